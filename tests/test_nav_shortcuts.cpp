// Verified shortcuts (graph-verified) and the navigation metrics the field uses: patch
// normalisation, the window test against a true revisit and a single-frame look-alike, the
// learned-proximity filter; ℓ, the tour's walk, SPL and shortcut precision by hand; and a
// session on a tour that laps its loop, where graph-verified beats the tour's SPL.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/nav/evaluate.h"
#include "core/nav/localise.h"
#include "core/nav/session.h"
#include "core/nav/shortcuts.h"
#include "tests/nav_decoders.h"

using namespace lm;

namespace {

// A walk of `count` feature rows (dimension 16) from `start`: steps in one random direction
// plus noise, so that frames farther apart in the walk look farther apart (distinct places).
MatrixRf random_walk(int count, std::mt19937& random, const Eigen::RowVectorXf& start) {
    std::normal_distribution<float> normal;
    Eigen::RowVectorXf drift(start.size());
    for (int j = 0; j < drift.size(); ++j) drift[j] = normal(random);
    drift *= 0.4f / drift.norm();
    MatrixRf out(count, start.size());
    Eigen::RowVectorXf x = start;
    for (int i = 0; i < count; ++i) {
        for (int j = 0; j < x.size(); ++j) x[j] += drift[j] + 0.1f * normal(random);
        out.row(i) = x;
    }
    return out;
}

// 120 frames: A (0..29) and B (30..59) are places walked once; 60..80 walk A's frames 5..25
// again in order (a true revisit), 81..119 a new place, in which frame 100 alone looks exactly
// like frame 15 (a single-frame look-alike).
MatrixRf revisit_features() {
    std::mt19937 random(5);
    std::normal_distribution<float> normal;
    MatrixRf f(120, 16);
    f.topRows(60) = random_walk(60, random, Eigen::RowVectorXf::Zero(16));
    for (int u = 0; u <= 20; ++u)
        for (int j = 0; j < 16; ++j) f(60 + u, j) = f(5 + u, j) + 0.03f * normal(random);
    f.bottomRows(39) = random_walk(39, random, Eigen::RowVectorXf::Constant(16, 8.f));
    f.row(100) = f.row(15);
    return f;
}

// Poses of a circular loop (radius 1.3 m) walked once in 80 frames of 0.1 m and 4.5 degrees,
// facing along the walk, then its first 40 poses again (80..119): a second lap over the same
// places in the same direction.
std::vector<Pose> lap_poses() {
    std::vector<Pose> poses;
    for (int i = 0; i < 120; ++i) {
        const double angle = 2 * M_PI * (i % 80) / 80.0;
        poses.push_back({i + 1, 1.3 * std::cos(angle), 1.3 * std::sin(angle), 0,
                         angle * 180 / M_PI + 90, 0, i % 80 < 40 ? "east" : "west"});
    }
    return poses;
}

}  // namespace

TEST_CASE("appearance features: grey patches at mean 0, and a plain image is all zeros", "[nav]") {
    MatrixRf frames(2, 8 * 8 * 3);
    std::mt19937 random(1);
    std::uniform_real_distribution<float> uniform(0.f, 1.f);
    for (int i = 0; i < frames.cols(); ++i) frames(0, i) = uniform(random);
    frames.row(1).setConstant(0.7f);
    const FeatureImages images = appearance_features(frames, 8, 8, 3, 4);
    const MatrixRf& f = images.rows;
    REQUIRE(f.rows() == 2);
    REQUIRE(f.cols() == 64);
    REQUIRE(images.width == 8);
    for (int by = 0; by < 8; by += 4)
        for (int bx = 0; bx < 8; bx += 4) {
            double sum = 0;
            for (int y = by; y < by + 4; ++y)
                for (int x = bx; x < bx + 4; ++x) sum += f(0, y * 8 + x);
            CHECK(sum == Approx(0).margin(1e-4));
        }
    CHECK(f.row(0).norm() > 1.f);
    CHECK(f.row(1).norm() == Approx(0).margin(1e-5));

    const FeatureImages pooled = appearance_features(frames, 8, 8, 3, 4, 2);
    REQUIRE(pooled.width == 4);
    REQUIRE(pooled.rows.cols() == 16);
    CHECK(pooled.rows(0, 5) == Approx((f(0, 18) + f(0, 19) + f(0, 26) + f(0, 27)) / 4));
    ShortcutOptions o;
    CHECK(feature_pool(o, 60) == 3);
    CHECK(feature_pool(o, 12) == 1);
    o.pool = 2;
    CHECK(feature_pool(o, 60) == 2);
}

TEST_CASE("verified shortcuts keep a revisit walked in order and drop a one-frame look-alike",
          "[nav]") {
    const FeatureImages images{revisit_features(), 16, 1};
    const MatrixRf& f = images.rows;
    ShortcutOptions o;
    o.shift_x = 0;  // feature vectors, not images
    const auto pairs = verified_shortcuts(images, MatrixRf(), o);
    int revisit = 0;
    for (const auto& [a, b] : pairs) {
        INFO(a << "-" << b);
        CHECK(a >= 5 - o.slack);
        CHECK(a <= 25 + o.slack);
        CHECK(std::abs(b - (a + 55)) <= o.slack);
        CHECK(b != 100);
        ++revisit;
    }
    CHECK(revisit >= 10);
    // The plain nearest-neighbour match takes the look-alike: frame 15's nearest far frame is 100.
    const Eigen::VectorXf d = (f.rowwise() - f.row(15)).rowwise().norm();
    int nearest = -1;
    for (int j = 0; j < f.rows(); ++j)
        if (std::abs(j - 15) > o.min_gap && (nearest < 0 || d[j] < d[nearest])) nearest = j;
    CHECK(nearest == 100);

    SECTION("a learned proximity that calls the revisit far removes it") {
        MatrixRf latents = MatrixRf::Zero(120, 2);
        for (int i = 60; i < 120; ++i) latents(i, 0) = 5;
        o.near_latent = 1;
        CHECK(verified_shortcuts(images, latents, o).empty());
    }
    SECTION("a window of one frame (w = 0) takes the look-alike too") {
        o.window = 0;
        o.neighbours = 1;
        bool alias = false;
        for (const auto& [a, b] : verified_shortcuts(images, MatrixRf(), o))
            alias = alias || b == 100;
        CHECK(alias);
    }
}

TEST_CASE("verified shortcuts find a revisit seen a few pixels to the side", "[nav]") {
    // 120 frames of 60 × 60: each shows its own random texture of 3 × 3 pixel cells, but frames
    // 60..80 show frames 5..25 again, moved 6 pixels sideways (a revisit a little off the line).
    const int size = 60, cell = 3, cells = size / cell;
    std::mt19937 random(3);
    std::uniform_real_distribution<float> uniform(0.f, 1.f);
    std::vector<MatrixRf> textures(99, MatrixRf(cells, cells));
    for (MatrixRf& t : textures)
        for (int i = 0; i < t.size(); ++i) t.data()[i] = uniform(random);
    MatrixRf frames(120, size * size * 3);
    for (int f = 0; f < 120; ++f) {
        const bool revisit = f >= 60 && f <= 80;
        const MatrixRf& t = textures[revisit ? f - 55 : f < 60 ? f : f - 21];
        const int shift = revisit ? 6 : 0;
        for (int c = 0; c < 3; ++c)
            for (int y = 0; y < size; ++y)
                for (int x = 0; x < size; ++x)
                    frames(f, (c * size + y) * size + x) =
                        t(y / cell, ((x + shift) % size) / cell) * (0.8f + 0.1f * c);
    }
    ShortcutOptions o;
    const FeatureImages images =
        appearance_features(frames, size, size, 3, o.patch, feature_pool(o, size));
    REQUIRE(images.width == 20);
    const auto pairs = verified_shortcuts(images, MatrixRf(), o);
    CHECK(pairs.size() >= 10);
    for (const auto& [a, b] : pairs) {
        INFO(a << "-" << b);
        CHECK(std::abs(b - (a + 55)) <= o.slack);
    }
    o.shift_x = 0;  // the same images compared in place: the revisit is not found
    CHECK(verified_shortcuts(images, MatrixRf(), o).size() < 3);
}

TEST_CASE("shortest walk, the tour's walk, SPL and shortcut precision by hand", "[nav]") {
    const std::vector<Pose> poses = {{1, 0.0, 0, 0, 0, 0, ""}, {2, 0.4, 0, 0, 0, 0, ""},
                                     {3, 0.8, 0, 0, 0, 0, ""}, {4, 0.1, 0, 0, 0, 0, ""},
                                     {5, 5.0, 0, 0, 0, 0, ""}, {6, 0.2, 0, 0, 90, 0, ""}};
    CHECK(*shortest_walk_m(poses, 0, 2) == Approx(0.8));
    CHECK(*shortest_walk_m(poses, 0, 3) == Approx(0.1));
    CHECK_FALSE(shortest_walk_m(poses, 0, 4).has_value());  // 4.2 m from anything
    CHECK_FALSE(shortest_walk_m(poses, 0, 5).has_value());  // a quarter turn away
    CHECK(tour_walk_m(poses, 0, 3) == Approx(0.4 + 0.4 + 0.7));
    CHECK(tour_walk_m(poses, 3, 0) == Approx(1.5));
    CHECK(spl(true, 2, 4) == Approx(0.5));
    CHECK(spl(true, 2, 1) == Approx(1.0));  // a walk shorter than ℓ (rounding) counts as ℓ
    CHECK(spl(false, 2, 2) == 0.0);
    int shortcuts = 0;
    const auto precision = shortcut_precision({{0, 1}, {0, 3}, {0, 2}, {2, 3}}, poses, shortcuts);
    CHECK(shortcuts == 2);  // (0,1) and (2,3) are tour edges
    CHECK(*precision == Approx(0.5));
    CHECK_FALSE(shortcut_precision({{0, 1}, {1, 2}}, poses, shortcuts).has_value());
    CHECK_FALSE(
        shortcut_precision({{0, 3}, {0, 2}}, {}, shortcuts).has_value());  // no poses: counted only
    CHECK(shortcuts == 2);
    const RouteMetrics m = route_metrics({0, 1, 2}, {0, 1, 2}, poses, {}, 0.8);
    CHECK(*m.spl == Approx(1.0));
    const RouteMetrics detour = route_metrics({0, 3, 1, 2, 1, 2}, {0, 1, 2}, poses, {}, 0.8);
    CHECK(*detour.spl == Approx(0.8 / 1.6));
}

TEST_CASE("limit share is the larger part of either limit a step uses, and the limits as text",
          "[nav]") {
    Pose a, b;
    b.x = 0.25;  // half the 0.5 m limit, no turn
    CHECK(limit_share(a, b) == Approx(0.5));
    b.yaw_deg = 27;  // 27 of 30 degrees outweighs half the distance
    CHECK(limit_share(a, b) == Approx(0.9));
    CHECK(within_limits(a, b));
    b.x = 0.6;  // past the distance limit: more than all of it
    CHECK(limit_share(a, b) == Approx(1.2));
    CHECK_FALSE(within_limits(a, b));
    a.yaw_deg = 170, b.yaw_deg = -175;  // 15 degrees across the wrap
    b.x = 0;
    CHECK(limit_share(a, b) == Approx(0.5));
    CHECK(limits_text() == "0.5 m and 30°");
    CHECK(limits_text(0.5) == "0.25 m and 15°");
    CHECK(limits_text(2, true) == "1 m and 60 deg");
}

TEST_CASE("distinct ratio compares like with like: a long tour segment is not > 1", "[nav]") {
    std::vector<Pose> poses;
    for (int i = 0; i < 300; ++i) poses.push_back({i + 1, 0.05 * i, 0, 0, 0, 0, ""});
    std::vector<int> segment(300), ideal;
    for (int i = 0; i < 300; ++i) segment[i] = i;
    for (int i = 0; i < 300; i += 10) ideal.push_back(i);  // 30 distinct frames, 0.5 m apart
    const RouteMetrics m = route_metrics(segment, ideal, poses);
    CHECK(m.distinct_frames == 300);
    CHECK(m.distinct_sampled == 30);
    CHECK(m.distinct_ratio == Approx(1.0));
    CHECK(route_metrics({0, 0, 0, 299}, ideal, poses).distinct_ratio == Approx(2.0 / 30));
}

TEST_CASE("graph-verified on a tour that laps its loop: shortcuts right, SPL above the tour's",
          "[nav]") {
    test::LinearDecoder decoder(3, 12 * 12 * 3, 2);
    const std::vector<Pose> poses = lap_poses();
    NavData data;
    data.decoder = &decoder;
    data.width = data.height = 12;
    data.channels = 3;
    data.poses = poses;
    data.latents.resize(120, 3);
    // Images are a fixed random function of the pose, so the second lap sees what the first saw.
    std::mt19937 random(9);
    std::normal_distribution<float> normal;
    Eigen::MatrixXf phase(432, 4);
    for (int i = 0; i < phase.size(); ++i) phase.data()[i] = normal(random);
    data.frames.resize(120, 432);
    for (int i = 0; i < 120; ++i) {
        const Pose& p = poses[i];
        const double yaw = p.yaw_deg * M_PI / 180;
        data.latents.row(i) << float(p.x), float(p.y), float(0.3 * std::cos(yaw));
        for (int c = 0; c < 432; ++c)
            data.frames(i, c) =
                float(0.5 + 0.4 * std::sin(2.5 * phase(c, 0) * p.x + 2.5 * phase(c, 1) * p.y +
                                           phase(c, 2) * std::cos(yaw) + phase(c, 3)));
    }
    data.key = "test-lap";
    NavSession session(std::move(data));
    PlanSettings settings;
    settings.planner.points = 20;
    settings.planner.graph.shortcuts.patch = 4;
    const nlohmann::json plan = session.plan(110, 10, "graph-verified", settings);
    REQUIRE(plan["graph"]["shortcuts"].get<int>() > 0);
    CHECK(plan["graph"]["shortcut_precision"] == 1.0);
    CHECK(plan["metrics"]["followable"] == true);
    CHECK(plan["route"].size() < 30);  // across the laps, not 100 frames back along the tour
    CHECK(plan["metrics"]["spl"].get<double>() > 0.9);

    const nlohmann::json bench = session.benchmark(30, 2, {"graph-verified", "tour"}, settings);
    CHECK(bench["shortcut_pairs"].get<int>() > 0);
    const auto& verified = bench["planners"][0];
    const auto& tour = bench["planners"][1];
    CHECK(verified["followable_rate"] == 1.0);
    CHECK(tour["followable_rate"] == 1.0);
    CHECK(verified["spl"].get<double>() > tour["spl"].get<double>());
    CHECK(verified["spl_shortcut"].get<double>() > tour["spl_shortcut"].get<double>() + 0.15);
    CHECK(verified["graph"]["shortcut_precision"] == 1.0);
    CHECK(tour["graph"]["shortcuts"] == 0);
}

TEST_CASE("shift-tolerant localisation finds a turned view that pixels miss", "[nav][localise]") {
    const int w = 60, h = 60, c = 3;
    const ShiftMatchOptions o = shift_match_options(w, h);
    CHECK(o.block == 4);
    CHECK(o.shift_x == 5);
    CHECK(o.shift_y == 2);
    CHECK(o.cell == 5);
    CHECK(o.cell_shift_x == 4);
    CHECK(o.cell_shift_y == 1);
    CHECK(shift_match_options(20, 20).block == 1);
    CHECK(shift_match_options(20, 20).cell == 2);
    // Frame 0: vertical stripes of period 24 px; frame 1: their mean, flat. The view is frame 0
    // turned by 8 px (a third of a period): nearer the flat frame in pixels, the same place.
    auto stripes = [&](int offset) {
        RowVectorRf image(w * h * c);
        for (int ch = 0; ch < c; ++ch)
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    image[(ch * h + y) * w + x] =
                        0.5f + 0.3f * float(std::sin(2 * M_PI * (x + offset) / 24.0));
        return image;
    };
    MatrixRf frames(2, w * h * c);
    frames.row(0) = stripes(0);
    frames.row(1).setConstant(0.5f);
    MatrixRf views(1, w * h * c);
    views.row(0) = stripes(8);
    CHECK((views.row(0) - frames.row(1)).squaredNorm() <
          (views.row(0) - frames.row(0)).squaredNorm());
    CHECK(nearest_shifted(frames, views, w, h, c, o) == std::vector<int>{0});
    CHECK(nearest_shifted(frames, views, w, h, c, ShiftMatchOptions{4, 0, 0}) ==
          std::vector<int>{1});
    CHECK(nearest_shifted(frames, views, w, h, c, ShiftMatchOptions{4, 5, 2, 0, 9, 0, 0}) ==
          std::vector<int>{0});
    CHECK(parse_localiser("appearance") == Localiser::appearance);
    CHECK_THROWS_WITH(parse_localiser("ssim"), Catch::Contains("--localise"));
}

TEST_CASE("gradient histograms: one orientation per edge, unit cells, flat cells zero",
          "[nav][localise]") {
    const int w = 8, h = 4, c = 3, cell = 4, bins = 4;
    // Left cell: a vertical edge (brightness rises with x), a horizontal gradient: bin 0.
    // Right cell: brightness rises with y, a vertical gradient at 90°: bin 2 of 4.
    MatrixRf image(1, w * h * c);
    for (int ch = 0; ch < c; ++ch)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                image(0, (ch * h + y) * w + x) = x < cell ? 0.1f * float(x) : 0.2f * float(y);
    const MatrixRf g = gradient_histograms(image, w, h, c, cell, bins);
    REQUIRE(g.cols() == bins * 2);
    auto at = [&](int bin, int cx) { return g(0, bin * 2 + cx); };
    // Pixels at x = 3, 4 straddle the two cells' ramps, so each cell is mostly, not only, its
    // own orientation; both are scaled to unit length.
    CHECK(at(0, 0) > 0.9f);
    CHECK(at(2, 1) > 0.9f);
    for (int cx = 0; cx < 2; ++cx) {
        float squares = 0;
        for (int b = 0; b < bins; ++b) squares += at(b, cx) * at(b, cx);
        CHECK(squares == Approx(1.0f));
    }
    const MatrixRf flat =
        gradient_histograms(MatrixRf::Constant(1, w * h * c, 0.5f), w, h, c, cell, bins);
    CHECK(flat.isZero());
}

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <set>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/nav/evaluate.h"
#include "core/nav/graph.h"
#include "core/nav/planner.h"
#include "core/nav/route.h"
#include "tests/nav_decoders.h"
#include "tests/support.h"

using namespace lm;

namespace {

// Largest distance of any path row from the straight line through its ends.
double max_off_line(const MatrixRf& path) {
    const RowVectorRf a = path.row(0), d = (path.row(path.rows() - 1) - path.row(0)).normalized();
    double worst = 0;
    for (int i = 0; i < path.rows(); ++i) {
        const RowVectorRf v = path.row(i) - a;
        worst = std::max(worst, static_cast<double>((v - v.dot(d) * d).norm()));
    }
    return worst;
}

PlanQuery query_of(const RowVectorRf& from, const RowVectorRf& to, int from_node = -1,
                   int to_node = -1) {
    PlanQuery q;
    q.from = from;
    q.to = to;
    q.from_node = from_node;
    q.to_node = to_node;
    return q;
}

RowVectorRf row(std::initializer_list<float> values) {
    RowVectorRf r(values.size());
    int i = 0;
    for (float v : values) r(i++) = v;
    return r;
}

}  // namespace

TEST_CASE("with a linear decoder every planner's path is the straight line", "[nav]") {
    test::LinearDecoder decoder(3, 12, 7);
    const RowVectorRf from = row({-1.0f, 0.5f, 2.0f}), to = row({2.0f, -1.0f, 0.0f});
    // Training latents: 12 points on the segment plus 30 scattered off it.
    MatrixRf latents(42, 3);
    for (int i = 0; i < 12; ++i)
        latents.row(i) = from + (to - from) * (static_cast<float>(i) / 11.0f);
    std::mt19937 random(5);
    std::normal_distribution<float> normal;
    for (int i = 12; i < 42; ++i)
        for (int c = 0; c < 3; ++c) latents(i, c) = 2.0f * normal(random);
    GraphOptions graph_options;
    graph_options.k = 6;
    auto graph =
        std::make_shared<const LatentGraph>(build_latent_graph(decoder, latents, graph_options));
    PlannerOptions options;
    options.points = 20;
    for (const auto& name : planner_names()) {
        INFO(name);
        const auto planner = make_planner(name, options, graph);
        const PlanResult result = planner->plan(decoder, query_of(from, to, 0, 11));
        REQUIRE(result.path.rows() == 20);
        CHECK((result.path.row(0) - from).norm() == 0.0f);
        CHECK((result.path.row(19) - to).norm() == 0.0f);
        CHECK(max_off_line(result.path) < 1e-4);
        if (is_graph_planner(name)) {
            CHECK(result.graph_route.size() == 20);
            for (int r : result.graph_route) CHECK(r < 12);
        }
    }
}

TEST_CASE("gd-energy on an embedded sphere converges to the great circle", "[nav]") {
    test::SphereDecoder decoder;
    const float deg = static_cast<float>(M_PI / 180.0);
    const RowVectorRf from = row({60 * deg, -60 * deg}), to = row({60 * deg, 60 * deg});
    const Eigen::Vector3f normal = test::SphereDecoder::point(from(0), from(1))
                                       .cross(test::SphereDecoder::point(to(0), to(1)))
                                       .normalized();
    auto worst_angle = [&](const MatrixRf& path) {
        const MatrixRf x = decoder.decode(path);
        double worst = 0;
        for (int i = 0; i < x.rows(); ++i)
            worst = std::max(
                worst, std::asin(std::abs(static_cast<double>(normal.dot(decoder.unembed(x, i))))) *
                           180 / M_PI);
        return worst;
    };
    PlannerOptions options;
    options.points = 20;
    options.sweeps = 300;
    options.tolerance = 0;
    const PlanResult straight =
        make_planner("straight", options)->plan(decoder, query_of(from, to));
    CHECK(worst_angle(straight.path) > 10.0);
    const PlanResult energy = make_planner("gd-energy", options)->plan(decoder, query_of(from, to));
    INFO("sweeps " << energy.sweeps << " final energy " << energy.energy_history.back());
    CHECK(worst_angle(energy.path) < 1.0);
    // Evenly spaced: every decoded step is within 2% of the mean step.
    const MatrixRf x = decoder.decode(energy.path);
    const double mean = polyline_length(x) / 19.0;
    for (int i = 0; i + 1 < 20; ++i)
        CHECK(std::abs((x.row(i + 1) - x.row(i)).norm() - mean) < 0.02 * mean);
    for (size_t i = 1; i < energy.energy_history.size(); ++i)
        CHECK(energy.energy_history[i] <= energy.energy_history[i - 1]);
}

// The wavefront batches updates j + 2s = const; each must see what the in-order sweep gives it.
// The sphere decoder works row by row, so batching cannot change its rounding: results are equal.
TEST_CASE("gd-length's wavefront makes exactly the in-order sweep's updates", "[nav]") {
    test::SphereDecoder decoder;
    const float deg = static_cast<float>(M_PI / 180.0);
    const PlanQuery query = query_of(row({20 * deg, 0}), row({150 * deg, 100 * deg}));
    for (const int points : {3, 4, 13})
        for (const double tolerance : {0.0, 2e-3}) {
            PlannerOptions options;
            options.points = points;
            options.sweeps = 30;
            options.tolerance = tolerance;
            const PlanResult wavefront = make_planner("gd-length", options)->plan(decoder, query);
            options.sequential = true;
            const PlanResult in_order = make_planner("gd-length", options)->plan(decoder, query);
            INFO(points << " points, tolerance " << tolerance << ", sweeps " << in_order.sweeps);
            CHECK(wavefront.sweeps == in_order.sweeps);
            CHECK(wavefront.length_history == in_order.length_history);
            CHECK(wavefront.path == in_order.path);
            if (tolerance == 0)
                CHECK(in_order.sweeps == 30);
            else if (points == 13)
                CHECK(in_order.sweeps < 30);  // the stop (and the wavefront's rollback) ran
        }
}

namespace {

// The thesis's update written plainly (Eq 5.2–5.3, one point at a time, in order, with the
// planner's step rule): trial step t of the local spacing along the normalised gradient,
// halved up to 6 times until the point's two segments shrink; the next trial is 1.5t, at most
// 1, or, once a kept step gave a convex fit, the curvature rule written out below.
MatrixRf plain_gd_length(const LatentDecoder& decoder, const PlanQuery& query, int points,
                         int sweeps, double step) {
    MatrixRf z = straight_path(query.from, query.to, points);
    MatrixRf x = decoder.decode(z);
    // Per point: the first trial without a curvature, and the curvature of the quadratic
    // through the last kept step (0: none). The planner's rule, written out plainly.
    std::vector<double> trial(points, step), curvature(points, 0.0);
    for (int s = 0; s < sweeps; ++s)
        for (int i = 1; i + 1 < points; ++i) {
            const float na = (x.row(i) - x.row(i - 1)).norm(),
                        nb = (x.row(i + 1) - x.row(i)).norm();
            MatrixRf u = MatrixRf::Zero(1, x.cols());
            if (na > 0) u.row(0) += (x.row(i) - x.row(i - 1)) / na;
            if (nb > 0) u.row(0) += (x.row(i) - x.row(i + 1)) / nb;
            const double f0 = static_cast<double>(na) + static_cast<double>(nb);
            const MatrixRf zi = z.row(i);
            const MatrixRf grad = decoder.vjp(zi, u);
            const float gnorm = grad.norm(), spacing = 0.5f * (z.row(i + 1) - z.row(i - 1)).norm();
            if (!(gnorm > 0 && spacing > 0)) continue;
            const float scale = spacing / gnorm;
            double t = trial[i];
            if (curvature[i] > 0)
                t = std::min({1.5 * gnorm / (curvature[i] * spacing), 4.0 * trial[i], 1.0});
            bool accepted = false;
            for (int attempt = 0; attempt < 6 && !accepted; ++attempt) {
                const MatrixRf candidate = zi - static_cast<float>(t * scale) * grad;
                const MatrixRf image = decoder.decode(candidate);
                const float ca = (image.row(0) - x.row(i - 1)).norm(),
                            cb = (x.row(i + 1) - image.row(0)).norm();
                const double f = static_cast<double>(ca) + static_cast<double>(cb);
                if (f < f0) {
                    z.row(i) = candidate.row(0);
                    x.row(i) = image.row(0);
                    trial[i] = std::min(1.5 * t, 1.0);
                    const double d = t * spacing;
                    curvature[i] = std::max(0.0, 2 * (f - f0 + gnorm * d) / (d * d));
                    accepted = true;
                } else {
                    t *= 0.5;
                }
            }
            if (!accepted) trial[i] = t;
        }
    return z;
}

}  // namespace

TEST_CASE("gd-length makes the plain in-order update's steps, whatever it batches", "[nav]") {
    // The sphere decoder works row by row, so batching cannot change its rounding: the
    // wavefront, with its batched VJPs and backtracking rounds, must give the plain update's
    // path bit for bit.
    test::SphereDecoder decoder;
    const float deg = static_cast<float>(M_PI / 180.0);
    const PlanQuery query = query_of(row({20 * deg, 0}), row({150 * deg, 100 * deg}));
    for (const int points : {3, 13, 30}) {
        PlannerOptions options;
        options.points = points;
        options.sweeps = 25;
        options.tolerance = 0;
        const PlanResult planned = make_planner("gd-length", options)->plan(decoder, query);
        INFO(points << " points");
        REQUIRE(planned.sweeps == 25);  // the reference runs every sweep
        CHECK(planned.path == plain_gd_length(decoder, query, points, 25, options.step));
    }
}

TEST_CASE("gd-length never increases the decoded length", "[nav]") {
    test::SphereDecoder decoder;
    const float deg = static_cast<float>(M_PI / 180.0);
    PlannerOptions options;
    options.points = 30;
    options.sweeps = 40;
    options.tolerance = 0;
    for (const bool sequential : {false, true})
        for (const auto& [a, b] : {std::pair{row({60 * deg, -60 * deg}), row({60 * deg, 60 * deg})},
                                   std::pair{row({20 * deg, 0}), row({150 * deg, 100 * deg})}}) {
            options.sequential = sequential;
            const PlanResult result =
                make_planner("gd-length", options)->plan(decoder, query_of(a, b));
            REQUIRE(result.length_history.size() >= 2);
            for (size_t i = 1; i < result.length_history.size(); ++i)
                CHECK(result.length_history[i] <= result.length_history[i - 1]);
            CHECK(result.length_history.back() < result.length_history.front());
            CHECK(result.length_history.back() ==
                  Approx(decoded_length(decoder, result.path)).epsilon(1e-5));
            CHECK(result.path.row(0) == a);
            CHECK(result.path.row(29) == b);
        }
    // The great-circle arc is the lower bound (chords of an arc are shorter than the arc).
    const Eigen::Vector3f p = test::SphereDecoder::point(60 * deg, -60 * deg),
                          q = test::SphereDecoder::point(60 * deg, 60 * deg);
    const double arc = std::acos(static_cast<double>(p.dot(q)));
    // Gauss–Seidel on the length needs O(N²) sweeps: few points, many sweeps.
    options.points = 8;
    options.sweeps = 400;
    const PlanResult result =
        make_planner("gd-length", options)
            ->plan(decoder, query_of(row({60 * deg, -60 * deg}), row({60 * deg, 60 * deg})));
    INFO("sweeps " << result.sweeps << " first " << result.length_history.front() << " last "
                   << result.length_history.back() << " arc " << arc);
    CHECK(result.length_history.back() <= arc * 1.001);
    CHECK(result.length_history.front() > arc * 1.02);
}

TEST_CASE("graph search finds the true shortest path on a hand-built graph", "[nav]") {
    // 0-1-2-5 costs 3; 0-3-4-5 costs 2.5; 0-5 directly costs 4; node 6 is alone.
    MatrixRf nodes = MatrixRf::Zero(7, 2);
    for (int i = 0; i < 7; ++i) nodes(i, 0) = static_cast<float>(i);
    const LatentGraph graph = graph_from_edges(nodes, {{0, 1, 1},
                                                       {1, 2, 1},
                                                       {2, 5, 1},
                                                       {0, 3, 0.5f},
                                                       {3, 4, 1},
                                                       {4, 5, 1},
                                                       {0, 5, 4},
                                                       {1, 4, 2}});
    const GraphPath path = shortest_path(graph, 0, 5);
    CHECK(path.nodes == std::vector<int>{0, 3, 4, 5});
    CHECK(path.length == Approx(2.5));
    CHECK(shortest_path(graph, 5, 0).nodes == std::vector<int>{5, 4, 3, 0});
    CHECK(shortest_path(graph, 2, 2).nodes == std::vector<int>{2});
    CHECK(graph.edge_count() == 8);
    const auto components = connected_components(graph);
    CHECK(components[0] == components[5]);
    CHECK(components[6] != components[0]);
    CHECK_THROWS_AS(shortest_path(graph, 0, 6), InputError);
    try {
        shortest_path(graph, 0, 6);
    } catch (const InputError& e) {
        CHECK(std::string(e.what()).find("frames 1 and 7") != std::string::npos);
        CHECK(std::string(e.what()).find("different components") != std::string::npos);
    }
    // The planner reports it the same way, not by crashing.
    PlannerOptions options;
    options.points = 10;
    const auto planner = make_planner("graph", options, std::make_shared<const LatentGraph>(graph));
    test::LinearDecoder decoder(2, 4, 1);
    CHECK_THROWS_AS(planner->plan(decoder, query_of(nodes.row(0), nodes.row(6), 0, 6)), InputError);
    const PlanResult result = planner->plan(decoder, query_of(nodes.row(0), nodes.row(5), 0, 5));
    CHECK(result.graph_nodes == std::vector<int>{0, 3, 4, 5});
    std::vector<int> distinct;
    for (int r : result.graph_route)
        if (distinct.empty() || distinct.back() != r) distinct.push_back(r);
    CHECK(distinct == std::vector<int>{0, 3, 4, 5});
}

TEST_CASE("the tour planner follows the recorded tour and its route keeps every frame", "[nav]") {
    // 30 latent points along a closed loop: frame 0 and 29 are neighbours in latent space,
    // so a k-NN graph jumps the seam, while the tour alone walks the whole way round.
    const int n = 30;
    MatrixRf latents(n, 2);
    for (int i = 0; i < n; ++i) {
        const double t = 2 * M_PI * i / n;
        latents(i, 0) = static_cast<float>(std::cos(t));
        latents(i, 1) = static_cast<float>(std::sin(t));
    }
    test::LinearDecoder decoder(2, 4, 1);
    GraphOptions base;
    base.k = 2;
    const GraphOptions tour_options = graph_options_for("tour", base);
    CHECK(tour_options.k == 0);
    CHECK(tour_options.tour_edges);
    CHECK(graph_options_for("graph", base).k == 2);
    CHECK_FALSE(graph_options_for("graph", base).tour_edges);
    const auto tour_graph =
        std::make_shared<const LatentGraph>(build_latent_graph(decoder, latents, tour_options));
    CHECK(tour_graph->edge_count() == n - 1);
    const auto knn_graph =
        std::make_shared<const LatentGraph>(build_latent_graph(decoder, latents, base));

    PlannerOptions options;
    options.points = 10;  // fewer than the 28 frames between frame 1 and frame 28
    const PlanQuery q = query_of(latents.row(1), latents.row(28), 1, 28);
    const PlanResult tour = make_planner("tour", options, tour_graph)->plan(decoder, q);
    std::vector<int> expected;
    for (int i = 1; i <= 28; ++i) expected.push_back(i);
    CHECK(tour.graph_nodes == expected);
    CHECK(tour.graph_route == expected);  // all 28 frames, not 10 of them
    CHECK(tour.path.rows() == 10);
    const PlanResult knn = make_planner("graph", options, knn_graph)->plan(decoder, q);
    CHECK(knn.graph_nodes == std::vector<int>{1, 0, 29, 28});  // across the seam
    CHECK(knn.graph_route.size() == 10);                       // short paths are resampled up to N
    CHECK(planner_order("tour") == 6);
    CHECK(figure_preference("gd-length") < figure_preference("tour"));
    CHECK(figure_preference("tour") < figure_preference("straight"));
}

TEST_CASE("graph edge weights are decoded segment lengths, and the cache round-trips", "[nav]") {
    test::LinearDecoder decoder(2, 5, 3);
    MatrixRf latents(30, 2);
    std::mt19937 random(9);
    std::uniform_real_distribution<float> uniform(-1, 1);
    for (int i = 0; i < latents.size(); ++i) latents.data()[i] = uniform(random);
    for (bool jvp : {false, true}) {
        GraphOptions options;
        options.k = 4;
        options.jvp = jvp;
        options.tour_edges = true;
        const LatentGraph graph = build_latent_graph(decoder, latents, options);
        for (int a = 0; a < 30; ++a) {
            CHECK(graph.adjacency[a].size() >= 4);
            for (const auto& [b, w] : graph.adjacency[a]) {
                const float expected =
                    ((latents.row(b) - latents.row(a)) * decoder.matrix().transpose()).norm();
                CHECK(w == Approx(expected).epsilon(1e-4));
            }
        }
        for (int a = 0; a + 1 < 30; ++a) {  // tour edges present
            bool found = false;
            for (const auto& [b, w] : graph.adjacency[a]) found = found || b == a + 1;
            CHECK(found);
        }
        test::TempDir dir("graph");
        const auto file = dir / "graph-k4.bin";
        save_graph(file, graph, "model-abc");
        const auto loaded = load_graph(file, "model-abc");
        REQUIRE(loaded);
        CHECK(loaded->nodes == graph.nodes);
        CHECK(loaded->adjacency == graph.adjacency);
        CHECK_FALSE(load_graph(file, "model-xyz"));
        CHECK_FALSE(load_graph(dir / "missing.bin", "model-abc"));
        std::string bytes = read_file(file);
        bytes[bytes.size() / 2] ^= 0x5a;
        write_file_atomic(file, bytes);
        CHECK_FALSE(load_graph(file, "model-abc"));

        // The latent cache shares the framing: round trip, another key, damage.
        const auto latents_file = dir / "latents.bin";
        save_latents(latents_file, latents, "model-abc|data");
        const auto read_back = load_latents(latents_file, "model-abc|data");
        REQUIRE(read_back);
        CHECK(*read_back == latents);
        CHECK_FALSE(load_latents(latents_file, "model-abc|other"));
        CHECK_FALSE(load_latents(file, "model-abc"));  // a graph file is not a latent file
        bytes = read_file(latents_file);
        bytes[bytes.size() - 9] ^= 0x01;
        write_file_atomic(latents_file, bytes);
        CHECK_FALSE(load_latents(latents_file, "model-abc|data"));
    }
}

namespace {
// Features = the first two pixels, doubled: matching in them ignores every other pixel.
struct FirstPixels : ImageFeatures {
    MatrixRf features(const MatrixRf& images) const override { return 2.0f * images.leftCols(2); }
};
}  // namespace

TEST_CASE("feature similarity matches in the features' space", "[nav]") {
    const int w = 2, h = 2, c = 1;
    MatrixRf frames(3, 4);
    frames << 0, 0, 9, 9,  //
        1, 1, 0, 0,        //
        5, 5, 1, 1;
    FrameMatcher matcher(frames, w, h, c);
    CHECK_FALSE(matcher.has_features());
    MatrixRf query(1, 4);
    query << 0.9f, 1.2f, 9, 9;  // pixels: frame 0; first two pixels: frame 1
    CHECK(matcher.nearest_euclidean(query) == std::vector<int>{0});
    CHECK_THROWS_WITH(matcher.nearest_feature(query), Catch::Contains("--similarity"));
    const FirstPixels features;
    int asked = 0;
    matcher.use_features(&features, [&](const MatrixRf& f) {
        ++asked;
        return features.features(f);
    });
    CHECK(asked == 0);  // nothing computed until a match needs it
    matcher.prepare(Similarity::euclidean);
    CHECK(asked == 0);
    matcher.prepare(Similarity::feature);  // computed ahead of the first match
    CHECK(asked == 1);
    CHECK(matcher.nearest_feature(query) == std::vector<int>{1});
    CHECK(matcher.nearest_feature(query) == std::vector<int>{1});
    CHECK(asked == 1);  // once
    CHECK(parse_similarity("feature") == Similarity::feature);
    CHECK(similarity_name(Similarity::feature) == "feature");
}

TEST_CASE("route matching equals brute force", "[nav]") {
    std::mt19937 random(11);
    std::uniform_real_distribution<float> uniform(0, 1);
    const int w = 6, h = 5, c = 3, n = 40;
    MatrixRf frames(n, w * h * c), latents(n, 4), queries(15, w * h * c), zq(15, 4);
    for (int i = 0; i < frames.size(); ++i) frames.data()[i] = uniform(random);
    for (int i = 0; i < latents.size(); ++i) latents.data()[i] = uniform(random);
    for (int i = 0; i < queries.size(); ++i) queries.data()[i] = uniform(random);
    for (int i = 0; i < zq.size(); ++i) zq.data()[i] = uniform(random);
    queries.row(3) = frames.row(17);  // exact copies must match themselves
    zq.row(4) = latents.row(22);
    const FrameMatcher matcher(frames, w, h, c, latents);
    const auto euclid = matcher.nearest_euclidean(queries);
    const auto latent = matcher.nearest_latent(zq);
    const auto ssim = matcher.nearest_ssim(queries);
    for (int q = 0; q < 15; ++q) {
        int best_e = 0, best_l = 0, best_s = 0;
        double score_s = -1e9;
        for (int f = 0; f < n; ++f) {
            if ((queries.row(q) - frames.row(f)).squaredNorm() <
                (queries.row(q) - frames.row(best_e)).squaredNorm())
                best_e = f;
            if ((zq.row(q) - latents.row(f)).squaredNorm() <
                (zq.row(q) - latents.row(best_l)).squaredNorm())
                best_l = f;
            const double s = matcher.ssim(queries.row(q).data(), frames.row(f).data());
            if (s > score_s) score_s = s, best_s = f;
        }
        CHECK(euclid[q] == best_e);
        CHECK(latent[q] == best_l);
        CHECK(ssim[q] == best_s);
    }
    CHECK(euclid[3] == 17);
    CHECK(ssim[3] == 17);
    CHECK(latent[4] == 22);
    CHECK(matcher.ssim(frames.row(2).data(), frames.row(2).data()) == Approx(1.0).epsilon(1e-5));
    CHECK(parse_similarity("ssim") == Similarity::ssim);
    CHECK_THROWS_AS(parse_similarity("cosine"), InputError);

    // The benchmark's shape class (50 queries against 1000 frames), where the GEMM runs its
    // large-matrix kernels on both threads.
    MatrixRf many(1000, 300), asked(50, 300);
    for (int i = 0; i < many.size(); ++i) many.data()[i] = uniform(random);
    for (int i = 0; i < asked.size(); ++i) asked.data()[i] = uniform(random);
    asked.row(7) = many.row(999);
    const Eigen::VectorXf norms = many.rowwise().squaredNorm();
    const auto nearest = nearest_rows(asked, many, norms);
    for (int q = 0; q < 50; ++q) {
        Eigen::Index best = 0;
        (many.rowwise() - asked.row(q)).rowwise().squaredNorm().minCoeff(&best);
        CHECK(nearest[q] == best);
    }
    CHECK(nearest[7] == 999);
}

TEST_CASE("resampling keeps every node of a short path and spaces a long one by arc length",
          "[nav]") {
    MatrixRf nodes(6, 1);
    for (int i = 0; i < 6; ++i) nodes(i, 0) = static_cast<float>(i * i);
    std::vector<int> rows;
    const MatrixRf path = resample_node_path(nodes, {0, 2, 5}, {4.0, 21.0}, 10, rows);
    std::vector<int> distinct;
    for (int r : rows)
        if (distinct.empty() || distinct.back() != r) distinct.push_back(r);
    CHECK(distinct == std::vector<int>{0, 2, 5});
    CHECK(path(0, 0) == 0.0f);
    CHECK(path(9, 0) == 25.0f);
    for (int i = 1; i < 10; ++i) CHECK(path(i, 0) >= path(i - 1, 0));
    const MatrixRf long_path =
        resample_node_path(nodes, {0, 1, 2, 3, 4, 5}, {1, 3, 5, 7, 9}, 3, rows);
    CHECK(rows == std::vector<int>{0, 3, 5});  // arc 0, 12.5 (nearest node 3 at 9..16), 25
    CHECK(long_path(1, 0) == Approx(12.5f));
}

TEST_CASE("the pose-graph ideal route is followable by construction", "[nav]") {
    // An L-shaped corridor: 0.2 m steps east, a turn in 15-degree steps, 0.2 m steps north,
    // shuffled into a random frame order, plus far-away distractors.
    std::vector<Pose> poses;
    for (int i = 0; i <= 10; ++i) poses.push_back({0, 0.2 * i, 0, 0, 0, 0, "hall"});
    for (int t = 1; t <= 6; ++t) poses.push_back({0, 2.0, 0, 0, 15.0 * t, 0, "hall"});
    for (int i = 1; i <= 10; ++i) poses.push_back({0, 2.0, 0.2 * i, 0, 90, 0, "kitchen"});
    for (int i = 0; i < 5; ++i) poses.push_back({0, 10.0 + i, 10.0, 0, 0, 0, "garden"});
    std::mt19937 random(4);
    std::shuffle(poses.begin(), poses.end(), random);
    int start = -1, goal = -1;
    for (int i = 0; i < static_cast<int>(poses.size()); ++i) {
        poses[i].frame = i + 1;
        if (poses[i].x == 0 && poses[i].y == 0) start = i;
        if (poses[i].x == 2.0 && std::abs(poses[i].y - 2.0) < 1e-9) goal = i;
    }
    const auto ideal = ideal_route_from_poses(poses, start, goal, 50);
    REQUIRE(ideal.size() == 50);
    CHECK(ideal.front() == start);
    CHECK(ideal.back() == goal);
    const RouteMetrics m = route_metrics(ideal, ideal, poses);
    CHECK(*m.followable);
    CHECK(*m.max_step_m <= 0.5);
    CHECK(*m.max_heading_deg <= 30);
    CHECK(*m.length_ratio == Approx(1.0));
    CHECK(*m.length_m == Approx(4.0).margin(0.6));
    CHECK(m.rooms == std::vector<std::string>{"hall", "kitchen"});
    int garden = 0;
    while (poses[garden].room != "garden") ++garden;
    CHECK_THROWS_AS(ideal_route_from_poses(poses, start, garden, 50), InputError);
}

TEST_CASE("route metrics on hand-made routes", "[nav]") {
    std::vector<Pose> poses = {{1, 0.0, 0, 0, 0, 0, "a"},
                               {2, 0.3, 0, 0, 10, 0, "a"},
                               {3, 0.6, 0, 0, 50, 0, "b"},
                               {4, 1.5, 0, 0, 350, 0, "c"},
                               {5, 0.45, 0, 0, 0, 0, "a"}};
    const std::vector<int> ideal = {0, 1, 4, 2, 2, 3};
    const RouteMetrics jump = route_metrics({0, 0, 2, 3, 3, 3}, ideal, poses);
    CHECK(jump.distinct_frames == 3);
    CHECK(jump.distinct_ideal == 5);
    CHECK(jump.distinct_ratio == Approx(0.6));
    CHECK(jump.step_m.size() == 5);
    CHECK(*jump.max_step_m == Approx(0.9));
    CHECK(*jump.max_heading_deg == Approx(60.0));  // 50 -> 350 is a 60 degree turn
    CHECK_FALSE(*jump.followable);
    CHECK(*jump.length_m == Approx(1.5));
    CHECK(*jump.ideal_length_m == Approx(1.5));
    CHECK(*jump.length_ratio == Approx(1.0));
    CHECK(jump.rooms == std::vector<std::string>{"a", "b", "c"});
    const RouteMetrics smooth = route_metrics({0, 1, 4}, ideal, poses);
    CHECK(smooth.followable.value());  // steps 0.3 and 0.15 m, turns of 10 degrees
    CHECK(*smooth.length_ratio == Approx(0.45 / 1.5));
    CHECK_FALSE(route_metrics({0, 1, 4, 2}, ideal, poses).followable.value());  // a 50 degree turn
    const RouteMetrics none = route_metrics({0, 1}, {0, 1}, {});
    CHECK_FALSE(none.followable.has_value());
    CHECK(to_json(none)["followable"].is_null());
    CHECK(to_json(jump)["distinct_rooms"] == 3);
}

TEST_CASE("unknown planner and bad point counts are input errors", "[nav]") {
    CHECK_THROWS_AS(make_planner("dijkstra", {}), InputError);
    PlannerOptions options;
    options.points = 1;
    CHECK_THROWS_AS(make_planner("straight", options), InputError);
}

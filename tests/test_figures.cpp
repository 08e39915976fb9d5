// Figure builders: every catalogue figure from a small synthetic run, determinism, goldens.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "core/common/files.h"
#include "render/figures/figures.h"
#include "render/figures/figures_common.h"
#include "render/figures/kmeans.h"
#include "render/figures/run_figures.h"
#include "render/figures/synthetic.h"
#include "tests/support.h"

using namespace lm;

namespace {

bool non_uniform(const Image8& image) {
    std::set<std::uint32_t> colours;
    for (std::size_t p = 0; p + 2 < image.data.size() && colours.size() < 20; p += image.channels)
        colours.insert((image.data[p] << 16) | (image.data[p + 1] << 8) | image.data[p + 2]);
    return colours.size() >= 20;
}

double mean_abs_difference(const Image8& a, const Image8& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.data.size(); ++i) s += std::abs(int(a.data[i]) - int(b.data[i]));
    return s / double(a.data.size());
}

const TileShape k_small{24, 24, 3};

}  // namespace

TEST_CASE("every catalogue figure of a synthetic run is a valid, non-uniform PNG", "[figures]") {
    test::TempDir dir("figures");
    auto run = make_synthetic_run(60, 3, 20, k_small, 7);
    run->inputs.grid_n = 8;
    const auto outcomes = render_run_figures(run->inputs, dir.path(), {{"revision", "test"}});
    std::set<std::string> written;
    for (const auto& o : outcomes) {
        INFO(o.name << ": " << o.reason);
        CHECK(o.written);
        if (!o.written) continue;
        written.insert(o.name);
        const PngFile png = read_png(dir / o.name);
        CHECK(png.image.width > 200);
        CHECK(png.image.height > 150);
        CHECK(non_uniform(png.image));
        CHECK(png.text.at("figure") + ".png" == o.name);
        CHECK(png.text.at("run") == "synthetic");
        CHECK(png.text.at("revision") == "test");
    }
    for (const char* name : {"loss.png",
                             "grid-d12.png",
                             "grid-d13.png",
                             "grid-d23.png",
                             "samples.png",
                             "reconstructions.png",
                             "architecture.png",
                             "floorplan.png",
                             "route-case1-straight.png",
                             "route-case1-gd-energy.png",
                             "route-case1-graph.png",
                             "route-case1-ideal.png",
                             "route-case1-reconstructed.png",
                             "distdiff-case1.png",
                             "neighbours-image-case1.png",
                             "neighbours-latent-case1.png",
                             "overlay-case1.png",
                             "latent-map.png",
                             "convergence-case1.png",
                             "benchmark.png"})
        CHECK(written.count(name));
}

TEST_CASE("figures whose inputs are absent are skipped with a reason", "[figures]") {
    test::TempDir dir("figures");
    auto run = make_synthetic_run(60, 2, 10, k_small, 3);
    run->inputs.poses.clear();
    run->inputs.floorplan.reset();
    run->inputs.decoder = nullptr;
    run->inputs.benchmark.clear();
    const auto outcomes = render_run_figures(run->inputs, dir.path(), {});
    std::map<std::string, FigureOutcome> by_name;
    for (const auto& o : outcomes) by_name[o.name] = o;
    CHECK_FALSE(by_name.at("overlay-case1.png").written);
    CHECK_FALSE(by_name.at("floorplan.png").written);
    CHECK_FALSE(by_name.at("grid-d12.png").written);
    CHECK_FALSE(by_name.at("benchmark.png").written);
    CHECK(by_name.at("grid-d12.png").reason.find("model") != std::string::npos);
    CHECK(by_name.at("loss.png").written);
    CHECK(by_name.at("route-case1-straight.png").written);  // real frames only
    CHECK_FALSE(std::filesystem::exists(dir / "overlay-case1.png"));
}

TEST_CASE("a figure rendered twice is byte-identical", "[figures]") {
    auto run = make_synthetic_run(60, 2, 10, k_small, 5);
    GridOptions o;
    o.n = 6;
    const FigureSpec spec = grid_figure(*run->decoder, k_small, o).spec;
    CHECK(encode_png(render_figure(spec)) == encode_png(render_figure(spec)));
    const FigureSpec loss = loss_figure(run->inputs.history, true);
    CHECK(encode_png(render_figure(loss)) == encode_png(render_figure(loss)));
}

TEST_CASE("grid values follow the normal quantiles and the circles sit on medoids", "[figures]") {
    CHECK(normal_quantile(0.5) == Approx(0).margin(1e-9));
    CHECK(normal_quantile(0.95) == Approx(1.6448536).epsilon(1e-6));
    CHECK(normal_quantile(0.05) == Approx(-1.6448536).epsilon(1e-6));
    GridOptions o;
    o.n = 15;
    const auto v = grid_values(o);
    REQUIRE(v.size() == 15);
    CHECK(v.front() == Approx(-1.6448536).epsilon(1e-6));
    CHECK(v[7] == Approx(0).margin(1e-9));
    o.mapping = GridMapping::raw;
    CHECK(grid_values(o).back() == Approx(0.95));
    o.mapping = GridMapping::inverse_cdf;
    o.n = 4;
    o.dim_a = 1;
    o.dim_b = 2;
    const MatrixRf z = grid_latents(3, o);
    CHECK(z.rows() == 16);
    CHECK(z(0, 0) == 0.f);                        // other dims fixed at 0
    CHECK(z(0, 1) == Approx(grid_values(o)[0]));  // column 0: smallest dim_a value
    CHECK(z(0, 2) == Approx(grid_values(o)[3]));  // top row: largest dim_b value
    auto run = make_synthetic_run(60, 3, 10, k_small, 5);
    o.representatives = 3;
    const GridFigure g = grid_figure(*run->decoder, k_small, o);
    CHECK(g.representatives.size() == 3);
    int circles = 0;
    for (const auto& s : g.spec.panels[0].shapes) circles += s.kind == ShapeKind::circle;
    CHECK(circles == 3);
}

TEST_CASE("k-means separates obvious clusters and medoids are members", "[figures]") {
    std::vector<std::vector<float>> points;
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < 10; ++i)
            points.push_back({float(c * 10 + (i % 3) * 0.1), float(c * -5 + (i % 2) * 0.1)});
    const KMeansResult r = kmeans(points, 3, 42);
    for (int c = 0; c < 3; ++c)
        for (int i = 1; i < 10; ++i) CHECK(r.labels[c * 10 + i] == r.labels[c * 10]);
    CHECK(r.labels[0] != r.labels[10]);
    CHECK(r.labels[10] != r.labels[20]);
    const auto medoids = cluster_medoids(points, r.labels, 3);
    REQUIRE(medoids.size() == 3);
    for (int m : medoids) CHECK(r.labels[m] >= 0);
    CHECK(kmeans(points, 3, 42).labels == r.labels);  // seeded
}

TEST_CASE("route strips mark repeated frames and caption frame numbers", "[figures]") {
    auto run = make_synthetic_run(60, 2, 10, k_small, 5);
    const TileBlock b = route_frames_block("real", run->frames, {3, 3, 4, 9, 9, 9}, k_small);
    CHECK(b.marked == std::vector<bool>{false, true, false, false, true, true});
    CHECK(b.captions[3] == "#9");
    const FigureSpec f = route_strip_figure("t", {b}, 10, 2);
    CHECK(f.note.find("Orange") != std::string::npos);
    CHECK(f.panels[0].tiles[1].border_width > 0);
    CHECK(f.panels[0].tiles[0].border_width == 0);
}

TEST_CASE("architecture figure has one box per layer and the parameter totals", "[figures]") {
    auto run = make_synthetic_run(60, 4, 10, TileShape{60, 60, 3}, 5);
    const FigureSpec f = architecture_figure(run->inputs.layers, {3, 60, 60});
    int boxes = 0;
    for (const auto& s : f.panels[0].shapes_below) boxes += s.kind == ShapeKind::rect;
    CHECK(boxes == int(run->inputs.layers.size()) + 2);  // plus the input and latent boxes
    std::int64_t total = 0;
    for (const auto& l : run->inputs.layers) total += l.parameters;
    CHECK(f.title.find(thousands(total)) != std::string::npos);
}

// Golden images: regenerate with `LATENTMAP_UPDATE_GOLDEN=1 ./build/latentmap_tests "[golden]"`.
TEST_CASE("golden images for three figure types", "[figures][golden]") {
    auto run = make_synthetic_run(60, 2, 12, k_small, 11);
    GridOptions o;
    o.n = 6;
    o.representatives = 3;
    const std::vector<std::pair<std::string, FigureSpec>> figures = {
        {"loss", loss_figure(run->inputs.history, false)},
        {"grid", grid_figure(*run->decoder, k_small, o).spec},
        {"neighbours-image", neighbours_image_figure(run->inputs.plans[1].route_image,
                                                     run->inputs.plans[1].ideal_image, "golden")},
    };
    const std::filesystem::path folder =
        std::filesystem::path(LATENTMAP_SOURCE_DIR) / "tests" / "golden";
    const bool update = std::getenv("LATENTMAP_UPDATE_GOLDEN") != nullptr;
    for (const auto& [name, spec] : figures) {
        const Image8 image = render_figure(spec);
        const auto path = folder / (name + ".png");
        if (update) {
            write_png(path, image);
            continue;
        }
        INFO(name
             << " (regenerate: LATENTMAP_UPDATE_GOLDEN=1 ./build/latentmap_tests \"[golden]\")");
        REQUIRE(std::filesystem::exists(path));
        const PngFile golden = read_png(path);
        REQUIRE(golden.image.width == image.width);
        REQUIRE(golden.image.height == image.height);
        CHECK(mean_abs_difference(golden.image, image) < 1.0);
    }
}

// Hidden (not run by default): the figure half of `latentmap bench render`, runnable while the
// scene benchmark is absent: ./build/latentmap_tests "[.bench-figures]"
#include "report/cli/commands.h"
TEST_CASE("bench render figures", "[.bench-figures]") {
    const nlohmann::json r = lm::cli::bench_render_figures(false);
    CHECK(r["grid_15x15"]["seconds"].get<double>() > 0);
}

TEST_CASE("loss axis leaves out a first-epoch outlier and says so", "[figures]") {
    // The demo's shape: epoch 1 far above, then a slow fall.
    std::vector<double> loss = {42431}, kl = {35171};
    for (int e = 2; e <= 41; ++e) {
        loss.push_back(6406 - (6406 - 5981) * (e - 2) / 39.0);
        kl.push_back(30 + e);
    }
    const LossRange spiked = loss_y_range({loss});
    REQUIRE(spiked.first_left_out);
    CHECK(spiked.lo == Approx(5981));
    CHECK(spiked.hi == Approx(6406));
    // A first epoch that only continues the fall stays on the axis.
    std::vector<double> smooth = loss;
    smooth[0] = 6600;
    CHECK_FALSE(loss_y_range({smooth}).first_left_out);
    CHECK_FALSE(loss_y_range({{42431, 6000}}).first_left_out);  // too few epochs to tell

    std::vector<EpochRow> history;
    for (std::size_t i = 0; i < loss.size(); ++i)
        history.push_back({int(i) + 1, loss[i], loss[i] - kl[i], kl[i], 1.0, {}, {}});
    FigureSpec f = loss_figure(history, false);
    layout_figure(f);
    for (const PanelSpec& p : f.panels) {
        REQUIRE(p.y.max);
        CHECK(p.y.hi < 7000);  // both panels: the spike is off the axis
        CHECK(p.labels.size() == 1);
    }
    CHECK(f.panels[0].y.hi > 6406);
    CHECK(f.note.find("Epoch 1 is left out") != std::string::npos);
    CHECK(f.note.find("42431") != std::string::npos);
    CHECK(loss_figure(history, true).note.empty());  // a log axis shows everything
}

TEST_CASE("latent map: one colour per planner, one dash per pair, every pair drawn", "[figures]") {
    LatentMapInput in;
    in.mu = MatrixRf::Random(30, 2);
    for (const char* pair : {"case1", "case2"})
        for (const char* method : {"straight", "gd-length"})
            in.paths.push_back({method, pair, MatrixRf::Random(5, 2)});
    const FigureSpec f = latent_map_figure(in);
    const PanelSpec& p = f.panels.at(0);
    std::vector<const LineSpec*> paths;
    for (const LineSpec& l : p.lines)
        if (l.marker_radius == 0 && l.width >= 1.5)
            paths.push_back(&l);  // not the tour, not room dots
    REQUIRE(paths.size() == 4);
    auto same_colour = [](const LineSpec* a, const LineSpec* b) {
        return to_hex(a->color) == to_hex(b->color);
    };
    CHECK_FALSE(same_colour(paths[0], paths[1]));  // straight vs gd-length, case1
    CHECK(same_colour(paths[0], paths[2]));        // straight in both pairs
    CHECK(paths[0]->dash != paths[2]->dash);       // ... told apart by the dash
    CHECK(paths[1]->dash == paths[0]->dash);
    int planners = 0, pairs = 0;
    for (const LegendEntry& e : p.legend_extra) {
        planners += e.label == "straight" || e.label == "gd-length";
        pairs += e.label == "case1" || e.label == "case2";
    }
    CHECK(planners == 2);
    CHECK(pairs == 2);
}

TEST_CASE("without a floor plan the tour seen from above is the map", "[figures]") {
    std::vector<Vec2> tour;
    for (int i = 0; i < 50; ++i) tour.push_back({3 * std::cos(i * 0.12), 2 * std::sin(i * 0.12)});
    const FigureSpec f = trajectory_figure(tour);
    const PanelSpec& p = f.panels.at(0);
    std::vector<std::string> dots;
    for (const ShapeSpec& s : p.shapes_below)
        if (s.kind == ShapeKind::circle) dots.push_back(to_hex(s.fill));
    REQUIRE(dots.size() == tour.size());
    CHECK(dots.front() != dots.back());  // coloured by frame number
    CHECK(std::any_of(p.labels.begin(), p.labels.end(),
                      [](const LabelSpec& l) { return l.text == "1 m"; }));
    CHECK(p.equal_aspect);

    MapBase base;
    base.tour = tour;
    const FigureSpec overlay =
        overlay_figure(base, {{"graph", {tour[0], tour[10], tour[40]}}}, {}, "routes");
    REQUIRE(overlay.panels.size() == 1);
    int tour_dots = 0, route_steps = 0;
    for (const ShapeSpec& s : overlay.panels[0].shapes_below)
        tour_dots += s.kind == ShapeKind::circle;
    for (const ShapeSpec& s : overlay.panels[0].shapes)
        route_steps += s.kind == ShapeKind::polyline && s.points.size() == 2;
    CHECK(tour_dots == 50);
    CHECK(route_steps >= 2);  // two route steps on top (plus the scale bar's strokes)
}

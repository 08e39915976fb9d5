#include <catch2/catch.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/nav/session.h"
#include "tests/nav_decoders.h"
#include "tests/support.h"

using namespace lm;

namespace {

// A corridor tour: frame i stands at x = 0.1 i m facing east; its latent point walks a
// gentle arc, and its image is the linear decoder's output there (2x2x3 pixels).
NavData corridor(const LatentDecoder& decoder, int n) {
    NavData data;
    data.decoder = &decoder;
    data.width = 2;
    data.height = 2;
    data.channels = 3;
    data.latents.resize(n, 3);
    for (int i = 0; i < n; ++i) {
        const float t = static_cast<float>(i) / static_cast<float>(n - 1);
        data.latents.row(i) << 3.0f * t, std::sin(3.0f * t), 0.2f * t * t;
    }
    data.frames = decoder.decode(data.latents);
    for (int i = 0; i < n; ++i)
        data.poses.push_back({i + 1, 0.1 * i, 0, 0, 0, 0, i < n / 2 ? "hall" : "kitchen"});
    data.key = "test-corridor";
    return data;
}

}  // namespace

TEST_CASE("a plan has every key of the plans schema", "[nav]") {
    test::LinearDecoder decoder(3, 12, 2);
    test::TempDir dir("session");
    NavData data = corridor(decoder, 60);
    data.cache_folder = dir.path();
    NavSession session(std::move(data));
    PlanSettings settings;
    settings.planner.points = 20;
    settings.planner.graph.k = 4;
    for (const auto& method : planner_names()) {
        INFO(method);
        const nlohmann::json plan = session.plan(4, 40, method, settings);
        for (const char* key :
             {"from", "to", "case", "method", "points", "similarity", "path", "route",
              "graph_route", "decoded_route", "ideal_route", "ideal_path", "metrics", "distdiff",
              "neighbours", "history", "seconds"})
            CHECK(plan.contains(key));
        for (const char* key :
             {"distinct_frames", "distinct_ideal", "distinct_ratio", "distinct_rooms", "rooms",
              "step_m", "heading_deg", "max_step_m", "max_heading_deg", "followable", "length_m",
              "ideal_length_m", "length_ratio"})
            CHECK(plan["metrics"].contains(key));
        CHECK(plan["from"] == 5);
        CHECK(plan["to"] == 41);
        // The tour walks all 37 frames 5..41 and keeps them; every other route has N frames.
        // graph-verified finds no shortcut on a corridor walked once: it walks the tour too.
        CHECK(plan["route"].size() == (method == "tour" || method == "graph-verified" ? 37u : 20u));
        CHECK(plan["path"].size() == 20);
        CHECK(plan["ideal_route"].size() == 20);
        CHECK(plan["ideal_source"] == "poses");
        CHECK(plan["route"].front() == 5);
        CHECK(plan["route"].back() == 41);
        CHECK(plan["distdiff"]["image"].size() == 19);
        CHECK(plan["neighbours"]["route_latent"].size() == 19);
        CHECK(plan["metrics"]["rooms"] == nlohmann::json({"hall", "kitchen"}));
        CHECK(plan["graph_route"].is_null() == !is_graph_planner(method));
        if (uses_tour_edges(method)) CHECK(plan["metrics"]["followable"] == true);
        CHECK(plan["metrics"]["spl"].is_number());
        CHECK(plan["graph"].is_null() == !is_graph_planner(method));
    }
    CHECK(std::filesystem::exists(dir / "graph-k4.bin"));
    CHECK(std::filesystem::exists(dir / "graph-k4-tour.bin"));
    CHECK(std::filesystem::exists(dir / "graph-k0-tour.bin"));
    CHECK_THROWS_AS(session.plan(0, 1, "teleport", settings), InputError);
    CHECK_THROWS_AS(frame_row("--to", 61, 60), InputError);
    CHECK(frame_row("--to", 60, 60) == 59);
    CHECK(thesis_case("case3") == std::pair{300, 750});
    CHECK(thesis_case("case3", 1000) == std::pair{300, 750});
    CHECK(thesis_case("case1", 240) == std::pair{1, 73});    // 1 + round(299*239/999 = 71.5)
    CHECK(thesis_case("case2", 240) == std::pair{73, 156});  // 649*239/999 = 155.3
    CHECK(thesis_case("case3", 240).second == 180);          // 749*239/999 = 179.2
    CHECK_THROWS_AS(thesis_case("case4"), InputError);
    settings.ideal = {4, 10, 20, 30, 40};
    CHECK(session.plan(4, 40, "straight", settings)["ideal_source"] == "list");
}

TEST_CASE("the benchmark scores every planner over random pairs", "[nav]") {
    test::LinearDecoder decoder(3, 12, 2);
    NavSession session(corridor(decoder, 50));
    PlanSettings settings;
    settings.planner.points = 30;
    settings.planner.sweeps = 5;
    settings.planner.graph.k = 4;
    const nlohmann::json bench = session.benchmark(12, 3, planner_names(), settings);
    CHECK(bench["pairs"] == 12);
    CHECK(bench["seed"] == 3);
    CHECK(bench["points"] == 30);
    REQUIRE(bench["planners"].size() == planner_names().size());
    for (const auto& p : bench["planners"]) {
        for (const char* key :
             {"method", "followable_rate", "spl", "success_shortcut", "spl_shortcut",
              "median_distinct_ratio", "median_max_step_m", "median_length_ratio", "ms_per_plan",
              "graph", "followable", "spl_values", "distinct_ratio", "max_step_m", "length_ratio"})
            CHECK(p.contains(key));
        CHECK(p["followable"].size() == 12);
    }
    CHECK(bench["planners"][4]["followable_rate"] == 1.0);  // graph-tour walks the corridor
    const nlohmann::json again = session.benchmark(12, 3, {"straight"}, settings);
    CHECK(again["pair_frames"] == bench["pair_frames"]);
    CHECK_THROWS_AS(session.benchmark(3, 1, {"straight", "nope"}, settings), InputError);
}

TEST_CASE("the benchmark matches the decoded planners' routes under more similarities", "[nav]") {
    test::LinearDecoder decoder(3, 12, 2);
    // Frame i shows what the decoder gives at frame 49 − i's latent, so pixels and latents
    // match a path point to different frames.
    NavData data = corridor(decoder, 50);
    data.frames = data.frames.colwise().reverse().eval();
    NavSession session(std::move(data));
    PlanSettings settings;
    settings.planner.points = 30;
    settings.planner.graph.k = 4;
    settings.more_similarities = {Similarity::latent,
                                  Similarity::euclidean};  // the repeat is dropped
    const nlohmann::json bench = session.benchmark(12, 3, {"straight", "graph-tour"}, settings);
    CHECK(bench["similarity"] == "euclidean");
    CHECK(bench["similarities"] == nlohmann::json({"euclidean", "latent"}));
    // straight once per similarity, right after each other; a graph planner once.
    REQUIRE(bench["planners"].size() == 3);
    std::vector<std::string> names;
    for (const auto& p : bench["planners"]) names.push_back(benchmark_entry_name(bench, p));
    CHECK(names == std::vector<std::string>{"straight", "straight@latent", "graph-tour"});
    CHECK(bench["planners"][1]["similarity"] == "latent");
    CHECK(bench["planners"][2]["similarity"].is_null());
    // The extra entry scores what a benchmark under that similarity alone scores.
    PlanSettings alone = settings;
    alone.similarity = Similarity::latent;
    alone.more_similarities.clear();
    const nlohmann::json latent = session.benchmark(12, 3, {"straight"}, alone);
    CHECK(latent["similarities"] == nlohmann::json({"latent"}));
    CHECK(benchmark_entry_name(latent, latent["planners"][0]) == "straight@latent");
    for (const char* key : {"followable", "spl_values", "distinct_ratio", "max_step_m"})
        CHECK(bench["planners"][1][key] == latent["planners"][0][key]);
    CHECK(bench["planners"][0]["max_step_m"] != bench["planners"][1]["max_step_m"]);
    // A file from before per-entry similarities: the benchmark's own names the decoded planners.
    const nlohmann::json old = {{"similarity", "feature"}};
    CHECK(benchmark_entry_name(old, {{"method", "gd-length"}}) == "gd-length@feature");
    CHECK(benchmark_entry_name(old, {{"method", "graph-verified"}}) == "graph-verified");
    CHECK(benchmark_entry_name(nlohmann::json::object(), {{"method", "straight"}}) == "straight");

    CHECK(parse_similarities("euclidean,feature") ==
          std::vector<Similarity>{Similarity::euclidean, Similarity::feature});
    CHECK(parse_similarities("euclidean, feature") == parse_similarities("euclidean,feature"));
    // A graph-only benchmark lists only the similarity its entries were named under.
    const nlohmann::json graphs = session.benchmark(4, 3, {"graph-tour"}, settings);
    CHECK(graphs["similarities"] == nlohmann::json({"euclidean"}));
    for (const char* bad : {"", "euclidean,", "euclidean,,latent", "latent,latent", "cosine"}) {
        INFO(bad);
        CHECK_THROWS_AS(parse_similarities(bad), InputError);
    }
}

TEST_CASE("novel views split by the share of the limits their nearest tour pose uses", "[nav]") {
    test::LinearDecoder decoder(3, 12, 2);
    NavSession session(corridor(decoder, 50));
    const NavData tour = corridor(decoder, 50);
    // Each view shows tour frame `shows` exactly, standing `aside` metres beside frame `beside`
    // (the corridor faces east, so only the distance counts): shares 0.1, 0.4, 0.5 (the edge
    // of the inside half, which counts in the second quarter), 0.9, 0.9 and 4.
    struct View {
        int shows, beside;
        double aside;
    };
    const std::vector<View> list = {{10, 10, 0.05}, {20, 20, 0.2}, {25, 25, 0.25},
                                    {40, 40, 0.45}, {45, 5, 0.45}, {30, 30, 2.0}};
    MatrixRf images(list.size(), tour.frames.cols()), latents(list.size(), tour.latents.cols());
    std::vector<Pose> views;
    for (size_t v = 0; v < list.size(); ++v) {
        images.row(v) = tour.frames.row(list[v].shows);
        latents.row(v) = tour.latents.row(list[v].shows);
        Pose p = tour.poses[list[v].beside];
        p.frame = int(v) + 1;
        p.y = list[v].aside;
        views.push_back(p);
    }
    PlanSettings settings;
    settings.more_similarities = {Similarity::latent};
    const nlohmann::json novel = session.novel_benchmark(images, latents, views, Localiser::latent,
                                                         2, 1, {"tour", "straight"}, settings);
    // The decoded planner is scored under both similarities, the graph planner once.
    REQUIRE(novel["planners"].size() == 3);
    CHECK(novel["planners"][2]["similarity"] == "latent");
    CHECK(benchmark_entry_name({{"novel", novel}}, novel["planners"][1]) == "straight");
    CHECK(novel["localisable"] == 5);  // not the view 2 m aside
    CHECK(novel["inside_half_limits"] == 3);
    CHECK(novel["localised"] == 4);  // the view beside frame 5 that shows frame 45 is missed
    const std::vector<std::pair<int, int>> expected = {{1, 1}, {2, 2}, {0, 0}, {2, 1}};
    REQUIRE(novel["by_limit_share"].size() == expected.size());
    for (size_t b = 0; b < expected.size(); ++b) {
        INFO("quarter " << b);
        CHECK(novel["by_limit_share"][b]["up_to"].get<double>() == Approx(0.25 * (b + 1)));
        CHECK(novel["by_limit_share"][b]["views"] == expected[b].first);
        CHECK(novel["by_limit_share"][b]["localised"] == expected[b].second);
    }
}

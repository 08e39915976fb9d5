// End to end: a tiny house tour, a tiny model trained for a few epochs, then `plan` and
// `benchmark`. Followable rates are printed (recorded), not asserted: thresholds belong to
// the benchmark on the default house, not to timed tests.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <iostream>

#include <nlohmann/json.hpp>

#include "core/common/files.h"
#include "core/nav/planner.h"
#include "tests/support.h"

using namespace lm;

TEST_CASE("plan and benchmark run end to end on a tiny trained run", "[nav][cli]") {
    test::TempDir dir("navcli");
    const std::string data = (dir / "data").string(), run = (dir / "run").string();
    auto house = test::run_cli("house --out " + data + " --frames 60 --size 20 --seed 2");
    REQUIRE(house.exit_code == 0);
    auto train = test::run_cli(
        "train --data " + data + " --out " + run +
        " --size 20 --filters 4 --hidden 16 --latent 2 --epochs 3 --threads 1 --seed 1");
    INFO(train.output);
    REQUIRE(train.exit_code == 0);

    auto plan = test::run_cli("plan --run " + run +
                              " --from 3 --to 50 --method gd-energy --points 20 --sweeps 5");
    INFO(plan.output);
    REQUIRE(plan.exit_code == 0);
    const nlohmann::json j = read_json(dir / "run/plans/3-50-gd-energy.json");
    for (const char* key : {"from", "to", "case", "method", "points", "similarity", "path", "route",
                            "graph_route", "decoded_route", "ideal_route", "ideal_path", "metrics",
                            "distdiff", "neighbours", "history", "seconds"})
        CHECK(j.contains(key));
    CHECK(j["route"].size() == 20);
    CHECK(j["metrics"]["followable"].is_boolean());

    // The first plan cached the encoder means. The next one reads them (the file is not
    // rewritten) and plans the same; a cache made for another model is ignored and replaced.
    const auto cache = dir / "run/latents.bin";
    const std::string replan =
        "plan --run " + run + " --from 3 --to 50 --method gd-energy --points 20 --sweeps 5";
    REQUIRE(std::filesystem::exists(cache));
    const auto written = std::filesystem::last_write_time(cache);
    REQUIRE(test::run_cli(replan).exit_code == 0);
    CHECK(std::filesystem::last_write_time(cache) == written);
    CHECK(read_json(dir / "run/plans/3-50-gd-energy.json")["path"] == j["path"]);
    save_latents(cache, MatrixRf::Zero(60, 2), "another model");
    const std::string stale = read_file(cache);
    REQUIRE(test::run_cli(replan).exit_code == 0);
    CHECK(read_file(cache) != stale);
    CHECK(read_json(dir / "run/plans/3-50-gd-energy.json")["path"] == j["path"]);

    auto graph =
        test::run_cli("plan --run " + run + " --from 3 --to 50 --method graph-tour --points 20");
    INFO(graph.output);
    REQUIRE(graph.exit_code == 0);
    CHECK(std::filesystem::exists(dir / "run/graph-k10-tour.bin"));
    CHECK(read_json(dir / "run/plans/3-50-graph-tour.json")["graph_route"].size() == 20);

    auto bench =
        test::run_cli("benchmark --run " + run + " --pairs 8 --seed 2 --points 20 --sweeps 5");
    INFO(bench.output);
    REQUIRE(bench.exit_code == 0);
    const nlohmann::json b = read_json(dir / "run/benchmark.json");
    CHECK(b["pairs"] == 8);
    REQUIRE(b["planners"].size() == planner_names().size());
    for (const auto& p : b["planners"]) {
        for (const char* key : {"method", "followable_rate", "median_distinct_ratio",
                                "median_max_step_m", "median_length_ratio", "ms_per_plan",
                                "followable", "distinct_ratio", "max_step_m", "length_ratio"})
            CHECK(p.contains(key));
        std::cout << "[nav] tiny run, " << p["method"].get<std::string>() << ": followable rate "
                  << p["followable_rate"].dump() << std::endl;
    }

    // Bad input: exit 2 with one line naming the input.
    auto out_of_range = test::run_cli("plan --run " + run + " --from 3 --to 61");
    CHECK(out_of_range.exit_code == 2);
    CHECK(out_of_range.output.find("--to") != std::string::npos);
    auto unknown = test::run_cli("plan --run " + run + " --from 3 --to 5 --method teleport");
    CHECK(unknown.exit_code == 2);
    CHECK(unknown.output.find("--method") != std::string::npos);
    auto no_model = test::run_cli("plan --run " + data + " --from 3 --to 5");
    CHECK(no_model.exit_code == 2);
    CHECK(no_model.output.find("model.lmv") != std::string::npos);
    auto bad_case = test::run_cli("plan --run " + run + " --case case4");
    CHECK(bad_case.exit_code == 2);
    CHECK(bad_case.output.find("--case") != std::string::npos);
    // 60 frames: the thesis's 1 -> 300 scales to 1 -> 1 + round(299*59/999) = 19.
    auto scaled_case =
        test::run_cli("plan --run " + run + " --case case1 --method straight --points 5");
    CHECK(scaled_case.exit_code == 0);
    CHECK(scaled_case.output.find("plan 1 -> 19") != std::string::npos);
    auto bad_methods = test::run_cli("benchmark --run " + run + " --methods straight,nope");
    CHECK(bad_methods.exit_code == 2);
}

TEST_CASE("benchmark --novel, a temporal run and the ablation over them", "[nav][cli]") {
    test::TempDir dir("navcli-novel");
    const std::string data = (dir / "data").string(), run = (dir / "run").string(),
                      temporal = (dir / "temporal").string();
    REQUIRE(test::run_cli("house --out " + data + " --frames 60 --size 20 --seed 2 --novel 8")
                .exit_code == 0);
    const std::string tiny =
        " --size 20 --filters 4 --hidden 16 --latent 2 --epochs 2 --threads 1 --seed 1";
    REQUIRE(test::run_cli("train --data " + data + " --out " + run + tiny).exit_code == 0);
    auto trained =
        test::run_cli("train --data " + data + " --out " + temporal + tiny + " --temporal 5");
    INFO(trained.output);
    REQUIRE(trained.exit_code == 0);
    CHECK(trained.output.find("temporal") != std::string::npos);
    CHECK(read_json(dir / "temporal/config.json")["temporal"]["weight"] == 5.0);

    const std::string methods =
        " --pairs 6 --seed 2 --points 10 --methods graph-tour,graph-verified,tour --novel 8";
    for (const std::string& r : {run, temporal}) {
        auto bench = test::run_cli("benchmark --run " + r + methods);
        INFO(bench.output);
        REQUIRE(bench.exit_code == 0);
        CHECK(bench.output.find("novel views: 8") != std::string::npos);
    }
    const nlohmann::json b = read_json(dir / "run/benchmark.json");
    REQUIRE(b["novel"].is_object());
    CHECK(b["novel"]["views"] == 8);
    CHECK(b["novel"]["localisable"].get<int>() <= 8);
    CHECK(b["novel"]["planners"].size() == 3);
    for (const char* l : {"latent", "euclidean", "appearance"}) {
        const auto& found = b["novel"]["localisers"][l];
        CHECK(found["localised"].get<int>() + found["near_misses"].get<int>() <=
              b["novel"]["localisable"].get<int>());
        CHECK(found["localised_inside"].get<int>() <= found["localised"].get<int>());
        CHECK(found["localised_inside"].get<int>() <= b["novel"]["inside_half_limits"].get<int>());
    }
    CHECK(b["novel"]["inside_half_limits"].get<int>() <= b["novel"]["localisable"].get<int>());
    // The split by limit share covers every localisable view once; its first two quarters are
    // the views within half both limits.
    for (const char* l : {"latent", "euclidean", "appearance"}) {
        const auto& found = b["novel"]["localisers"][l];
        REQUIRE(found["by_limit_share"].size() == 4);
        int views = 0, localised = 0, inside = 0;
        for (int i = 0; i < 4; ++i) {
            const auto& band = found["by_limit_share"][i];
            CHECK(band["up_to"].get<double>() == Approx(0.25 * (i + 1)));
            CHECK(band["localised"].get<int>() <= band["views"].get<int>());
            views += band["views"].get<int>();
            localised += band["localised"].get<int>();
            if (i < 2) inside += band["views"].get<int>();
        }
        CHECK(views == b["novel"]["localisable"].get<int>());
        CHECK(localised == found["localised"].get<int>());
        CHECK(inside == b["novel"]["inside_half_limits"].get<int>());
    }
    const std::string localise = b["novel"]["localise"];
    CHECK(b["novel"]["by_limit_share"] == b["novel"]["localisers"][localise]["by_limit_share"]);
    // 60 frames of the house tour are too far apart for a followable walk: SPL may be null.
    for (const auto& p : b["planners"]) CHECK(p.contains("spl"));

    const std::string table = (dir / "run/ablation.json").string();
    auto ablation = test::run_cli("ablation --out " + table + " tiny=" + run + "," + temporal);
    INFO(ablation.output);
    REQUIRE(ablation.exit_code == 0);
    const nlohmann::json a = read_json(table);
    REQUIRE(a["houses"].size() == 1);
    REQUIRE(a["houses"][0]["rows"].size() == 4);
    CHECK(a["houses"][0]["rows"][1]["method"] == "graph-verified");
    CHECK(a["houses"][0]["rows"][3]["run"] == temporal);
    CHECK(a["houses"][0]["rows"][0]["success"] == b["planners"][0]["followable_rate"]);

    // Bad input: one line naming the input, exit 2, nothing written.
    auto check_refused = [](const std::string& arguments, const std::string& expected) {
        INFO(arguments);
        auto result = test::run_cli(arguments);
        INFO(result.output);
        CHECK(result.exit_code == 2);
        CHECK(result.output.find(expected) != std::string::npos);
    };
    check_refused("benchmark --run " + run + " --pairs 2 --novel 9", "fewer than --novel 9");
    check_refused("benchmark --run " + run + " --pairs 2 --novel 2 --localise ssim", "--localise");
    check_refused(
        "train --data " + data + " --out " + (dir / "r2").string() + tiny + " --temporal -1",
        "--temporal");
    check_refused("train --data " + data + " --out " + (dir / "r2").string() + tiny +
                      " --temporal 1 --temporal-far 2",
                  "--temporal-far");
    check_refused("ablation --out " + (dir / "x.json").string() + " tiny=" + run,
                  "HOUSE=THESIS_RUN,TEMPORAL_RUN");
    check_refused("ablation --out " + (dir / "x.json").string() + " tiny=" + run + "," + data,
                  "benchmark.json");
    check_refused("ablation --out " + (dir / "x.json").string() + " tiny=" + run + "," + run,
                  "without --temporal");
    check_refused(
        "ablation --out " + (dir / "x.json").string() + " tiny=" + temporal + "," + temporal,
        "trained with --temporal");
    CHECK_FALSE(std::filesystem::exists(dir / "x.json"));
    std::filesystem::remove_all(dir / "data/novel");
    check_refused("benchmark --run " + run + " --pairs 2 --novel 4", "no novel views");
}

// RunFolder (core/data/run_folder.h): every file of a run written and read back through the one
// owner, and each reader's InputError for a damaged file (file, line or field, expectation).
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/run_folder.h"
#include "tests/support.h"

using namespace lm;
using Catch::Matchers::Contains;
using nlohmann::json;

TEST_CASE("run folder: the files of a run have their documented names", "[runfolder]") {
    const RunFolder run{"R"};
    CHECK(run.config_file() == fs::path("R/config.json"));
    CHECK(run.model_file() == fs::path("R/model.lmv"));
    CHECK(run.history_file() == fs::path("R/history.csv"));
    CHECK(run.latent_file() == fs::path("R/latent.csv"));
    CHECK(run.sharpness_file() == fs::path("R/sharpness.json"));
    CHECK(run.benchmark_file() == fs::path("R/benchmark.json"));
    CHECK(run.ablation_file() == fs::path("R/ablation.json"));
    CHECK(run.plan_file(1, 300, "graph-tour") == fs::path("R/plans/1-300-graph-tour.json"));
    CHECK(run.latents_cache() == fs::path("R/latents.bin"));
    CHECK(run.features_cache() == fs::path("R/features.bin"));
    CHECK(run.figure_path("loss.png") == fs::path("R/figures/loss.png"));
    CHECK(run.report_dir() == fs::path("R/report"));
}

TEST_CASE("run folder: config, history and latent round trip", "[runfolder]") {
    test::TempDir dir("runfolder");
    const RunFolder run{dir.path()};
    write_run_config(run, {{"seed", 3}, {"data", "D"}, {"model", {{"latent", 2}}}});
    const json config = read_run_config(run.config_file());
    CHECK(config["format"] == k_run_format);
    CHECK(config["seed"] == 3);

    const std::vector<HistoryRow> rows = {{1, 9.5, 9, 0.5, 2, 0.25, 1.5},
                                          {2, 8.5, 8, 0.5, 2.5, 0.125, 1.25}};
    for (const bool temporal : {false, true})
        for (const bool discriminator : {false, true}) {
            write_history(run.history_file(), rows, temporal, discriminator);
            bool cumulative = true;
            const auto back = read_history(run.history_file(), cumulative);
            CHECK_FALSE(cumulative);
            REQUIRE(back.size() == 2);
            CHECK(back[1].epoch == 2);
            CHECK(back[1].seconds == 2.5);
            CHECK(back[1].temporal.has_value() == temporal);
            CHECK(back[1].discriminator.has_value() == discriminator);
            if (discriminator) CHECK(*back[0].discriminator == 1.5);
        }
    std::vector<HistoryRow> clock(3);
    for (int i = 0; i < 3; ++i) clock[std::size_t(i)].seconds = i + 1;
    write_history(run.history_file(), clock, false, false);
    bool cumulative = false;
    read_history(run.history_file(), cumulative);
    CHECK(cumulative);  // seconds that rise like a clock

    MatrixRf mu(3, 2), logvar(3, 2);
    mu << 0.5f, -1.25f, 2, 0, 1e-3f, 7;
    logvar.setConstant(-1);
    write_latent_csv(run.latent_file(), mu, logvar);
    CHECK(read_file(run.latent_file()).rfind("frame,mu_1,mu_2,logvar_1,logvar_2\n1,", 0) == 0);
    CHECK(read_latent_means(run.latent_file()) == mu);
}

TEST_CASE("run folder: plans, benchmark and sharpness round trip", "[runfolder]") {
    test::TempDir dir("runfolder");
    const RunFolder run{dir.path()};
    CHECK(read_plans(run).empty());  // no plans/ folder
    write_plan(run.plan_file(1, 300, "straight"),
               {{"method", "straight"}, {"from", 1}, {"to", 300}, {"case", "case1"}});
    write_plan(run.plan_file(2, 5, "graph"), {{"method", "graph"}, {"from", 2}, {"to", 5}});
    auto plans = read_plans(run);
    REQUIRE(plans.size() == 2);
    if (plans[0].method != "straight") std::swap(plans[0], plans[1]);
    CHECK(plans[0].key == "case1");
    CHECK(plans[1].key == "2-5");
    CHECK(plans[1].to == 5);

    write_benchmark(run, {{"pairs", 4}, {"planners", {{{"method", "graph"}, {"spl", 0.5}}}}});
    CHECK(read_benchmark(run.benchmark_file())["planners"][0]["spl"] == 0.5);
    write_json_atomic(run.sharpness_file(), {{"gradient_ratio", 0.5}, {"ssim", 0.75}});
    CHECK(read_sharpness(run.sharpness_file())["ssim"] == 0.75);
}

TEST_CASE("run folder: damaged files name the file, line or field", "[runfolder]") {
    test::TempDir dir("runfolder");
    const RunFolder run{dir.path()};
    bool cumulative = false;
    write_file_atomic(run.history_file(), "epoch,loss\n1,2\n");
    CHECK_THROWS_WITH(read_history(run.history_file(), cumulative),
                      Contains("history.csv:1") && Contains("expected the header"));
    write_file_atomic(run.history_file(),
                      "epoch,loss,reconstruction,kl,seconds\n1,2,3,4,5\n\n2,3\n");
    CHECK_THROWS_WITH(read_history(run.history_file(), cumulative),
                      Contains("history.csv:4: expected 5 comma-separated values"));
    write_file_atomic(run.latent_file(), "frame,x\n");
    CHECK_THROWS_WITH(read_latent_means(run.latent_file()),
                      Contains("latent.csv:1") && Contains("frame,mu_1..mu_k"));
    write_file_atomic(run.latent_file(), "");
    CHECK_THROWS_WITH(read_latent_means(run.latent_file()), Contains("expected a header line"));

    write_json_atomic(run.config_file(), {{"format", k_run_format + 1}});
    CHECK_THROWS_WITH(read_run_config(run.config_file()), Contains("is newer"));
    write_json_atomic(run.config_file(), {{"model", {{"latent", "two"}}}});
    CHECK_THROWS_WITH(read_run_config(run.config_file()),
                      Contains("config.json: field 'model.latent': expected an integer"));
    write_json_atomic(run.config_file(), json::array());
    CHECK_THROWS_AS(read_run_config(run.config_file()), InputError);

    write_plan(run.plan_file(1, 2, "graph"), {{"method", "graph"}, {"from", "one"}, {"to", 2}});
    CHECK_THROWS_WITH(read_plans(run), Contains("1-2-graph.json: from"));
    write_json_atomic(run.benchmark_file(), {{"pairs", 2}});
    CHECK_THROWS_WITH(read_benchmark(run.benchmark_file()), Contains("benchmark.json: planners"));
    write_json_atomic(run.sharpness_file(), {{"gradient_ratio", 0.5}});
    CHECK_THROWS_WITH(read_sharpness(run.sharpness_file()), Contains("sharpness.json: ssim"));
}

// `latentmap figures --run RUN` end to end on a tiny run folder made in the test.
#include <catch2/catch.hpp>

#include <fstream>

#include "core/common/files.h"
#include "core/data/floorplan.h"
#include "core/data/poses.h"
#include "core/model/checkpoint.h"
#include "render/figures/synthetic.h"
#include "render/gl/png.h"
#include "report/figures_run.h"
#include "tests/support.h"

using namespace lm;
namespace fs = std::filesystem;

namespace {

// A run folder with every file the figures read: tiny model (12×12, latent 2), 40 frames.
void make_run(const fs::path& root, bool poses) {
    const VaeConfig config{12, 12, 3, 4, 16, 2, 0.5f};
    Vae vae(config, 1);
    const TileShape shape{12, 12, 3};
    auto synthetic = make_synthetic_run(40, 2, 10, shape, 2);
    const fs::path data = root / "data", run = root / "run";
    for (int i = 0; i < synthetic->frames.rows(); ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%06d.png", i + 1);
        write_png(data / "frames" / name, tile_from_row(synthetic->frames.row(i).data(), shape));
    }
    if (poses) {
        write_poses_csv(data / "poses.csv", synthetic->inputs.poses);
        write_floorplan(data / "floorplan.json", *synthetic->inputs.floorplan);
    }
    write_json_atomic(data / "dataset.json", {{"source", "test"}, {"count", 40}});
    write_json_atomic(
        run / "config.json",
        {{"data", fs::absolute(data).string()}, {"model", to_json(config)}, {"seed", 1}});
    save_checkpoint(run / "model.lmv", vae, nullptr, nullptr);
    std::string history = "epoch,loss,reconstruction,kl,seconds\n";
    for (int e = 1; e <= 5; ++e)
        history += std::to_string(e) + "," + std::to_string(400 - e * 10) + "," +
                   std::to_string(390 - e * 10) + ",10,0.5\n";
    write_file_atomic(run / "history.csv", history);
    std::string latent = "frame,mu_1,mu_2,logvar_1,logvar_2\n";
    for (int i = 0; i < 40; ++i)
        latent += std::to_string(i + 1) + "," + std::to_string(synthetic->inputs.latent_mu(i, 0)) +
                  "," + std::to_string(synthetic->inputs.latent_mu(i, 1)) + ",-1,-1\n";
    write_file_atomic(run / "latent.csv", latent);
    const PlanFigureData& p = synthetic->inputs.plans[1];
    nlohmann::json path = nlohmann::json::array(), ideal_path = nlohmann::json::array();
    for (int i = 0; i < p.path.rows(); ++i) path.push_back({p.path(i, 0), p.path(i, 1)});
    for (int i = 0; i < p.ideal_path.rows(); ++i)
        ideal_path.push_back({p.ideal_path(i, 0), p.ideal_path(i, 1)});
    nlohmann::json plan = {
        {"from", 1},
        {"to", 20},
        {"case", nullptr},
        {"method", "gd-energy"},
        {"points", 10},
        {"similarity", "euclidean"},
        {"path", path},
        {"route", p.route},
        {"graph_route", nullptr},
        {"ideal_route", p.ideal_route},
        {"ideal_path", ideal_path},
        {"decoded_route", p.route},
        {"metrics", {{"distinct_frames", 4}}},
        {"distdiff", {{"image", p.distdiff_image}, {"latent", p.distdiff_latent}}},
        {"neighbours",
         {{"route_image", p.route_image},
          {"ideal_image", p.ideal_image},
          {"route_latent", p.route_latent},
          {"ideal_latent", p.ideal_latent}}},
        {"history", {{"length", p.history_length}, {"energy", p.history_energy}}},
        {"seconds", 0.1}};
    write_json_atomic(run / "plans" / "1-20-gd-energy.json", plan);
    write_json_atomic(run / "benchmark.json", {{"pairs", 4},
                                               {"seed", 1},
                                               {"points", 10},
                                               {"planners",
                                                {{{"method", "straight"},
                                                  {"followable_rate", 0.25},
                                                  {"median_distinct_ratio", 0.3},
                                                  {"ms_per_plan", 1.0}},
                                                 {{"method", "gd-energy"},
                                                  {"followable_rate", 0.75},
                                                  {"median_distinct_ratio", 0.8},
                                                  {"ms_per_plan", 9.0}}}}});
}

}  // namespace

TEST_CASE("figures --run renders the run's figures with text chunks", "[figures]") {
    test::TempDir dir("figcli");
    make_run(dir.path(), true);
    const auto result = test::run_cli("figures --run " + (dir / "run").string());
    INFO(result.output);
    REQUIRE(result.exit_code == 0);
    for (const char* name :
         {"loss.png", "grid-d12.png", "samples.png", "reconstructions.png", "architecture.png",
          "floorplan.png", "route-1-20-gd-energy.png", "route-1-20-ideal.png",
          "route-1-20-reconstructed.png", "distdiff-1-20.png", "neighbours-image-1-20.png",
          "neighbours-latent-1-20.png", "overlay-1-20.png", "latent-map.png",
          "convergence-1-20.png", "benchmark.png"}) {
        INFO(name);
        const fs::path file = dir / "run" / "figures" / name;
        REQUIRE(fs::exists(file));
        const PngFile png = read_png(file);
        CHECK(png.text.at("run") == "run");
        CHECK(png.text.at("figure") + ".png" == name);
        CHECK(png.text.count("revision") == 1);
    }
    CHECK(read_png(dir / "run" / "figures" / "grid-d12.png").text.at("parameters").find("n=15") !=
          std::string::npos);
}

TEST_CASE("figures --run skips what the data does not allow and rejects damaged files",
          "[figures]") {
    test::TempDir dir("figcli");
    make_run(dir.path(), false);
    auto result = test::run_cli("figures --run " + (dir / "run").string());
    INFO(result.output);
    REQUIRE(result.exit_code == 0);
    CHECK(result.output.find("skipped overlay-1-20.png: no poses") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "run" / "figures" / "overlay-1-20.png"));

    write_file_atomic(dir / "run" / "plans" / "1-20-gd-energy.json",
                      R"({"method": "gd-energy", "path": [[0, 0]], "route": ["x"]})");
    result = test::run_cli("figures --run " + (dir / "run").string());
    CHECK(result.exit_code == 2);
    CHECK(result.output.find("1-20-gd-energy.json") != std::string::npos);

    write_file_atomic(dir / "run" / "history.csv",
                      "epoch,loss,reconstruction,kl,seconds\n1,2,oops,4,5\n");
    result = test::run_cli("figures --run " + (dir / "run").string());
    CHECK(result.exit_code == 2);
    CHECK(result.output.find("history.csv") != std::string::npos);
    CHECK(test::run_cli("figures --run " + (dir / "nowhere").string()).exit_code == 2);
}

TEST_CASE("latent.csv reader rejects damaged lines with the line number", "[figures]") {
    test::TempDir dir("figcli");
    write_file_atomic(dir / "latent.csv",
                      "frame,mu_1,mu_2,logvar_1,logvar_2\n1,0.5,0.25,-1,-1\n2,0.1,0.2,-1,-1\n");
    const MatrixRf mu = read_latent_means(dir / "latent.csv");
    CHECK(mu.rows() == 2);
    CHECK(mu(0, 1) == 0.25f);
    write_file_atomic(dir / "bad.csv", "frame,mu_1,mu_2,logvar_1,logvar_2\n1,0.5,x,-1,-1\n");
    CHECK_THROWS_WITH(read_latent_means(dir / "bad.csv"), Catch::Contains("bad.csv:2"));
}

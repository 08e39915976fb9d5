// The bad-input matrix of docs/bad-input.md: each row exits 2 with one line naming the input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/common/files.h"
#include "core/common/image.h"
#include "render/gl/png.h"
#include "tests/support.h"

using namespace lm;

namespace {

void write_frame(const fs::path& file, int width, int height) {
    Image8 image(width, height, 3);
    for (size_t i = 0; i < image.data.size(); ++i)
        image.data[i] = static_cast<std::uint8_t>(i % 251);
    write_png(file, image);
}

struct Row {
    std::string arguments;
    std::string expected;  // a part of the one line
};

// Exit 2 and a message holding row.expected. whole_output: the output is that one line and
// nothing else; otherwise one error line among the command's progress lines.
void check_refused(const Row& row, bool whole_output) {
    INFO(row.arguments);
    auto result = test::run_cli(row.arguments);
    INFO(result.output);
    CHECK(result.exit_code == 2);
    CHECK(result.output.find(row.expected) != std::string::npos);
    if (whole_output)
        CHECK(std::count(result.output.begin(), result.output.end(), '\n') == 1);
    else
        CHECK(test::error_lines(result.output) == 1);
}

}  // namespace

TEST_CASE("the bad-input matrix: exit 2 and one line naming the input", "[cli][bad-input]") {
    test::TempDir dir("bad");
    const auto d = dir.path().string();
    fs::create_directories(dir / "empty");
    write_frame(dir / "mixed/frames/000001.png", 16, 16);
    write_frame(dir / "mixed/frames/000002.png", 12, 10);
    write_file_atomic(dir / "text/frames/000001.png", "hello, not an image");
    const std::string png = encode_png(Image8(16, 16, 3, 90));
    write_file_atomic(dir / "truncated/frames/000001.png", png.substr(0, png.size() / 2));
    {
        std::vector<unsigned char> jpeg;
        REQUIRE(cv::imencode(".jpg", cv::Mat(32, 32, CV_8UC3, cv::Scalar(40, 90, 200)), jpeg));
        write_file_atomic(
            dir / "truncated-jpeg/frames/000001.jpg",
            std::string_view(reinterpret_cast<const char*>(jpeg.data()), jpeg.size() / 2));
    }
    write_file_atomic(dir / "video.mp4", "not a video");
    write_frame(dir / "good/frames/000001.png", 16, 16);
    write_frame(dir / "good/frames/000002.png", 16, 16);

    const std::vector<Row> rows = {
        {"train --data " + d + "/nope --out " + d + "/r", "nope"},
        {"train --data " + d + "/empty --out " + d + "/r", "frames"},
        {"train --data " + d + "/mixed --out " + d + "/r", "000002.png"},
        {"train --data " + d + "/text --out " + d + "/r", "000001.png"},
        {"train --data " + d + "/truncated --out " + d + "/r", "000001.png"},
        {"train --data " + d + "/truncated-jpeg --out " + d + "/r",
         "000001.jpg: truncated or damaged JPEG"},
        {"frames --video " + d + "/video.mp4 --out " + d + "/v", "video.mp4"},
        {"frames --images " + d + "/truncated-jpeg/frames --out " + d + "/v",
         "000001.jpg: truncated or damaged JPEG"},
        {"train --data " + d + "/good --out " + d + "/r --epochs -1", "--epochs"},
        {"train --data " + d + "/good --out " + d + "/r --lr nan", "--lr"},
        {"plan --run " + d + "/empty --from 1 --to 2", "model.lmv"},
        {"report --run " + d + "/nope", "nope"},
        // A folder without a run's config.json is not a run folder: refused, nothing written.
        {"report --run " + d + "/empty", "empty: not a run folder (no config.json"},
        {"figures --run " + d + "/empty", "empty: not a run folder (no config.json"},
        {"compare " + d + "/empty " + d + "/good --out " + d + "/v", "empty: not a run folder"},
        // Count and size options have bounds: exit 2 before anything is allocated.
        {"train --data " + d + "/good --out " + d + "/r --batch 5000",
         "--batch: expected an integer in 1..1024"},
        {"train --data " + d + "/good --out " + d + "/r --size 4000",
         "dense weights, expected at most"},
        {"frames --images " + d + "/good/frames --out " + d + "/v --count 100000000",
         "--count: expected a number of frames in 1..100000"},
    };
    for (const auto& row : rows) {
        check_refused(row, true);
        CHECK_FALSE(fs::exists(dir / "v"));
    }
    CHECK(fs::is_empty(dir / "empty"));  // report/figures wrote nothing into the non-run folder
}

TEST_CASE("bad input that needs a trained run: model size, newer run format, --points",
          "[cli][bad-input]") {
    test::TempDir dir("bad-run");
    const auto d = dir.path().string();
    for (int i = 1; i <= 6; ++i) {
        char name[32];
        std::snprintf(name, sizeof(name), "good/frames/%06d.png", i);
        write_frame(dir / name, 16, 16);
    }
    const std::string run = d + "/run";
    const std::string tiny = " --size 12 --filters 4 --hidden 16 --latent 2 --batch 3";
    REQUIRE(test::run_cli("train --data " + d + "/good --out " + run + tiny + " --epochs 1")
                .exit_code == 0);
    const std::string model_before = sha256_file(dir / "run/model.lmv");

    std::vector<Row> rows = {
        // The checkpoint holds a 12x12 model; --size 8 would load the frames at 8x8.
        {"train --data " + d + "/good --out " + run +
             " --resume --epochs 2 --size 8 --filters 4 --hidden 16 --latent 2",
         "12x12 model"},
        {"plan --run " + run + " --from 1 --to 2 --points 1", "--points"},
        {"plan --run " + run + " --from 1 --to 7", "--to"},
        // Frame numbers are 1-based: 0 is out of range, not a missing option.
        {"plan --run " + run + " --from 0 --to 2", "--from: frame 0 is out of range"},
        {"plan --run " + run + " --from 1", "expected --from and --to"},
        {"plan --run " + run + " --from 1 --to 2 --points 1000000000",
         "--points: expected 2..10000 points, got 1000000000"},
        {"benchmark --run " + run + " --pairs 1000000000", "--pairs: expected 1..100000 pairs"},
        {"benchmark --run " + run + " --novel 1000000000",
         "--novel: expected 0 or 2..100000 views"},
        {"benchmark --run " + run + " --points 1000000000", "--points: expected 2..10000 points"},
        {"benchmark --run " + run + " --similarity euclidean,",
         "--similarity: expected similarity names separated by commas, got 'euclidean,'"},
        {"plan --run " + run + " --from 1 --to 2 --k 0", "--k: expected an integer in 1..1000"},
        // --resume cannot change what the run fixed: refused naming both values.
        {"train --data " + d + "/good --out " + run +
             " --size 12 --filters 4 --hidden 16 --latent 3 --resume --epochs 2",
         "--latent: the run in " + run + " was trained with --latent 2, cannot resume with 3"},
        {"train --data " + d + "/good --out " + run + tiny + " --resume --epochs 2 --lr 0.5",
         "--lr: the run in " + run + " was trained with --lr 0.001, cannot resume with 0.5"},
        {"train --data " + d + "/good --out " + run + tiny + " --resume --epochs 2 --edges 5",
         "--edges: the run in " + run + " was trained with --edges 0, cannot resume with 5"},
        {"train --data " + d + "/good --out " + run + tiny + " --resume --epochs 2 --ssim 5",
         "--ssim: the run in " + run + " was trained with --ssim 0, cannot resume with 5"},
    };
    for (const auto& row : rows) check_refused(row, false);
    CHECK(sha256_file(dir / "run/model.lmv") == model_before);

    // A run folder written by a newer latentmap: every reader refuses it by name.
    nlohmann::json config = read_json(dir / "run/config.json");
    CHECK(config["format"] == k_run_format);
    config["format"] = k_run_format + 1;
    write_json_atomic(dir / "run/config.json", config);
    for (const std::string& arguments :
         {"plan --run " + run + " --from 1 --to 2", "report --run " + run, "figures --run " + run,
          "train --data " + d + "/good --out " + run + tiny + " --resume --epochs 2"})
        check_refused({arguments, "config.json: run folder format " +
                                      std::to_string(k_run_format + 1) + " is newer"},
                      false);
    CHECK(sha256_file(dir / "run/model.lmv") == model_before);
    config["format"] = k_run_format;
    write_json_atomic(dir / "run/config.json", config);

    // Wrong-typed JSON values and non-finite CSV numbers: every reader names file, field, line.
    write_json_atomic(dir / "run/plans/1-2-straight.json",
                      {{"method", "straight"},
                       {"from", 1},
                       {"to", 2},
                       {"path", {{0, 0}, {1, 1}}},
                       {"route", {1, 2}},
                       {"metrics", {{"distinct_ratio", 0.5}}}});
    write_json_atomic(dir / "run/benchmark.json",
                      {{"pairs", 2}, {"planners", {{{"method", "straight"}, {"spl", 0.5}}}}});
    REQUIRE(test::run_cli("figures --run " + run).exit_code == 0);
    using Edit = std::function<std::string(const std::string&)>;
    auto replace = [](std::string from, std::string to) {
        return Edit([from, to](const std::string& text) {
            std::string out = text;
            const auto at = out.find(from);
            if (at != std::string::npos) out.replace(at, from.size(), to);
            return out;
        });
    };
    auto set_json = [](std::function<void(nlohmann::json&)> edit) {
        return Edit([edit](const std::string& text) {
            nlohmann::json j = nlohmann::json::parse(text);
            edit(j);
            return j.dump();
        });
    };
    struct Damage {
        std::string file;
        Edit edit;
        std::string expected;
    };
    const std::vector<Damage> damages = {
        {"history.csv", replace("\n1,", "\nnan,"),
         "history.csv:2: field 'epoch': expected a finite number, found 'nan'"},
        {"latent.csv",
         [](const std::string&) {
             return std::string("frame,mu_1,mu_2,logvar_1,logvar_2\n1,inf,0,0,0\n");
         },
         "latent.csv:2: field 'mu_1': expected a finite number, found 'inf'"},
        {"plans/1-2-straight.json",
         set_json([](nlohmann::json& j) { j["metrics"]["distinct_ratio"] = "half"; }),
         "1-2-straight.json: field 'metrics.distinct_ratio': expected a number, found \"half\""},
        {"benchmark.json", set_json([](nlohmann::json& j) { j["planners"][0]["spl"] = "x"; }),
         "benchmark.json: field 'planners[0].spl': expected a number, found \"x\""},
        {"config.json", set_json([](nlohmann::json& j) { j["seed"] = "one"; }),
         "config.json: field 'seed': expected an integer, found \"one\""},
    };
    for (const Damage& damage : damages) {
        const fs::path file = dir / "run" / damage.file;
        const std::string good = read_file(file);
        const std::string bad = damage.edit(good);
        REQUIRE(bad != good);
        write_file_atomic(file, bad);
        const std::string figures_before = sha256_file(dir / "run/figures/loss.png");
        for (const std::string command : {"figures", "report"}) {
            check_refused({command + " --run " + run, damage.expected}, false);
            CHECK(sha256_file(dir / "run/figures/loss.png") == figures_before);
        }
        CHECK_FALSE(fs::exists(dir / "run/report"));
        write_file_atomic(file, good);
    }
}

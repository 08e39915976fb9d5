// The bad-input matrix of docs/bad-input.md: each row exits 2 with one line naming the input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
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
    for (size_t i = 0; i < image.data.size(); ++i) image.data[i] = static_cast<std::uint8_t>(i % 251);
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
    if (whole_output) CHECK(std::count(result.output.begin(), result.output.end(), '\n') == 1);
    else CHECK(test::error_lines(result.output) == 1);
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
        write_file_atomic(dir / "truncated-jpeg/frames/000001.jpg",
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
        {"train --data " + d + "/truncated-jpeg --out " + d + "/r", "000001.jpg: truncated or damaged JPEG"},
        {"frames --video " + d + "/video.mp4 --out " + d + "/v", "video.mp4"},
        {"frames --images " + d + "/truncated-jpeg/frames --out " + d + "/v", "000001.jpg: truncated or damaged JPEG"},
        {"train --data " + d + "/good --out " + d + "/r --epochs -1", "--epochs"},
        {"train --data " + d + "/good --out " + d + "/r --lr nan", "--lr"},
        {"plan --run " + d + "/empty --from 1 --to 2", "model.lmv"},
        {"report --run " + d + "/nope", "nope"},
    };
    for (const auto& row : rows) {
        check_refused(row, true);
        CHECK_FALSE(fs::exists(dir / "v"));
    }
}

TEST_CASE("bad input that needs a trained run: model size, newer run format, --points", "[cli][bad-input]") {
    test::TempDir dir("bad-run");
    const auto d = dir.path().string();
    for (int i = 1; i <= 6; ++i) {
        char name[32];
        std::snprintf(name, sizeof(name), "good/frames/%06d.png", i);
        write_frame(dir / name, 16, 16);
    }
    const std::string run = d + "/run";
    const std::string tiny = " --size 12 --filters 4 --hidden 16 --latent 2 --batch 3";
    REQUIRE(test::run_cli("train --data " + d + "/good --out " + run + tiny + " --epochs 1").exit_code == 0);
    const std::string model_before = sha256_file(dir / "run/model.lmv");

    std::vector<Row> rows = {
        // The checkpoint holds a 12x12 model; --size 8 would load the frames at 8x8.
        {"train --data " + d + "/good --out " + run + " --resume --epochs 2 --size 8 --filters 4 --hidden 16 --latent 2", "12x12 model"},
        {"plan --run " + run + " --from 1 --to 2 --points 1", "--points"},
        {"plan --run " + run + " --from 1 --to 7", "--to"},
        // Frame numbers are 1-based: 0 is out of range, not a missing option.
        {"plan --run " + run + " --from 0 --to 2", "--from: frame 0 is out of range"},
        {"plan --run " + run + " --from 1", "expected --from and --to"},
    };
    for (const auto& row : rows) check_refused(row, false);

    // A run folder written by a newer latentmap: every reader refuses it by name.
    nlohmann::json config = read_json(dir / "run/config.json");
    CHECK(config["format"] == k_run_format);
    config["format"] = k_run_format + 1;
    write_json_atomic(dir / "run/config.json", config);
    for (const std::string& arguments : {"plan --run " + run + " --from 1 --to 2", "report --run " + run, "figures --run " + run,
                                        "train --data " + d + "/good --out " + run + tiny + " --resume --epochs 2"})
        check_refused({arguments, "config.json: run folder format " + std::to_string(k_run_format + 1) + " is newer"}, false);
    CHECK(sha256_file(dir / "run/model.lmv") == model_before);
}

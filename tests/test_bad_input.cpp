// The bad-input matrix of docs/bad-input.md: each row exits 2 with one line naming the input.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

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
    write_file_atomic(dir / "video.mp4", "not a video");
    write_frame(dir / "good/frames/000001.png", 16, 16);
    write_frame(dir / "good/frames/000002.png", 16, 16);

    const std::vector<Row> rows = {
        {"train --data " + d + "/nope --out " + d + "/r", "nope"},
        {"train --data " + d + "/empty --out " + d + "/r", "frames"},
        {"train --data " + d + "/mixed --out " + d + "/r", "000002.png"},
        {"train --data " + d + "/text --out " + d + "/r", "000001.png"},
        {"train --data " + d + "/truncated --out " + d + "/r", "000001.png"},
        {"frames --video " + d + "/video.mp4 --out " + d + "/v", "video.mp4"},
        {"train --data " + d + "/good --out " + d + "/r --epochs -1", "--epochs"},
        {"train --data " + d + "/good --out " + d + "/r --lr nan", "--lr"},
        {"plan --run " + d + "/empty --from 1 --to 2", "model.lmv"},
        {"report --run " + d + "/nope", "nope"},
    };
    for (const auto& row : rows) {
        INFO(row.arguments);
        auto result = test::run_cli(row.arguments);
        INFO(result.output);
        CHECK(result.exit_code == 2);
        CHECK(result.output.find(row.expected) != std::string::npos);
        // One line: the message, and nothing else.
        CHECK(std::count(result.output.begin(), result.output.end(), '\n') == 1);
        CHECK_FALSE(fs::exists(dir / "v"));
    }
}

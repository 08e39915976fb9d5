#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/files.h"
#include "core/data/import.h"
#include "core/data/poses.h"
#include "render/gl/png.h"
#include "tests/support.h"

using namespace lm;
using Catch::Matchers::Contains;

namespace {

void write_solid_png(const fs::path& file, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    Image8 image(12, 10, 3);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 12; ++x)
            image.at(x, y, 0) = r, image.at(x, y, 1) = g, image.at(x, y, 2) = b;
    write_png(file, image);
}

}  // namespace

TEST_CASE("frames --images: natural order, resized, CSV poses renumbered", "[house]") {
    test::TempDir dir("frames");
    // Natural order: 1, 2, 10 (lexicographic would put 10 before 2).
    write_solid_png(dir / "in/1.png", 200, 0, 0);
    write_solid_png(dir / "in/10.png", 0, 0, 200);
    write_solid_png(dir / "in/2.png", 0, 200, 0);
    write_file_atomic(dir / "poses.csv",
                      "frame,x,y,z,yaw_deg,pitch_deg,room\n1,0,0,1.5,0,0,a\n2,1,0,1.5,90,0,b\n3,2,"
                      "0,1.5,180,0,c\n");
    auto r = test::run_cli("frames --images " + (dir / "in").string() + " --out " +
                           (dir / "data").string() + " --size 8 --poses " +
                           (dir / "poses.csv").string());
    REQUIRE(r.exit_code == 0);
    const auto third = read_png(dir / "data/frames/000003.png").image;
    CHECK(third.width == 8);
    CHECK(third.at(4, 4, 2) == 200);
    CHECK(read_png(dir / "data/frames/000002.png").image.at(0, 0, 1) == 200);
    const auto poses = read_poses_csv(dir / "data/poses.csv");
    REQUIRE(poses.size() == 3);
    CHECK(poses[2].room == "c");
    CHECK(read_json(dir / "data/dataset.json")["count"] == 3);
}

TEST_CASE("frames --images with TUM poses matched by the nearest timestamp", "[house]") {
    test::TempDir dir("frames");
    write_solid_png(dir / "rgb/100.000.png", 10, 10, 10);
    write_solid_png(dir / "rgb/100.500.png", 20, 20, 20);
    write_file_atomic(dir / "gt.txt",
                      "# TUM\n99.99 1 2 3 0 0 0 1\n100.2 9 9 9 0 0 0 1\n100.52 4 5 6 -0.70710678 0 "
                      "0 0.70710678\n");
    ImportedFrames frames = import_images(dir / "rgb", 0, 8);
    auto poses = match_poses(dir / "gt.txt", frames, false);
    REQUIRE(poses.size() == 2);
    CHECK(poses[0].x == Approx(1));
    CHECK(poses[1].x == Approx(4));
    CHECK(poses[1].yaw_deg == Approx(90));
    // Poses far from every frame: rejected.
    write_file_atomic(dir / "far.txt", "5 1 2 3 0 0 0 1\n");
    CHECK_THROWS_WITH(match_poses(dir / "far.txt", frames, false),
                      Contains("far.txt") && Contains("no TUM pose"));
}

TEST_CASE("frames: bad pose files and unmatched poses exit 2 and write nothing", "[house]") {
    test::TempDir dir("frames");
    write_solid_png(dir / "in/a1.png", 1, 2, 3);
    write_solid_png(dir / "in/a2.png", 4, 5, 6);
    write_file_atomic(dir / "bad.csv",
                      "frame,x,y,z,yaw_deg,pitch_deg,room\n1,0,0,0,0,0,a\n2,0,0,0,zero,0,b\n");
    auto r = test::run_cli("frames --images " + (dir / "in").string() + " --out " +
                           (dir / "data").string() + " --poses " + (dir / "bad.csv").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("bad.csv:3"));
    CHECK_FALSE(fs::exists(dir / "data"));
    write_file_atomic(dir / "late.csv", "frame,x,y,z,yaw_deg,pitch_deg,room\n50,0,0,0,0,0,a\n");
    r = test::run_cli("frames --images " + (dir / "in").string() + " --out " +
                      (dir / "data").string() + " --poses " + (dir / "late.csv").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("matches any frame"));
    CHECK_FALSE(fs::exists(dir / "data"));
    r = test::run_cli("frames --out " + (dir / "data").string());
    CHECK(r.exit_code == 2);
    r = test::run_cli("frames --images " + (dir / "nothing").string() + " --out " +
                      (dir / "data").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("nothing"));
    int entries = 0;
    for (auto& e : fs::directory_iterator(dir.path()))
        entries += e.path().filename().string()[0] == '.';
    CHECK(entries == 0);  // no temporary folders left behind
}

TEST_CASE("frames --video: equal intervals, too-short and unreadable videos exit 2", "[house]") {
    test::TempDir dir("video");
    const fs::path video = dir / "tour.avi";
    {
        cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                               cv::Size(32, 24));
        REQUIRE(writer.isOpened());
        for (int k = 0; k < 20; ++k)
            writer.write(cv::Mat(24, 32, CV_8UC3, cv::Scalar(10 * k, 100, 255 - 10 * k)));
    }
    auto r =
        test::run_cli("frames --video " + video.string() + " --out " + (dir / "data").string() +
                      " --from 0:00.5 --to 0:01.5 --count 5 --size 16");
    REQUIRE(r.exit_code == 0);
    CHECK(fs::exists(dir / "data/frames/000005.png"));
    CHECK_FALSE(fs::exists(dir / "data/frames/000006.png"));
    // Frame 1 is video frame 5 (t = 0.5 s): red 255 - 50, blue 50 (BGR in OpenCV; MJPG is lossy);
    // frame 5 is video frame 13 (t = 1.3 s).
    const auto first = read_png(dir / "data/frames/000001.png").image;
    CHECK(std::abs(int(first.at(8, 8, 0)) - 205) < 12);
    CHECK(std::abs(int(first.at(8, 8, 2)) - 50) < 12);
    CHECK(std::abs(int(read_png(dir / "data/frames/000005.png").image.at(8, 8, 0)) - 125) < 12);
    r = test::run_cli("frames --video " + video.string() + " --out " + (dir / "d2").string() +
                      " --to 0:05");
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("shorter"));
    CHECK_FALSE(fs::exists(dir / "d2"));
    write_file_atomic(dir / "fake.mp4", "not a video");
    r = test::run_cli("frames --video " + (dir / "fake.mp4").string() + " --out " +
                      (dir / "d3").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("fake.mp4"));
    CHECK_FALSE(fs::exists(dir / "d3"));
}

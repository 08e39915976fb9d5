// Image-folder import as users bring sequences: a synthetic 7-Scenes-style folder (jpg colour
// frames, 16-bit depth pngs, 4x4 pose files side by side), tilted trajectories levelled.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>

#include "core/common/files.h"
#include "core/data/import.h"
#include "core/data/levelling.h"
#include "core/data/poses.h"
#include "tests/support.h"

using namespace lm;
using Catch::Matchers::Contains;

namespace {

constexpr double k_pi = 3.14159265358979323846;

std::string frame_name(int number, const std::string& tail) {
    char name[64];
    std::snprintf(name, sizeof name, "frame-%06d.%s", number, tail.c_str());
    return name;
}

// A level tour in our axes: an ellipse 2 x 1.2 m at eye height with a small bob, the camera
// facing along the path and pitched 10 degrees down; then turned by `tilt` (our axes).
struct Camera {
    Eigen::Vector3d at, right, down, forward;
};
std::vector<Camera> tour(int n, const Eigen::Matrix3d& tilt) {
    std::vector<Camera> out;
    for (int i = 0; i < n; ++i) {
        const double a = 2 * k_pi * i / n;
        Camera c;
        c.at = {2 * std::cos(a), 1.2 * std::sin(a), 1.4 + 0.03 * std::sin(5 * a)};
        const Eigen::Vector3d along =
            Eigen::Vector3d(-2 * std::sin(a), 1.2 * std::cos(a), 0).normalized();
        const double pitch = -10 * k_pi / 180;
        c.forward = std::cos(pitch) * along + std::sin(pitch) * Eigen::Vector3d::UnitZ();
        c.right = c.forward.cross(Eigen::Vector3d::UnitZ()).normalized();
        c.down = c.forward.cross(c.right);
        for (Eigen::Vector3d* v : {&c.at, &c.right, &c.down, &c.forward}) *v = tilt * *v;
        out.push_back(c);
    }
    return out;
}

Eigen::Vector3d file_axes(const Eigen::Vector3d& ours) {
    const Vec3d f = to_7scenes_axes({ours.x(), ours.y(), ours.z()});
    return {f[0], f[1], f[2]};
}

// frame-N.pose.txt: camera-to-world in the file's axes (columns: right, down, forward, at).
void write_pose(const fs::path& file, const Camera& c) {
    const Eigen::Vector3d cols[] = {file_axes(c.right), file_axes(c.down), file_axes(c.forward),
                                    file_axes(c.at)};
    std::string text;
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 4; ++k) text += std::to_string(cols[k](r)) + (k < 3 ? " " : "\n");
    }
    write_file_atomic(file, text + "0 0 0 1\n");
}

void write_colour_jpg(const fs::path& file, int shade, int width = 16, int height = 12) {
    std::vector<unsigned char> bytes;
    REQUIRE(cv::imencode(
        ".jpg", cv::Mat(height, width, CV_8UC3, cv::Scalar(shade, 255 - shade, 90)), bytes));
    write_file_atomic(file, std::string(bytes.begin(), bytes.end()));
}

void write_depth_png(const fs::path& file) {
    std::vector<unsigned char> bytes;
    REQUIRE(cv::imencode(".png", cv::Mat(12, 16, CV_16UC1, cv::Scalar(1500)), bytes));
    write_file_atomic(file, std::string(bytes.begin(), bytes.end()));
}

// A 7-Scenes-style folder: colour jpg, depth png and pose txt for each listed frame number.
void write_sequence(const fs::path& folder, const std::vector<int>& numbers,
                    const std::vector<Camera>& cameras) {
    for (int number : numbers) {
        write_colour_jpg(folder / frame_name(number, "color.jpg"), (number * 20) % 256);
        write_depth_png(folder / frame_name(number, "depth.png"));
    }
    for (std::size_t i = 0; i < cameras.size(); ++i)
        write_pose(folder / frame_name(int(i), "pose.txt"), cameras[i]);
}

Eigen::Matrix3d tilt_by(double degrees) {
    return Eigen::AngleAxisd(degrees * k_pi / 180, Eigen::Vector3d(1, 1, 0).normalized())
        .toRotationMatrix();
}

}  // namespace

TEST_CASE("7-Scenes folder with jpg colour: depth skipped, poses matched by number",
          "[house][import]") {
    test::TempDir dir("7scenes");
    const auto cameras = tour(10, Eigen::Matrix3d::Identity());
    // Every second frame of the sequence was kept; poses exist for all ten.
    write_sequence(dir / "seq", {0, 2, 4, 6, 8}, cameras);
    const ImportedFrames frames = import_images(dir / "seq", 0, 8);
    REQUIRE(frames.images.size() == 5);
    CHECK(frames.skipped == 5);
    CHECK(frames.names[1] == "frame-000002.color.jpg");
    CHECK(frames.warnings.empty());
    const MatchedPoses matched = import_poses(dir / "seq", frames, false);
    REQUIRE(matched.poses.size() == 5);
    CHECK(matched.format == "7scenes");
    // By number: the third frame (frame-000004) has pose 4, not pose 2 as by position.
    CHECK(matched.poses[2].frame == 3);
    CHECK(matched.poses[2].x == Approx(cameras[4].at.x()).margin(1e-5));
    CHECK(matched.poses[2].y == Approx(cameras[4].at.y()).margin(1e-5));
    REQUIRE(matched.camera_up.size() == 5);
    CHECK(matched.camera_up[0][2] > 0.9);  // pitched 10 degrees down: up is mostly +z

    // The CLI says how many it skipped; a frame without a pose is named with the file it needs.
    auto r =
        test::run_cli("frames --images " + (dir / "seq").string() + " --poses " +
                      (dir / "seq").string() + " --out " + (dir / "data").string() + " --size 8");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.output, Contains("skipped 5 depth"));
    CHECK(read_json(dir / "data/dataset.json")["count"] == 5);
    fs::remove(dir / "seq" / frame_name(6, "pose.txt"));
    r = test::run_cli("frames --images " + (dir / "seq").string() + " --poses " +
                      (dir / "seq").string() + " --out " + (dir / "data2").string() + " --size 8");
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("frame-000006.color.jpg") && Contains("frame-000006.pose.txt"));
    CHECK_FALSE(fs::exists(dir / "data2"));
}

TEST_CASE("image folders: masks and depth never frames, mixed sizes and kinds warned",
          "[house][import]") {
    test::TempDir dir("mixed");
    write_colour_jpg(dir / "in/1.jpg", 10);
    write_colour_jpg(dir / "in/2.jpg", 20, 32, 24);
    write_depth_png(dir / "in/3.png");  // 16-bit grey without a telling name: taken, but warned
    write_depth_png(dir / "in/1_depth.png");
    write_colour_jpg(dir / "in/2-mask.jpg", 0);
    const ImportedFrames frames = import_images(dir / "in", 0, 8);
    REQUIRE(frames.images.size() == 3);
    CHECK(frames.skipped == 2);
    REQUIRE(frames.warnings.size() == 2);
    CHECK_THAT(frames.warnings[0],
               Contains("mix image sizes") && Contains("16x12") && Contains("32x24"));
    CHECK_THAT(frames.warnings[1],
               Contains("mix image kinds") && Contains("16-bit grey") && Contains("8-bit colour"));
    auto r = test::run_cli("frames --images " + (dir / "in").string() + " --out " +
                           (dir / "data").string() + " --size 8");
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.output,
               Contains("warning") && Contains("mix image sizes") && Contains("skipped 2"));
}

TEST_CASE("levelling: a trajectory tilted by 25 degrees is found and turned level",
          "[house][import]") {
    const auto cameras = tour(40, tilt_by(25));
    std::vector<Pose> poses;
    std::vector<Vec3d> ups;
    for (const Camera& c : cameras) {
        Pose p;
        p.x = c.at.x(), p.y = c.at.y(), p.z = c.at.z();
        yaw_pitch_from_view(c.forward.x(), c.forward.y(), c.forward.z(), p.yaw_deg, p.pitch_deg);
        poses.push_back(p);
        ups.push_back({-c.down.x(), -c.down.y(), -c.down.z()});
    }
    const Levelling l = estimate_up(poses, ups);
    REQUIRE(l.source == "estimated");
    CHECK(l.tilt_deg == Approx(25).margin(1.0));
    level_poses(poses, l.up);
    // Level again: every camera at eye height (the bob alone), pitched 10 degrees down, and
    // the ground steps as long as the untilted tour's.
    const auto level = tour(40, Eigen::Matrix3d::Identity());
    double worst_height = 0, worst_pitch = 0, worst_step = 0;
    for (std::size_t i = 0; i < poses.size(); ++i) {
        worst_height = std::max(
            worst_height, std::fabs(poses[i].z - poses[0].z - (level[i].at.z() - level[0].at.z())));
        worst_pitch = std::max(worst_pitch, std::fabs(poses[i].pitch_deg + 10));
        if (i == 0) continue;
        const double truth = std::hypot(level[i].at.x() - level[i - 1].at.x(),
                                        level[i].at.y() - level[i - 1].at.y());
        worst_step =
            std::max(worst_step, std::fabs(pose_distance_m(poses[i], poses[i - 1]) / truth - 1));
    }
    CHECK(worst_height < 0.02);
    CHECK(worst_pitch < 1.0);
    CHECK(worst_step < 0.01);
    // Upside-down camera ups flip the sign; a straight-line tour has no plane to fit.
    for (auto& u : ups) u = {-u[0], -u[1], -u[2]};
    CHECK(estimate_up(poses, ups).up[2] < -0.99);
    std::vector<Pose> line;
    for (int i = 0; i < 10; ++i) line.push_back({i + 1, 0.3 * i, 0.1 * i, 1.5, 0, 0, ""});
    CHECK(estimate_up(line, {}).source == "assumed");
}

TEST_CASE("frames --poses levels a tilted 7-Scenes tour and records it, and --up overrides",
          "[house][import]") {
    test::TempDir dir("tilt");
    const auto cameras = tour(24, tilt_by(25));
    std::vector<int> numbers;
    for (int i = 0; i < 24; ++i) numbers.push_back(i);
    write_sequence(dir / "seq", numbers, cameras);
    const std::string base = "frames --images " + (dir / "seq").string() + " --poses " +
                             (dir / "seq").string() + " --size 8";
    auto r = test::run_cli(base + " --out " + (dir / "data").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto levelling = read_json(dir / "data/dataset.json")["levelling"];
    CHECK(levelling["source"] == "estimated");
    CHECK(levelling["tilt_deg"].get<double>() == Approx(25).margin(1.0));
    // Recorded in the file's axes: the tilted up, which the file's -y is 25 degrees from.
    const Eigen::Vector3d expected = file_axes(tilt_by(25) * Eigen::Vector3d::UnitZ());
    CHECK(levelling["up"][1].get<double>() == Approx(expected.y()).margin(0.02));
    const auto poses = read_poses_csv(dir / "data/poses.csv");
    double lo = 1e9, hi = -1e9;
    for (const Pose& p : poses) lo = std::min(lo, p.z), hi = std::max(hi, p.z);
    CHECK(hi - lo < 0.1);  // the bob (0.06 m) and little else; tilted, the heights span 1.6 m

    r = test::run_cli(base + " --up 0,-1,0 --out " + (dir / "given").string());
    REQUIRE(r.exit_code == 0);
    const auto given = read_json(dir / "given/dataset.json")["levelling"];
    CHECK(given["source"] == "given");
    CHECK(given["tilt_deg"].get<double>() == Approx(0).margin(1e-9));
    r = test::run_cli(base + " --up 0,0,0 --out " + (dir / "bad").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("--up"));
    CHECK_FALSE(fs::exists(dir / "bad"));
}

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/floorplan.h"
#include "core/data/poses.h"
#include "tests/support.h"

using namespace lm;
using Catch::Matchers::Contains;

TEST_CASE("poses.csv round trip keeps every field", "[poses]") {
    test::TempDir dir("poses");
    std::vector<Pose> poses = {{1, 0.5, 1.25, 1.6, 90, -5, "hall"},
                               {2, -1, 2, 1.6, -179.5, 10, "dining, room"}};
    write_poses_csv(dir / "poses.csv", poses);
    auto back = read_poses_csv(dir / "poses.csv");
    REQUIRE(back.size() == 2);
    CHECK(back[1].frame == 2);
    CHECK(back[1].yaw_deg == Approx(-179.5));
    CHECK(back[1].room == "dining, room");
    CHECK(back[0].y == Approx(1.25));
}

TEST_CASE("poses.csv rejects bad lines with their line number", "[poses]") {
    test::TempDir dir("poses");
    write_file_atomic(
        dir / "a.csv",
        "frame,x,y,z,yaw_deg,pitch_deg,room\n1,0,0,0,0,0,hall\n2,0,zero,0,0,0,hall\n");
    CHECK_THROWS_WITH(read_poses_csv(dir / "a.csv"), Contains("a.csv:3") && Contains("y"));
    write_file_atomic(dir / "b.csv", "frame,x,y\n");
    CHECK_THROWS_WITH(read_poses_csv(dir / "b.csv"), Contains("b.csv:1") && Contains("header"));
    write_file_atomic(dir / "c.csv", "frame,x,y,z,yaw_deg,pitch_deg,room\n1,0,0,0,0,0\n");
    CHECK_THROWS_WITH(read_poses_csv(dir / "c.csv"), Contains("c.csv:2"));
}

TEST_CASE("TUM groundtruth: known yaw and pitch from quaternions", "[poses]") {
    test::TempDir dir("tum");
    write_file_atomic(dir / "groundtruth.txt",
                      "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
                      "1305031102.1753 1.0 2.0 1.5 -0.70710678 0 0 0.70710678\n"
                      "1305031102.2000 1.1 2.0 1.5 -0.5 0 0 0.8660254\n"
                      "1305031102.3000 1.2 2.0 1.5 0 0 0 1\n");
    auto poses = read_tum_poses(dir / "groundtruth.txt");
    REQUIRE(poses.size() == 3);
    CHECK(poses[0].time == Approx(1305031102.1753));
    CHECK(poses[0].pose.x == Approx(1.0));
    CHECK(poses[0].pose.yaw_deg == Approx(90).margin(1e-6));
    CHECK(poses[0].pose.pitch_deg == Approx(0).margin(1e-6));
    CHECK(poses[1].pose.yaw_deg == Approx(90).margin(1e-5));
    CHECK(poses[1].pose.pitch_deg == Approx(30).margin(1e-5));
    CHECK(poses[2].pose.pitch_deg == Approx(90).margin(1e-6));

    write_file_atomic(dir / "bad.txt", "# c\n1 2 3 4 0 0 0 1\n1 2 3 4 0 0 1\n");
    CHECK_THROWS_WITH(read_tum_poses(dir / "bad.txt"), Contains("bad.txt:3"));
    write_file_atomic(dir / "bad2.txt", "1 2 3 4 0 0 0 one\n");
    CHECK_THROWS_WITH(read_tum_poses(dir / "bad2.txt"), Contains("bad2.txt:1") && Contains("one"));
}

TEST_CASE("7-Scenes pose folders: known positions and angles", "[poses]") {
    test::TempDir dir("7scenes");
    // Identity rotation: looking along the file's +z, i.e. our +y.
    write_file_atomic(dir / "frame-000000.pose.txt", "1 0 0 1\n0 1 0 2\n0 0 1 3\n0 0 0 1\n");
    // Rotation about y by +90 degrees: optical axis along the file's +x.
    write_file_atomic(dir / "frame-000001.pose.txt", "0 0 1 0\n0 1 0 0\n-1 0 0 0\n0 0 0 1\n");
    // Optical axis (0, -0.5, 0.866): tilted up (file y points down).
    write_file_atomic(dir / "frame-000002.pose.txt",
                      "1 0 0 0\n0 0.8660254 -0.5 0\n0 0.5 0.8660254 0\n0 0 0 1\n");
    write_file_atomic(dir / "frame-000000.color.png", "not read");
    auto poses = read_7scenes_poses(dir.path());
    REQUIRE(poses.size() == 3);
    CHECK(poses[0].frame == 1);
    CHECK(poses[0].x == Approx(1));
    CHECK(poses[0].y == Approx(3));
    CHECK(poses[0].z == Approx(-2));
    CHECK(poses[0].yaw_deg == Approx(90));
    CHECK(poses[1].yaw_deg == Approx(0).margin(1e-9));
    CHECK(poses[2].yaw_deg == Approx(90));
    CHECK(poses[2].pitch_deg == Approx(30).margin(1e-5));

    write_file_atomic(dir / "frame-000003.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 x 0\n0 0 0 1\n");
    CHECK_THROWS_WITH(read_7scenes_poses(dir.path()), Contains("frame-000003.pose.txt:3"));
}

TEST_CASE("pose distance and heading change wrap around", "[poses]") {
    Pose a{1, 0, 0, 0, 170, 0, ""}, b{2, 3, 4, 0, -170, 0, ""};
    CHECK(pose_distance_m(a, b) == Approx(5));
    CHECK(pose_heading_change_deg(a, b) == Approx(20));
}

TEST_CASE("floor plan JSON round trip and room lookup", "[poses]") {
    test::TempDir dir("plan");
    FloorPlan plan;
    plan.rooms = {{"hall", {{0, 0}, {2, 0}, {2, 3}, {0, 3}}},
                  {"kitchen", {{2, 0}, {5, 0}, {5, 3}, {2, 3}}}};
    plan.doors = {{{2, 1}, {2, 1.9}, "hall", "kitchen"}};
    plan.walls = {{{0, 0}, {5, 0}}};
    write_floorplan(dir / "floorplan.json", plan);
    FloorPlan back = read_floorplan(dir / "floorplan.json");
    REQUIRE(back.rooms.size() == 2);
    CHECK(back.doors[0].room_b == "kitchen");
    CHECK(back.room_at({1, 1}) == "hall");
    CHECK(back.room_at({4, 2.5}) == "kitchen");
    CHECK(back.room_at({6, 1}) == "");
    write_file_atomic(dir / "bad.json",
                      R"({"rooms":[{"name":"a","polygon":[[0,0],[1,"x"],[1,1]]}]})");
    CHECK_THROWS_WITH(read_floorplan(dir / "bad.json"), Contains("rooms[0].polygon[1]"));
}

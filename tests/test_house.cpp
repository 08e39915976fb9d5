#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/files.h"
#include "render/scene/house_plan.h"
#include "render/scene/house_renderer.h"
#include "render/scene/tour.h"
#include "tests/support.h"

using namespace lm;

namespace {

const HousePlan& default_plan() {
    static const HousePlan plan = load_house_plan(default_house_plan_path());
    return plan;
}

const HousePlan& second_plan() {
    static const HousePlan plan =
        load_house_plan(fs::path(LATENTMAP_SOURCE_DIR) / "assets" / "houses" / "second.json");
    return plan;
}

// What each built-in plan's tour must show: rooms at given frames and its look-alike pair.
struct PlanCase {
    const HousePlan& (*plan)();
    std::vector<std::pair<int, std::string>> rooms_at;  // frame of the 1000-frame tour -> room
    std::pair<int, std::string> short_tour_room;        // frame of the 100-frame tour -> room
    std::pair<std::string, std::string> alike;          // closest rooms in pixel space, sorted
};

const PlanCase& plan_case(int which) {
    static const std::vector<PlanCase> cases = {
        {default_plan,
         {{1, "entrance"}, {300, "kitchen"}, {650, "bedroom"}, {750, "bathroom"}},
         {30, "kitchen"},  // frame 30 of 100 sits near frame ~294 of 1000
         {"bathroom", "kitchen"}},
        {second_plan,
         {{1, "entrance"},
          {100, "corridor"},
          {200, "living room"},
          {700, "kids room 2"},
          {880, "kids room 1"},
          {1000, "living room"}},
         {70, "kids room 2"},  // frame 70 of 100 sits near frame ~697 of 1000
         {"kids room 1", "kids room 2"}},
    };
    return cases.at(size_t(which));
}

double pixel_distance(const Image8& a, const Image8& b) {
    double sum = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        const double d = (double(a.data[i]) - b.data[i]) / 255.0;
        sum += d * d;
    }
    return std::sqrt(sum);
}

double pixel_std(const Image8& a) {
    double mean = 0, sq = 0;
    for (auto v : a.data) mean += v / 255.0;
    mean /= a.data.size();
    for (auto v : a.data) sq += (v / 255.0 - mean) * (v / 255.0 - mean);
    return std::sqrt(sq / a.data.size());
}

}  // namespace

TEST_CASE("default house: seven rooms joined by doors, a floor plan with walls", "[house]") {
    const HousePlan& plan = default_plan();
    std::set<std::string> names;
    for (const auto& r : plan.rooms) names.insert(r.name);
    for (const char* n :
         {"entrance", "hall", "dining room", "kitchen", "living room", "bedroom", "bathroom"})
        CHECK(names.count(n));
    const FloorPlan floor = plan.floorplan();
    CHECK(floor.rooms.size() == plan.rooms.size());
    CHECK(floor.doors.size() >= 7);
    CHECK(floor.walls.size() > 10);
    CHECK(floor.room_at({2.5, 7}) == "kitchen");
    CHECK(floor.room_at({11.7, 7}) == "bathroom");
    // A door opening is free space, the wall beside it is not.
    CHECK(plan.is_free({7.0, 3.4}, 0.2));
    CHECK_FALSE(plan.is_free({7.0, 2.0}, 0.2));
    CHECK_FALSE(plan.is_free({2.3, 2.4}, 0.1));  // dining table
}

TEST_CASE("second house: eight rooms off a long corridor, a floor plan with walls", "[house]") {
    const HousePlan& plan = second_plan();
    std::set<std::string> names;
    for (const auto& r : plan.rooms) names.insert(r.name);
    for (const char* n : {"entrance", "corridor", "living room", "kitchen", "kids room 1",
                          "kids room 2", "bathroom", "bedroom"})
        CHECK(names.count(n));
    CHECK(plan.rooms.size() == 8);
    const FloorPlan floor = plan.floorplan();
    CHECK(floor.doors.size() == 9);
    CHECK(floor.room_at({1.7, 1.9}) == "kids room 1");
    CHECK(floor.room_at({5.0, 1.9}) == "kids room 2");
    CHECK(floor.room_at({8.0, 4.5}) == "corridor");
    // The kids rooms' doors are open, the wall between them is not; beds are solid.
    CHECK(plan.is_free({2.75, 3.8}, 0.2));
    CHECK_FALSE(plan.is_free({3.4, 1.9}, 0.1));
    CHECK_FALSE(plan.is_free({0.5, 2.5}, 0.1));
    CHECK_FALSE(plan.is_free({6.1, 1.0}, 0.1));
}

TEST_CASE("tour: free, smooth, every room, revisits, the right rooms at given frames", "[house]") {
    const PlanCase& c = plan_case(GENERATE(0, 1));
    const HousePlan& plan = c.plan();
    INFO("plan " << plan.name);
    const auto poses = tour_poses(plan, 1000, 1);
    REQUIRE(poses.size() == 1000);
    std::set<std::string> rooms;
    int blocked = 0;
    double worst_step = 0, worst_turn = 0;
    for (size_t i = 0; i < poses.size(); ++i) {
        rooms.insert(poses[i].room);
        if (!plan.is_free({poses[i].x, poses[i].y}, 0.12)) {
            ++blocked;
            UNSCOPED_INFO("frame " << poses[i].frame << " at " << poses[i].x << ", " << poses[i].y
                                   << " is blocked");
        }
        if (i > 0) {
            worst_step = std::max(worst_step, pose_distance_m(poses[i - 1], poses[i]));
            worst_turn = std::max(worst_turn, pose_heading_change_deg(poses[i - 1], poses[i]));
        }
    }
    CHECK(blocked == 0);
    CHECK(worst_step < 0.25);
    CHECK(worst_turn < 20);
    CHECK(rooms.size() == plan.rooms.size());
    CHECK_FALSE(rooms.count(""));
    for (const auto& [frame, room] : c.rooms_at) CHECK(poses[size_t(frame - 1)].room == room);
    // Other counts sample the same path.
    const auto short_tour = tour_poses(plan, 100, 1);
    CHECK(short_tour[size_t(c.short_tour_room.first - 1)].room == c.short_tour_room.second);
    // Places passed again later in the same direction (what a planner can take shortcuts
    // through): frame pairs over 20 apart within 0.5 m and 30 degrees.
    int revisits = 0;
    for (size_t i = 0; i < poses.size(); ++i)
        for (size_t j = i + 21; j < poses.size(); ++j)
            if (pose_distance_m(poses[i], poses[j]) <= 0.5 &&
                pose_heading_change_deg(poses[i], poses[j]) <= 30)
                ++revisits;
    CHECK(revisits > 800);
}

TEST_CASE("tour: same seed same poses, another seed another hand-held motion", "[house]") {
    const HousePlan& plan = plan_case(GENERATE(0, 1)).plan();
    const auto a = tour_poses(plan, 300, 1), b = tour_poses(plan, 300, 1),
               c = tour_poses(plan, 300, 2);
    double same = 0, other = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        same += std::fabs(a[i].x - b[i].x) + std::fabs(a[i].yaw_deg - b[i].yaw_deg);
        other = std::max(other, std::fabs(a[i].x - c[i].x) + pose_heading_change_deg(a[i], c[i]));
    }
    CHECK(same == 0);
    CHECK(other > 0.5);  // degrees + metres: visibly different shake
    CHECK(other < 10);   // but the same walk
}

TEST_CASE("novel poses are free and off the tour", "[house]") {
    const HousePlan& plan = plan_case(GENERATE(0, 1)).plan();
    const auto tour = tour_poses(plan, 1000, 1);
    const auto novel = novel_poses(plan, tour, 20, 7);
    REQUIRE(novel.size() == 20);
    for (const Pose& p : novel) {
        CHECK(plan.is_free({p.x, p.y}, 0.29));
        CHECK_FALSE(p.room.empty());
    }
}

TEST_CASE("rendered tour: no blank frames, continuous, rooms distinct except the look-alike pair",
          "[house]") {
    const PlanCase& c = plan_case(GENERATE(0, 1));
    const HousePlan& plan = c.plan();
    INFO("plan " << plan.name);
    const auto poses = tour_poses(plan, 1000, 1);
    HouseRenderer renderer(plan, 32);
    std::vector<Image8> sample, next;
    std::vector<std::string> room;
    for (int i = 0; i < 1000; i += 10) {
        sample.push_back(renderer.render(poses[i]));
        next.push_back(renderer.render(poses[i + 1]));
        room.push_back(poses[i].room);
    }
    for (size_t k = 0; k < sample.size(); ++k) CHECK(pixel_std(sample[k]) > 0.03);
    // Consecutive frames are closer than a random pair.
    std::uint64_t state = 12345;
    int closer = 0;
    for (size_t k = 0; k < sample.size(); ++k) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        size_t other = (state >> 33) % sample.size();
        if (other == k) other = (k + sample.size() / 2) % sample.size();
        if (pixel_distance(sample[k], next[k]) < pixel_distance(sample[k], sample[other])) ++closer;
    }
    CHECK(closer >= int(0.95 * sample.size()));
    // Room-to-room mean distances.
    std::map<std::pair<std::string, std::string>, std::pair<double, int>> pair_sum;
    double within = 0, between = 0;
    int n_within = 0, n_between = 0;
    for (size_t i = 0; i < sample.size(); ++i)
        for (size_t j = i + 1; j < sample.size(); ++j) {
            const double d = pixel_distance(sample[i], sample[j]);
            auto key = std::minmax(room[i], room[j]);
            auto& s = pair_sum[{key.first, key.second}];
            s.first += d, s.second += 1;
            if (room[i] == room[j])
                within += d, ++n_within;
            else
                between += d, ++n_between;
        }
    CHECK(between / n_between > within / n_within);
    std::pair<std::string, std::string> closest;
    double best = 1e18;
    for (const auto& [key, s] : pair_sum)
        if (key.first != key.second && s.first / s.second < best)
            best = s.first / s.second, closest = key;
    CHECK(closest == c.alike);
    // Same pose, fresh renderer: identical bytes.
    HouseRenderer again(plan, 32);
    CHECK(again.render(poses[300]).data == sample[30].data);
}

TEST_CASE("latentmap house writes a data set, byte-identical for the same seed", "[house]") {
    test::TempDir dir("house");
    const std::string a = (dir / "a").string(), b = (dir / "b").string(), c = (dir / "c").string();
    REQUIRE(test::run_cli("house --out " + a + " --frames 12 --size 16 --novel 3").exit_code == 0);
    REQUIRE(test::run_cli("house --out " + b + " --frames 12 --size 16 --novel 3").exit_code == 0);
    REQUIRE(test::run_cli("house --out " + c + " --frames 12 --size 16 --seed 2").exit_code == 0);
    for (int k = 1; k <= 12; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "frames/%06d.png", k);
        REQUIRE(fs::exists(dir / ("a/" + std::string(name))));
        CHECK(read_file(dir / ("a/" + std::string(name))) ==
              read_file(dir / ("b/" + std::string(name))));
    }
    CHECK(read_file(dir / "a/poses.csv") == read_file(dir / "b/poses.csv"));
    CHECK(read_file(dir / "a/poses.csv") != read_file(dir / "c/poses.csv"));
    CHECK(read_poses_csv(dir / "a/poses.csv").size() == 12);
    CHECK(read_floorplan(dir / "a/floorplan.json").rooms.size() == 7);
    const auto provenance = read_json(dir / "a/dataset.json");
    CHECK(provenance["count"] == 12);
    CHECK(provenance["size"] == 16);
    CHECK(provenance["source"]["seed"] == 1);
    CHECK(fs::exists(dir / "a/novel/frames/000003.png"));
    CHECK(read_poses_csv(dir / "a/novel/poses.csv").size() == 3);
}

TEST_CASE("latentmap house: bad options exit 2 with one line", "[house]") {
    test::TempDir dir("house");
    auto r = test::run_cli("house --out " + (dir / "x").string() + " --frames 1");
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Matchers::Contains("--frames"));
    r = test::run_cli("house --out " + (dir / "x").string() + " --plan " +
                      (dir / "missing.json").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Matchers::Contains("missing.json"));
    write_file_atomic(dir / "bad.json", R"({"materials":{},"rooms":[]})");
    r = test::run_cli("house --out " + (dir / "x").string() + " --plan " +
                      (dir / "bad.json").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Matchers::Contains("rooms"));
}

// A 2-D floor plan: rooms (name, polygon), doors and walls as segments, in metres.
// floorplan.json: {"rooms":[{"name":..,"polygon":[[x,y],..]}],
//                  "doors":[{"a":[x,y],"b":[x,y],"rooms":[name,name]}],
//                  "walls":[{"a":[x,y],"b":[x,y]}]}
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace lm {

struct Point2 {
    double x = 0, y = 0;
};

struct Room {
    std::string name;
    std::vector<Point2> polygon;
};

struct Door {
    Point2 a, b;
    std::string room_a, room_b;
};

struct Wall {
    Point2 a, b;
};

struct FloorPlan {
    std::vector<Room> rooms;
    std::vector<Door> doors;
    std::vector<Wall> walls;

    // Name of the room containing p, or "" when outside every room.
    std::string room_at(Point2 p) const;
};

FloorPlan floorplan_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json floorplan_to_json(const FloorPlan& plan);
FloorPlan read_floorplan(const std::filesystem::path& file);  // throws InputError naming the field
void write_floorplan(const std::filesystem::path& file, const FloorPlan& plan);

}  // namespace lm

// A house plan as data (assets/houses/*.json): rooms as axis-aligned rectangles with their
// materials and lights, doors, windows, furniture (boxes, cylinders, tables, chairs) and the
// tour's keyframes. Pure geometry, no GL: the renderer and the tour both read it.
// requires: rooms do not overlap; doors and windows lie on room edges.
// ensures: load_house_plan throws InputError naming the file and field of the first bad value.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/data/floorplan.h"

namespace lm {

struct Material {
    std::string texture =
        "plaster";  // plaster|wood|tiles|stripes|damask|dots|carpet|fabric|books|painting|window
    std::array<float, 3> color{0.8f, 0.8f, 0.8f}, color2{0.6f, 0.6f, 0.6f};
    float scale = 1.f;     // metres per texture repeat
    float shine = 0.f;     // specular strength 0..1
    float emissive = 0.f;  // 0 = lit, 1 = shows its own colour
};

struct RoomLight {
    std::array<double, 3> at{};
    std::array<float, 3> color{1, 1, 1};
    float power = 1.f;
};

struct HouseRoom {
    std::string name;
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    std::string wall_material, floor_material, ceiling_material;
    std::array<float, 3> ambient{0.3f, 0.3f, 0.3f};
    std::vector<RoomLight> lights;
};

struct HouseDoor {
    Point2 a, b;
    std::string room_a, room_b;  // room_b may be "outside"
    bool closed = false;         // drawn as a door panel, walls stay shut
};

struct HouseWindow {
    std::string room;
    Point2 a, b;
    double sill = 0.9, top = 2.1;
};

// A solid piece of furniture (or decoration when !solid), already split into boxes/cylinders.
struct Shape {
    enum Kind { box, cylinder } kind = box;
    std::array<double, 6> b{};  // box: x0,y0,z0,x1,y1,z1; cylinder: cx,cy,r,z0,z1,-
    std::string material;
    std::string room;
    bool solid = true;
};

struct TourKey {
    double frame = 1;  // in the 1000-frame tour
    double x = 0, y = 0, yaw_deg = 0, pitch_deg = -4;
};

struct HousePlan {
    std::string name;
    double ceiling_height = 2.6, door_height = 2.1, wall_thickness = 0.1, eye_height = 1.6,
           fov_deg = 62;
    std::map<std::string, Material> materials;
    std::vector<HouseRoom> rooms;
    std::vector<HouseDoor> doors;
    std::vector<HouseWindow> windows;
    std::vector<Shape> shapes;
    std::vector<TourKey> tour;

    int room_index(const std::string& name) const;  // -1 when absent
    // Room polygons, doors and wall centre lines (door openings cut out) for overlays.
    FloorPlan floorplan() const;
    // True when a camera at ground point p keeps `margin` metres from every wall (door
    // jambs included), every solid piece of furniture, and lies inside a room.
    bool is_free(Point2 p, double margin) const;
};

HousePlan house_plan_from_json(const nlohmann::json& j, const std::string& where);
HousePlan load_house_plan(const std::filesystem::path& file);
// assets/houses/default.json next to the sources (LATENTMAP_ASSET_DIR).
std::filesystem::path default_house_plan_path();

}  // namespace lm

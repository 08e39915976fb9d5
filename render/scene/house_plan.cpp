#include "render/scene/house_plan.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"

namespace lm {

namespace {

using nlohmann::json;

double number(const json& j, const std::string& where) {
    if (!j.is_number()) throw_input_error(where, "expected a number");
    double v = j.get<double>();
    if (!std::isfinite(v)) throw_input_error(where, "expected a finite number");
    return v;
}

std::vector<double> numbers(const json& j, size_t count, const std::string& where) {
    if (!j.is_array() || j.size() != count)
        throw_input_error(where, "expected an array of " + std::to_string(count) + " numbers");
    std::vector<double> out;
    for (size_t i = 0; i < count; ++i)
        out.push_back(number(j[i], where + "[" + std::to_string(i) + "]"));
    return out;
}

std::array<float, 3> colour(const json& j, const std::string& where) {
    auto v = numbers(j, 3, where);
    for (double c : v)
        if (c < 0 || c > 1) throw_input_error(where, "expected colour components in [0,1]");
    return {float(v[0]), float(v[1]), float(v[2])};
}

std::string text(const json& j, const char* key, const std::string& where) {
    if (!j.contains(key) || !j[key].is_string())
        throw_input_error(where + "." + key, "expected a string");
    return j[key].get<std::string>();
}

Point2 point(const json& j, const std::string& where) {
    auto v = numbers(j, 2, where);
    return {v[0], v[1]};
}

double segment_distance(Point2 p, Point2 a, Point2 b) {
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

// Interval [a,b] along an axis-aligned line.
struct Interval {
    double a, b;
};

std::vector<Interval> subtract(std::vector<Interval> pieces, Interval cut) {
    std::vector<Interval> out;
    for (const Interval& p : pieces) {
        if (cut.b <= p.a || cut.a >= p.b) {
            out.push_back(p);
            continue;
        }
        if (cut.a > p.a) out.push_back({p.a, cut.a});
        if (cut.b < p.b) out.push_back({cut.b, p.b});
    }
    return out;
}

}  // namespace

int HousePlan::room_index(const std::string& name) const {
    for (size_t i = 0; i < rooms.size(); ++i)
        if (rooms[i].name == name) return int(i);
    return -1;
}

FloorPlan HousePlan::floorplan() const {
    FloorPlan plan;
    for (const HouseRoom& r : rooms)
        plan.rooms.push_back({r.name, {{r.x0, r.y0}, {r.x1, r.y0}, {r.x1, r.y1}, {r.x0, r.y1}}});
    for (const HouseDoor& d : doors) plan.doors.push_back({d.a, d.b, d.room_a, d.room_b});
    // Wall centre lines: the union of room edges on each axis line, minus open doors.
    struct Line {
        bool horizontal;
        double at;
        std::vector<Interval> spans;
    };
    std::vector<Line> lines;
    auto add = [&](bool horizontal, double at, double a, double b) {
        for (Line& l : lines)
            if (l.horizontal == horizontal && std::fabs(l.at - at) < 1e-6) {
                l.spans.push_back({a, b});
                return;
            }
        lines.push_back({horizontal, at, {{a, b}}});
    };
    for (const HouseRoom& r : rooms) {
        add(true, r.y0, r.x0, r.x1);
        add(true, r.y1, r.x0, r.x1);
        add(false, r.x0, r.y0, r.y1);
        add(false, r.x1, r.y0, r.y1);
    }
    for (Line& l : lines) {
        std::sort(l.spans.begin(), l.spans.end(), [](Interval p, Interval q) { return p.a < q.a; });
        std::vector<Interval> merged;
        for (Interval s : l.spans) {
            if (!merged.empty() && s.a <= merged.back().b + 1e-9)
                merged.back().b = std::max(merged.back().b, s.b);
            else
                merged.push_back(s);
        }
        for (const HouseDoor& d : doors) {
            if (d.closed) continue;
            const bool horizontal = std::fabs(d.a.y - d.b.y) < 1e-9;
            const double at = horizontal ? d.a.y : d.a.x;
            if (horizontal != l.horizontal || std::fabs(at - l.at) > 1e-6) continue;
            const double a = horizontal ? std::min(d.a.x, d.b.x) : std::min(d.a.y, d.b.y);
            const double b = horizontal ? std::max(d.a.x, d.b.x) : std::max(d.a.y, d.b.y);
            merged = subtract(merged, {a, b});
        }
        for (Interval s : merged) {
            if (s.b - s.a < 1e-9) continue;
            if (l.horizontal)
                plan.walls.push_back({{s.a, l.at}, {s.b, l.at}});
            else
                plan.walls.push_back({{l.at, s.a}, {l.at, s.b}});
        }
    }
    return plan;
}

bool HousePlan::is_free(Point2 p, double margin) const {
    bool inside = false;
    for (const HouseRoom& r : rooms)
        if (p.x >= r.x0 && p.x <= r.x1 && p.y >= r.y0 && p.y <= r.y1) inside = true;
    if (!inside) return false;
    const FloorPlan plan = floorplan();
    for (const Wall& w : plan.walls)
        if (segment_distance(p, w.a, w.b) < wall_thickness / 2 + margin) return false;
    for (const Shape& s : shapes) {
        if (!s.solid) continue;
        double d;
        if (s.kind == Shape::box) {
            const double dx = std::max({s.b[0] - p.x, 0.0, p.x - s.b[3]});
            const double dy = std::max({s.b[1] - p.y, 0.0, p.y - s.b[4]});
            d = std::hypot(dx, dy);
        } else {
            d = std::hypot(p.x - s.b[0], p.y - s.b[1]) - s.b[2];
        }
        if (d < margin) return false;
    }
    return true;
}

namespace {

// Each reader below takes one part of a house plan's JSON; `where` names it in errors.

void read_sizes(const json& j, const std::string& where, HousePlan& h) {
    if (j.contains("name") && !j["name"].is_string())
        throw_input_error(where + ".name", "expected a string");
    h.name = j.value("name", std::string("house"));
    auto opt = [&](const char* key, double& v) {
        if (j.contains(key)) v = number(j[key], where + "." + key);
    };
    opt("ceiling_height", h.ceiling_height);
    opt("door_height", h.door_height);
    opt("wall_thickness", h.wall_thickness);
    opt("eye_height", h.eye_height);
    opt("fov_deg", h.fov_deg);
    if (!(h.door_height < h.ceiling_height) || h.wall_thickness <= 0 || h.fov_deg < 10 ||
        h.fov_deg > 150)
        throw_input_error(
            where,
            "expected door_height < ceiling_height, wall_thickness > 0, fov_deg in [10,150]");
}

Material read_material(const json& m, const std::string& w) {
    static const std::vector<std::string> k_textures = {"plaster", "wood",     "tiles",  "stripes",
                                                        "damask",  "dots",     "carpet", "fabric",
                                                        "books",   "painting", "window"};
    if (!m.is_object()) throw_input_error(w, "expected an object {texture, color, ...}");
    if (m.contains("texture") && !m["texture"].is_string())
        throw_input_error(w + ".texture", "expected a string");
    Material mat;
    mat.texture = m.value("texture", std::string("plaster"));
    if (std::find(k_textures.begin(), k_textures.end(), mat.texture) == k_textures.end())
        throw_input_error(w + ".texture",
                          "expected one of plaster, wood, tiles, stripes, damask, dots, carpet, "
                          "fabric, books, painting, window");
    mat.color = colour(m.value("color", json::array({0.8, 0.8, 0.8})), w + ".color");
    mat.color2 = m.contains("color2") ? colour(m["color2"], w + ".color2") : mat.color;
    if (m.contains("scale")) mat.scale = float(number(m["scale"], w + ".scale"));
    if (m.contains("shine")) mat.shine = float(number(m["shine"], w + ".shine"));
    if (m.contains("emissive")) mat.emissive = float(number(m["emissive"], w + ".emissive"));
    if (mat.scale <= 0) throw_input_error(w + ".scale", "expected a positive number");
    return mat;
}

void read_materials(const json& j, const std::string& where, HousePlan& h) {
    if (!j.contains("materials") || !j["materials"].is_object())
        throw_input_error(where + ".materials", "expected an object of named materials");
    for (const auto& [name, m] : j["materials"].items())
        h.materials[name] = read_material(m, where + ".materials." + name);
}

// The name under `key` of `obj`, which must be one of the plan's materials.
std::string material_name(const HousePlan& h, const json& obj, const char* key,
                          const std::string& w) {
    std::string name = text(obj, key, w);
    if (!h.materials.count(name))
        throw_input_error(w + "." + key, "unknown material \"" + name + "\"");
    return name;
}

void read_lights(const json& r, const std::string& w, HouseRoom& room) {
    if (!r.contains("lights")) return;
    if (!r["lights"].is_array()) throw_input_error(w + ".lights", "expected an array");
    for (size_t k = 0; k < r["lights"].size(); ++k) {
        const json& l = r["lights"][k];
        const std::string lw = w + ".lights[" + std::to_string(k) + "]";
        RoomLight light;
        auto at = numbers(l.value("at", json()), 3, lw + ".at");
        light.at = {at[0], at[1], at[2]};
        if (l.contains("color")) light.color = colour(l["color"], lw + ".color");
        if (l.contains("power")) light.power = float(number(l["power"], lw + ".power"));
        room.lights.push_back(light);
    }
}

void read_rooms(const json& j, const std::string& where, HousePlan& h) {
    if (!j.contains("rooms") || !j["rooms"].is_array() || j["rooms"].empty())
        throw_input_error(where + ".rooms", "expected a non-empty array of rooms");
    for (size_t i = 0; i < j["rooms"].size(); ++i) {
        const json& r = j["rooms"][i];
        const std::string w = where + ".rooms[" + std::to_string(i) + "]";
        if (!r.is_object())
            throw_input_error(w, "expected an object {name, rect, walls, floor, ceiling}");
        HouseRoom room;
        room.name = text(r, "name", w);
        auto rect = numbers(r.value("rect", json()), 4, w + ".rect");
        room.x0 = rect[0], room.y0 = rect[1], room.x1 = rect[2], room.y1 = rect[3];
        if (!(room.x1 > room.x0 + 0.5 && room.y1 > room.y0 + 0.5))
            throw_input_error(w + ".rect",
                              "expected [x0,y0,x1,y1] with x1 > x0 and y1 > y0 (at least 0.5 m)");
        room.wall_material = material_name(h, r, "walls", w);
        room.floor_material = material_name(h, r, "floor", w);
        room.ceiling_material = material_name(h, r, "ceiling", w);
        if (r.contains("ambient")) room.ambient = colour(r["ambient"], w + ".ambient");
        read_lights(r, w, room);
        if (h.room_index(room.name) >= 0)
            throw_input_error(w + ".name", "duplicate room name \"" + room.name + "\"");
        h.rooms.push_back(room);
    }
}

void check_known_room(const HousePlan& h, const std::string& name, const std::string& w,
                      bool allow_outside) {
    if (h.room_index(name) < 0 && !(allow_outside && name == "outside"))
        throw_input_error(w, "unknown room \"" + name + "\"");
}

void check_on_axis(Point2 a, Point2 b, const std::string& w) {
    if (std::fabs(a.x - b.x) > 1e-9 && std::fabs(a.y - b.y) > 1e-9)
        throw_input_error(w, "expected a horizontal or vertical segment along a room edge");
}

// The optional array `key` of `j`, each element handed to `read` with its name in errors.
template <typename Read>
void read_list(const json& j, const std::string& where, const char* key, Read read) {
    if (!j.contains(key)) return;
    if (!j[key].is_array()) throw_input_error(where + "." + key, "expected an array");
    for (size_t i = 0; i < j[key].size(); ++i)
        read(j[key][i], where + "." + key + "[" + std::to_string(i) + "]");
}

HouseDoor read_door(const HousePlan& h, const json& d, const std::string& w) {
    HouseDoor door;
    if (!d.is_object()) throw_input_error(w, "expected an object {rooms, a, b}");
    if (!d.contains("rooms") || !d["rooms"].is_array() || d["rooms"].size() != 2 ||
        !d["rooms"][0].is_string() || !d["rooms"][1].is_string())
        throw_input_error(w + ".rooms", "expected two room names");
    door.room_a = d["rooms"][0].get<std::string>();
    door.room_b = d["rooms"][1].get<std::string>();
    check_known_room(h, door.room_a, w + ".rooms[0]", false);
    check_known_room(h, door.room_b, w + ".rooms[1]", true);
    door.a = point(d.value("a", json()), w + ".a");
    door.b = point(d.value("b", json()), w + ".b");
    check_on_axis(door.a, door.b, w);
    if (d.contains("closed") && !d["closed"].is_boolean())
        throw_input_error(w + ".closed", "expected true or false");
    door.closed = d.value("closed", false);
    return door;
}

HouseWindow read_window(const HousePlan& h, const json& d, const std::string& w) {
    if (!d.is_object()) throw_input_error(w, "expected an object {room, a, b}");
    HouseWindow win;
    win.room = text(d, "room", w);
    check_known_room(h, win.room, w + ".room", false);
    win.a = point(d.value("a", json()), w + ".a");
    win.b = point(d.value("b", json()), w + ".b");
    check_on_axis(win.a, win.b, w);
    if (d.contains("sill")) win.sill = number(d["sill"], w + ".sill");
    if (d.contains("top")) win.top = number(d["top"], w + ".top");
    return win;
}

// A box from two corners, in any order.
Shape box_shape(const Shape& s, double x0, double y0, double z0, double x1, double y1, double z1) {
    Shape b = s;
    b.kind = Shape::box;
    b.b = {std::min(x0, x1), std::min(y0, y1), std::min(z0, z1),
           std::max(x0, x1), std::max(y0, y1), std::max(z0, z1)};
    return b;
}

// A chair: seat, four legs and a back on side "n", "s", "e" or "w".
void add_chair(const json& c, const std::string& w, const Shape& s, std::vector<Shape>& shapes) {
    if (!c.is_array() || c.size() != 5 || !c[4].is_string())
        throw_input_error(w + ".chair", "expected [x0,y0,x1,y1,\"n|s|e|w\"]");
    std::vector<double> v;
    for (int k = 0; k < 4; ++k) v.push_back(number(c[k], w + ".chair[" + std::to_string(k) + "]"));
    const double x0 = v[0], y0 = v[1], x1 = v[2], y1 = v[3], seat = 0.45, back = 0.95, t = 0.05;
    const std::string side = c[4].get<std::string>();
    if (side != "n" && side != "s" && side != "e" && side != "w")
        throw_input_error(w + ".chair[4]", "expected n, s, e or w");
    shapes.push_back(box_shape(s, x0, y0, seat - 0.04, x1, y1, seat));
    for (int k = 0; k < 4; ++k) {
        const double lx = (k & 1) ? x1 - t : x0, ly = (k & 2) ? y1 - t : y0;
        shapes.push_back(box_shape(s, lx, ly, 0, lx + t, ly + t, seat - 0.04));
    }
    if (side == "n")
        shapes.push_back(box_shape(s, x0, y1 - t, seat, x1, y1, back));
    else if (side == "s")
        shapes.push_back(box_shape(s, x0, y0, seat, x1, y0 + t, back));
    else if (side == "e")
        shapes.push_back(box_shape(s, x1 - t, y0, seat, x1, y1, back));
    else
        shapes.push_back(box_shape(s, x0, y0, seat, x0 + t, y1, back));
}

// One piece of furniture: a box, a cylinder, a table (top and legs) or a chair.
void read_furniture_piece(const HousePlan& h, const json& f, const std::string& w,
                          std::vector<Shape>& shapes) {
    if (!f.is_object()) throw_input_error(w, "expected an object");
    if (f.contains("solid") && !f["solid"].is_boolean())
        throw_input_error(w + ".solid", "expected true or false");
    Shape s;
    s.room = text(f, "room", w);
    check_known_room(h, s.room, w + ".room", false);
    s.material = material_name(h, f, "material", w);
    s.solid = f.value("solid", true);
    if (f.contains("box")) {
        auto v = numbers(f["box"], 6, w + ".box");
        shapes.push_back(box_shape(s, v[0], v[1], v[2], v[3], v[4], v[5]));
    } else if (f.contains("cyl")) {
        auto v = numbers(f["cyl"], 5, w + ".cyl");
        if (v[2] <= 0) throw_input_error(w + ".cyl", "expected a positive radius");
        s.kind = Shape::cylinder;
        s.b = {v[0], v[1], v[2], std::min(v[3], v[4]), std::max(v[3], v[4]), 0};
        shapes.push_back(s);
    } else if (f.contains("table")) {
        auto v = numbers(f["table"], 5, w + ".table");
        const double x0 = v[0], y0 = v[1], x1 = v[2], y1 = v[3], top = v[4], leg = 0.05, in = 0.04;
        shapes.push_back(box_shape(s, x0, y0, top - 0.04, x1, y1, top));
        for (int k = 0; k < 4; ++k) {
            const double lx = (k & 1) ? x1 - in - leg : x0 + in,
                         ly = (k & 2) ? y1 - in - leg : y0 + in;
            shapes.push_back(box_shape(s, lx, ly, 0, lx + leg, ly + leg, top - 0.04));
        }
    } else if (f.contains("chair")) {
        add_chair(f["chair"], w, s, shapes);
    } else {
        throw_input_error(w, "expected one of box, cyl, table, chair");
    }
}

void read_tour(const json& j, const std::string& where, HousePlan& h) {
    if (!j.contains("tour") || !j["tour"].is_array() || j["tour"].size() < 2)
        throw_input_error(where + ".tour", "expected at least two keyframes");
    for (size_t i = 0; i < j["tour"].size(); ++i) {
        const json& k = j["tour"][i];
        const std::string w = where + ".tour[" + std::to_string(i) + "]";
        if (!k.is_object()) throw_input_error(w, "expected an object {frame, at, yaw}");
        TourKey key;
        key.frame = number(k.value("frame", json()), w + ".frame");
        Point2 at = point(k.value("at", json()), w + ".at");
        key.x = at.x, key.y = at.y;
        key.yaw_deg = number(k.value("yaw", json()), w + ".yaw");
        if (k.contains("pitch")) key.pitch_deg = number(k["pitch"], w + ".pitch");
        if (!h.tour.empty() && key.frame <= h.tour.back().frame)
            throw_input_error(w + ".frame", "expected increasing frame numbers");
        h.tour.push_back(key);
    }
}

}  // namespace

HousePlan house_plan_from_json(const json& j, const std::string& where) {
    if (!j.is_object()) throw_input_error(where, "expected a JSON object describing a house");
    HousePlan h;
    read_sizes(j, where, h);
    read_materials(j, where, h);
    read_rooms(j, where, h);
    read_list(j, where, "doors",
              [&](const json& d, const std::string& w) { h.doors.push_back(read_door(h, d, w)); });
    read_list(j, where, "windows", [&](const json& d, const std::string& w) {
        h.windows.push_back(read_window(h, d, w));
    });
    read_list(j, where, "furniture", [&](const json& f, const std::string& w) {
        read_furniture_piece(h, f, w, h.shapes);
    });
    read_tour(j, where, h);
    return h;
}

HousePlan load_house_plan(const fs::path& file) {
    return house_plan_from_json(read_json(file), file.string());
}

fs::path default_house_plan_path() {
    return fs::path(LATENTMAP_ASSET_DIR) / "houses" / "default.json";
}

}  // namespace lm

#include "core/data/floorplan.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"

namespace lm {

namespace {

using nlohmann::json;

Point2 point_from_json(const json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
        throw_input_error(where, "expected a point [x, y] in metres");
    Point2 p{j[0].get<double>(), j[1].get<double>()};
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
        throw_input_error(where, "expected finite coordinates");
    return p;
}

json point_to_json(Point2 p) {
    return json::array({p.x, p.y});
}

const json& require_array(const json& j, const char* key, const std::string& where) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_array())
        throw_input_error(where + "." + key, "expected an array");
    return j[key];
}

std::string require_string(const json& j, const char* key, const std::string& where) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_string())
        throw_input_error(where + "." + key, "expected a string");
    return j[key].get<std::string>();
}

}  // namespace

std::string FloorPlan::room_at(Point2 p) const {
    for (const Room& room : rooms) {
        bool inside = false;  // even-odd rule: count edge crossings of a ray towards +x
        const auto& poly = room.polygon;
        if (poly.size() < 3) continue;
        for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
            const Point2 a = poly[i], b = poly[j];
            if ((a.y > p.y) != (b.y > p.y)) {
                const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if (p.x < x) inside = !inside;
            }
        }
        if (inside) return room.name;
    }
    return "";
}

FloorPlan floorplan_from_json(const json& j, const std::string& where) {
    if (!j.is_object())
        throw_input_error(where, "expected a JSON object with rooms, doors and walls");
    FloorPlan plan;
    const json& rooms = require_array(j, "rooms", where);
    for (size_t i = 0; i < rooms.size(); ++i) {
        const std::string w = where + ".rooms[" + std::to_string(i) + "]";
        Room room;
        room.name = require_string(rooms[i], "name", w);
        const json& poly = require_array(rooms[i], "polygon", w);
        if (poly.size() < 3) throw_input_error(w + ".polygon", "expected at least 3 points");
        for (size_t k = 0; k < poly.size(); ++k)
            room.polygon.push_back(
                point_from_json(poly[k], w + ".polygon[" + std::to_string(k) + "]"));
        plan.rooms.push_back(std::move(room));
    }
    if (j.contains("doors")) {
        const json& doors = require_array(j, "doors", where);
        for (size_t i = 0; i < doors.size(); ++i) {
            const std::string w = where + ".doors[" + std::to_string(i) + "]";
            if (!doors[i].is_object()) throw_input_error(w, "expected an object {a, b, rooms}");
            Door d;
            d.a = point_from_json(doors[i].value("a", json()), w + ".a");
            d.b = point_from_json(doors[i].value("b", json()), w + ".b");
            const json& names = require_array(doors[i], "rooms", w);
            if (names.size() != 2 || !names[0].is_string() || !names[1].is_string())
                throw_input_error(w + ".rooms", "expected two room names");
            d.room_a = names[0].get<std::string>();
            d.room_b = names[1].get<std::string>();
            plan.doors.push_back(d);
        }
    }
    if (j.contains("walls")) {
        const json& walls = require_array(j, "walls", where);
        for (size_t i = 0; i < walls.size(); ++i) {
            const std::string w = where + ".walls[" + std::to_string(i) + "]";
            if (!walls[i].is_object()) throw_input_error(w, "expected an object {a, b}");
            plan.walls.push_back({point_from_json(walls[i].value("a", json()), w + ".a"),
                                  point_from_json(walls[i].value("b", json()), w + ".b")});
        }
    }
    return plan;
}

json floorplan_to_json(const FloorPlan& plan) {
    json rooms = json::array(), doors = json::array(), walls = json::array();
    for (const Room& r : plan.rooms) {
        json poly = json::array();
        for (Point2 p : r.polygon) poly.push_back(point_to_json(p));
        rooms.push_back({{"name", r.name}, {"polygon", poly}});
    }
    for (const Door& d : plan.doors)
        doors.push_back({{"a", point_to_json(d.a)},
                         {"b", point_to_json(d.b)},
                         {"rooms", {d.room_a, d.room_b}}});
    for (const Wall& w : plan.walls)
        walls.push_back({{"a", point_to_json(w.a)}, {"b", point_to_json(w.b)}});
    return {{"rooms", rooms}, {"doors", doors}, {"walls", walls}};
}

FloorPlan read_floorplan(const fs::path& file) {
    return floorplan_from_json(read_json(file), file.string());
}

void write_floorplan(const fs::path& file, const FloorPlan& plan) {
    write_json_atomic(file, floorplan_to_json(plan));
}

}  // namespace lm

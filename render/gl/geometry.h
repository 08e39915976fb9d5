// Plain 2-D drawing types shared by the canvas and the chart kit (no GL here):
// points and rectangles in pixels (origin top-left, y down), 8-bit colours, a
// colour-blind-safe palette (Okabe–Ito), and polygon triangulation by ear clipping.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace lm {

struct Vec2 {
    double x = 0, y = 0;
};

struct RectF {
    double x = 0, y = 0, w = 0, h = 0;
    double right() const { return x + w; }
    double bottom() const { return y + h; }
    bool contains(Vec2 p) const { return p.x >= x && p.x <= x + w && p.y >= y && p.y <= y + h; }
    // True when the interiors intersect (touching edges do not count).
    bool overlaps(const RectF& o) const {
        return x < o.right() && o.x < right() && y < o.bottom() && o.y < bottom();
    }
};

struct Rgba {
    std::uint8_t r = 0, g = 0, b = 0, a = 255;
    bool operator==(const Rgba&) const = default;
};

// Same colour with alpha scaled to `alpha` in [0,1].
Rgba with_alpha(Rgba c, double alpha);
// Mix towards white by t in [0,1] (pastel fills for rooms and boxes).
Rgba lighten(Rgba c, double t);
// "#RRGGBB" for logs and tests.
std::string to_hex(Rgba c);

namespace palette {
inline constexpr Rgba k_ink{33, 33, 33, 255};       // axes, text
inline constexpr Rgba k_grid{226, 226, 226, 255};   // grid lines
inline constexpr Rgba k_muted{110, 110, 110, 255};  // secondary text
inline constexpr Rgba k_blue{0, 114, 178, 255};     // Okabe–Ito blue
inline constexpr Rgba k_red{213, 94, 0, 255};       // vermillion
inline constexpr Rgba k_green{0, 158, 115, 255};    // bluish green
inline constexpr Rgba k_orange{230, 159, 0, 255};
inline constexpr Rgba k_purple{204, 121, 167, 255};  // reddish purple
inline constexpr Rgba k_sky{86, 180, 233, 255};
inline constexpr Rgba k_yellow{240, 228, 66, 255};
inline constexpr Rgba k_black{0, 0, 0, 255};
inline constexpr Rgba k_white{255, 255, 255, 255};
// Categorical order used for series, rooms and planners.
inline constexpr std::array<Rgba, 7> k_categorical{k_blue,   k_red, k_green, k_orange,
                                                   k_purple, k_sky, k_yellow};
inline Rgba category(std::size_t i) {
    return k_categorical[i % k_categorical.size()];
}
}  // namespace palette

// Triangulates a simple polygon (either winding, no self-intersections) by ear clipping.
// ensures: indices into `polygon`, three per triangle, polygon.size()-2 triangles for n >= 3.
std::vector<int> triangulate_polygon(const std::vector<Vec2>& polygon);

// Splits a polyline into dash pieces: pattern = {on, off, on, off, ...} in the polyline's units.
std::vector<std::vector<Vec2>> dash_polyline(const std::vector<Vec2>& points,
                                             const std::vector<double>& pattern);

}  // namespace lm

#include "render/gl/geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lm {

Rgba with_alpha(Rgba c, double alpha) {
    c.a = static_cast<std::uint8_t>(std::lround(std::clamp(alpha, 0.0, 1.0) * c.a));
    return c;
}

Rgba lighten(Rgba c, double t) {
    auto mix = [t](std::uint8_t v) {
        return static_cast<std::uint8_t>(std::lround(v + (255.0 - v) * std::clamp(t, 0.0, 1.0)));
    };
    return {mix(c.r), mix(c.g), mix(c.b), c.a};
}

std::string to_hex(Rgba c) {
    char buffer[8];
    std::snprintf(buffer, sizeof buffer, "#%02X%02X%02X", c.r, c.g, c.b);
    return buffer;
}

namespace {
double cross(Vec2 o, Vec2 a, Vec2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}
bool inside_triangle(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
    const double d1 = cross(a, b, p), d2 = cross(b, c, p), d3 = cross(c, a, p);
    const bool negative = d1 < 0 || d2 < 0 || d3<0, positive = d1> 0 || d2 > 0 || d3 > 0;
    return !(negative && positive);
}
}  // namespace

std::vector<int> triangulate_polygon(const std::vector<Vec2>& polygon) {
    std::vector<int> out;
    const int n = static_cast<int>(polygon.size());
    if (n < 3) return out;
    double area = 0;
    for (int i = 0; i < n; ++i) {
        const Vec2 a = polygon[i], b = polygon[(i + 1) % n];
        area += a.x * b.y - b.x * a.y;
    }
    const double orientation = area >= 0 ? 1.0 : -1.0;  // ears are convex in the polygon's winding
    std::vector<int> index(n);
    for (int i = 0; i < n; ++i) index[i] = i;
    int guard = 0;
    while (index.size() > 3 && guard < 4 * n * n) {
        ++guard;
        bool clipped = false;
        const int m = static_cast<int>(index.size());
        for (int i = 0; i < m; ++i) {
            const int ia = index[(i + m - 1) % m], ib = index[i], ic = index[(i + 1) % m];
            const Vec2 a = polygon[ia], b = polygon[ib], c = polygon[ic];
            if (cross(a, b, c) * orientation <= 0) continue;  // reflex or degenerate corner
            bool empty = true;
            for (int j = 0; j < m && empty; ++j) {
                const int k = index[j];
                if (k == ia || k == ib || k == ic) continue;
                if (inside_triangle(polygon[k], a, b, c)) empty = false;
            }
            if (!empty) continue;
            out.insert(out.end(), {ia, ib, ic});
            index.erase(index.begin() + i);
            clipped = true;
            break;
        }
        if (!clipped) {  // degenerate input: fall back to a fan so something is drawn
            for (std::size_t i = 1; i + 1 < index.size(); ++i)
                out.insert(out.end(), {index[0], index[i], index[i + 1]});
            return out;
        }
    }
    if (index.size() == 3) out.insert(out.end(), {index[0], index[1], index[2]});
    return out;
}

std::vector<std::vector<Vec2>> dash_polyline(const std::vector<Vec2>& points,
                                             const std::vector<double>& pattern) {
    std::vector<std::vector<Vec2>> pieces;
    if (points.size() < 2) return pieces;
    if (pattern.empty()) return {points};
    std::size_t phase = 0;
    double left = pattern[0];
    bool on = true;
    std::vector<Vec2> current{points[0]};
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        Vec2 a = points[i];
        const Vec2 b = points[i + 1];
        double remaining = std::hypot(b.x - a.x, b.y - a.y);
        while (remaining > 0) {
            const double step = std::min(left, remaining);
            const double t = step / remaining;
            const Vec2 p{a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t};
            if (on) current.push_back(p);
            a = p;
            remaining -= step;
            left -= step;
            if (left <= 1e-9) {
                if (on && current.size() >= 2) pieces.push_back(current);
                current.clear();
                on = !on;
                phase = (phase + 1) % pattern.size();
                left = std::max(pattern[phase], 1e-3);
                if (on) current.push_back(a);
            }
        }
    }
    if (on && current.size() >= 2) pieces.push_back(current);
    return pieces;
}

}  // namespace lm

#include "render/scene/textures.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace lm {

namespace {

constexpr int N = k_texture_size;

std::uint32_t hash2(int x, int y, std::uint32_t salt) {
    std::uint32_t h =
        std::uint32_t(x) * 0x8da6b343u ^ std::uint32_t(y) * 0xd8163841u ^ salt * 0xcb1ab31fu;
    h ^= h >> 13;
    h *= 0x85ebca6bu;
    h ^= h >> 16;
    return h;
}
double hash01(int x, int y, std::uint32_t salt) {
    return (hash2(x, y, salt) & 0xffffff) / double(0x1000000);
}

// Tileable value noise with `cells` cells across the layer.
double value_noise(double u, double v, int cells, std::uint32_t salt) {
    const double x = u * cells, y = v * cells;
    const int ix = int(std::floor(x)), iy = int(std::floor(y));
    const double fx = x - ix, fy = y - iy;
    auto at = [&](int i, int j) {
        return hash01(((i % cells) + cells) % cells, ((j % cells) + cells) % cells, salt);
    };
    const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
    const double a = at(ix, iy) + sx * (at(ix + 1, iy) - at(ix, iy));
    const double b = at(ix, iy + 1) + sx * (at(ix + 1, iy + 1) - at(ix, iy + 1));
    return a + sy * (b - a);
}

double fbm(double u, double v, int cells, std::uint32_t salt, int octaves = 4) {
    double sum = 0, amp = 0.5, norm = 0;
    for (int o = 0; o < octaves; ++o) {
        sum += amp * value_noise(u, v, cells << o, salt + o);
        norm += amp;
        amp *= 0.5;
    }
    return sum / norm;
}

double smooth(double e0, double e1, double x) {
    double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

using Texel = std::pair<double, double>;  // red (colour mix), green (brightness)

Texel plaster(double u, double v) {
    return {0.0, 0.5 + 0.10 * (fbm(u, v, 8, 1) - 0.5)};
}

Texel wood(double u, double v) {
    const int planks = 8;
    const int p = int(u * planks);
    const double offset = hash01(p, 0, 7);
    // A joint somewhere along each plank.
    const double joint = std::fmod(v + offset, 1.0);
    const double across = u * planks - p;
    const double grain =
        std::sin((v * 6 + 2.5 * fbm(u, v, 4, 3 + p) + offset * 9) * 2 * std::numbers::pi * 1.5);
    double r = 0.5 + 0.35 * grain + 0.15 * (fbm(u * 4, v, 16, 5) - 0.5);
    double g = 0.5 + 0.16 * (hash01(p, 1, 11) - 0.5);
    if (across < 0.03 || across > 0.97 || joint < 0.006) g = 0.22;
    return {std::clamp(r, 0.0, 1.0), g};
}

Texel tiles(double u, double v) {
    const int n = 4;
    const double x = u * n, y = v * n;
    const int ix = int(x), iy = int(y);
    const double fx = x - ix, fy = y - iy;
    const double grout = 0.035;
    const double edge = std::min({fx, 1 - fx, fy, 1 - fy});
    const double r = 1.0 - smooth(grout * 0.5, grout, edge);
    const double g = 0.5 + 0.05 * (hash01(ix, iy, 13) - 0.5) + 0.03 * (fbm(u, v, 16, 17) - 0.5) +
                     0.04 * smooth(0.25, 0.0, edge);  // a soft highlight towards the glaze edge
    return {r, g};
}

Texel stripes(double u, double v) {
    const int n = 4;
    const double f = u * n - std::floor(u * n);
    double r = smooth(0.46, 0.5, f) - smooth(0.96, 1.0, f);
    if (std::fabs(f - 0.25) < 0.015) r = 0.7;  // a pinstripe
    return {std::clamp(r, 0.0, 1.0), 0.5 + 0.06 * (fbm(u, v, 16, 19) - 0.5)};
}

Texel damask(double u, double v) {
    const int n = 2;
    double x = u * n, y = v * n;
    // Offset every other row for a diamond lattice.
    if (int(std::floor(y)) % 2) x += 0.5;
    const double fx = x - std::floor(x) - 0.5, fy = y - std::floor(y) - 0.5;
    const double d = std::fabs(fx) + std::fabs(fy);
    const double ring = std::sqrt(fx * fx + fy * fy);
    double r = smooth(0.36, 0.33, d) * (0.6 + 0.4 * std::cos(ring * 40));
    r = std::max(r, smooth(0.05, 0.03, std::fabs(d - 0.45)));
    return {std::clamp(r, 0.0, 1.0), 0.5 + 0.05 * (fbm(u, v, 8, 23) - 0.5)};
}

Texel dots(double u, double v) {
    const int n = 4;
    double x = u * n, y = v * n;
    if (int(std::floor(y)) % 2) x += 0.5;
    const double fx = x - std::floor(x) - 0.5, fy = y - std::floor(y) - 0.5;
    const double d = std::sqrt(fx * fx + fy * fy);
    return {smooth(0.2, 0.16, d), 0.5 + 0.05 * (fbm(u, v, 8, 29) - 0.5)};
}

Texel carpet(double u, double v) {
    const double n = fbm(u, v, 16, 31, 4);
    const double speck = hash01(int(u * N), int(v * N), 37);
    return {smooth(0.35, 0.65, n), 0.5 + 0.14 * (speck - 0.5)};
}

Texel fabric(double u, double v) {
    const double w =
        std::sin(u * 2 * std::numbers::pi * 32) * std::sin(v * 2 * std::numbers::pi * 32);
    return {0.5 + 0.5 * w, 0.5 + 0.06 * (fbm(u, v, 8, 41) - 0.5) + 0.05 * w};
}

Texel books(double u, double v) {
    const int rows = 4;
    const double y = v * rows;
    const int row = int(y);
    const double fy = y - row;
    if (fy < 0.1) return {0.5, 0.18};  // shelf board shadow line
    // Spines of varying width along u.
    double x = 0;
    int k = 0;
    while (true) {
        const double width = 0.02 + 0.03 * hash01(k, row, 43);
        if (u < x + width || x > 1) break;
        x += width;
        ++k;
    }
    const double height = 0.7 + 0.25 * hash01(k, row, 47);
    if (fy > height) return {0.5, 0.15};
    const double tone = hash01(k, row, 53);
    return {tone, 0.3 + 0.45 * hash01(k, row, 59)};
}

Texel painting(double u, double v) {
    if (u < 0.06 || u > 0.94 || v < 0.06 || v > 0.94) return {0.5, 0.12};  // dark frame
    double r = 0;
    for (int k = 0; k < 5; ++k) {
        const double cx = 0.2 + 0.6 * hash01(k, 0, 61), cy = 0.2 + 0.6 * hash01(k, 1, 61);
        const double rad = 0.12 + 0.15 * hash01(k, 2, 61);
        r += smooth(rad, rad * 0.7, std::hypot(u - cx, v - cy)) * (k % 2 ? 1 : -0.6);
    }
    r = std::clamp(0.45 + 0.6 * r + 0.15 * (fbm(u, v, 4, 67) - 0.5), 0.0, 1.0);
    return {r, 0.5 + 0.25 * (v - 0.5)};
}

Texel window(double u, double v) {
    // Bottom: garden and hedges (colour 1); top: sky with soft clouds (colour 2).
    const double horizon = 0.32 + 0.05 * (fbm(u, 0.3, 8, 71) - 0.5);
    const double r = smooth(horizon - 0.01, horizon + 0.01, v);
    const double g = r > 0.5 ? 0.5 + 0.25 * smooth(0.5, 0.8, fbm(u, v, 4, 73)) - 0.08 * (v - 0.5)
                             : 0.32 + 0.22 * fbm(u, v, 16, 79);
    return {r, g};
}

}  // namespace

const std::vector<std::string>& texture_names() {
    static const std::vector<std::string> names = {"plaster", "wood",     "tiles",  "stripes",
                                                   "damask",  "dots",     "carpet", "fabric",
                                                   "books",   "painting", "window"};
    return names;
}

float texture_units(const std::string& name) {
    if (name == "tiles" || name == "stripes" || name == "dots") return 4;
    if (name == "damask") return 2;
    return 1;
}

std::vector<std::uint8_t> make_texture_layers() {
    using Fn = Texel (*)(double, double);
    const Fn fns[] = {plaster, wood,   tiles, stripes,  damask, dots,
                      carpet,  fabric, books, painting, window};
    const size_t layers = texture_names().size();
    std::vector<std::uint8_t> out(layers * N * N * 4);
    for (size_t l = 0; l < layers; ++l)
        for (int y = 0; y < N; ++y)
            for (int x = 0; x < N; ++x) {
                const Texel t = fns[l]((x + 0.5) / N, (y + 0.5) / N);
                std::uint8_t* p = &out[((l * N + y) * N + x) * 4];
                p[0] = std::uint8_t(std::lround(std::clamp(t.first, 0.0, 1.0) * 255));
                p[1] = std::uint8_t(std::lround(std::clamp(t.second, 0.0, 1.0) * 255));
                p[2] = 0;
                p[3] = 255;
            }
    return out;
}

}  // namespace lm

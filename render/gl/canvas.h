// A 2-D vector canvas on the thread's OSMesa context (GL 3.3 core shaders), drawn into a
// multisampled framebuffer object (anti-aliasing) and resolved into an RGB Image8 by finish().
// Coordinates are pixels, origin at the top-left, y down. Primitives are batched and drawn
// in call order; opaque fills of axis-aligned rectangles on integer pixels read back exactly.
// Text comes from lm::Font (FreeType) through a glyph atlas texture.
#pragma once

#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "core/common/image.h"
#include "render/gl/geometry.h"

namespace lm {

enum class HAlign { left, center, right };
enum class VAlign { top, middle, baseline, bottom };
enum class Filter { nearest, linear };

struct TextStyle {
    int size = 13;  // pixels
    Rgba color = palette::k_ink;
    HAlign halign = HAlign::left;
    VAlign valign = VAlign::baseline;
    bool rotate90 = false;  // reads bottom to top (y-axis labels); alignment is along the text
};

struct StrokeStyle {
    Rgba color = palette::k_ink;
    double width = 1.0;
    std::vector<double> dash;  // {on, off, ...} in pixels; empty = solid
    StrokeStyle(Rgba c = palette::k_ink, double w = 1.0, std::vector<double> d = {}) : color(c), width(w), dash(std::move(d)) {}
};

class Canvas {
public:
    // requires: width, height >= 1. Binds the thread's GL context (created on first use).
    Canvas(int width, int height, Rgba background = palette::k_white);
    ~Canvas();
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    int width() const { return width_; }
    int height() const { return height_; }

    void fill_rect(const RectF& rect, Rgba color);
    void stroke_rect(const RectF& rect, const StrokeStyle& stroke);
    void line(Vec2 a, Vec2 b, const StrokeStyle& stroke);
    void polyline(const std::vector<Vec2>& points, const StrokeStyle& stroke, bool closed = false);
    void fill_circle(Vec2 center, double radius, Rgba color);
    void stroke_circle(Vec2 center, double radius, const StrokeStyle& stroke);
    void fill_polygon(const std::vector<Vec2>& polygon, Rgba color);  // simple polygon, any winding
    // Line from a to b with a filled triangular head at b (head length in pixels).
    void arrow(Vec2 a, Vec2 b, const StrokeStyle& stroke, double head = 8.0);
    // A textured quad. Image8 with 1, 3 or 4 channels; Image (float, [0,1]) with 1 or 3.
    void image(const RectF& dest, const Image8& image, Filter filter = Filter::linear);
    void image(const RectF& dest, const Image& image, Filter filter = Filter::linear);

    // Draws text with its anchor at `at`; returns the box it covers (unrotated: x,y,w,h).
    RectF text(std::string_view utf8, Vec2 at, const TextStyle& style);

    // Restricts drawing to `rect` until pop_clip (nested clips intersect).
    void push_clip(const RectF& rect);
    void pop_clip();

    // Resolves the multisampled buffer; ensures: width x height x 3 pixels, top row first.
    Image8 finish();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int width_, height_;
};

// Where a text's box lands for a given anchor and style (no GL; same rule as Canvas::text).
RectF text_box(std::string_view utf8, Vec2 at, const TextStyle& style);

}  // namespace lm

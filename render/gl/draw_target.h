// The drawing primitives every figure is drawn through (render/figures/chart.h): pixels, origin
// at the top-left, y down, drawn in call order. Two targets implement them: the GL Canvas
// (render/gl/canvas.h, a raster image) and the SvgCanvas (render/gl/svg_canvas.h, a vector
// document), so a figure's PNG and SVG come from the same calls on the same data.
#pragma once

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
    StrokeStyle(Rgba c = palette::k_ink, double w = 1.0, std::vector<double> d = {})
        : color(c), width(w), dash(std::move(d)) {}
};

class DrawTarget {
  public:
    virtual ~DrawTarget() = default;
    virtual int width() const = 0;
    virtual int height() const = 0;

    virtual void fill_rect(const RectF& rect, Rgba color) = 0;
    virtual void stroke_rect(const RectF& rect, const StrokeStyle& stroke) = 0;
    virtual void line(Vec2 a, Vec2 b, const StrokeStyle& stroke) = 0;
    virtual void polyline(const std::vector<Vec2>& points, const StrokeStyle& stroke,
                          bool closed = false) = 0;
    virtual void fill_circle(Vec2 center, double radius, Rgba color) = 0;
    virtual void stroke_circle(Vec2 center, double radius, const StrokeStyle& stroke) = 0;
    virtual void fill_polygon(const std::vector<Vec2>& polygon,
                              Rgba color) = 0;  // simple polygon, any winding
    // Line from a to b with a filled triangular head at b (head length in pixels).
    virtual void arrow(Vec2 a, Vec2 b, const StrokeStyle& stroke, double head = 8.0) = 0;
    // An image stretched over dest. Image8 with 1, 3 or 4 channels.
    virtual void image(const RectF& dest, const Image8& image, Filter filter = Filter::linear) = 0;
    // Image (float, [0,1]) with 1 or 3 channels: rounded to 8 bits, then as above.
    void image(const RectF& dest, const Image& image, Filter filter = Filter::linear) {
        this->image(dest, to_8bit(image), filter);
    }

    // Draws text with its anchor at `at`; returns the box it covers (unrotated: x,y,w,h).
    virtual RectF text(std::string_view utf8, Vec2 at, const TextStyle& style) = 0;

    // Restricts drawing to `rect` until pop_clip (nested clips intersect).
    virtual void push_clip(const RectF& rect) = 0;
    virtual void pop_clip() = 0;
};

// Where a text's box lands for a given anchor and style: FreeType metrics, no GL; the rule both
// targets place text by. baseline_origin is the baseline's start (rounded to whole pixels).
RectF text_box(std::string_view utf8, Vec2 at, const TextStyle& style);
Vec2 text_baseline_origin(std::string_view utf8, Vec2 at, const TextStyle& style);

}  // namespace lm

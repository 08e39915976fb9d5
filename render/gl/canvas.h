// A 2-D vector canvas on the thread's OSMesa context (GL 3.3 core shaders), drawn into a
// multisampled framebuffer object (anti-aliasing) and resolved into an RGB Image8 by finish().
// Coordinates are pixels, origin at the top-left, y down. Primitives are batched and drawn
// in call order; opaque fills of axis-aligned rectangles on integer pixels read back exactly.
// Text comes from lm::Font (FreeType) through a glyph atlas texture. The primitives are those
// of DrawTarget (render/gl/draw_target.h), which the SVG canvas draws too.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "core/common/image.h"
#include "render/gl/draw_target.h"
#include "render/gl/geometry.h"

namespace lm {

class Canvas final : public DrawTarget {
  public:
    // requires: width, height >= 1. Binds the thread's GL context (created on first use).
    Canvas(int width, int height, Rgba background = palette::k_white);
    ~Canvas();
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    int width() const override { return width_; }
    int height() const override { return height_; }

    using DrawTarget::image;
    void fill_rect(const RectF& rect, Rgba color) override;
    void stroke_rect(const RectF& rect, const StrokeStyle& stroke) override;
    void line(Vec2 a, Vec2 b, const StrokeStyle& stroke) override;
    void polyline(const std::vector<Vec2>& points, const StrokeStyle& stroke,
                  bool closed = false) override;
    void fill_circle(Vec2 center, double radius, Rgba color) override;
    void stroke_circle(Vec2 center, double radius, const StrokeStyle& stroke) override;
    void fill_polygon(const std::vector<Vec2>& polygon, Rgba color) override;
    void arrow(Vec2 a, Vec2 b, const StrokeStyle& stroke, double head = 8.0) override;
    void image(const RectF& dest, const Image8& image, Filter filter = Filter::linear) override;
    RectF text(std::string_view utf8, Vec2 at, const TextStyle& style) override;
    void push_clip(const RectF& rect) override;
    void pop_clip() override;

    // Resolves the multisampled buffer; ensures: width x height x 3 pixels, top row first.
    Image8 finish();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int width_, height_;
};

}  // namespace lm

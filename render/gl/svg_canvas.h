// A DrawTarget that writes an SVG 1.1 document instead of pixels: rectangles, circles and
// paths (every line and polygon as a <path>), text as <text> in DejaVu Sans placed by the same
// FreeType metrics as the GL canvas (its advance width pinned with textLength, so layout holds
// with another font), images as base64 PNG <image>s, clips as <clipPath> groups. No GL.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/text.h"  // xml_escape
#include "render/gl/draw_target.h"

namespace lm {

class SvgCanvas final : public DrawTarget {
  public:
    // requires: width, height >= 1. The background fills the whole page.
    SvgCanvas(int width, int height, Rgba background = palette::k_white);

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

    // The document: <title> and one <desc> line per metadata entry (figure id, run, revision).
    // ensures: well-formed XML, every clip closed. requires: push_clip/pop_clip balanced.
    std::string finish(const std::string& title,
                       const std::map<std::string, std::string>& metadata) const;

  private:
    int width_, height_;
    std::string body_, defs_;
    int clips_open_ = 0, clip_count_ = 0;
};

}  // namespace lm

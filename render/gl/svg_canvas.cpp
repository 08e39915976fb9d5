#include "render/gl/svg_canvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "core/common/text.h"  // base64
#include "render/gl/font.h"
#include "render/gl/png.h"

namespace lm {

namespace {

// Coordinates to two decimals, trailing zeros dropped: small files, sub-pixel exact enough.
std::string num(double v) {
    if (std::abs(v) < 0.005) return "0";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.2f", v);
    std::string s = buffer;
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
    return s;
}

std::string hex_color(Rgba c) {
    char buffer[8];
    std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", c.r, c.g, c.b);
    return buffer;
}

// fill="…" (and fill-opacity when not opaque).
std::string fill_attr(Rgba c) {
    std::string s = std::string(" fill=\"") + hex_color(c) + "\"";
    if (c.a < 255) s += std::string(" fill-opacity=\"") + num(c.a / 255.0) + "\"";
    return s;
}

std::string stroke_attr(const StrokeStyle& stroke, bool closed) {
    std::string s = std::string(" fill=\"none\" stroke=\"") + hex_color(stroke.color) +
                    "\" stroke-width=\"" + num(stroke.width) + "\"";
    if (stroke.color.a < 255)
        s += std::string(" stroke-opacity=\"") + num(stroke.color.a / 255.0) + "\"";
    s += closed ? " stroke-linejoin=\"miter\"" : " stroke-linejoin=\"round\"";
    if (!stroke.dash.empty()) {
        s += " stroke-dasharray=\"";
        for (std::size_t i = 0; i < stroke.dash.size(); ++i) {
            if (i) s += ' ';
            s += num(stroke.dash[i]);
        }
        s += "\"";
    }
    return s;
}

std::string path_data(const std::vector<Vec2>& points, bool closed) {
    std::string d;
    for (std::size_t i = 0; i < points.size(); ++i)
        d += (i ? " L" : "M") + num(points[i].x) + " " + num(points[i].y);
    if (closed) d += " Z";
    return d;
}

}  // namespace

SvgCanvas::SvgCanvas(int width, int height, Rgba background) : width_(width), height_(height) {
    LM_CHECK(width >= 1 && height >= 1, "svg canvas needs a positive size");
    fill_rect({0, 0, double(width), double(height)}, background);
}

void SvgCanvas::fill_rect(const RectF& r, Rgba color) {
    if (color.a == 0 || r.w <= 0 || r.h <= 0) return;
    body_ += std::string("<rect x=\"") + num(r.x) + "\" y=\"" + num(r.y) + "\" width=\"" +
             num(r.w) + "\" height=\"" + num(r.h) + "\"" + fill_attr(color) + "/>\n";
}

void SvgCanvas::stroke_rect(const RectF& r, const StrokeStyle& stroke) {
    polyline({{r.x, r.y}, {r.right(), r.y}, {r.right(), r.bottom()}, {r.x, r.bottom()}}, stroke,
             true);
}

void SvgCanvas::line(Vec2 a, Vec2 b, const StrokeStyle& stroke) {
    polyline({a, b}, stroke);
}

void SvgCanvas::polyline(const std::vector<Vec2>& points, const StrokeStyle& stroke, bool closed) {
    if (points.size() < 2 || stroke.color.a == 0) return;
    body_ += std::string("<path d=\"") + path_data(points, closed && points.size() > 2) + "\"" +
             stroke_attr(stroke, closed) + "/>\n";
}

void SvgCanvas::fill_circle(Vec2 c, double radius, Rgba color) {
    if (color.a == 0) return;
    body_ += std::string("<circle cx=\"") + num(c.x) + "\" cy=\"" + num(c.y) + "\" r=\"" +
             num(radius) + "\"" + fill_attr(color) + "/>\n";
}

void SvgCanvas::stroke_circle(Vec2 c, double radius, const StrokeStyle& stroke) {
    if (stroke.color.a == 0) return;
    body_ += std::string("<circle cx=\"") + num(c.x) + "\" cy=\"" + num(c.y) + "\" r=\"" +
             num(radius) + "\"" + stroke_attr(stroke, true) + "/>\n";
}

void SvgCanvas::fill_polygon(const std::vector<Vec2>& polygon, Rgba color) {
    if (polygon.size() < 3 || color.a == 0) return;
    body_ +=
        std::string("<path d=\"") + path_data(polygon, true) + "\"" + fill_attr(color) + "/>\n";
}

void SvgCanvas::arrow(Vec2 a, Vec2 b, const StrokeStyle& stroke, double head) {
    // Same geometry as the GL canvas: the shaft stops where the head begins.
    const double dx = b.x - a.x, dy = b.y - a.y, length = std::hypot(dx, dy);
    if (length < 1e-9) return;
    const double ux = dx / length, uy = dy / length, h = std::min(head, length * 0.6), w = h * 0.45;
    const Vec2 base{b.x - ux * h, b.y - uy * h};
    line(a, {base.x + ux * 0.5, base.y + uy * 0.5}, stroke);
    fill_polygon({b, {base.x - uy * w, base.y + ux * w}, {base.x + uy * w, base.y - ux * w}},
                 stroke.color);
}

void SvgCanvas::image(const RectF& dest, const Image8& image, Filter filter) {
    LM_CHECK(image.channels == 1 || image.channels == 3 || image.channels == 4,
             "svg image: 1, 3 or 4 channels");
    if (image.width == 0 || image.height == 0) return;
    PngOptions options;
    options.compression_level = 1;  // tiles are small; speed matters more than a few bytes
    body_ += std::string("<image x=\"") + num(dest.x) + "\" y=\"" + num(dest.y) + "\" width=\"" +
             num(dest.w) + "\" height=\"" + num(dest.h) + "\" preserveAspectRatio=\"none\"" +
             (filter == Filter::nearest ? " style=\"image-rendering:pixelated\"" : "") +
             " xlink:href=\"data:image/png;base64," + base64(encode_png(image, options)) + "\"/>\n";
}

RectF SvgCanvas::text(std::string_view utf8, Vec2 at, const TextStyle& style) {
    const RectF box = text_box(utf8, at, style);
    if (utf8.empty()) return box;
    const Vec2 o = text_baseline_origin(utf8, at, style);
    const double advance = Font::shared().measure(utf8, style.size).width;
    body_ += "<text";
    if (style.rotate90)
        body_ +=
            std::string(" transform=\"translate(") + num(o.x) + " " + num(o.y) + ") rotate(-90)\"";
    else
        body_ += std::string(" x=\"") + num(o.x) + "\" y=\"" + num(o.y) + "\"";
    body_ +=
        std::string(" font-size=\"") + std::to_string(style.size) + "\"" + fill_attr(style.color);
    if (advance > 0) body_ += std::string(" textLength=\"") + num(advance) + "\"";
    body_ += std::string(">") + xml_escape(utf8) + "</text>\n";
    return box;
}

void SvgCanvas::push_clip(const RectF& r) {
    const std::string id = std::string("clip") + std::to_string(++clip_count_);
    defs_ += "<clipPath id=\"" + id + "\"><rect x=\"" + num(r.x) + "\" y=\"" + num(r.y) +
             "\" width=\"" + num(r.w) + "\" height=\"" + num(r.h) + "\"/></clipPath>\n";
    body_ += "<g clip-path=\"url(#" + id + ")\">\n";
    ++clips_open_;
}

void SvgCanvas::pop_clip() {
    LM_CHECK(clips_open_ > 0, "pop_clip without push_clip");
    body_ += "</g>\n";
    --clips_open_;
}

std::string SvgCanvas::finish(const std::string& title,
                              const std::map<std::string, std::string>& metadata) const {
    LM_CHECK(clips_open_ == 0, "svg canvas finished with an open clip");
    std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    out +=
        "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
        "version=\"1.1\" width=\"" +
        std::to_string(width_) + "\" height=\"" + std::to_string(height_) + "\" viewBox=\"0 0 " +
        std::to_string(width_) + " " + std::to_string(height_) +
        "\" font-family=\"DejaVu Sans, Verdana, sans-serif\">\n";
    out += std::string("<title>") + xml_escape(title) + "</title>\n";
    if (!metadata.empty()) {
        out += "<desc>";
        for (const auto& [key, value] : metadata) out += xml_escape(key + ": " + value) + "\n";
        out += "</desc>\n";
    }
    if (!defs_.empty()) out += "<defs>\n" + defs_ + "</defs>\n";
    return out + body_ + "</svg>\n";
}

}  // namespace lm

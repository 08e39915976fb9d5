#include "render/gl/canvas.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>

#include "render/gl/shader.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/common/error.h"
#include "render/gl/context.h"
#include "render/gl/font.h"

namespace lm {

namespace {

constexpr int k_atlas_size = 2048;

const char* k_solid_vs = R"(#version 330 core
layout(location = 0) in vec2 position;
layout(location = 1) in vec4 color;
uniform vec2 viewport;
out vec4 v_color;
void main() {
    v_color = color;
    gl_Position = vec4(position.x / viewport.x * 2.0 - 1.0, 1.0 - position.y / viewport.y * 2.0, 0.0, 1.0);
})";
const char* k_solid_fs = R"(#version 330 core
in vec4 v_color;
out vec4 frag;
void main() { frag = v_color; })";
const char* k_texture_vs = R"(#version 330 core
layout(location = 0) in vec2 position;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 color;
uniform vec2 viewport;
out vec2 v_uv;
out vec4 v_color;
void main() {
    v_uv = uv;
    v_color = color;
    gl_Position = vec4(position.x / viewport.x * 2.0 - 1.0, 1.0 - position.y / viewport.y * 2.0, 0.0, 1.0);
})";
// mask == 1: the texture is glyph coverage in the red channel, tinted by the vertex colour.
const char* k_texture_fs = R"(#version 330 core
in vec2 v_uv;
in vec4 v_color;
uniform sampler2D tex;
uniform int mask;
out vec4 frag;
void main() {
    vec4 t = texture(tex, v_uv);
    frag = mask == 1 ? vec4(v_color.rgb, v_color.a * t.r) : t * v_color;
})";

GLuint compile(GLenum kind, const char* source) {
    return compile_gl_shader(kind, source, "canvas");
}

GLuint link(const char* vs, const char* fs) {
    const GLuint program = glCreateProgram();
    const GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
    glAttachShader(program, v);
    glAttachShader(program, f);
    glLinkProgram(program);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) throw std::runtime_error("canvas shader: link failed");
    return program;
}

struct AtlasEntry {
    int x = 0, y = 0;
};

// Per-thread GL objects shared by every canvas: the context, programs, buffers, glyph atlas.
struct GlState {
    GlContext context{16, 16};
    GLuint solid = 0, textured = 0;
    GLuint vao = 0, vbo = 0;
    GLuint atlas = 0;
    int samples = 4;
    std::map<std::pair<char32_t, int>, AtlasEntry> glyphs;
    int shelf_x = 1, shelf_y = 1, shelf_h = 0;

    GlState() {
        solid = link(k_solid_vs, k_solid_fs);
        textured = link(k_texture_vs, k_texture_fs);
        glGenVertexArrays(1, &vao);
        glGenBuffers(1, &vbo);
        glGenTextures(1, &atlas);
        glBindTexture(GL_TEXTURE_2D, atlas);
        std::vector<std::uint8_t> zeros(std::size_t(k_atlas_size) * k_atlas_size, 0);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, k_atlas_size, k_atlas_size, 0, GL_RED,
                     GL_UNSIGNED_BYTE, zeros.data());
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        GLint max_samples = 0;
        glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
        samples = std::clamp(int(max_samples), 1,
                             4);  // llvmpipe shades every sample: 8 cost ~2x 4 for no visible gain
    }
    ~GlState() {
        context.make_current();
        glDeleteTextures(1, &atlas);
        glDeleteBuffers(1, &vbo);
        glDeleteVertexArrays(1, &vao);
        glDeleteProgram(solid);
        glDeleteProgram(textured);
    }

    // Returns the glyph's place in the atlas, uploading it on first use.
    AtlasEntry place(char32_t code, int size, const GlyphBitmap& g) {
        const auto key = std::make_pair(code, size);
        if (auto it = glyphs.find(key); it != glyphs.end()) return it->second;
        if (shelf_x + g.width + 1 > k_atlas_size) {
            shelf_x = 1;
            shelf_y += shelf_h + 1;
            shelf_h = 0;
        }
        LM_CHECK(shelf_y + g.height + 1 <= k_atlas_size, "glyph atlas full");
        AtlasEntry e{shelf_x, shelf_y};
        if (g.width > 0 && g.height > 0) {
            glBindTexture(GL_TEXTURE_2D, atlas);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            glTexSubImage2D(GL_TEXTURE_2D, 0, e.x, e.y, g.width, g.height, GL_RED, GL_UNSIGNED_BYTE,
                            g.coverage.data());
        }
        shelf_x += g.width + 1;
        shelf_h = std::max(shelf_h, g.height);
        glyphs.emplace(key, e);
        return e;
    }
};

GlState& gl_state() {
    thread_local std::unique_ptr<GlState> state;
    if (!state) state = std::make_unique<GlState>();
    state->context.make_current();
    return *state;
}

struct TextPlacement {
    Vec2 origin;  // baseline start, pixels
    double width = 0, ascent = 0, descent = 0;
};

// Local text frame: x along the baseline, y down. Rotated text reads bottom to top.
Vec2 to_canvas(const TextPlacement& p, bool rotate90, double lx, double ly) {
    if (!rotate90) return {p.origin.x + lx, p.origin.y + ly};
    return {p.origin.x + ly, p.origin.y - lx};
}

TextPlacement place_text(std::string_view utf8, Vec2 at, const TextStyle& style) {
    const TextExtent e = Font::shared().measure(utf8, style.size);
    TextPlacement p;
    p.width = e.width;
    p.ascent = e.ascent;
    p.descent = e.descent;
    const double ax = style.halign == HAlign::left     ? 0
                      : style.halign == HAlign::center ? e.width / 2
                                                       : e.width;
    const double ay = style.valign == VAlign::top        ? -e.ascent
                      : style.valign == VAlign::middle   ? (-e.ascent + e.descent) / 2
                      : style.valign == VAlign::baseline ? 0
                                                         : e.descent;
    // origin = at - R(ax, ay); rounded so glyph texels land on whole pixels.
    if (!style.rotate90)
        p.origin = {at.x - ax, at.y - ay};
    else
        p.origin = {at.x - ay, at.y + ax};
    p.origin = {std::round(p.origin.x), std::round(p.origin.y)};
    return p;
}

}  // namespace

Vec2 text_baseline_origin(std::string_view utf8, Vec2 at, const TextStyle& style) {
    return place_text(utf8, at, style).origin;
}

RectF text_box(std::string_view utf8, Vec2 at, const TextStyle& style) {
    const TextPlacement p = place_text(utf8, at, style);
    const Vec2 a = to_canvas(p, style.rotate90, 0, -p.ascent),
               b = to_canvas(p, style.rotate90, p.width, p.descent);
    return {std::min(a.x, b.x), std::min(a.y, b.y), std::abs(b.x - a.x), std::abs(b.y - a.y)};
}

struct Canvas::Impl {
    GlState* gl = nullptr;
    GLuint ms_fbo = 0, ms_color = 0, resolve_fbo = 0, resolve_color = 0;
    std::vector<float> batch;  // x, y, r, g, b, a per vertex
    std::vector<RectF> clips;
    int width = 0, height = 0;

    void vertex(Vec2 p, Rgba c) {
        batch.insert(batch.end(),
                     {float(p.x), float(p.y), c.r / 255.f, c.g / 255.f, c.b / 255.f, c.a / 255.f});
    }
    void triangle(Vec2 a, Vec2 b, Vec2 c, Rgba color) {
        vertex(a, color);
        vertex(b, color);
        vertex(c, color);
    }
    void quad(Vec2 a, Vec2 b, Vec2 c, Vec2 d, Rgba color) {  // a b c d in order around
        triangle(a, b, c, color);
        triangle(a, c, d, color);
    }
    void flush() {
        if (batch.empty()) return;
        glUseProgram(gl->solid);
        glUniform2f(glGetUniformLocation(gl->solid, "viewport"), float(width), float(height));
        glBindVertexArray(gl->vao);
        glBindBuffer(GL_ARRAY_BUFFER, gl->vbo);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(batch.size() * sizeof(float)), batch.data(),
                     GL_STREAM_DRAW);
        glEnableVertexAttribArray(0);
        glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
        glEnableVertexAttribArray(1);
        glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                              reinterpret_cast<void*>(2 * sizeof(float)));
        glDisableVertexAttribArray(2);
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(batch.size() / 6));
        batch.clear();
    }
    // Textured triangles: x, y, u, v, r, g, b, a per vertex.
    void draw_textured(const std::vector<float>& vertices, GLuint texture, bool mask) {
        if (vertices.empty()) return;
        flush();
        glUseProgram(gl->textured);
        glUniform2f(glGetUniformLocation(gl->textured, "viewport"), float(width), float(height));
        glUniform1i(glGetUniformLocation(gl->textured, "mask"), mask ? 1 : 0);
        glUniform1i(glGetUniformLocation(gl->textured, "tex"), 0);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, texture);
        glBindVertexArray(gl->vao);
        glBindBuffer(GL_ARRAY_BUFFER, gl->vbo);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(),
                     GL_STREAM_DRAW);
        const GLsizei stride = 8 * sizeof(float);
        glEnableVertexAttribArray(0);
        glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, nullptr);
        glEnableVertexAttribArray(1);
        glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride,
                              reinterpret_cast<void*>(2 * sizeof(float)));
        glEnableVertexAttribArray(2);
        glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride,
                              reinterpret_cast<void*>(4 * sizeof(float)));
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(vertices.size() / 8));
    }
    void apply_clip() {
        if (clips.empty()) {
            glDisable(GL_SCISSOR_TEST);
            return;
        }
        const RectF& c = clips.back();
        const int x0 = int(std::floor(c.x)), y0 = int(std::floor(c.y));
        const int x1 = int(std::ceil(c.right())), y1 = int(std::ceil(c.bottom()));
        glEnable(GL_SCISSOR_TEST);
        glScissor(x0, height - y1, std::max(0, x1 - x0), std::max(0, y1 - y0));
    }
    // One segment as a quad of the given width (butt caps).
    void segment(Vec2 a, Vec2 b, double width, Rgba color) {
        const double dx = b.x - a.x, dy = b.y - a.y, length = std::hypot(dx, dy);
        if (length < 1e-9) return;
        const double nx = -dy / length * width / 2, ny = dx / length * width / 2;
        quad({a.x + nx, a.y + ny}, {b.x + nx, b.y + ny}, {b.x - nx, b.y - ny}, {a.x - nx, a.y - ny},
             color);
    }
    void disk(Vec2 c, double r, Rgba color) {
        const int n = std::clamp(int(r * 1.5) + 12, 16, 96);
        for (int i = 0; i < n; ++i) {
            const double t0 = 2 * std::numbers::pi * i / n, t1 = 2 * std::numbers::pi * (i + 1) / n;
            triangle(c, {c.x + r * std::cos(t0), c.y + r * std::sin(t0)},
                     {c.x + r * std::cos(t1), c.y + r * std::sin(t1)}, color);
        }
    }
    void solid_polyline(const std::vector<Vec2>& pts, double width, Rgba color) {
        for (std::size_t i = 0; i + 1 < pts.size(); ++i) segment(pts[i], pts[i + 1], width, color);
        // Round joins hide the notches between thick segments.
        if (width >= 2.5)
            for (std::size_t i = 1; i + 1 < pts.size(); ++i) disk(pts[i], width / 2, color);
    }
};

Canvas::Canvas(int width, int height, Rgba background)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
    LM_CHECK(width >= 1 && height >= 1, "canvas size must be positive");
    Impl& m = *impl_;
    m.gl = &gl_state();
    m.width = width;
    m.height = height;
    glGenRenderbuffers(1, &m.ms_color);
    glBindRenderbuffer(GL_RENDERBUFFER, m.ms_color);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, m.gl->samples, GL_RGBA8, width, height);
    glGenFramebuffers(1, &m.ms_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m.ms_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.ms_color);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("canvas: multisampled framebuffer incomplete");
    glGenRenderbuffers(1, &m.resolve_color);
    glBindRenderbuffer(GL_RENDERBUFFER, m.resolve_color);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glGenFramebuffers(1, &m.resolve_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m.resolve_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                              m.resolve_color);
    glBindFramebuffer(GL_FRAMEBUFFER, m.ms_fbo);
    glViewport(0, 0, width, height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_SCISSOR_TEST);
    glEnable(GL_MULTISAMPLE);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glClearColor(background.r / 255.f, background.g / 255.f, background.b / 255.f, 1.f);
    glClear(GL_COLOR_BUFFER_BIT);
}

Canvas::~Canvas() {
    Impl& m = *impl_;
    m.gl->context.make_current();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &m.ms_fbo);
    glDeleteFramebuffers(1, &m.resolve_fbo);
    glDeleteRenderbuffers(1, &m.ms_color);
    glDeleteRenderbuffers(1, &m.resolve_color);
}

void Canvas::fill_rect(const RectF& r, Rgba color) {
    impl_->quad({r.x, r.y}, {r.right(), r.y}, {r.right(), r.bottom()}, {r.x, r.bottom()}, color);
}

void Canvas::stroke_rect(const RectF& r, const StrokeStyle& stroke) {
    // Drawn inside-centred on the edges; corners filled so thick frames look closed.
    polyline({{r.x, r.y}, {r.right(), r.y}, {r.right(), r.bottom()}, {r.x, r.bottom()}}, stroke,
             true);
}

void Canvas::line(Vec2 a, Vec2 b, const StrokeStyle& stroke) {
    polyline({a, b}, stroke);
}

void Canvas::polyline(const std::vector<Vec2>& points, const StrokeStyle& stroke, bool closed) {
    std::vector<Vec2> pts = points;
    if (closed && pts.size() > 2) pts.push_back(pts.front());
    if (stroke.dash.empty()) {
        impl_->solid_polyline(pts, stroke.width, stroke.color);
        if (closed && pts.size() > 2 && stroke.width >= 1.5) {
            // Square corners for closed outlines: extend by half a width at each vertex.
            for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
                const Vec2 a = pts[i], b = pts[i + 1];
                const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
                if (len < 1e-9) continue;
                const double ex = dx / len * stroke.width / 2, ey = dy / len * stroke.width / 2;
                impl_->segment({a.x - ex, a.y - ey}, a, stroke.width, stroke.color);
            }
        }
        return;
    }
    for (const auto& piece : dash_polyline(pts, stroke.dash))
        impl_->solid_polyline(piece, stroke.width, stroke.color);
}

void Canvas::fill_circle(Vec2 center, double radius, Rgba color) {
    impl_->disk(center, radius, color);
}

void Canvas::stroke_circle(Vec2 center, double radius, const StrokeStyle& stroke) {
    const int n = std::clamp(int(radius * 1.5) + 16, 24, 128);
    if (!stroke.dash.empty()) {
        std::vector<Vec2> pts;
        for (int i = 0; i <= n; ++i) {
            const double t = 2 * std::numbers::pi * i / n;
            pts.push_back({center.x + radius * std::cos(t), center.y + radius * std::sin(t)});
        }
        polyline(pts, stroke);
        return;
    }
    const double r0 = std::max(0.0, radius - stroke.width / 2), r1 = radius + stroke.width / 2;
    for (int i = 0; i < n; ++i) {
        const double t0 = 2 * std::numbers::pi * i / n, t1 = 2 * std::numbers::pi * (i + 1) / n;
        const Vec2 a{center.x + r0 * std::cos(t0), center.y + r0 * std::sin(t0)},
            b{center.x + r1 * std::cos(t0), center.y + r1 * std::sin(t0)};
        const Vec2 c{center.x + r1 * std::cos(t1), center.y + r1 * std::sin(t1)},
            d{center.x + r0 * std::cos(t1), center.y + r0 * std::sin(t1)};
        impl_->quad(a, b, c, d, stroke.color);
    }
}

void Canvas::fill_polygon(const std::vector<Vec2>& polygon, Rgba color) {
    const std::vector<int> tris = triangulate_polygon(polygon);
    for (std::size_t i = 0; i + 2 < tris.size(); i += 3)
        impl_->triangle(polygon[tris[i]], polygon[tris[i + 1]], polygon[tris[i + 2]], color);
}

void Canvas::arrow(Vec2 a, Vec2 b, const StrokeStyle& stroke, double head) {
    const double dx = b.x - a.x, dy = b.y - a.y, length = std::hypot(dx, dy);
    if (length < 1e-9) return;
    const double ux = dx / length, uy = dy / length;
    const double h = std::min(head, length * 0.6);
    const Vec2 base{b.x - ux * h, b.y - uy * h};
    StrokeStyle shaft = stroke;
    line(a, {base.x + ux * 0.5, base.y + uy * 0.5}, shaft);
    const double w = h * 0.45;
    impl_->triangle(b, {base.x - uy * w, base.y + ux * w}, {base.x + uy * w, base.y - ux * w},
                    stroke.color);
}

void Canvas::image(const RectF& dest, const Image8& image, Filter filter) {
    LM_CHECK(image.channels == 1 || image.channels == 3 || image.channels == 4,
             "canvas image: 1, 3 or 4 channels");
    if (image.width == 0 || image.height == 0) return;
    std::vector<std::uint8_t> rgba(std::size_t(image.width) * image.height * 4, 255);
    for (std::size_t p = 0; p < std::size_t(image.width) * image.height; ++p)
        for (int c = 0; c < 4; ++c) {
            if (c == 3 && image.channels != 4) continue;
            const int source = image.channels == 1 ? 0 : c;
            rgba[p * 4 + c] = image.data[p * image.channels + source];
        }
    GLuint texture = 0;
    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA,
                 GL_UNSIGNED_BYTE, rgba.data());
    const GLint f = filter == Filter::nearest ? GL_NEAREST : GL_LINEAR;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, f);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, f);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    const float x0 = float(dest.x), y0 = float(dest.y), x1 = float(dest.right()),
                y1 = float(dest.bottom());
    const std::vector<float> v = {x0, y0, 0, 0, 1, 1, 1, 1, x1, y0, 1, 0, 1, 1, 1, 1,
                                  x1, y1, 1, 1, 1, 1, 1, 1, x0, y0, 0, 0, 1, 1, 1, 1,
                                  x1, y1, 1, 1, 1, 1, 1, 1, x0, y1, 0, 1, 1, 1, 1, 1};
    impl_->draw_textured(v, texture, false);
    glDeleteTextures(1, &texture);
}

RectF Canvas::text(std::string_view utf8, Vec2 at, const TextStyle& style) {
    Font& font = Font::shared();
    const TextPlacement p = place_text(utf8, at, style);
    const std::u32string codes = decode_utf8(utf8);
    std::vector<float> v;
    const float inv = 1.f / k_atlas_size;
    const Rgba c = style.color;
    const float cr = c.r / 255.f, cg = c.g / 255.f, cb = c.b / 255.f, ca = c.a / 255.f;
    long pen = 0;
    for (std::size_t i = 0; i < codes.size(); ++i) {
        const GlyphBitmap& g = font.glyph(codes[i], style.size);
        if (g.width > 0 && g.height > 0) {
            const AtlasEntry e = impl_->gl->place(codes[i], style.size, g);
            const double lx0 = std::round(pen / 64.0) + g.left, ly0 = -g.top;
            const double lx1 = lx0 + g.width, ly1 = ly0 + g.height;
            const Vec2 q00 = to_canvas(p, style.rotate90, lx0, ly0),
                       q10 = to_canvas(p, style.rotate90, lx1, ly0);
            const Vec2 q11 = to_canvas(p, style.rotate90, lx1, ly1),
                       q01 = to_canvas(p, style.rotate90, lx0, ly1);
            const float u0 = e.x * inv, v0 = e.y * inv, u1 = (e.x + g.width) * inv,
                        v1 = (e.y + g.height) * inv;
            auto push = [&](Vec2 q, float u, float t) {
                v.insert(v.end(), {float(q.x), float(q.y), u, t, cr, cg, cb, ca});
            };
            push(q00, u0, v0);
            push(q10, u1, v0);
            push(q11, u1, v1);
            push(q00, u0, v0);
            push(q11, u1, v1);
            push(q01, u0, v1);
        }
        pen += g.advance;
        if (i + 1 < codes.size()) pen += font.kerning(codes[i], codes[i + 1], style.size);
    }
    impl_->draw_textured(v, impl_->gl->atlas, true);
    return text_box(utf8, at, style);
}

void Canvas::push_clip(const RectF& rect) {
    impl_->flush();
    RectF r = rect;
    if (!impl_->clips.empty()) {
        const RectF& o = impl_->clips.back();
        const double x0 = std::max(r.x, o.x), y0 = std::max(r.y, o.y);
        const double x1 = std::min(r.right(), o.right()), y1 = std::min(r.bottom(), o.bottom());
        r = {x0, y0, std::max(0.0, x1 - x0), std::max(0.0, y1 - y0)};
    }
    impl_->clips.push_back(r);
    impl_->apply_clip();
}

void Canvas::pop_clip() {
    LM_CHECK(!impl_->clips.empty(), "pop_clip without push_clip");
    impl_->flush();
    impl_->clips.pop_back();
    impl_->apply_clip();
}

Image8 Canvas::finish() {
    Impl& m = *impl_;
    m.flush();
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.ms_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.resolve_fbo);
    glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.resolve_fbo);
    std::vector<std::uint8_t> rgba(std::size_t(width_) * height_ * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    glBindFramebuffer(GL_FRAMEBUFFER, m.ms_fbo);
    m.apply_clip();
    Image8 out(width_, height_, 3);
    for (int y = 0; y < height_; ++y) {
        const std::uint8_t* row =
            rgba.data() + std::size_t(height_ - 1 - y) * width_ * 4;  // GL rows are bottom first
        for (int x = 0; x < width_; ++x)
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = row[x * 4 + c];
    }
    return out;
}

}  // namespace lm

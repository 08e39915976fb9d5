#include "render/scene/house_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include "render/gl/shader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/common/error.h"
#include "render/gl/context.h"
#include "render/scene/textures.h"

namespace lm {

namespace {

constexpr int k_max_rooms = 16;
constexpr int k_lights_per_room = 4;

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
V3 operator-(V3 a, V3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 operator*(V3 a, double s) {
    return {a.x * s, a.y * s, a.z * s};
}
V3 cross(V3 a, V3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double dot(V3 a, V3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 normalized(V3 a) {
    return a * (1.0 / std::sqrt(dot(a, a)));
}

// Per-vertex layout: position 3, normal 3, uv 2, colour1 3, colour2 3, layer, emissive, shine,
// room.
constexpr int k_floats = 19;

struct Surface {
    Material material;
    int layer = 0;
    bool unit_uv = false;  // paintings and windows map the whole layer onto a face
    int room = 0;
};

class MeshBuilder {
  public:
    std::vector<float> data;

    // Quad origin + s*du + t*dv, s,t in [0,1], facing `normal`.
    void face(V3 origin, V3 du, V3 dv, V3 normal, const Surface& surface) {
        const V3 corners[4] = {origin, origin + du, origin + du + dv, origin + dv};
        static const int order[6] = {0, 1, 2, 0, 2, 3};
        emit(corners, order, 6, normal, surface);
    }

    void triangle(V3 a, V3 b, V3 c, V3 normal, const Surface& surface) {
        const V3 corners[4] = {a, b, c, c};
        static const int order[3] = {0, 1, 2};
        emit(corners, order, 3, normal, surface);
    }

    void emit(const V3* corners, const int* order, int count, V3 normal, const Surface& surface) {
        static const double st[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        const double repeat = surface.material.scale * texture_units(surface.material.texture);
        for (int n = 0; n < count; ++n) {
            const int k = order[n];
            const V3 p = corners[k];
            double u, v;
            if (surface.unit_uv) {
                u = st[k][0], v = st[k][1];
            } else if (std::fabs(normal.z) > 0.5) {
                u = p.x / repeat, v = p.y / repeat;
            } else if (std::fabs(normal.x) > 0.5) {
                u = p.y / repeat, v = p.z / repeat;
            } else {
                u = p.x / repeat, v = p.z / repeat;
            }
            const auto& m = surface.material;
            const float values[k_floats] = {float(p.x),      float(p.y),      float(p.z),
                                            float(normal.x), float(normal.y), float(normal.z),
                                            float(u),        float(v),        m.color[0],
                                            m.color[1],      m.color[2],      m.color2[0],
                                            m.color2[1],     m.color2[2],     float(surface.layer),
                                            m.emissive,      m.shine,         float(surface.room)};
            data.insert(data.end(), values, values + k_floats - 1);
            data.push_back(0);  // padding keeps the stride a round 19 floats
        }
    }

    void box(double x0, double y0, double z0, double x1, double y1, double z1, const Surface& s,
             bool bottom) {
        const double dx = x1 - x0, dy = y1 - y0, dz = z1 - z0;
        face({x0, y0, z1}, {dx, 0, 0}, {0, dy, 0}, {0, 0, 1}, s);  // top
        if (bottom) face({x0, y1, z0}, {dx, 0, 0}, {0, -dy, 0}, {0, 0, -1}, s);
        face({x0, y0, z0}, {dx, 0, 0}, {0, 0, dz}, {0, -1, 0}, s);   // south
        face({x1, y1, z0}, {-dx, 0, 0}, {0, 0, dz}, {0, 1, 0}, s);   // north
        face({x0, y1, z0}, {0, -dy, 0}, {0, 0, dz}, {-1, 0, 0}, s);  // west
        face({x1, y0, z0}, {0, dy, 0}, {0, 0, dz}, {1, 0, 0}, s);    // east
    }

    void cylinder(double cx, double cy, double r, double z0, double z1, const Surface& s,
                  bool bottom) {
        const int segments = 20;
        for (int k = 0; k < segments; ++k) {
            const double a0 = 2 * std::numbers::pi * k / segments,
                         a1 = 2 * std::numbers::pi * (k + 1) / segments, am = (a0 + a1) / 2;
            const V3 p0{cx + r * std::cos(a0), cy + r * std::sin(a0), z0},
                p1{cx + r * std::cos(a1), cy + r * std::sin(a1), z0};
            face(p0, p1 - p0, {0, 0, z1 - z0}, {std::cos(am), std::sin(am), 0}, s);
            const V3 c{cx, cy, z1};
            triangle(c, V3{p0.x, p0.y, z1}, V3{p1.x, p1.y, z1}, {0, 0, 1}, s);
            if (bottom) triangle(V3{cx, cy, z0}, p1, p0, {0, 0, -1}, s);
        }
    }
};

struct Hole {
    double a, b, z0, z1;
    bool window;
};

const char* k_vertex_shader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec3 a_c1;
layout(location = 4) in vec3 a_c2;
layout(location = 5) in vec4 a_params;  // layer, emissive, shine, room
uniform mat4 u_view_proj;
out vec3 v_pos;
out vec3 v_normal;
out vec2 v_uv;
flat out vec3 v_c1;
flat out vec3 v_c2;
flat out vec3 v_params;
flat out int v_room;
void main() {
    v_pos = a_pos;
    v_normal = a_normal;
    v_uv = a_uv;
    v_c1 = a_c1;
    v_c2 = a_c2;
    v_params = a_params.xyz;
    v_room = int(a_params.w + 0.5);
    gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";

const char* k_fragment_shader = R"(#version 330 core
in vec3 v_pos;
in vec3 v_normal;
in vec2 v_uv;
flat in vec3 v_c1;
flat in vec3 v_c2;
flat in vec3 v_params;
flat in int v_room;
uniform sampler2DArray u_tex;
uniform vec3 u_eye;
uniform float u_ceiling;
uniform vec4 u_light_pos[64];
uniform vec4 u_light_col[64];
uniform vec4 u_room_rect[16];
uniform vec4 u_room_ambient[16];
out vec4 o_color;
void main() {
    vec4 t = texture(u_tex, vec3(v_uv, v_params.x));
    vec3 albedo = pow(clamp(mix(v_c1, v_c2, t.r) * (0.5 + t.g), 0.0, 1.0), vec3(2.2));
    vec3 n = normalize(v_normal);
    // Cheap ambient occlusion: darken towards the room's corners and edges. The smallest
    // distance is usually the plane the fragment lies on, so use the second smallest.
    vec4 rr = u_room_rect[v_room];
    float dx = min(v_pos.x - rr.x, rr.z - v_pos.x);
    float dy = min(v_pos.y - rr.y, rr.w - v_pos.y);
    float dz = min(v_pos.z, u_ceiling - v_pos.z);
    float lo = min(dx, min(dy, dz)), hi = max(dx, max(dy, dz));
    float mid = dx + dy + dz - lo - hi;
    float ao = 1.0 - 0.45 * exp(-max(mid, 0.0) / 0.35);
    vec3 light = u_room_ambient[v_room].rgb * (0.8 + 0.2 * n.z) * ao;
    vec3 view = normalize(u_eye - v_pos);
    vec3 spec = vec3(0.0);
    for (int k = 0; k < 4; ++k) {
        int i = v_room * 4 + k;
        vec3 l = u_light_pos[i].xyz - v_pos;
        float d2 = max(dot(l, l), 1e-4);
        l *= inversesqrt(d2);
        vec3 c = u_light_col[i].rgb / (1.0 + d2 / 5.0);
        float ndl = max(dot(n, l), 0.0);
        light += c * ndl * (0.55 + 0.45 * ao);
        vec3 h = normalize(l + view);
        spec += c * pow(max(dot(n, h), 0.0), 48.0) * ndl;
    }
    vec3 lit = albedo * light + spec * v_params.z * 0.35;
    vec3 color = mix(lit, albedo * 1.7, v_params.y);
    color = vec3(1.0) - exp(-color * 1.9);
    o_color = vec4(pow(color, vec3(1.0 / 2.2)), 1.0);
}
)";

GLuint compile(GLenum kind, const char* source) {
    return compile_gl_shader(kind, source, "house");
}

}  // namespace

struct HouseRenderer::Impl {
    HousePlan plan;
    int size = 0, ss = 1, full = 0;
    GlContext context;
    GLuint program = 0, vao = 0, vbo = 0, texture = 0;
    GLsizei vertex_count = 0;
    GLint u_view_proj = -1, u_eye = -1;

    Impl(const HousePlan& p, int s, int supersample)
        : plan(p),
          size(s),
          ss(supersample > 0 ? supersample
                             : (s <= 128   ? 4
                                : s <= 256 ? 2
                                           : 1)),
          full(s * ss),
          context(full, full) {
        LM_CHECK(plan.rooms.size() <= size_t(k_max_rooms), "at most 16 rooms");
        build_program();
        build_textures();
        build_mesh();
        glViewport(0, 0, full, full);
        glEnable(GL_DEPTH_TEST);
        glDisable(GL_CULL_FACE);
    }

    ~Impl() {
        glDeleteBuffers(1, &vbo);
        glDeleteVertexArrays(1, &vao);
        glDeleteTextures(1, &texture);
        glDeleteProgram(program);
    }

    void build_program() {
        GLuint vs = compile(GL_VERTEX_SHADER, k_vertex_shader),
               fs = compile(GL_FRAGMENT_SHADER, k_fragment_shader);
        program = glCreateProgram();
        glAttachShader(program, vs);
        glAttachShader(program, fs);
        glLinkProgram(program);
        glDeleteShader(vs);
        glDeleteShader(fs);
        GLint ok = 0;
        glGetProgramiv(program, GL_LINK_STATUS, &ok);
        if (!ok) throw std::runtime_error("house shader: link failed");
        glUseProgram(program);
        u_view_proj = glGetUniformLocation(program, "u_view_proj");
        u_eye = glGetUniformLocation(program, "u_eye");
        glUniform1i(glGetUniformLocation(program, "u_tex"), 0);
        glUniform1f(glGetUniformLocation(program, "u_ceiling"), float(plan.ceiling_height));
    }

    void build_textures() {
        const auto layers = make_texture_layers();
        glGenTextures(1, &texture);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D_ARRAY, texture);
        glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGBA8, k_texture_size, k_texture_size,
                     GLsizei(texture_names().size()), 0, GL_RGBA, GL_UNSIGNED_BYTE, layers.data());
        glGenerateMipmap(GL_TEXTURE_2D_ARRAY);
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_REPEAT);
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_REPEAT);
    }

    Surface surface(const std::string& material, int room) const {
        Surface s;
        auto it = plan.materials.find(material);
        if (it != plan.materials.end()) s.material = it->second;
        const auto& names = texture_names();
        s.layer = int(std::find(names.begin(), names.end(), s.material.texture) - names.begin());
        s.unit_uv = s.material.texture == "painting" || s.material.texture == "window";
        s.room = room;
        return s;
    }

    Surface builtin(std::array<float, 3> color, float emissive, int room) const {
        Surface s;
        s.material.color = s.material.color2 = color;
        s.material.emissive = emissive;
        s.material.shine = 0.3f;
        s.room = room;
        return s;
    }

    // A wall's frame: (s along the wall, depth d into the room from the edge line, z) to the
    // world, for the edge line x = `line` (or y = `line` when `horizontal`) and the room on the
    // `inward` (+1 or -1) side.
    struct WallFrame {
        bool horizontal;
        double line, inward;
        V3 at(double s, double d, double z) const {
            return horizontal ? V3{s, line + inward * d, z} : V3{line + inward * d, s, z};
        }
        V3 along() const { return horizontal ? V3{1, 0, 0} : V3{0, 1, 0}; }
        V3 normal() const { return horizontal ? V3{0, inward, 0} : V3{inward, 0, 0}; }
    };

    // The wall's materials in room r, with built-in stand-ins for those the plan lacks.
    struct WallSurfaces {
        Surface wall, skirt, frame, floor, glass;
    };
    WallSurfaces wall_surfaces(int r) const {
        const HouseRoom& room = plan.rooms[r];
        return {surface(room.wall_material, r),
                plan.materials.count("skirting") ? surface("skirting", r)
                                                 : builtin({0.93f, 0.93f, 0.91f}, 0, r),
                plan.materials.count("frame_white") ? surface("frame_white", r)
                                                    : builtin({0.95f, 0.95f, 0.94f}, 0, r),
                surface(room.floor_material, r),
                plan.materials.count("window") ? surface("window", r)
                                               : builtin({0.8f, 0.9f, 1.0f}, 1, r)};
    }

    // The heights of the wall left solid at `mid` along it, from 0 to H, once the holes that
    // span `mid` are cut out.
    static std::vector<std::pair<double, double>> solid_spans(double mid, double H,
                                                              const std::vector<Hole>& holes) {
        std::vector<std::pair<double, double>> solid = {{0, H}};
        for (const Hole& o : holes) {
            if (mid < o.a || mid > o.b) continue;
            std::vector<std::pair<double, double>> next;
            for (auto [z0, z1] : solid) {
                if (o.z1 <= z0 || o.z0 >= z1) {
                    next.push_back({z0, z1});
                    continue;
                }
                if (o.z0 > z0) next.push_back({z0, o.z0});
                if (o.z1 < z1) next.push_back({o.z1, z1});
            }
            solid = next;
        }
        return solid;
    }

    // The wall's face from s0 to s1, half a wall thickness (h) towards the room, cut at every
    // hole's ends; each solid piece down to the floor gets a skirting board.
    void wall_faces(MeshBuilder& mesh, const WallFrame& w, const WallSurfaces& m, double h,
                    double s0, double s1, const std::vector<Hole>& holes) const {
        const double H = plan.ceiling_height;
        const V3 along = w.along(), normal = w.normal();
        // Winding does not matter (no culling); keep du along +s.
        std::vector<double> cuts = {s0, s1};
        for (const Hole& o : holes) {
            cuts.push_back(std::clamp(o.a, s0, s1));
            cuts.push_back(std::clamp(o.b, s0, s1));
        }
        std::sort(cuts.begin(), cuts.end());
        for (size_t i = 0; i + 1 < cuts.size(); ++i) {
            const double a = cuts[i], b = cuts[i + 1];
            if (b - a < 1e-6) continue;
            for (auto [z0, z1] : solid_spans((a + b) / 2, H, holes)) {
                if (z1 - z0 < 1e-6) continue;
                mesh.face(w.at(a, h, z0), along * (b - a), {0, 0, z1 - z0}, normal, m.wall);
                if (z0 < 1e-6) {  // skirting board along the foot of the wall
                    const double t = 0.014, top = std::min(0.09, z1);
                    mesh.face(w.at(a, h + t, 0), along * (b - a), {0, 0, top}, normal, m.skirt);
                    mesh.face(w.at(a, h, top), along * (b - a), normal * t, {0, 0, 1}, m.skirt);
                }
            }
        }
    }

    // A window in the hole from a to b along the wall: sill reveal, glass, frame, mullion,
    // transom and sill board.
    static void window(MeshBuilder& mesh, const WallFrame& w, const WallSurfaces& m, double h,
                       double a, double b, const Hole& o) {
        const V3 along = w.along(), normal = w.normal();
        mesh.face(w.at(a, 0, o.z0), along * (b - a), normal * h, {0, 0, 1}, m.frame);
        mesh.face(w.at(a, 0, o.z0), along * (b - a), {0, 0, o.z1 - o.z0}, normal, m.glass);
        // Frame, mullion and transom, a little in front of the glass.
        const double bar_w = 0.045, d = 0.04;
        auto bar = [&](double sa, double sb, double za, double zb) {
            V3 p = w.at(sa, 0.002, za), q = w.at(sb, 0.002 + d, zb);
            mesh.box(std::min(p.x, q.x), std::min(p.y, q.y), za, std::max(p.x, q.x),
                     std::max(p.y, q.y), zb, m.frame, true);
        };
        bar(a, b, o.z0, o.z0 + bar_w);
        bar(a, b, o.z1 - bar_w, o.z1);
        bar(a, a + bar_w, o.z0, o.z1);
        bar(b - bar_w, b, o.z0, o.z1);
        bar((a + b) / 2 - bar_w / 2, (a + b) / 2 + bar_w / 2, o.z0, o.z1);
        const double zt = o.z0 + 0.7 * (o.z1 - o.z0);
        bar(a, b, zt - bar_w / 2, zt + bar_w / 2);
        // Sill board.
        V3 p = w.at(a - 0.05, h, o.z0 - 0.03), q = w.at(b + 0.05, h + 0.06, o.z0);
        mesh.box(std::min(p.x, q.x), std::min(p.y, q.y), o.z0 - 0.03, std::max(p.x, q.x),
                 std::max(p.y, q.y), o.z0, m.frame, true);
    }

    // One wall of room `r`, seen from inside: on the edge line x = `line` (or y = `line` when
    // `horizontal`), from s0 to s1 along it, its face half a wall thickness towards the room
    // (`inward`: +1 or -1); `holes` (doors, windows) cut out with reveals down to the line.
    void wall(MeshBuilder& mesh, int r, bool horizontal, double line, double inward, double s0,
              double s1, const std::vector<Hole>& holes) const {
        const double h = plan.wall_thickness / 2;
        const WallSurfaces m = wall_surfaces(r);
        const WallFrame w{horizontal, line, inward};
        const V3 along = w.along(), normal = w.normal();
        wall_faces(mesh, w, m, h, s0, s1, holes);
        for (const Hole& o : holes) {
            const double a = std::max(o.a, s0), b = std::min(o.b, s1);
            if (b - a < 1e-6) continue;
            // Reveals: sides, top and (windows) sill, from the wall face to the centre line.
            mesh.face(w.at(a, 0, o.z0), normal * h, {0, 0, o.z1 - o.z0}, along, m.wall);
            mesh.face(w.at(b, 0, o.z0), normal * h, {0, 0, o.z1 - o.z0}, along * -1, m.wall);
            mesh.face(w.at(a, 0, o.z1), along * (b - a), normal * h, {0, 0, -1}, m.wall);
            if (o.window)
                window(mesh, w, m, h, a, b, o);
            else
                mesh.face(w.at(a, 0, 0.001), along * (b - a), normal * h, {0, 0, 1}, m.floor);
        }
    }

    void build_mesh() {
        MeshBuilder mesh;
        const double h = plan.wall_thickness / 2, H = plan.ceiling_height;
        for (int r = 0; r < int(plan.rooms.size()); ++r) {
            const HouseRoom& room = plan.rooms[r];
            const double x0 = room.x0 + h, y0 = room.y0 + h, x1 = room.x1 - h, y1 = room.y1 - h;
            mesh.face({x0, y0, 0}, {x1 - x0, 0, 0}, {0, y1 - y0, 0}, {0, 0, 1},
                      surface(room.floor_material, r));
            mesh.face({x0, y0, H}, {x1 - x0, 0, 0}, {0, y1 - y0, 0}, {0, 0, -1},
                      surface(room.ceiling_material, r));
            struct Edge {
                bool horizontal;
                double line, inward, s0, s1;
            };
            const Edge edges[4] = {{true, room.y0, 1, x0, x1},
                                   {true, room.y1, -1, x0, x1},
                                   {false, room.x0, 1, y0, y1},
                                   {false, room.x1, -1, y0, y1}};
            for (const Edge& e : edges) {
                std::vector<Hole> holes;
                auto on_edge = [&](Point2 a, Point2 b) {
                    if (e.horizontal)
                        return std::fabs(a.y - e.line) < 1e-6 && std::fabs(b.y - e.line) < 1e-6;
                    return std::fabs(a.x - e.line) < 1e-6 && std::fabs(b.x - e.line) < 1e-6;
                };
                for (const HouseDoor& d : plan.doors) {
                    if (d.closed || !on_edge(d.a, d.b)) continue;
                    if (d.room_a != room.name && d.room_b != room.name) continue;
                    const double a = e.horizontal ? std::min(d.a.x, d.b.x) : std::min(d.a.y, d.b.y);
                    const double b = e.horizontal ? std::max(d.a.x, d.b.x) : std::max(d.a.y, d.b.y);
                    holes.push_back({a, b, 0, plan.door_height, false});
                }
                for (const HouseWindow& w : plan.windows) {
                    if (w.room != room.name || !on_edge(w.a, w.b)) continue;
                    const double a = e.horizontal ? std::min(w.a.x, w.b.x) : std::min(w.a.y, w.b.y);
                    const double b = e.horizontal ? std::max(w.a.x, w.b.x) : std::max(w.a.y, w.b.y);
                    holes.push_back({a, b, w.sill, w.top, true});
                }
                wall(mesh, r, e.horizontal, e.line, e.inward, e.s0, e.s1, holes);
            }
            for (const RoomLight& l : room.lights)
                if (l.at[2] > H - 0.3) {
                    const Surface lamp = plan.materials.count("ceiling_lamp")
                                             ? surface("ceiling_lamp", r)
                                             : builtin({1, 0.98f, 0.92f}, 0.9f, r);
                    mesh.cylinder(l.at[0], l.at[1], 0.17, H - 0.05, H - 0.001, lamp, true);
                }
        }
        for (const Shape& s : plan.shapes) {
            const Surface surf = surface(s.material, plan.room_index(s.room));
            if (s.kind == Shape::box)
                mesh.box(s.b[0], s.b[1], s.b[2], s.b[3], s.b[4], s.b[5], surf, s.b[2] > 1e-6);
            else
                mesh.cylinder(s.b[0], s.b[1], s.b[2], s.b[3], s.b[4], surf, s.b[3] > 1e-6);
        }
        vertex_count = GLsizei(mesh.data.size() / k_floats);
        glGenVertexArrays(1, &vao);
        glBindVertexArray(vao);
        glGenBuffers(1, &vbo);
        glBindBuffer(GL_ARRAY_BUFFER, vbo);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mesh.data.size() * sizeof(float)),
                     mesh.data.data(), GL_STATIC_DRAW);
        const GLsizei stride = k_floats * sizeof(float);
        const int sizes[6] = {3, 3, 2, 3, 3, 4};
        size_t offset = 0;
        for (int a = 0; a < 6; ++a) {
            glEnableVertexAttribArray(a);
            glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, stride,
                                  reinterpret_cast<void*>(offset * sizeof(float)));
            offset += sizes[a];
        }
        upload_lights();
    }

    void upload_lights() {
        std::vector<float> pos(64 * 4, 0.f), col(64 * 4, 0.f), rect(16 * 4, 0.f),
            ambient(16 * 4, 0.f);
        for (int r = 0; r < int(plan.rooms.size()); ++r) {
            const HouseRoom& room = plan.rooms[r];
            const double h = plan.wall_thickness / 2;
            rect[r * 4 + 0] = float(room.x0 + h), rect[r * 4 + 1] = float(room.y0 + h);
            rect[r * 4 + 2] = float(room.x1 - h), rect[r * 4 + 3] = float(room.y1 - h);
            for (int c = 0; c < 3; ++c)
                ambient[r * 4 + c] = room.ambient[c] * room.ambient[c] * 1.6f;
            int n = 0;
            auto add = [&](V3 at, std::array<float, 3> colour, float power) {
                if (n >= k_lights_per_room) return;
                const int i = r * k_lights_per_room + n++;
                pos[i * 4 + 0] = float(at.x), pos[i * 4 + 1] = float(at.y),
                            pos[i * 4 + 2] = float(at.z);
                for (int c = 0; c < 3; ++c) col[i * 4 + c] = colour[c] * power;
            };
            for (const RoomLight& l : room.lights)
                add({l.at[0], l.at[1], l.at[2]}, l.color, 1.6f * l.power);
            // Daylight through each window, from a point just inside it.
            for (const HouseWindow& w : plan.windows) {
                if (w.room != room.name) continue;
                const double cx = (w.a.x + w.b.x) / 2, cy = (w.a.y + w.b.y) / 2;
                const double dx = (room.x0 + room.x1) / 2 - cx, dy = (room.y0 + room.y1) / 2 - cy;
                const bool horizontal = std::fabs(w.a.y - w.b.y) < 1e-9;
                const V3 in =
                    horizontal ? V3{0, dy > 0 ? 1.0 : -1.0, 0} : V3{dx > 0 ? 1.0 : -1.0, 0, 0};
                const double area = std::hypot(w.b.x - w.a.x, w.b.y - w.a.y) * (w.top - w.sill);
                add(V3{cx, cy, (w.sill + w.top) / 2} + in * 0.7, {0.85f, 0.92f, 1.0f},
                    float(0.45 * area));
            }
        }
        glUniform4fv(glGetUniformLocation(program, "u_light_pos"), 64, pos.data());
        glUniform4fv(glGetUniformLocation(program, "u_light_col"), 64, col.data());
        glUniform4fv(glGetUniformLocation(program, "u_room_rect"), 16, rect.data());
        glUniform4fv(glGetUniformLocation(program, "u_room_ambient"), 16, ambient.data());
    }

    Image8 render(const Pose& pose) {
        context.make_current();
        const double yaw = pose.yaw_deg * std::numbers::pi / 180,
                     pitch = pose.pitch_deg * std::numbers::pi / 180;
        const V3 eye{pose.x, pose.y, pose.z};
        const V3 f{std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                   std::sin(pitch)};
        const V3 s = normalized(cross(f, {0, 0, 1}));
        const V3 u = cross(s, f);
        const double near = 0.04, far = 40,
                     t = 1.0 / std::tan(plan.fov_deg * std::numbers::pi / 360);
        // Column-major view and projection, multiplied here in double precision.
        double view[16] = {s.x, u.x, -f.x, 0, s.y,          u.y,          -f.y,        0,
                           s.z, u.z, -f.z, 0, -dot(s, eye), -dot(u, eye), dot(f, eye), 1};
        double proj[16] = {t,
                           0,
                           0,
                           0,
                           0,
                           t,
                           0,
                           0,
                           0,
                           0,
                           (far + near) / (near - far),
                           -1,
                           0,
                           0,
                           2 * far * near / (near - far),
                           0};
        float vp[16];
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) {
                double sum = 0;
                for (int k = 0; k < 4; ++k) sum += proj[k * 4 + r] * view[c * 4 + k];
                vp[c * 4 + r] = float(sum);
            }
        glUseProgram(program);
        glUniformMatrix4fv(u_view_proj, 1, GL_FALSE, vp);
        glUniform3f(u_eye, float(eye.x), float(eye.y), float(eye.z));
        glClearColor(0.1f, 0.1f, 0.1f, 1);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glBindVertexArray(vao);
        glDrawArrays(GL_TRIANGLES, 0, vertex_count);
        const Image8 big = context.read_pixels();
        // Area filter: average each ss x ss block.
        Image8 out(size, size, 3);
        const int n = ss * ss;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                for (int c = 0; c < 3; ++c) {
                    int sum = 0;
                    for (int j = 0; j < ss; ++j)
                        for (int i = 0; i < ss; ++i) sum += big.at(x * ss + i, y * ss + j, c);
                    out.at(x, y, c) = std::uint8_t((sum + n / 2) / n);
                }
        return out;
    }
};

HouseRenderer::HouseRenderer(const HousePlan& plan, int size, int supersample)
    : impl_(std::make_unique<Impl>(plan, size, supersample)) {}
HouseRenderer::~HouseRenderer() = default;
int HouseRenderer::size() const {
    return impl_->size;
}
Image8 HouseRenderer::render(const Pose& pose) {
    return impl_->render(pose);
}

}  // namespace lm

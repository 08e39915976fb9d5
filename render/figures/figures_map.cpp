// Builders for maps: the floor plan, routes over it, and the latent map of the tour.
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/common/error.h"
#include "render/figures/figures.h"
#include "render/figures/figures_common.h"

namespace lm {

namespace {

Vec2 polygon_centroid(const std::vector<Point2>& poly) {
    double a = 0, cx = 0, cy = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Point2 p = poly[i], q = poly[(i + 1) % poly.size()];
        const double c = p.x * q.y - q.x * p.y;
        a += c;
        cx += (p.x + q.x) * c;
        cy += (p.y + q.y) * c;
    }
    if (std::abs(a) < 1e-12) {
        Vec2 m;
        for (const auto& p : poly) m = {m.x + p.x / poly.size(), m.y + p.y / poly.size()};
        return m;
    }
    return {cx / (3 * a), cy / (3 * a)};
}

struct Bounds {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    void add(double x, double y) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
    }
    bool empty() const { return x1 < x0; }
};

Bounds plan_bounds(const FloorPlan& plan) {
    Bounds b;
    for (const auto& r : plan.rooms)
        for (const auto& p : r.polygon) b.add(p.x, p.y);
    for (const auto& w : plan.walls) {
        b.add(w.a.x, w.a.y);
        b.add(w.b.x, w.b.y);
    }
    if (b.empty()) b = {0, 0, 1, 1};
    return b;
}

// A sequential colour (dark blue → teal → yellow) for colouring by tour position.
Rgba sequential(double t) {
    const Rgba stops[] = {
        {48, 18, 99, 255}, {33, 102, 172, 255}, {0, 158, 115, 255}, {240, 200, 40, 255}};
    t = std::clamp(t, 0.0, 1.0) * 3;
    const int i = std::min(2, int(t));
    const double u = t - i;
    auto mix = [u](std::uint8_t a, std::uint8_t b) {
        return std::uint8_t(std::lround(a + (b - a) * u));
    };
    return {mix(stops[i].r, stops[i + 1].r), mix(stops[i].g, stops[i + 1].g),
            mix(stops[i].b, stops[i + 1].b), 255};
}

double nice_length(double target) {
    const double magnitude = std::pow(10.0, std::floor(std::log10(target)));
    double best = magnitude;
    for (double m : {1.0, 2.0, 5.0})
        if (m * magnitude <= target) best = m * magnitude;
    return best;
}

// A map panel: equal aspect, no axes, the bounds padded, room below for the scale bar.
void set_map_axes(PanelSpec& p, const Bounds& b) {
    const double w = b.x1 - b.x0, h = b.y1 - b.y0;
    p.equal_aspect = true;
    p.x.visible = p.y.visible = false;
    p.frame = false;
    p.clip = false;
    p.x.nice_limits = p.y.nice_limits = false;
    const double pad = 0.04 * std::max(w, h);
    p.x.min = b.x0 - pad;
    p.x.max = b.x1 + pad;
    p.y.min = b.y0 - pad - 0.09 * std::max(w, h);  // room for the scale bar
    p.y.max = b.y1 + pad;
}

// Scale bar: a 1-2-5 length near a fifth of the map's width, under it.
void add_scale_bar(PanelSpec& p, const Bounds& b) {
    const double w = b.x1 - b.x0, h = b.y1 - b.y0;
    const double pad = 0.04 * std::max(w, h);
    const double length = nice_length(std::max(w, 1e-6) / 5);
    const double y = b.y0 - pad - 0.05 * std::max(w, h);
    ShapeSpec bar;
    bar.kind = ShapeKind::polyline;
    bar.points = {{b.x0, y}, {b.x0 + length, y}};
    bar.stroke = palette::k_ink;
    bar.stroke_width = 3;
    p.shapes.push_back(bar);
    for (double x : {b.x0, b.x0 + length}) {
        ShapeSpec tick;
        tick.kind = ShapeKind::polyline;
        tick.points = {{x, y - 0.015 * std::max(w, h)}, {x, y + 0.015 * std::max(w, h)}};
        tick.stroke = palette::k_ink;
        tick.stroke_width = 1.5;
        p.shapes.push_back(tick);
    }
    LabelSpec scale;
    scale.text = fixed(length, length < 1 ? 1 : 0) + " m";
    scale.at = {b.x0 + length, y};
    scale.offset_px = {8, 0};
    scale.halign = HAlign::left;
    scale.size = 11;
    p.labels.push_back(scale);
}

// Rooms filled and named, walls, doors, and a scale bar under the plan.
void add_floorplan(PanelSpec& p, const FloorPlan& plan, bool names, bool corner_names,
                   double fill_lightness) {
    const Bounds b = plan_bounds(plan);
    set_map_axes(p, b);
    for (std::size_t i = 0; i < plan.rooms.size(); ++i) {
        const Room& room = plan.rooms[i];
        ShapeSpec s;
        s.kind = ShapeKind::polygon;
        for (const auto& q : room.polygon) s.points.push_back({q.x, q.y});
        s.fill = lighten(palette::category(i), fill_lightness);
        s.stroke = lighten(palette::k_muted, 0.4);
        s.stroke_width = 1;
        p.shapes_below.push_back(s);
    }
    for (const auto& wall : plan.walls) {
        ShapeSpec s;
        s.kind = ShapeKind::polyline;
        s.points = {{wall.a.x, wall.a.y}, {wall.b.x, wall.b.y}};
        s.stroke = palette::k_ink;
        s.stroke_width = 3;
        p.shapes_below.push_back(s);
    }
    for (const auto& door : plan.doors) {  // an opening in the wall, with its jambs
        ShapeSpec gap;
        gap.kind = ShapeKind::polyline;
        gap.points = {{door.a.x, door.a.y}, {door.b.x, door.b.y}};
        gap.stroke = palette::k_white;
        gap.stroke_width = 6;
        p.shapes_below.push_back(gap);
        ShapeSpec mark = gap;
        mark.stroke = palette::k_orange;
        mark.stroke_width = 3;
        p.shapes_below.push_back(mark);
    }
    if (names)
        for (const auto& room : plan.rooms) {
            LabelSpec l;
            l.text = room.name;
            l.size = 12;
            if (corner_names) {
                // In a room's top-left corner, out of the way of routes drawn over the plan.
                Bounds rb;
                for (const auto& q : room.polygon) rb.add(q.x, q.y);
                l.at = {rb.x0, rb.y1};
                l.offset_px = {6, 5};
                l.halign = HAlign::left;
                l.valign = VAlign::top;
                l.size = 11;
                l.color = palette::k_muted;
            } else {
                l.at = polygon_centroid(room.polygon);
                l.size = 13;
            }
            p.labels.push_back(l);
        }
    add_scale_bar(p, b);
}

Bounds tour_bounds(const std::vector<Vec2>& tour) {
    Bounds b;
    for (const Vec2& v : tour) b.add(v.x, v.y);
    if (b.empty()) return {0, 0, 1, 1};
    // A tour along a line still gets a map a metre wide.
    const double grow_x = std::max(0.0, 1 - (b.x1 - b.x0)) / 2,
                 grow_y = std::max(0.0, 1 - (b.y1 - b.y0)) / 2;
    return {b.x0 - grow_x, b.y0 - grow_y, b.x1 + grow_x, b.y1 + grow_y};
}

Bounds map_bounds(const MapBase& base) {
    return base.plan ? plan_bounds(*base.plan) : tour_bounds(base.tour);
}

// The camera tour seen from above: a thin line in tour order under dots coloured by frame
// number (dark blue at frame 1 to yellow at the last), lightened towards white by `lightness`.
void add_tour(PanelSpec& p, const std::vector<Vec2>& tour, double lightness) {
    set_map_axes(p, tour_bounds(tour));
    ShapeSpec line;
    line.kind = ShapeKind::polyline;
    line.points = tour;
    line.stroke = lighten(palette::k_muted, 0.5 + lightness / 2);
    line.stroke_width = 1;
    p.shapes_below.push_back(line);
    for (std::size_t i = 0; i < tour.size(); ++i) {
        ShapeSpec dot;
        dot.kind = ShapeKind::circle;
        dot.points = {tour[i]};
        dot.radius_px = 2.2;
        dot.fill =
            lighten(sequential(tour.size() > 1 ? double(i) / (tour.size() - 1) : 0.0), lightness);
        p.shapes_below.push_back(dot);
    }
    if (lightness == 0) {  // the overlays' legends have no room; their note says it instead
        p.legend_extra.push_back({"frame 1", sequential(0), LegendKind::marker});
        p.legend_extra.push_back(
            {"frame " + std::to_string(tour.size()), sequential(1), LegendKind::marker});
    }
    add_scale_bar(p, tour_bounds(tour));
}

void add_map(PanelSpec& p, const MapBase& base) {
    if (base.plan)
        add_floorplan(p, *base.plan, true, true, 0.85);
    else
        add_tour(p, base.tour, 0.45);
}

}  // namespace

FigureSpec trajectory_figure(const std::vector<Vec2>& tour) {
    LM_CHECK(!tour.empty(), "trajectory_figure needs the tour's positions");
    FigureSpec f;
    const Bounds b = tour_bounds(tour);
    const double aspect = (b.y1 - b.y0) / std::max(b.x1 - b.x0, 1e-6);
    f.width = 900;
    f.height = int(std::clamp(760 * aspect + 120, 400.0, 1100.0));
    f.title = "Camera tour seen from above (no floor plan)";
    PanelSpec p;
    add_tour(p, tour, 0.0);
    p.legend = LegendPlace::below;
    f.panels = {p};
    f.note = "Dots: the camera's ground position at each frame, coloured by frame number.";
    return f;
}

FigureSpec floorplan_figure(const FloorPlan& plan) {
    FigureSpec f;
    const Bounds b = plan_bounds(plan);
    const double aspect = (b.y1 - b.y0) / std::max(b.x1 - b.x0, 1e-6);
    f.width = 900;
    f.height = int(std::clamp(760 * aspect + 120, 400.0, 1100.0));
    f.title = "Floor plan";
    PanelSpec p;
    add_floorplan(p, plan, true, false, 0.72);
    if (!plan.doors.empty())
        p.legend_extra.push_back({"door", palette::k_orange, LegendKind::line});
    p.legend = LegendPlace::below;
    f.panels = {p};
    return f;
}

FigureSpec overlay_figure(const FloorPlan& plan, const std::vector<PlannedRoute>& routes,
                          const std::vector<Vec2>& ideal, const std::string& title, double jump_m) {
    MapBase base;
    base.plan = plan;
    return overlay_figure(base, routes, ideal, title, jump_m);
}

namespace {

// A route's steps: blue when a robot could take them, red when they jump further than jump_m.
// Returns whether any step jumps.
bool add_route_steps(PanelSpec& p, const std::vector<Vec2>& positions, double jump_m) {
    bool any_jump = false;
    for (std::size_t i = 0; i + 1 < positions.size(); ++i) {
        const Vec2 a = positions[i], c = positions[i + 1];
        const bool jump = std::hypot(c.x - a.x, c.y - a.y) > jump_m;
        any_jump |= jump;
        ShapeSpec s;
        s.kind = ShapeKind::polyline;
        s.points = {a, c};
        s.stroke = jump ? palette::k_red : palette::k_blue;
        s.stroke_width = jump ? 2.4 : 2;
        p.shapes.push_back(s);
    }
    return any_jump;
}

// A route's points, one per run of identical positions (a route often stays put): the index of
// the run's first point and the position.
std::vector<std::pair<std::size_t, Vec2>> position_runs(const std::vector<Vec2>& positions) {
    std::vector<std::pair<std::size_t, Vec2>> groups;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        const Vec2 v = positions[i];
        if (groups.empty() ||
            std::hypot(groups.back().second.x - v.x, groups.back().second.y - v.y) > 1e-9)
            groups.push_back({i, v});
    }
    return groups;
}

// The runs that get a number: at most ~25, none closer than min_gap to another (dense routes,
// e.g. the tour's, bunch where the camera slows down); the first and the last are always
// numbered, the last displacing crowded neighbours.
std::vector<std::size_t> numbered_runs(const std::vector<std::pair<std::size_t, Vec2>>& groups,
                                       double min_gap) {
    const std::size_t stride = std::max<std::size_t>(1, (groups.size() + 24) / 25);
    auto near = [&](std::size_t g, std::size_t h) {
        return std::hypot(groups[g].second.x - groups[h].second.x,
                          groups[g].second.y - groups[h].second.y) < min_gap;
    };
    std::vector<std::size_t> numbered;
    for (std::size_t g = 0; g < groups.size(); ++g) {
        const bool last = g + 1 == groups.size();
        if (g % stride != 0 && !last) continue;
        if (last) {
            while (numbered.size() > 1 && near(numbered.back(), g)) numbered.pop_back();
            numbered.push_back(g);  // g > every entry, so never a duplicate
            continue;
        }
        if (std::none_of(numbered.begin(), numbered.end(),
                         [&](std::size_t h) { return near(h, g); }))
            numbered.push_back(g);
    }
    return numbered;
}

// A dot per run of positions and the numbers of the numbered runs.
void add_route_points(PanelSpec& p, const std::vector<Vec2>& positions, double min_gap) {
    const auto groups = position_runs(positions);
    for (std::size_t g = 0; g < groups.size(); ++g) {
        ShapeSpec dot;
        dot.kind = ShapeKind::circle;
        dot.points = {groups[g].second};
        dot.radius_px = 3.2;
        dot.fill = palette::k_blue;
        dot.stroke = palette::k_white;
        dot.stroke_width = 1;
        p.shapes.push_back(dot);
    }
    for (const std::size_t g : numbered_runs(groups, min_gap)) {
        LabelSpec l;
        l.text = std::to_string(groups[g].first + 1);
        l.at = groups[g].second;
        l.offset_px = {5, -5};
        l.halign = HAlign::left;
        l.valign = VAlign::bottom;
        l.size = 10;
        l.background = with_alpha(palette::k_white, 0.7);
        p.labels.push_back(l);
    }
}

void add_start_and_goal(PanelSpec& p, const std::vector<Vec2>& positions) {
    if (positions.empty()) return;
    ShapeSpec start, goal;
    start.kind = goal.kind = ShapeKind::circle;
    start.points = {positions.front()};
    goal.points = {positions.back()};
    start.radius_px = goal.radius_px = 7;
    start.fill = palette::k_green;
    goal.fill = palette::k_black;
    start.stroke = goal.stroke = palette::k_white;
    start.stroke_width = goal.stroke_width = 1.5;
    p.shapes.push_back(start);
    p.shapes.push_back(goal);
}

// One planner's panel: the map, the ideal route dashed, the route's steps, points and ends.
PanelSpec overlay_panel(const MapBase& base, const Bounds& b, const PlannedRoute& route,
                        const std::vector<Vec2>& ideal, double jump_m) {
    PanelSpec p;
    p.title = route.method;
    add_map(p, base);
    if (ideal.size() >= 2) {
        LineSpec l;
        l.points = ideal;
        l.color = palette::k_muted;
        l.width = 2;
        l.dash = {6, 4};
        l.legend = "ideal route";
        p.lines.push_back(l);
    }
    const bool any_jump = add_route_steps(p, route.positions, jump_m);
    add_route_points(p, route.positions, 0.04 * (b.x1 - b.x0));
    add_start_and_goal(p, route.positions);
    p.legend_extra.push_back({"route step", palette::k_blue, LegendKind::line});
    if (any_jump)
        p.legend_extra.push_back(
            {"step > " + fixed(jump_m, 1) + " m", palette::k_red, LegendKind::line});
    p.legend_extra.push_back({"start", palette::k_green, LegendKind::marker});
    p.legend_extra.push_back({"goal", palette::k_black, LegendKind::marker});
    p.legend = LegendPlace::below;
    return p;
}

}  // namespace

FigureSpec overlay_figure(const MapBase& base, const std::vector<PlannedRoute>& routes,
                          const std::vector<Vec2>& ideal, const std::string& title, double jump_m) {
    FigureSpec f;
    f.title = title;
    const int n = std::max<int>(1, int(routes.size()));
    f.columns = std::min(n, 3);
    const int rows = (n + f.columns - 1) / f.columns;
    const Bounds b = map_bounds(base);
    const double aspect = (b.y1 - b.y0) / std::max(b.x1 - b.x0, 1e-6);
    const double cell_w = f.columns == 1 ? 820 : 520;
    f.width = int(cell_w * f.columns + 40);
    f.height = int(rows * (cell_w * aspect + 150) + 60);
    for (const PlannedRoute& route : routes)
        f.panels.push_back(overlay_panel(base, b, route, ideal, jump_m));
    f.note =
        "Numbers: position of the point in the route (1 = start); a number is shown once per run "
        "of repeated frames.";
    if (!base.plan) f.note += " Pale dots: the tour, dark blue at frame 1 to yellow at the last.";
    return f;
}

namespace {

// Planned paths over the latent map: the colour names the planner (legend), the dash the pair
// (legend when there is more than one pair); start and goal dots in the path's colour.
template <typename Project>
void add_latent_paths(PanelSpec& p, const std::vector<LatentMapPath>& paths,
                      const Project& project) {
    const std::vector<std::vector<double>> dashes = {{}, {8, 4}, {2, 3}, {10, 3, 2, 3}, {4, 4}};
    std::vector<std::string> methods, pairs;
    auto index_of = [](std::vector<std::string>& names, const std::string& name) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (it != names.end()) return std::size_t(it - names.begin());
        names.push_back(name);
        return names.size() - 1;
    };
    std::vector<bool> named;
    for (const LatentMapPath& path : paths) {
        const std::size_t m = index_of(methods, path.method), q = index_of(pairs, path.pair);
        LineSpec s;
        s.points = project(path.path);
        s.color = palette::category(m);
        // Later planners draw thinner, so a path equal to an earlier one shows as a core in it.
        s.width = std::max(1.6, 4.2 - 0.8 * double(m));
        s.dash = dashes[q % dashes.size()];
        named.resize(methods.size(), false);
        if (!named[m]) {
            p.legend_extra.push_back({path.method, s.color, LegendKind::line});
            named[m] = true;
        }
        p.lines.push_back(s);
        if (s.points.empty()) continue;
        for (const Vec2& end : {s.points.front(), s.points.back()}) {
            ShapeSpec dot;
            dot.kind = ShapeKind::circle;
            dot.points = {end};
            dot.radius_px = 5;
            dot.fill = s.color;
            dot.stroke = palette::k_white;
            dot.stroke_width = 1;
            p.shapes.push_back(dot);
        }
    }
    if (pairs.size() > 1)
        for (std::size_t q = 0; q < pairs.size(); ++q)
            p.legend_extra.push_back({pairs[q], palette::k_ink, LegendKind::dashed,
                                      dashes[q % dashes.size()].empty()
                                          ? std::vector<double>{40, 1}
                                          : dashes[q % dashes.size()]});
}

// The plane a latent map is drawn in: two chosen dimensions, or the top two principal
// directions of the encoded frames.
struct LatentProjection {
    Eigen::MatrixXd basis;    // latent x 2
    Eigen::RowVectorXd mean;  // subtracted first (zero for chosen dimensions)
    std::string xlabel, ylabel;

    std::vector<Vec2> operator()(const MatrixRf& m) const {
        std::vector<Vec2> out;
        const Eigen::MatrixXd p = (m.cast<double>().rowwise() - mean) * basis;
        for (Eigen::Index i = 0; i < p.rows(); ++i) out.push_back({p(i, 0), p(i, 1)});
        return out;
    }
};

LatentProjection latent_projection(const LatentMapInput& in) {
    const int k = int(in.mu.cols());
    LatentProjection proj{Eigen::MatrixXd::Zero(k, 2), Eigen::RowVectorXd::Zero(k), "", ""};
    if (in.pca && k > 2) {
        const Eigen::MatrixXd x = in.mu.cast<double>();
        proj.mean = x.colwise().mean();
        const Eigen::MatrixXd centred = x.rowwise() - proj.mean;
        const Eigen::MatrixXd cov =
            centred.transpose() * centred / std::max<Eigen::Index>(1, x.rows() - 1);
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov);
        for (int j = 0; j < 2; ++j) {
            Eigen::VectorXd v = solver.eigenvectors().col(k - 1 - j);
            Eigen::Index arg;
            v.cwiseAbs().maxCoeff(&arg);
            if (v(arg) < 0) v = -v;  // fixed sign so the picture does not flip between runs
            proj.basis.col(j) = v;
        }
        const double total = solver.eigenvalues().sum();
        proj.xlabel = "PC 1 (" +
                      fixed(100 * solver.eigenvalues()(k - 1) / std::max(total, 1e-12), 0) +
                      "% of variance)";
        proj.ylabel = "PC 2 (" +
                      fixed(100 * solver.eigenvalues()(k - 2) / std::max(total, 1e-12), 0) +
                      "% of variance)";
    } else {
        const int a = std::clamp(in.dim_a, 0, k - 1), b = std::clamp(in.dim_b, 0, k - 1);
        proj.basis(a, 0) = 1;
        if (k > 1) proj.basis(b, 1) = 1;
        proj.xlabel = "μ" + subscript(a + 1);
        proj.ylabel = "μ" + subscript(b + 1);
    }
    return proj;
}

// The encoded frames coloured by room (one marker series per room, for the legend), or by
// frame number when the frames have no rooms.
void add_encoded_frames(PanelSpec& p, const std::vector<Vec2>& points, const LatentMapInput& in) {
    const bool rooms = in.rooms.size() == points.size() && !in.rooms.empty();
    if (rooms) {
        std::map<std::string, std::size_t> room_index;
        for (const auto& r : in.rooms)
            if (!room_index.count(r)) room_index.emplace(r, room_index.size());
        for (const auto& [name, index] : room_index) {
            LineSpec s;
            s.width = 0;
            s.marker_radius = 3;
            // Pale under planned paths, which use the same colours at full strength.
            s.color = in.paths.empty() ? palette::category(index)
                                       : lighten(palette::category(index), 0.55);
            s.legend = name.empty() ? "(no room)" : name;
            for (std::size_t i = 0; i < points.size(); ++i)
                if (in.rooms[i] == name) s.points.push_back(points[i]);
            p.lines.push_back(s);
        }
        return;
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        ShapeSpec dot;
        dot.kind = ShapeKind::circle;
        dot.points = {points[i]};
        dot.radius_px = 3;
        dot.fill = sequential(points.size() > 1 ? double(i) / (points.size() - 1) : 0.0);
        p.shapes_below.push_back(dot);
    }
    p.legend_extra.push_back({"frame 1", sequential(0), LegendKind::marker});
    p.legend_extra.push_back(
        {"frame " + std::to_string(points.size()), sequential(1), LegendKind::marker});
}

}  // namespace

FigureSpec latent_map_figure(const LatentMapInput& in) {
    LM_CHECK(in.mu.cols() >= 1 && in.mu.rows() >= 1, "latent map needs encoded frames");
    const LatentProjection project = latent_projection(in);
    const std::vector<Vec2> points = project(in.mu);
    FigureSpec f;
    f.width = 980;
    f.height = 760;
    f.title = "Latent map of the tour (encoder means)";
    PanelSpec p;
    p.x.label = project.xlabel;
    p.y.label = project.ylabel;
    p.x.grid = p.y.grid = true;
    LineSpec tour;
    tour.points = points;
    tour.color = {170, 170, 170, 255};
    tour.width = 0.8;
    p.lines.push_back(tour);
    add_encoded_frames(p, points, in);
    add_latent_paths(p, in.paths, project);
    p.legend = LegendPlace::outside_right;
    f.note =
        "Grey line: tour order." +
        std::string(in.paths.empty()
                        ? ""
                        : " Coloured lines: planned latent paths, one colour per planner and one "
                          "dash per start/goal pair (dots at start and goal).");
    f.panels = {p};
    return f;
}

}  // namespace lm

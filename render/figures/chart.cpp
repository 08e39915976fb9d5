#include "render/figures/chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/common/error.h"
#include "render/gl/canvas.h"
#include "render/gl/font.h"
#include "render/gl/svg_canvas.h"

namespace lm {

// ---- ticks -------------------------------------------------------------------------------

std::string format_tick(double v, double step) {
    if (std::abs(v) < step * 1e-6) v = 0;
    char buffer[64];
    const double a = std::abs(v);
    if (a != 0 && (a >= 1e6 || a < 1e-4)) {
        std::snprintf(buffer, sizeof buffer, "%.3g", v);
        return buffer;
    }
    int decimals = 0;
    if (step > 0) decimals = std::max(0, int(-std::floor(std::log10(step) + 1e-9)));
    // Steps like 2.5 need one more digit than their magnitude suggests.
    if (step > 0) {
        const double scaled = step * std::pow(10.0, decimals);
        if (std::abs(scaled - std::round(scaled)) > 1e-6) ++decimals;
    }
    std::snprintf(buffer, sizeof buffer, "%.*f", std::min(decimals, 10), v);
    return buffer;
}

namespace {
double nice_step(double raw) {
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * magnitude >= raw * (1 - 1e-9)) return m * magnitude;
    return 10 * magnitude;
}
// The next smaller step of the 1-2-5 sequence.
double smaller_step(double step) {
    const double magnitude = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    const double m = step / magnitude;
    return m > 4 ? 2 * magnitude : m > 1.5 ? magnitude : 0.5 * magnitude;
}
void widen_degenerate(double& lo, double& hi) {
    if (!(hi > lo)) {
        const double pad = lo == 0 ? 1.0 : std::abs(lo) * 0.1;
        lo -= pad;
        hi += pad;
    }
}
}  // namespace

Ticks nice_ticks(double lo, double hi, int target) {
    widen_degenerate(lo, hi);
    target = std::max(target, 2);
    Ticks t;
    // Largest 1-2-5 step that still gives at least two ticks inside [lo, hi].
    t.step = nice_step((hi - lo) / target);
    for (int attempt = 0; attempt < 8; ++attempt) {
        t.values.clear();
        const double first = std::ceil(lo / t.step - 1e-9) * t.step;
        for (int i = 0; i < 1000; ++i) {
            double v = first + i * t.step;
            if (v > hi + std::abs(hi - lo) * 1e-9) break;
            v = std::round(v / t.step) * t.step;  // no 0.30000000000000004
            if (std::abs(v) < t.step * 1e-9) v = 0;
            t.values.push_back(v);
        }
        if (t.values.size() >= 2) break;
        t.step = smaller_step(t.step);
    }
    for (double v : t.values) t.labels.push_back(format_tick(v, t.step));
    return t;
}

std::pair<double, double> nice_range(double lo, double hi, int target) {
    widen_degenerate(lo, hi);
    const double step = nice_step((hi - lo) / std::max(target, 2));
    return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step};
}

Ticks log_ticks(double lo, double hi, int target) {
    LM_CHECK(lo > 0 && hi > lo, "log_ticks needs 0 < lo < hi");
    Ticks t;
    const int d0 = int(std::floor(std::log10(lo) + 1e-9)),
              d1 = int(std::ceil(std::log10(hi) - 1e-9));
    const int decades = std::max(1, d1 - d0);
    std::vector<double> mantissas = {1};
    if (decades <= 1)
        mantissas = {1, 2, 5};
    else if (decades <= 2 && target >= 6)
        mantissas = {1, 3};
    const int stride = std::max(1, int(std::ceil(double(decades) / std::max(target, 2))));
    for (int d = d0; d <= d1; ++d) {
        if ((d - d0) % stride != 0) continue;
        for (double m : mantissas) {
            const double v = m * std::pow(10.0, d);
            if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.values.push_back(v);
        }
    }
    if (t.values.size() < 2) {  // a short range inside one decade: fall back to linear ticks
        Ticks linear = nice_ticks(lo, hi, target);
        return linear;
    }
    for (double v : t.values) {
        char buffer[32];
        if (v >= 1e-3 && v < 1e5)
            std::snprintf(buffer, sizeof buffer, "%g", v);
        else
            std::snprintf(buffer, sizeof buffer, "%.0e", v);
        t.labels.push_back(buffer);
    }
    return t;
}

// ---- histograms --------------------------------------------------------------------------

std::string normalization_label(Normalization n) {
    switch (n) {
        case Normalization::count:
            return "count";
        case Normalization::probability:
            return "probability";
        case Normalization::density:
            return "density";
    }
    return "count";
}

std::vector<double> shared_bin_edges(const std::vector<std::vector<double>>& sets, int bins) {
    LM_CHECK(bins >= 1, "at least one bin");
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& set : sets)
        for (double v : set)
            if (std::isfinite(v)) {
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
    if (!std::isfinite(lo)) {
        lo = 0;
        hi = 1;
    }
    if (!(hi > lo)) {
        lo -= 0.5;
        hi += 0.5;
    }
    std::vector<double> edges(bins + 1);
    for (int i = 0; i <= bins; ++i) edges[i] = lo + (hi - lo) * i / bins;
    edges.back() = hi;
    return edges;
}

std::vector<double> histogram(const std::vector<double>& values, const std::vector<double>& edges,
                              Normalization n) {
    LM_CHECK(edges.size() >= 2, "histogram needs two edges");
    const std::size_t bins = edges.size() - 1;
    std::vector<double> h(bins, 0.0);
    double counted = 0;
    for (double v : values) {
        if (!std::isfinite(v) || v < edges.front() || v > edges.back()) continue;
        std::size_t i =
            std::size_t(std::upper_bound(edges.begin(), edges.end(), v) - edges.begin());
        i = i == 0 ? 0 : std::min(i - 1, bins - 1);  // the last bin is closed on the right
        h[i] += 1;
        counted += 1;
    }
    if (n == Normalization::count || counted == 0) return h;
    for (std::size_t i = 0; i < bins; ++i) {
        h[i] /= counted;
        if (n == Normalization::density) h[i] /= (edges[i + 1] - edges[i]);
    }
    return h;
}

// ---- layout ------------------------------------------------------------------------------

namespace {

struct Extent {
    double lo = std::numeric_limits<double>::infinity(),
           hi = -std::numeric_limits<double>::infinity();
    void add(double v) {
        if (!std::isfinite(v)) return;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    bool empty() const { return !(hi >= lo); }
};

void data_extents(const PanelSpec& p, Extent& ex, Extent& ey) {
    auto add_point = [&](Vec2 v) {
        if (p.x.scale == AxisScale::log && v.x <= 0) return;
        if (p.y.scale == AxisScale::log && v.y <= 0) return;
        ex.add(v.x);
        ey.add(v.y);
    };
    for (const auto& l : p.lines)
        for (Vec2 v : l.points) add_point(v);
    for (const auto& b : p.bars)
        for (std::size_t i = 0; i < b.height.size(); ++i) {
            ex.add(b.left[i]);
            ex.add(b.right[i]);
            if (p.y.scale == AxisScale::linear) ey.add(0);
            if (p.y.scale == AxisScale::linear || b.height[i] > 0) ey.add(b.height[i]);
        }
    for (const auto& t : p.tiles) {
        ex.add(t.x0);
        ex.add(t.x1);
        ey.add(t.y0);
        ey.add(t.y1);
    }
    for (const auto* shapes : {&p.shapes_below, &p.shapes})
        for (const auto& s : *shapes)
            for (Vec2 v : s.points) {
                add_point(v);
                if (s.kind == ShapeKind::circle && s.radius_data > 0) {
                    add_point({v.x - s.radius_data, v.y - s.radius_data});
                    add_point({v.x + s.radius_data, v.y + s.radius_data});
                }
            }
    for (const auto& m : p.markers) (m.vertical ? ex : ey).add(m.value);
}

double text_width(const std::string& s, int size) {
    return Font::shared().measure(s, size).width;
}
double text_height(int size) {
    const Font& f = Font::shared();
    return f.ascent(size) + f.descent(size);
}

// Resolves limits for one axis from the data extent and the spec.
void resolve_limits(AxisSpec& a, Extent e, int target, bool pad) {
    if (a.include_zero && a.scale == AxisScale::linear) e.add(0);
    double lo = a.min.value_or(e.empty() ? (a.scale == AxisScale::log ? 1.0 : 0.0) : e.lo);
    double hi = a.max.value_or(e.empty() ? (a.scale == AxisScale::log ? 10.0 : 1.0) : e.hi);
    if (a.scale == AxisScale::log) {
        lo = std::max(lo, 1e-300);
        if (!(hi > lo)) hi = lo * 10;
        if (!a.min && a.nice_limits) lo = std::pow(10.0, std::floor(std::log10(lo) + 1e-9));
        if (!a.max && a.nice_limits) hi = std::pow(10.0, std::ceil(std::log10(hi) - 1e-9));
        if (!(hi > lo)) hi = lo * 10;
    } else {
        widen_degenerate(lo, hi);
        if (a.nice_limits && a.custom_ticks.empty()) {
            auto [nlo, nhi] =
                nice_range(lo, a.headroom && !a.max ? hi + (hi - lo) * 0.06 : hi, target);
            if (!a.min) lo = nlo;
            if (!a.max) hi = nhi;
        } else if (pad) {
            const double d = (hi - lo) * 0.04;
            if (!a.min) lo -= d;
            if (!a.max) hi += d;
        }
    }
    a.lo = lo;
    a.hi = hi;
}

Ticks make_ticks(const AxisSpec& a, int target) {
    if (!a.custom_ticks.empty()) {
        Ticks t;
        t.values = a.custom_ticks;
        t.labels = a.custom_labels;
        if (t.labels.size() != t.values.size()) {
            t.labels.clear();
            for (double v : t.values) t.labels.push_back(format_tick(v, 0.01));
        }
        return t;
    }
    Ticks t =
        a.scale == AxisScale::log ? log_ticks(a.lo, a.hi, target) : nice_ticks(a.lo, a.hi, target);
    return t;
}

// Keeps every k-th tick (smallest k) so that labels along an axis are at least `gap` apart.
// `extent(i)` gives the label's length along the axis and `position(i)` its centre.
template <class Extent, class Position>
Ticks thin_ticks(const Ticks& t, double gap, Extent extent, Position position) {
    for (std::size_t stride = 1; stride <= std::max<std::size_t>(1, t.values.size()); ++stride) {
        bool ok = true;
        for (std::size_t i = stride; i < t.values.size(); i += stride) {
            const double apart = std::abs(position(i) - position(i - stride));
            if (apart < extent(i) / 2 + extent(i - stride) / 2 + gap) {
                ok = false;
                break;
            }
        }
        if (!ok) continue;
        Ticks out;
        out.step = t.step * stride;
        for (std::size_t i = 0; i < t.values.size(); i += stride) {
            out.values.push_back(t.values[i]);
            out.labels.push_back(t.labels[i]);
        }
        return out;
    }
    Ticks out;
    out.step = t.step;
    if (!t.values.empty()) {
        out.values.push_back(t.values.front());
        out.labels.push_back(t.labels.front());
    }
    return out;
}

double map_axis(const AxisSpec& a, double v) {
    if (a.scale == AxisScale::log) {
        const double l = std::log10(std::max(v, 1e-300));
        return (l - std::log10(a.lo)) / (std::log10(a.hi) - std::log10(a.lo));
    }
    return (v - a.lo) / (a.hi - a.lo);
}

constexpr double k_tick_length = 4;
constexpr double k_tick_gap = 3;

}  // namespace

Vec2 to_pixels(const PanelSpec& p, Vec2 d) {
    double tx = map_axis(p.x, d.x), ty = map_axis(p.y, d.y);
    if (p.x.inverted) tx = 1 - tx;
    if (p.y.inverted) ty = 1 - ty;
    return {p.plot.x + tx * p.plot.w, p.plot.bottom() - ty * p.plot.h};
}

std::vector<LegendEntry> legend_entries(const PanelSpec& p) {
    std::vector<LegendEntry> out;
    for (const auto& b : p.bars)
        if (!b.legend.empty())
            out.push_back({b.legend, b.color,
                           b.style == BarStyle::filled ? LegendKind::box : LegendKind::line});
    for (const auto& l : p.lines)
        if (!l.legend.empty())
            out.push_back({l.legend, l.color,
                           !l.dash.empty() ? LegendKind::dashed
                           : l.width < 0.5 ? LegendKind::marker
                                           : LegendKind::line,
                           l.dash});
    for (const auto& m : p.markers)
        if (!m.legend.empty()) out.push_back({m.legend, m.color, LegendKind::dashed, m.dash});
    for (const auto& e : p.legend_extra) out.push_back(e);
    return out;
}

namespace {

RectF legend_size(const std::vector<LegendEntry>& entries, int size) {
    double w = 0;
    for (const auto& e : entries) w = std::max(w, text_width(e.label, size));
    const double row = std::round(text_height(size) + 4);
    return {0, 0, std::ceil(w + 38), std::ceil(entries.size() * row + 10)};
}

// All entries in one row (legends under a panel).
RectF legend_row_size(const std::vector<LegendEntry>& entries, int size) {
    double w = 8;
    for (const auto& e : entries) w += 28 + text_width(e.label, size) + 14;
    return {0, 0, std::ceil(w), std::ceil(text_height(size) + 12)};
}

int legend_clutter(const PanelSpec& p, const RectF& box) {
    int score = 0;
    for (const auto& l : p.lines) {
        for (std::size_t i = 0; i < l.points.size(); ++i) {
            if (box.contains(to_pixels(p, l.points[i]))) score += 2;
            if (i + 1 < l.points.size()) {
                const Vec2 a = to_pixels(p, l.points[i]), b = to_pixels(p, l.points[i + 1]);
                for (int k = 1; k < 4; ++k)
                    if (box.contains({a.x + (b.x - a.x) * k / 4, a.y + (b.y - a.y) * k / 4}))
                        ++score;
            }
        }
    }
    for (const auto& b : p.bars)
        for (std::size_t i = 0; i < b.height.size(); ++i) {
            const double base = p.y.scale == AxisScale::log ? p.y.lo : 0.0;
            const Vec2 a = to_pixels(p, {b.left[i], b.height[i]}),
                       c = to_pixels(p, {b.right[i], base});
            const RectF r{std::min(a.x, c.x), std::min(a.y, c.y), std::abs(c.x - a.x),
                          std::abs(c.y - a.y)};
            if (r.overlaps(box)) score += 3;
        }
    for (const auto& s : p.shapes)
        for (Vec2 v : s.points)
            if (box.contains(to_pixels(p, v))) ++score;
    for (const auto& t : p.tiles) {
        const Vec2 a = to_pixels(p, {t.x0, t.y0}), c = to_pixels(p, {t.x1, t.y1});
        const RectF r{std::min(a.x, c.x), std::min(a.y, c.y), std::abs(c.x - a.x),
                      std::abs(c.y - a.y)};
        if (r.overlaps(box)) score += 3;
    }
    return score;
}

// The plot rectangle inside the cell, with the axes' limits and ticks resolved: the y tick
// labels' width decides the plot width, which decides the x ticks, so it takes three passes.
RectF plot_area(const FigureSpec& fig, PanelSpec& p, const RectF& cell, const Extent& ex,
                const Extent& ey, double top, double bottom, double legend_right_w) {
    const double tick_h = text_height(fig.tick_size), label_h = text_height(fig.label_size);
    int target_x = 6, target_y = 6;
    RectF plot;
    for (int pass = 0; pass < 3; ++pass) {
        resolve_limits(p.x, ex, target_x, p.equal_aspect || !p.x.custom_ticks.empty());
        resolve_limits(p.y, ey, target_y, p.equal_aspect || !p.y.custom_ticks.empty());
        p.x.ticks = make_ticks(p.x, target_x);
        p.y.ticks = make_ticks(p.y, target_y);
        double ytick_w = 0;
        for (const auto& s : p.y.ticks.labels)
            ytick_w = std::max(ytick_w, text_width(s, fig.tick_size));
        double left = cell.x;
        if (p.y.visible)
            left += std::ceil((p.y.label.empty() ? 2 : label_h + 6) + ytick_w + k_tick_length +
                              k_tick_gap);
        double last_half = 6;
        if (p.x.visible && !p.x.ticks.labels.empty())
            last_half = std::max(6.0, text_width(p.x.ticks.labels.back(), fig.tick_size) / 2 + 2);
        const double right = cell.right() - std::ceil(last_half) - legend_right_w;
        plot = {std::round(left), std::round(top), std::round(std::max(10.0, right - left)),
                std::round(std::max(10.0, bottom - top))};
        const double xw = plot.w, yh = plot.h;
        double widest = 0;
        for (const auto& s : p.x.ticks.labels)
            widest = std::max(widest, text_width(s, fig.tick_size));
        target_x = std::clamp(int(xw / std::max(widest + 24, 60.0)), 2, 10);
        target_y = std::clamp(int(yh / std::max(tick_h * 3, 40.0)), 2, 10);
    }
    return plot;
}

// A fixed plot size (centred when asked), or equal aspect: one data unit as long on both axes.
RectF fit_plot(const PanelSpec& p, RectF plot, bool centre_fixed) {
    if (p.fixed_plot_w > 0 && p.fixed_plot_h > 0) {
        if (centre_fixed)
            plot.x = std::round(plot.x + std::max(0.0, (plot.w - p.fixed_plot_w) / 2));
        plot.w = p.fixed_plot_w;
        plot.h = p.fixed_plot_h;
    } else if (p.equal_aspect) {
        const double dx = std::abs(p.x.hi - p.x.lo), dy = std::abs(p.y.hi - p.y.lo);
        const double scale = std::min(plot.w / dx, plot.h / dy);
        const double w = std::round(dx * scale), h = std::round(dy * scale);
        plot = {std::round(plot.x + (plot.w - w) / 2), std::round(plot.y + (plot.h - h) / 2), w, h};
    }
    return plot;
}

// Tick labels thinned until they do not overlap, and the boxes of those kept.
void place_tick_labels(const FigureSpec& fig, PanelSpec& p) {
    const RectF& plot = p.plot;
    const double tick_h = text_height(fig.tick_size);
    if (p.x.visible) {
        p.x.ticks = thin_ticks(
            p.x.ticks, 8,
            [&](std::size_t i) { return text_width(p.x.ticks.labels[i], fig.tick_size); },
            [&](std::size_t i) {
                return to_pixels(p, {p.x.ticks.values[i], p.y.lo}).x;
            });
        for (std::size_t i = 0; i < p.x.ticks.values.size(); ++i) {
            const double x = to_pixels(p, {p.x.ticks.values[i], p.y.lo}).x;
            TextStyle s{fig.tick_size, palette::k_ink, HAlign::center, VAlign::top};
            p.tick_label_boxes.push_back(
                text_box(p.x.ticks.labels[i], {x, plot.bottom() + k_tick_length + k_tick_gap}, s));
        }
    }
    if (p.y.visible) {
        p.y.ticks = thin_ticks(
            p.y.ticks, 4, [&](std::size_t) { return tick_h; },
            [&](std::size_t i) {
                return to_pixels(p, {p.x.lo, p.y.ticks.values[i]}).y;
            });
        for (std::size_t i = 0; i < p.y.ticks.values.size(); ++i) {
            const double y = to_pixels(p, {p.x.lo, p.y.ticks.values[i]}).y;
            TextStyle s{fig.tick_size, palette::k_ink, HAlign::right, VAlign::middle};
            p.tick_label_boxes.push_back(
                text_box(p.y.ticks.labels[i], {plot.x - k_tick_length - k_tick_gap, y}, s));
        }
    }
}

// The title over the plot, the x label under the tick labels, the y label left of them.
void place_titles(const FigureSpec& fig, PanelSpec& p, const RectF& cell) {
    const RectF& plot = p.plot;
    const double tick_h = text_height(fig.tick_size);
    double ylabel_right = plot.x - k_tick_length - k_tick_gap;
    for (const auto& b : p.tick_label_boxes)
        if (b.right() <= plot.x) ylabel_right = std::min(ylabel_right, b.x);
    p.title_box = p.title.empty()
                      ? RectF{}
                      : text_box(p.title, {plot.x + plot.w / 2, cell.y + 2},
                                 {fig.label_size, palette::k_ink, HAlign::center, VAlign::top});
    p.xlabel_box = p.x.label.empty() || !p.x.visible
                       ? RectF{}
                       : text_box(p.x.label,
                                  {plot.x + plot.w / 2,
                                   plot.bottom() + k_tick_length + k_tick_gap + tick_h + 4},
                                  {fig.label_size, palette::k_ink, HAlign::center, VAlign::top});
    p.ylabel_box =
        p.y.label.empty() || !p.y.visible
            ? RectF{}
            : text_box(p.y.label, {ylabel_right - 6, plot.y + plot.h / 2},
                       {fig.label_size, palette::k_ink, HAlign::center, VAlign::bottom, true});
}

// Legend: below the panel, a fixed corner, or the inside corner with the least data under it.
void place_legend(const FigureSpec& fig, PanelSpec& p, const RectF& legend, bool has_entries) {
    const RectF& plot = p.plot;
    p.legend_box = {};
    if (!has_entries || p.legend == LegendPlace::none) return;
    if (p.legend == LegendPlace::outside_right) {
        p.legend_box = {std::round(plot.right() + 14), plot.y, legend.w, legend.h};
    } else if (p.legend == LegendPlace::below) {
        const double tick_h = text_height(fig.tick_size);
        const double y =
            (p.x.visible ? std::max(p.xlabel_box.bottom(),
                                    plot.bottom() + k_tick_length + k_tick_gap + tick_h)
                         : plot.bottom()) +
            6;
        p.legend_box = {std::round(plot.x + (plot.w - legend.w) / 2), std::round(y), legend.w,
                        legend.h};
    } else {
        const double inset = 8;
        auto corner = [&](LegendPlace place) {
            const bool right =
                place == LegendPlace::top_right || place == LegendPlace::bottom_right;
            const bool topc = place == LegendPlace::top_right || place == LegendPlace::top_left;
            return RectF{std::round(right ? plot.right() - inset - legend.w : plot.x + inset),
                         std::round(topc ? plot.y + inset : plot.bottom() - inset - legend.h),
                         legend.w, legend.h};
        };
        LegendPlace place = p.legend;
        if (place == LegendPlace::automatic) {
            int best = std::numeric_limits<int>::max();
            for (LegendPlace c : {LegendPlace::top_right, LegendPlace::top_left,
                                  LegendPlace::bottom_right, LegendPlace::bottom_left}) {
                const RectF r = corner(c);
                const int score = legend_clutter(p, {r.x - 6, r.y - 6, r.w + 12, r.h + 12});
                if (score < best) {
                    best = score;
                    place = c;
                }
            }
        }
        p.legend_box = corner(place);
    }
}

// Lays a panel out in its cell: the plot rectangle, its ticks, titles and legend.
void layout_panel(const FigureSpec& fig, PanelSpec& p, const RectF& cell, bool centre_fixed) {
    p.box = cell;
    p.tick_label_boxes.clear();
    Extent ex, ey;
    data_extents(p, ex, ey);
    p.y.headroom = !p.bars.empty();  // value labels and bar tops need air below the frame
    const double tick_h = text_height(fig.tick_size), label_h = text_height(fig.label_size);
    const auto entries = legend_entries(p);
    const bool legend_below = p.legend == LegendPlace::below && !entries.empty();
    const bool legend_right = p.legend == LegendPlace::outside_right && !entries.empty();
    const RectF legend = entries.empty() || p.legend == LegendPlace::none ? RectF{}
                         : legend_below ? legend_row_size(entries, fig.tick_size)
                                        : legend_size(entries, fig.tick_size);
    const double top = cell.y + (p.title.empty() ? 4 : std::ceil(label_h + 8));
    double bottom = cell.bottom();
    if (p.x.visible)
        bottom -=
            std::ceil(k_tick_length + k_tick_gap + tick_h + (p.x.label.empty() ? 2 : label_h + 6));
    if (legend_below) bottom -= legend.h + 6;
    const RectF plot =
        plot_area(fig, p, cell, ex, ey, top, bottom, legend_right ? legend.w + 14 : 0);
    p.plot = fit_plot(p, plot, centre_fixed);
    place_tick_labels(fig, p);
    place_titles(fig, p, cell);
    place_legend(fig, p, legend, !entries.empty());
}

}  // namespace

void layout_figure_impl(FigureSpec& spec, bool centre_fixed) {
    const int n = static_cast<int>(spec.panels.size());
    const int columns = spec.columns > 0 ? spec.columns : std::max(1, n);
    const int rows = std::max(1, (n + columns - 1) / columns);
    double top = spec.margin;
    if (!spec.title.empty()) top += std::ceil(text_height(spec.title_size) + 8);
    double bottom = spec.height - spec.margin;
    if (!spec.note.empty()) bottom -= std::ceil(text_height(spec.tick_size) + 6);
    const double width = spec.width - 2 * spec.margin;
    const double cell_w = (width - (columns - 1) * spec.gap) / columns;
    std::vector<double> weights = spec.row_weights;
    if (int(weights.size()) != rows) weights.assign(rows, 1.0);
    double total = 0;
    for (double w : weights) total += w;
    const double usable = bottom - top - (rows - 1) * spec.gap;
    double y = top;
    for (int r = 0; r < rows; ++r) {
        const double h = usable * weights[r] / total;
        for (int c = 0; c < columns; ++c) {
            const int i = r * columns + c;
            if (i >= n) break;
            const RectF cell{std::round(spec.margin + c * (cell_w + spec.gap)), std::round(y),
                             std::floor(cell_w), std::floor(h)};
            layout_panel(spec, spec.panels[i], cell, centre_fixed);
        }
        y += h + spec.gap;
    }
}

void layout_figure(FigureSpec& spec) {
    layout_figure_impl(spec, true);
}

void fit_figure(FigureSpec& spec) {
    spec.width = std::max(spec.width, 4000);
    spec.height = std::max(spec.height, 4000);
    layout_figure_impl(spec, false);
    const int n = static_cast<int>(spec.panels.size());
    const int columns = spec.columns > 0 ? spec.columns : std::max(1, n);
    const int rows = std::max(1, (n + columns - 1) / columns);
    double cell_w = 0, cell_h = 0;
    for (const auto& p : spec.panels) {
        double right = p.plot.right(), bottom = p.plot.bottom();
        for (const auto& b : p.tick_label_boxes) {
            right = std::max(right, b.right());
            bottom = std::max(bottom, b.bottom());
        }
        for (const RectF& b : {p.xlabel_box, p.legend_box, p.title_box}) {
            if (b.w <= 0) continue;
            right = std::max(right, b.right());
            bottom = std::max(bottom, b.bottom());
        }
        for (const auto& l : p.labels) {  // captions under tiles hang below the plot
            const Vec2 at = to_pixels(p, l.at);
            const RectF r = text_box(l.text, {at.x + l.offset_px.x, at.y + l.offset_px.y},
                                     {l.size, l.color, l.halign, l.valign, l.rotate90});
            right = std::max(right, r.right());
            bottom = std::max(bottom, r.bottom());
        }
        cell_w = std::max(cell_w, right - p.box.x + 6);
        cell_h = std::max(cell_h, bottom - p.box.y + 6);
    }
    double top = spec.margin;
    if (!spec.title.empty()) top += std::ceil(text_height(spec.title_size) + 8);
    double extra_bottom = spec.margin;
    if (!spec.note.empty()) extra_bottom += std::ceil(text_height(spec.tick_size) + 6);
    double title_w =
        spec.title.empty() ? 0 : text_width(spec.title, spec.title_size) + 2 * spec.margin;
    double note_w = spec.note.empty() ? 0 : text_width(spec.note, spec.tick_size) + 2 * spec.margin;
    spec.width = int(std::ceil(std::max(
        {2 * spec.margin + columns * cell_w + (columns - 1) * spec.gap, title_w, note_w})));
    spec.height = int(std::ceil(top + rows * cell_h + (rows - 1) * spec.gap + extra_bottom));
    spec.row_weights.clear();
    layout_figure(spec);
}

// ---- drawing -----------------------------------------------------------------------------

namespace {

void draw_shape(DrawTarget& canvas, const PanelSpec& p, const ShapeSpec& s) {
    std::vector<Vec2> px;
    for (Vec2 v : s.points) px.push_back(to_pixels(p, v));
    const StrokeStyle stroke{s.stroke, s.stroke_width, s.dash};
    switch (s.kind) {
        case ShapeKind::rect: {
            if (px.size() < 2) return;
            const RectF r{std::min(px[0].x, px[1].x), std::min(px[0].y, px[1].y),
                          std::abs(px[1].x - px[0].x), std::abs(px[1].y - px[0].y)};
            if (s.fill.a) canvas.fill_rect(r, s.fill);
            if (s.stroke.a) canvas.stroke_rect(r, stroke);
            break;
        }
        case ShapeKind::circle: {
            if (px.empty()) return;
            double r = s.radius_px;
            if (s.radius_data > 0)
                r = std::abs(to_pixels(p, {s.points[0].x + s.radius_data, s.points[0].y}).x -
                             px[0].x);
            if (s.fill.a) canvas.fill_circle(px[0], r, s.fill);
            if (s.stroke.a) canvas.stroke_circle(px[0], r, stroke);
            break;
        }
        case ShapeKind::polygon:
            if (s.fill.a) canvas.fill_polygon(px, s.fill);
            if (s.stroke.a) canvas.polyline(px, stroke, true);
            break;
        case ShapeKind::polyline:
            canvas.polyline(px, stroke);
            break;
        case ShapeKind::arrow:
            if (px.size() >= 2)
                canvas.arrow(px[0], px[1], stroke, std::max(7.0, s.stroke_width * 4));
            break;
    }
}

void draw_legend(DrawTarget& canvas, const FigureSpec& fig, const PanelSpec& p) {
    const auto entries = legend_entries(p);
    if (entries.empty() || p.legend_box.w <= 0) return;
    const RectF& b = p.legend_box;
    canvas.fill_rect(b, with_alpha(palette::k_white, 0.92));
    canvas.stroke_rect({b.x + 0.5, b.y + 0.5, b.w - 1, b.h - 1}, {{200, 200, 200, 255}, 1});
    const double row = std::round(text_height(fig.tick_size) + 4);
    const bool in_row = p.legend == LegendPlace::below;
    double x = b.x + 8;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const auto& e = entries[i];
        const double cy = in_row ? b.y + b.h / 2 : b.y + 5 + row * (i + 0.5);
        const double x0 = in_row ? x : b.x + 8, x1 = x0 + 20;
        switch (e.kind) {
            case LegendKind::box:
                canvas.fill_rect({x0, std::round(cy - 5), 20, 10}, e.color);
                break;
            case LegendKind::line:
                canvas.line({x0, cy}, {x1, cy}, {e.color, 2.2});
                break;
            case LegendKind::dashed:
                canvas.line({x0, cy}, {x1, cy},
                            {e.color, 2.0, e.dash.empty() ? std::vector<double>{5, 3} : e.dash});
                break;
            case LegendKind::marker:
                canvas.fill_circle({(x0 + x1) / 2, cy}, 4, e.color);
                break;
        }
        canvas.text(e.label, {x1 + 6, cy},
                    {fig.tick_size, palette::k_ink, HAlign::left, VAlign::middle});
        x = x1 + 6 + text_width(e.label, fig.tick_size) + 14;
    }
}

void draw_grid(DrawTarget& canvas, const PanelSpec& p) {
    const RectF& plot = p.plot;
    const StrokeStyle grid{palette::k_grid, 1};
    if (p.x.grid)
        for (double v : p.x.ticks.values) {
            const double x = std::floor(to_pixels(p, {v, p.y.lo}).x) + 0.5;
            canvas.line({x, plot.y}, {x, plot.bottom()}, grid);
        }
    if (p.y.grid)
        for (double v : p.y.ticks.values) {
            const double y = std::floor(to_pixels(p, {p.x.lo, v}).y) + 0.5;
            canvas.line({plot.x, y}, {plot.right(), y}, grid);
        }
}

void draw_tiles(DrawTarget& canvas, const PanelSpec& p) {
    for (const auto& t : p.tiles) {
        const Vec2 a = to_pixels(p, {t.x0, t.y0}), c = to_pixels(p, {t.x1, t.y1});
        const RectF r{std::round(std::min(a.x, c.x)), std::round(std::min(a.y, c.y)),
                      std::round(std::abs(c.x - a.x)), std::round(std::abs(c.y - a.y))};
        canvas.image(r, t.image, t.filter);
        if (t.border.a && t.border_width > 0) {  // outside the tile, so its content stays visible
            const double h = t.border_width / 2;
            canvas.stroke_rect({r.x - h, r.y - h, r.w + 2 * h, r.h + 2 * h},
                               {t.border, t.border_width});
        }
    }
}

void draw_filled_bars(DrawTarget& canvas, const PanelSpec& p, const BarSpec& b, double base) {
    for (std::size_t i = 0; i < b.height.size(); ++i) {
        if (p.y.scale == AxisScale::log && b.height[i] <= 0) continue;
        const Vec2 a = to_pixels(p, {b.left[i], b.height[i]}), c = to_pixels(p, {b.right[i], base});
        // Half a pixel off each side leaves a hairline between adjacent bins.
        const double x0 = std::min(a.x, c.x) + 0.5, w = std::max(1.0, std::abs(c.x - a.x) - 1);
        canvas.fill_rect({x0, std::min(a.y, c.y), w, std::abs(c.y - a.y)},
                         with_alpha(b.color, b.alpha));
    }
}

// A step outline: up the left edge, along the top, down between bins (over a pale fill when
// the bars are translucent).
void draw_outline_bars(DrawTarget& canvas, const PanelSpec& p, const BarSpec& b, double base) {
    std::vector<Vec2> pts;
    for (std::size_t i = 0; i < b.height.size(); ++i) {
        const double h = p.y.scale == AxisScale::log && b.height[i] <= 0 ? base : b.height[i];
        if (i == 0 || b.left[i] != b.right[i - 1]) {
            if (!pts.empty()) pts.push_back(to_pixels(p, {b.right[i - 1], base}));
            pts.push_back(to_pixels(p, {b.left[i], base}));
        }
        pts.push_back(to_pixels(p, {b.left[i], h}));
        pts.push_back(to_pixels(p, {b.right[i], h}));
    }
    if (!b.height.empty()) pts.push_back(to_pixels(p, {b.right.back(), base}));
    if (b.alpha < 1) {
        for (std::size_t i = 0; i < b.height.size(); ++i) {
            const Vec2 a = to_pixels(p, {b.left[i], b.height[i]}),
                       c = to_pixels(p, {b.right[i], base});
            canvas.fill_rect(
                {std::min(a.x, c.x), std::min(a.y, c.y), std::abs(c.x - a.x), std::abs(c.y - a.y)},
                with_alpha(b.color, b.alpha));
        }
    }
    canvas.polyline(pts, {b.color, 2.0});
}

void draw_bars(DrawTarget& canvas, const PanelSpec& p) {
    const double base = p.y.scale == AxisScale::log ? p.y.lo : 0.0;
    for (const auto& b : p.bars) {
        if (b.style == BarStyle::filled)
            draw_filled_bars(canvas, p, b, base);
        else
            draw_outline_bars(canvas, p, b, base);
    }
}

void draw_lines(DrawTarget& canvas, const PanelSpec& p) {
    for (const auto& l : p.lines) {
        std::vector<Vec2> px;
        for (Vec2 v : l.points) {
            if ((p.x.scale == AxisScale::log && v.x <= 0) ||
                (p.y.scale == AxisScale::log && v.y <= 0))
                continue;
            px.push_back(to_pixels(p, v));
        }
        if (l.width > 0) canvas.polyline(px, {l.color, l.width, l.dash});
        if (l.marker_radius > 0)
            for (Vec2 v : px) canvas.fill_circle(v, l.marker_radius, l.color);
    }
}

void draw_markers(DrawTarget& canvas, const PanelSpec& p) {
    const RectF& plot = p.plot;
    for (const auto& m : p.markers) {
        if (m.vertical) {
            const double x = to_pixels(p, {m.value, p.y.lo}).x;
            canvas.line({x, plot.y}, {x, plot.bottom()}, {m.color, m.width, m.dash});
        } else {
            const double y = to_pixels(p, {p.x.lo, m.value}).y;
            canvas.line({plot.x, y}, {plot.right(), y}, {m.color, m.width, m.dash});
        }
    }
}

// Bar value labels and free labels, drawn outside the clip.
void draw_labels(DrawTarget& canvas, const FigureSpec& fig, const PanelSpec& p) {
    for (const auto& b : p.bars)
        for (std::size_t i = 0; i < b.value_labels.size() && i < b.height.size(); ++i) {
            const Vec2 top = to_pixels(p, {(b.left[i] + b.right[i]) / 2, b.height[i]});
            canvas.text(b.value_labels[i], {top.x, top.y - 3},
                        {fig.tick_size - 1, palette::k_muted, HAlign::center, VAlign::bottom});
        }
    for (const auto& l : p.labels) {
        const Vec2 at = to_pixels(p, l.at);
        const Vec2 pos{at.x + l.offset_px.x, at.y + l.offset_px.y};
        const TextStyle style{l.size, l.color, l.halign, l.valign, l.rotate90};
        if (l.background.a) {
            const RectF r = text_box(l.text, pos, style);
            canvas.fill_rect({r.x - 3, r.y - 1, r.w + 6, r.h + 2}, l.background);
        }
        canvas.text(l.text, pos, style);
    }
}

// Axes: thin dark lines on the left and bottom, outward ticks with their labels.
void draw_axes(DrawTarget& canvas, const FigureSpec& fig, const PanelSpec& p) {
    const RectF& plot = p.plot;
    const StrokeStyle axis{palette::k_ink, 1};
    const double ax = std::floor(plot.x) - 0.5, ay = std::floor(plot.bottom()) + 0.5;
    if (p.frame && p.x.visible) canvas.line({ax - 0.5, ay}, {plot.right(), ay}, axis);
    if (p.frame && p.y.visible) canvas.line({ax, plot.y}, {ax, ay + 0.5}, axis);
    const TextStyle tick_style{fig.tick_size, palette::k_ink, HAlign::center, VAlign::top};
    if (p.x.visible)
        for (std::size_t i = 0; i < p.x.ticks.values.size(); ++i) {
            const double x = std::floor(to_pixels(p, {p.x.ticks.values[i], p.y.lo}).x) + 0.5;
            canvas.line({x, ay}, {x, ay + k_tick_length}, axis);
            canvas.text(p.x.ticks.labels[i], {x, plot.bottom() + k_tick_length + k_tick_gap},
                        tick_style);
        }
    if (p.y.visible)
        for (std::size_t i = 0; i < p.y.ticks.values.size(); ++i) {
            const double y = std::floor(to_pixels(p, {p.x.lo, p.y.ticks.values[i]}).y) + 0.5;
            canvas.line({ax - k_tick_length, y}, {ax, y}, axis);
            canvas.text(p.y.ticks.labels[i], {plot.x - k_tick_length - k_tick_gap, y},
                        {fig.tick_size, palette::k_ink, HAlign::right, VAlign::middle});
        }
}

// The panel title and the axis labels, in the boxes layout_panel placed.
void draw_titles(DrawTarget& canvas, const FigureSpec& fig, const PanelSpec& p) {
    if (!p.title.empty())
        canvas.text(p.title, {p.plot.x + p.plot.w / 2, p.box.y + 2},
                    {fig.label_size, palette::k_ink, HAlign::center, VAlign::top});
    if (p.xlabel_box.w > 0)
        canvas.text(p.x.label, {p.xlabel_box.x + p.xlabel_box.w / 2, p.xlabel_box.y},
                    {fig.label_size, palette::k_ink, HAlign::center, VAlign::top});
    if (p.ylabel_box.w > 0)
        canvas.text(p.y.label, {p.ylabel_box.right(), p.ylabel_box.y + p.ylabel_box.h / 2},
                    {fig.label_size, palette::k_ink, HAlign::center, VAlign::bottom, true});
}

// Back to front: background, grid, data (clipped to the plot), labels, axes, titles, legend.
void draw_panel(DrawTarget& canvas, const FigureSpec& fig, const PanelSpec& p) {
    if (p.plot_background.a) canvas.fill_rect(p.plot, p.plot_background);
    draw_grid(canvas, p);
    if (p.clip) canvas.push_clip(p.plot);
    draw_tiles(canvas, p);
    for (const auto& s : p.shapes_below) draw_shape(canvas, p, s);
    draw_bars(canvas, p);
    draw_lines(canvas, p);
    draw_markers(canvas, p);
    for (const auto& s : p.shapes) draw_shape(canvas, p, s);
    if (p.clip) canvas.pop_clip();
    draw_labels(canvas, fig, p);
    draw_axes(canvas, fig, p);
    draw_titles(canvas, fig, p);
    draw_legend(canvas, fig, p);
}

}  // namespace

void draw_figure(DrawTarget& canvas, const FigureSpec& spec) {
    if (!spec.title.empty())
        canvas.text(spec.title, {spec.width / 2.0, spec.margin},
                    {spec.title_size, palette::k_ink, HAlign::center, VAlign::top});
    for (const auto& p : spec.panels) draw_panel(canvas, spec, p);
    if (!spec.note.empty())
        canvas.text(spec.note, {spec.margin, spec.height - spec.margin},
                    {spec.tick_size, palette::k_muted, HAlign::left, VAlign::bottom});
}

Image8 render_figure(FigureSpec spec) {
    layout_figure(spec);
    Canvas canvas(spec.width, spec.height);
    draw_figure(canvas, spec);
    return canvas.finish();
}

std::string render_figure_svg(FigureSpec spec, const std::string& title,
                              const std::map<std::string, std::string>& metadata) {
    layout_figure(spec);
    SvgCanvas canvas(spec.width, spec.height);
    draw_figure(canvas, spec);
    return canvas.finish(title, metadata);
}

}  // namespace lm

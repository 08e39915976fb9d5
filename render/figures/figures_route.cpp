// Builders for route figures: tile strips, distance histograms, convergence, benchmark.
#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "render/figures/figures.h"
#include "render/figures/figures_common.h"

namespace lm {

// ---- strips --------------------------------------------------------------------------------

FigureSpec route_strip_figure(const std::string& title, const std::vector<TileBlock>& blocks,
                              int columns, int scale) {
    FigureSpec f;
    f.title = title;
    f.columns = 1;
    bool any_marked = false;
    for (const auto& b : blocks) {
        if (b.tiles.empty()) continue;
        const int w = b.tiles[0].width * scale, h = b.tiles[0].height * scale;
        TileGridLayout g;
        g.tile_w = w;
        g.tile_h = h;
        g.pad = 6;
        g.caption = b.captions.empty() ? 0 : 16;
        PanelSpec p = tile_grid_panel(b.tiles, columns, g);
        p.title = b.title;
        const double cell_w = w + g.pad, cell_h = h + g.pad + g.caption;
        for (std::size_t i = 0; i < b.tiles.size(); ++i) {
            const int r = int(i) / columns, c = int(i) % columns;
            const bool marked = i < b.marked.size() && b.marked[i];
            if (marked) {
                any_marked = true;
                p.tiles[i].border = palette::k_orange;
                p.tiles[i].border_width = 4;
            }
            if (i < b.captions.size() && !b.captions[i].empty()) {
                LabelSpec l;
                l.text = b.captions[i];
                l.at = {c * cell_w + w / 2.0, r * cell_h + h + 2.0};
                l.valign = VAlign::top;
                l.size = 11;
                l.color = marked ? Rgba{170, 95, 0, 255} : palette::k_ink;
                p.labels.push_back(l);
            }
        }
        f.panels.push_back(std::move(p));
    }
    if (any_marked)
        f.note = "Orange frame: the same real frame as the step before (the route does not move).";
    fit_figure(f);
    return f;
}

TileBlock route_frames_block(const std::string& title, const MatrixRf& frames,
                             const std::vector<int>& route, const TileShape& shape) {
    TileBlock b;
    b.title = title;
    for (std::size_t i = 0; i < route.size(); ++i) {
        const int frame = route[i];
        LM_CHECK(frame >= 1 && frame <= frames.rows(), "route frame out of range");
        b.tiles.push_back(tile_from_row(frames.row(frame - 1).data(), shape));
        // Appended, not "#" + to_string: GCC 12 warns falsely (-Wrestrict) on that operator+.
        std::string caption = "#";
        caption += std::to_string(frame);
        b.captions.push_back(std::move(caption));
        b.marked.push_back(i > 0 && route[i - 1] == frame);
    }
    return b;
}

TileBlock decoded_block(const std::string& title, const MatrixRf& decoded, const TileShape& shape) {
    TileBlock b;
    b.title = title;
    for (int i = 0; i < decoded.rows(); ++i) {
        b.tiles.push_back(tile_from_row(decoded.row(i).data(), shape));
        b.captions.push_back(std::to_string(i + 1));
    }
    return b;
}

// ---- histograms ----------------------------------------------------------------------------

namespace {

int bins_for(std::size_t n) {
    return std::clamp(int(std::ceil(std::sqrt(double(std::max<std::size_t>(n, 1))) * 1.5)), 6, 30);
}

BarSpec histogram_bars(const std::vector<double>& values, const std::vector<double>& edges,
                       Normalization n, Rgba color, BarStyle style, double alpha,
                       const std::string& legend) {
    BarSpec b;
    const std::vector<double> h = histogram(values, edges, n);
    for (std::size_t i = 0; i < h.size(); ++i) {
        b.left.push_back(edges[i]);
        b.right.push_back(edges[i + 1]);
        b.height.push_back(h[i]);
    }
    b.color = color;
    b.style = style;
    b.alpha = alpha;
    b.legend = legend;
    return b;
}

double max_height(const std::vector<BarSpec>& bars) {
    double m = 0;
    for (const auto& b : bars)
        for (double h : b.height) m = std::max(m, h);
    return m;
}

}  // namespace

FigureSpec distdiff_figure(const std::vector<double>& image, const std::vector<double>& latent,
                           const std::string& title) {
    FigureSpec f;
    f.width = 1100;
    f.height = 440;
    f.title = title;
    const std::pair<const std::vector<double>*, std::string> sets[] = {{&image, "image space"},
                                                                       {&latent, "latent space"}};
    for (const auto& [values, name] : sets) {
        PanelSpec p;
        p.title = name;
        p.x.label = "neighbour distance − distance to a random frame";
        p.y.label = normalization_label(Normalization::count);
        p.y.grid = true;
        p.y.include_zero = true;
        const auto edges = shared_bin_edges({*values, {0.0}}, bins_for(values->size()));
        p.bars.push_back(histogram_bars(*values, edges, Normalization::count, palette::k_blue,
                                        BarStyle::filled, 0.85, ""));
        MarkerSpec zero;
        zero.value = 0;
        zero.legend = "zero";
        p.markers.push_back(zero);
        f.panels.push_back(p);
    }
    return f;
}

FigureSpec neighbours_image_figure(const std::vector<double>& route,
                                   const std::vector<double>& ideal, const std::string& title,
                                   Normalization normalization) {
    FigureSpec f;
    f.width = 760;
    f.height = 480;
    f.title = title;
    PanelSpec p;
    p.x.label = "distance between neighbouring images (Euclidean)";
    p.y.label = normalization_label(normalization);
    p.y.grid = true;
    p.y.include_zero = true;
    const auto edges =
        shared_bin_edges({route, ideal}, bins_for(std::max(route.size(), ideal.size())));
    p.bars.push_back(histogram_bars(route, edges, normalization, palette::k_blue, BarStyle::step,
                                    0.3, "route (planned)"));
    p.bars.push_back(histogram_bars(ideal, edges, normalization, palette::k_red, BarStyle::step,
                                    0.3, "ideal route"));
    f.panels = {p};
    return f;
}

FigureSpec neighbours_latent_figure(const std::vector<double>& route,
                                    const std::vector<double>& ideal, const std::string& title,
                                    Normalization normalization) {
    FigureSpec f;
    f.width = 1100;
    f.height = 440;
    f.title = title;
    const auto edges =
        shared_bin_edges({route, ideal}, bins_for(std::max(route.size(), ideal.size())));
    PanelSpec left, right;
    left.title = "planned path";
    right.title = "ideal path (encoder means)";
    left.bars.push_back(
        histogram_bars(route, edges, normalization, palette::k_blue, BarStyle::filled, 0.85, ""));
    right.bars.push_back(
        histogram_bars(ideal, edges, normalization, palette::k_red, BarStyle::filled, 0.85, ""));
    const double top = std::max(max_height(left.bars), max_height(right.bars));
    for (PanelSpec* p : {&left, &right}) {
        p->x.label = "distance between neighbouring latent points";
        p->y.label = normalization_label(normalization);
        p->y.grid = true;
        p->y.include_zero = true;
        p->y.max = nice_range(0, top > 0 ? top : 1, 5).second;  // shared y range for comparison
        p->x.min = edges.front();
        p->x.max = edges.back();
    }
    f.panels = {left, right};
    return f;
}

// ---- convergence and benchmark ---------------------------------------------------------------

FigureSpec convergence_figure(const std::vector<ConvergenceSeries>& series,
                              const std::string& title) {
    FigureSpec f;
    f.width = 1100;
    f.height = 440;
    f.title = title;
    PanelSpec length, energy;
    length.title = "decoded path length";
    energy.title = "curve energy";
    length.y.label = "length (image space)";
    energy.y.label = "energy Σ‖g(zₙ₊₁) − g(zₙ)‖²";
    for (std::size_t i = 0; i < series.size(); ++i) {
        const auto& s = series[i];
        LineSpec a, b;
        a.legend = b.legend = s.method;
        a.color = b.color = palette::category(i);
        for (std::size_t k = 0; k < s.length.size(); ++k)
            a.points.push_back({double(k + 1), s.length[k]});
        for (std::size_t k = 0; k < s.energy.size(); ++k)
            b.points.push_back({double(k + 1), s.energy[k]});
        if (s.length.size() < 30) a.marker_radius = b.marker_radius = 2.5;
        if (!a.points.empty()) length.lines.push_back(a);
        if (!b.points.empty()) energy.lines.push_back(b);
    }
    for (PanelSpec* p : {&length, &energy}) {
        p->x.label = "sweep";
        p->y.grid = true;
    }
    f.panels = {length, energy};
    return f;
}

namespace {

// One bar per planner at offset `at` (of width 0.22) in a group of three.
void add_bar(BarSpec& bar, double x, double at, double value) {
    bar.left.push_back(x + at - 0.11);
    bar.right.push_back(x + at + 0.11);
    bar.height.push_back(value);
    bar.value_labels.push_back(fixed(value, 2));
}

}  // namespace

namespace {

// Success, SPL and SPL over the shortcut pairs, three bars per row, on a 0..1 axis.
PanelSpec quality_panel(const std::vector<BenchmarkRow>& rows, const std::string& title) {
    PanelSpec rates;
    rates.title = title;
    BarSpec success, spl, spl_shortcut;
    success.legend = "success (followable)";
    success.color = palette::k_blue;
    spl.legend = "SPL";
    spl.color = palette::k_orange;
    spl_shortcut.legend = "SPL, shortcut pairs";
    spl_shortcut.color = palette::k_purple;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto& r = rows[i];
        const double x = double(i);
        if (r.has_followable) add_bar(success, x, -0.25, r.followable_rate);
        if (r.spl) add_bar(spl, x, 0, *r.spl);
        if (r.spl_shortcut) add_bar(spl_shortcut, x, 0.25, *r.spl_shortcut);
        rates.x.custom_ticks.push_back(x);
        rates.x.custom_labels.push_back(r.method);
    }
    for (BarSpec* bar : {&success, &spl, &spl_shortcut})
        if (!bar->height.empty()) rates.bars.push_back(*bar);
    rates.y.min = 0;
    rates.y.max = 1.15;
    rates.y.custom_ticks = {0, 0.2, 0.4, 0.6, 0.8, 1.0};
    rates.y.custom_labels = {"0", "0.2", "0.4", "0.6", "0.8", "1"};
    rates.y.label = "fraction of pairs";
    rates.y.grid = true;
    rates.legend = LegendPlace::below;
    rates.x.min = -0.6;
    rates.x.max = rows.empty() ? 0.6 : rows.size() - 0.4;
    rates.x.nice_limits = false;
    return rates;
}

}  // namespace

FigureSpec benchmark_figure(const std::vector<BenchmarkRow>& rows) {
    FigureSpec f;
    f.width = 1200;
    f.height = 460;
    f.title = "Planners over random start/goal pairs";
    PanelSpec rates = quality_panel(rows, "success and SPL"), speed;
    speed.title = "planning time";
    BarSpec ms;
    ms.color = palette::k_green;
    bool any_followable = false;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto& r = rows[i];
        any_followable = any_followable || r.has_followable;
        ms.left.push_back(double(i) - 0.3);
        ms.right.push_back(double(i) + 0.3);
        ms.height.push_back(r.ms_per_plan);
        ms.value_labels.push_back(fixed(r.ms_per_plan, r.ms_per_plan < 1    ? 2
                                                       : r.ms_per_plan < 10 ? 1
                                                                            : 0));
        speed.x.custom_ticks.push_back(double(i));
        speed.x.custom_labels.push_back(r.method);
    }
    speed.bars.push_back(ms);
    speed.y.label = "ms per plan";
    speed.y.include_zero = true;
    speed.y.grid = true;
    speed.x.min = -0.6;
    speed.x.max = rows.empty() ? 0.6 : rows.size() - 0.4;
    speed.x.nice_limits = false;
    if (!any_followable) f.note = "No poses in this run: success and SPL are not measured.";
    f.panels = {rates, speed};
    return f;
}

FigureSpec ablation_figure(const std::vector<AblationPanel>& panels) {
    FigureSpec f;
    f.width = 600 * int(std::max<std::size_t>(1, panels.size()));
    f.height = 460;
    f.title = "Ablation: what each part adds to the map";
    for (const auto& panel : panels) f.panels.push_back(quality_panel(panel.rows, panel.house));
    return f;
}

}  // namespace lm

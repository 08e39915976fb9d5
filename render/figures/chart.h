// The chart kit, data first: a FigureSpec (panels with axes, polylines, bars, tiles, shapes,
// labels, legends) is plain data; layout_figure() turns it into pixel boxes and ticks using
// only font metrics (tests check it without GL); draw_figure() draws it through the DrawTarget
// primitives, onto the GL Canvas (render_figure, a PNG's pixels) or the SvgCanvas
// (render_figure_svg, a vector document): one drawing path, two backends.
// Tick choice (1-2-5 steps, log decades), tick-label fitting and histogram binning live here.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/common/image.h"
#include "render/gl/draw_target.h"
#include "render/gl/geometry.h"

namespace lm {

// ---- ticks -------------------------------------------------------------------------------
struct Ticks {
    std::vector<double> values;
    std::vector<std::string> labels;
    double step = 0;  // linear scales
};

// "Nice" linear ticks: step from {1,2,5}×10^k, about `target` of them covering [lo, hi].
// ensures: values ascending, within [lo, hi] (plus 1e-9 relative slack), at least 2 when lo < hi.
Ticks nice_ticks(double lo, double hi, int target);
// Decades (and 2, 5 subdivisions when the range is short) for a log axis. requires: 0 < lo < hi.
Ticks log_ticks(double lo, double hi, int target);
// Shortest decimal label for v at the given step ("0.25", "1e+04", "-3").
std::string format_tick(double v, double step);
// Range widened to the enclosing ticks ("nice" limits).
std::pair<double, double> nice_range(double lo, double hi, int target);

// ---- histograms --------------------------------------------------------------------------
enum class Normalization { count, probability, density };
std::string normalization_label(Normalization n);  // "count", "probability", "density"

// `bins` equal-width edges spanning every value of every set (so overlays share bins).
// ensures: bins+1 ascending edges; a single repeated value gets a unit-wide range around it.
std::vector<double> shared_bin_edges(const std::vector<std::vector<double>>& sets, int bins);
// Heights per bin; values outside [edges.front(), edges.back()] are ignored; the last bin is
// closed on the right. probability sums to 1; density integrates to 1.
std::vector<double> histogram(const std::vector<double>& values, const std::vector<double>& edges,
                              Normalization n);

// ---- figure spec -------------------------------------------------------------------------
enum class AxisScale { linear, log };

struct AxisSpec {
    std::string label;
    AxisScale scale = AxisScale::linear;
    std::optional<double> min, max;    // fixed limits; else from the data
    bool nice_limits = true;           // widen automatic limits to ticks
    bool include_zero = false;         // automatic limits include 0 (bar charts)
    bool visible = true;               // ticks, labels and the axis line
    bool grid = false;                 // light grid lines at the ticks
    bool inverted = false;             // values grow downwards (image rows) / leftwards
    std::vector<double> custom_ticks;  // fixed tick positions (labels below, thinned to fit)
    std::vector<std::string> custom_labels;
    bool headroom = false;  // set by layout for bar panels: a little space above the data
    // Results of layout:
    double lo = 0, hi = 1;
    Ticks ticks;
};

struct LineSpec {
    std::vector<Vec2> points;  // data coordinates
    Rgba color = palette::k_blue;
    double width = 1.6;
    std::vector<double> dash;  // pixels
    double marker_radius = 0;  // > 0 draws a dot at each point
    std::string legend;
};

enum class BarStyle { filled, step };
struct BarSpec {
    std::vector<double> left, right, height;  // one bar per index (data coordinates)
    Rgba color = palette::k_blue;
    BarStyle style = BarStyle::filled;
    double alpha = 1.0;  // fill opacity
    std::string legend;
    std::vector<std::string> value_labels;  // optional text above each bar
};

struct MarkerSpec {  // vertical or horizontal reference line
    bool vertical = true;
    double value = 0;
    Rgba color = palette::k_ink;
    double width = 1.2;
    std::vector<double> dash{5, 4};
    std::string legend;
};

struct TileSpec {
    Image8 image;
    double x0 = 0, y0 = 0, x1 = 1, y1 = 1;  // data rectangle (any corner order)
    Filter filter = Filter::linear;
    Rgba border{0, 0, 0, 0};  // alpha 0 = none
    double border_width = 0;
};

enum class ShapeKind { rect, circle, polygon, polyline, arrow };
struct ShapeSpec {
    ShapeKind kind = ShapeKind::rect;
    std::vector<Vec2>
        points;              // rect: two corners; circle: centre; polygon/polyline/arrow: vertices
    double radius_px = 0;    // circle radius in pixels (or use radius_data)
    double radius_data = 0;  // circle radius in x-data units when > 0
    Rgba fill{0, 0, 0, 0};
    Rgba stroke{0, 0, 0, 0};
    double stroke_width = 1;
    std::vector<double> dash;
};

struct LabelSpec {
    std::string text;
    Vec2 at;         // data coordinates
    Vec2 offset_px;  // added after mapping
    int size = 11;
    Rgba color = palette::k_ink;
    HAlign halign = HAlign::center;
    VAlign valign = VAlign::middle;
    bool rotate90 = false;
    Rgba background{0, 0, 0, 0};  // alpha > 0 draws a box behind the text
};

enum class LegendKind { line, box, marker, dashed };
struct LegendEntry {
    std::string label;
    Rgba color;
    LegendKind kind = LegendKind::line;
    std::vector<double> dash;  // for dashed entries; empty = a default dash
    LegendEntry(std::string l = {}, Rgba c = {}, LegendKind k = LegendKind::line,
                std::vector<double> d = {})
        : label(std::move(l)), color(c), kind(k), dash(std::move(d)) {}
};
// below: one row under the panel; outside_right: a column right of the plot.
enum class LegendPlace {
    automatic,
    top_right,
    top_left,
    bottom_right,
    bottom_left,
    below,
    outside_right,
    none
};

struct PanelSpec {
    std::string title;
    AxisSpec x, y;
    bool equal_aspect = false;  // one x unit = one y unit in pixels (maps, tiles)
    bool frame = true;          // axis lines at the left and bottom
    Rgba plot_background{0, 0, 0, 0};
    std::vector<TileSpec> tiles;
    std::vector<ShapeSpec> shapes_below;  // drawn before data (rooms, boxes)
    std::vector<BarSpec> bars;
    std::vector<LineSpec> lines;
    std::vector<MarkerSpec> markers;
    std::vector<ShapeSpec> shapes;  // drawn after data
    std::vector<LabelSpec> labels;
    std::vector<LegendEntry> legend_extra;  // besides those from named series
    LegendPlace legend = LegendPlace::automatic;
    bool clip = true;  // clip data to the plot area
    double fixed_plot_w = 0,
           fixed_plot_h = 0;  // > 0: the plot area has exactly this size (tile grids)
    // Results of layout (pixels):
    RectF box, plot, legend_box;
    std::vector<RectF> tick_label_boxes;  // x then y
    RectF title_box, xlabel_box, ylabel_box;
};

struct FigureSpec {
    int width = 800, height = 500;
    std::string title;
    std::string note;  // small text at the bottom (e.g. what a marking means)
    int columns = 0;   // panels per row; 0 = all in one row
    std::vector<PanelSpec> panels;
    std::vector<double> row_weights;  // relative row heights; empty = equal
    int title_size = 16, label_size = 13, tick_size = 11;
    double margin = 12, gap = 18;
};

// Computes axes limits and ticks, panel boxes, plot areas, tick/legend/label boxes.
void layout_figure(FigureSpec& spec);
// Lays out, then sets width/height to what the content needs (panels with fixed plot sizes).
void fit_figure(FigureSpec& spec);
// Draws a laid-out spec onto a target. requires: layout_figure(spec) was called.
void draw_figure(DrawTarget& target, const FigureSpec& spec);
// Draws a spec (laying it out first). ensures: spec.width x spec.height RGB image.
Image8 render_figure(FigureSpec spec);
// The same drawing as an SVG document of spec.width x spec.height (laid out first): text as
// <text>, lines and polygons as paths, tiles as embedded PNGs; title and metadata in its header.
std::string render_figure_svg(FigureSpec spec, const std::string& title,
                              const std::map<std::string, std::string>& metadata);

// Data → pixel mapping of a laid-out panel.
Vec2 to_pixels(const PanelSpec& panel, Vec2 data);

// Legend entries of a panel (named series first, then legend_extra).
std::vector<LegendEntry> legend_entries(const PanelSpec& panel);

}  // namespace lm

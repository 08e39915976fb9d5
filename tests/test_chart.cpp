// Chart kit as plain data: ticks, histograms, layout boxes, label fitting (no GL needed).
#include <catch2/catch.hpp>

#include <cmath>

#include "render/figures/chart.h"
#include "render/gl/font.h"
#include "render/gl/geometry.h"

using namespace lm;

namespace {
bool is_125(double step) {
    const double m = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
    return std::abs(m - 1) < 1e-6 || std::abs(m - 2) < 1e-6 || std::abs(m - 5) < 1e-6 ||
           std::abs(m - 10) < 1e-6;
}
}  // namespace

TEST_CASE("nice ticks use 1-2-5 steps and cover the range over many ranges", "[chart]") {
    const double los[] = {0, -1, 0.001, 3, -250, 1e-6, 99.5, 12345, -0.3};
    const double widths[] = {1, 0.7, 3.3, 10, 47, 1e-5, 0.002, 5e4, 2.5};
    for (double lo : los)
        for (double w : widths)
            for (int target : {3, 5, 8}) {
                const double hi = lo + w;
                const Ticks t = nice_ticks(lo, hi, target);
                INFO(lo << " " << hi << " " << target);
                REQUIRE(t.values.size() >= 2);
                CHECK(t.values.size() <= std::size_t(2 * target + 2));
                CHECK(is_125(t.step));
                for (std::size_t i = 0; i < t.values.size(); ++i) {
                    CHECK(t.values[i] >= lo - 1e-9 * w - 1e-12 * std::abs(lo));
                    CHECK(t.values[i] <= hi + 1e-9 * w + 1e-12 * std::abs(hi));
                    if (i) CHECK(t.values[i] - t.values[i - 1] == Approx(t.step));
                }
                // Labels are distinct: the formatting keeps enough digits.
                for (std::size_t i = 1; i < t.labels.size(); ++i)
                    CHECK(t.labels[i] != t.labels[i - 1]);
            }
}

TEST_CASE("known tick answers", "[chart]") {
    Ticks t = nice_ticks(0, 1, 5);
    CHECK(t.labels == std::vector<std::string>{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"});
    t = nice_ticks(0, 100, 5);
    CHECK(t.labels == std::vector<std::string>{"0", "20", "40", "60", "80", "100"});
    t = nice_ticks(-1, 1, 4);
    CHECK(t.labels == std::vector<std::string>{"-1.0", "-0.5", "0.0", "0.5", "1.0"});
    t = nice_ticks(0.1, 0.35, 5);
    CHECK(t.labels.front() == "0.10");
    auto [lo, hi] = nice_range(0.13, 9.2, 5);
    CHECK(lo == 0);
    CHECK(hi == 10);
    t = log_ticks(1, 1e4, 6);
    CHECK(t.labels == std::vector<std::string>{"1", "10", "100", "1000", "10000"});
    CHECK(log_ticks(1, 1e6, 4).labels.back() == "1e+06");
    t = log_ticks(10, 100, 6);
    CHECK(t.values == std::vector<double>{10, 20, 50, 100});
    CHECK(format_tick(2.5, 0.5) == "2.5");
    CHECK(format_tick(-0.0000000001, 0.1) == "0.0");
}

TEST_CASE("histogram edges and counts match a hand computation", "[chart]") {
    const std::vector<double> a = {0, 1, 1, 2, 3.9, 4}, b = {-2, 6};
    const auto edges = shared_bin_edges({a, b}, 4);
    CHECK(edges == std::vector<double>{-2, 0, 2, 4, 6});
    // [-2,0): -2 → 1 ; [0,2): 0,1,1 → 3 ; [2,4): 2,3.9 → 2 ; [4,6]: 4 → 1 (b: 6 in the closed last
    // bin)
    CHECK(histogram(a, edges, Normalization::count) == std::vector<double>{0, 3, 2, 1});
    CHECK(histogram(b, edges, Normalization::count) == std::vector<double>{1, 0, 0, 1});
    const auto p = histogram(a, edges, Normalization::probability);
    CHECK(p[1] == Approx(0.5));
    const auto d = histogram(a, edges, Normalization::density);
    CHECK(d[1] == Approx(0.25));  // 3 / (6 * 2)
    double integral = 0;
    for (std::size_t i = 0; i < d.size(); ++i) integral += d[i] * (edges[i + 1] - edges[i]);
    CHECK(integral == Approx(1));
    CHECK(histogram({-5, 10}, edges, Normalization::count) ==
          std::vector<double>{0, 0, 0, 0});  // outside
    const auto single = shared_bin_edges({{3, 3}}, 2);
    CHECK(single.front() < 3);
    CHECK(single.back() > 3);
    CHECK(normalization_label(Normalization::density) == "density");
}

TEST_CASE("layout: panels, plots and labels do not overlap", "[chart]") {
    FigureSpec f;
    f.width = 900;
    f.height = 400;
    f.title = "Two panels";
    for (int i = 0; i < 2; ++i) {
        PanelSpec p;
        p.title = i ? "right" : "left";
        p.x.label = "epoch";
        p.y.label = "nats per image";
        LineSpec l;
        for (int k = 0; k < 50; ++k)
            l.points.push_back({double(k), 1000.0 + 12345.678 * std::exp(-k / 9.0)});
        l.legend = "loss";
        p.lines.push_back(l);
        f.panels.push_back(p);
    }
    layout_figure(f);
    const PanelSpec& a = f.panels[0];
    const PanelSpec& b = f.panels[1];
    CHECK_FALSE(a.box.overlaps(b.box));
    CHECK_FALSE(a.plot.overlaps(b.plot));
    for (const PanelSpec* p : {&a, &b}) {
        CHECK(p->plot.x >= p->box.x);
        CHECK(p->plot.right() <= p->box.right());
        CHECK(p->plot.bottom() <= p->box.bottom());
        CHECK(p->plot.w > 200);
        for (const RectF& t : p->tick_label_boxes) {
            CHECK_FALSE(t.overlaps(p->plot));
            CHECK(t.x >= 0);
            CHECK(t.right() <= f.width);
            CHECK(t.bottom() <= f.height);
        }
        for (std::size_t i = 0; i < p->tick_label_boxes.size(); ++i)
            for (std::size_t j = i + 1; j < p->tick_label_boxes.size(); ++j)
                CHECK_FALSE(p->tick_label_boxes[i].overlaps(p->tick_label_boxes[j]));
        CHECK_FALSE(p->ylabel_box.overlaps(p->plot));
        for (const RectF& t : p->tick_label_boxes) {
            CHECK_FALSE(p->ylabel_box.overlaps(t));
            CHECK_FALSE(p->xlabel_box.overlaps(t));
        }
        CHECK(p->ylabel_box.x >= p->box.x - 1);
        // The legend sits inside the plot, in the corner away from the decaying curve.
        CHECK(p->legend_box.x >= p->plot.x);
        CHECK(p->legend_box.right() <= p->plot.right());
        CHECK(p->legend_box.x > p->plot.x + p->plot.w / 2);
    }
}

TEST_CASE("tick labels are thinned until they fit", "[chart]") {
    FigureSpec f;
    f.width = 260;
    f.height = 200;
    PanelSpec p;
    for (int i = 0; i < 30; ++i) {
        p.x.custom_ticks.push_back(i);
        p.x.custom_labels.push_back("label" + std::to_string(i));
    }
    p.x.min = -0.5;
    p.x.max = 29.5;
    LineSpec l;
    l.points = {{0, 0}, {29, 1}};
    p.lines.push_back(l);
    f.panels = {p};
    layout_figure(f);
    const PanelSpec& q = f.panels[0];
    CHECK(q.x.ticks.values.size() < 30);
    CHECK(q.x.ticks.values.size() >= 2);
    const std::size_t nx = q.x.ticks.values.size();
    for (std::size_t i = 1; i < nx; ++i)
        CHECK_FALSE(q.tick_label_boxes[i - 1].overlaps(q.tick_label_boxes[i]));
    // A long range on a small axis still gives few, readable linear ticks.
    FigureSpec g = f;
    g.panels[0].x = AxisSpec{};
    g.panels[0].lines[0].points = {{0, 0}, {123456789, 1}};
    layout_figure(g);
    for (std::size_t i = 1; i < g.panels[0].x.ticks.values.size(); ++i)
        CHECK_FALSE(g.panels[0].tick_label_boxes[i - 1].overlaps(g.panels[0].tick_label_boxes[i]));
}

TEST_CASE("text is measured with the font's metrics", "[chart]") {
    const Font& font = Font::shared();
    const TextExtent a = font.measure("latent", 13), b = font.measure("latent map", 13),
                     c = font.measure("latent", 26);
    CHECK(a.width > 20);
    CHECK(b.width > a.width);
    CHECK(c.width == Approx(2 * a.width).epsilon(0.1));
    CHECK(a.ascent > 8);
    CHECK(decode_utf8("z₁ μ→") == std::u32string{U'z', U'₁', U' ', U'μ', U'→'});
    CHECK(decode_utf8("\xff") == std::u32string{0xFFFD});
    const RectF r = text_box("abc", {100, 50}, {13, palette::k_ink, HAlign::right, VAlign::top});
    CHECK(r.right() == Approx(100).margin(1));
    CHECK(r.y == Approx(50).margin(1));
    const RectF v =
        text_box("abc", {100, 50}, {13, palette::k_ink, HAlign::center, VAlign::middle, true});
    CHECK(v.h == Approx(a.width * 3 / 6.0 * 0 + font.measure("abc", 13).width)
                     .margin(1));  // rotated: length runs vertically
    CHECK(v.y + v.h / 2 == Approx(50).margin(1));
}

TEST_CASE("polygon triangulation and dashes", "[chart]") {
    const std::vector<Vec2> l_shape = {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 3}, {0, 3}};
    const auto tris = triangulate_polygon(l_shape);
    REQUIRE(tris.size() == 12);
    double area = 0;
    for (std::size_t i = 0; i < tris.size(); i += 3) {
        const Vec2 a = l_shape[tris[i]], b = l_shape[tris[i + 1]], c = l_shape[tris[i + 2]];
        area += std::abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y)) / 2;
    }
    CHECK(area == Approx(6));  // 4*1 + 1*2
    const auto dashes = dash_polyline({{0, 0}, {10, 0}}, {2, 1});
    CHECK(dashes.size() == 4);  // [0,2] [3,5] [6,8] [9,10]
    CHECK(dashes[1].front().x == Approx(3));
    CHECK(dashes.back().back().x == Approx(10));
}

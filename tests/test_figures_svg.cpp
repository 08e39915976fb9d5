// SVG figures: every catalogue figure of a synthetic run drawn as SVG parses as XML (expat),
// carries as <text> exactly the labels its figure data holds, embeds one PNG per image tile,
// and `render_run_figures` / `figures --format` write and remove the right files.
#include <catch2/catch.hpp>

#include <expat.h>

#include <map>
#include <set>

#include "core/common/files.h"
#include "render/figures/chart.h"
#include "render/figures/run_figures.h"
#include "render/figures/synthetic.h"
#include "render/gl/svg_canvas.h"
#include "tests/support.h"

using namespace lm;

namespace {

// What an SVG holds, as parsed by expat.
struct SvgContents {
    bool parsed = false;
    std::string error;
    std::string root;
    std::multiset<std::string> texts;  // character data of each <text>
    int images = 0, paths = 0;
};

SvgContents parse_svg(const std::string& document) {
    struct State {
        SvgContents out;
        int depth = 0;
        bool in_text = false;
        std::string text;
    } state;
    XML_Parser parser = XML_ParserCreate("UTF-8");
    XML_SetUserData(parser, &state);
    XML_SetElementHandler(
        parser,
        [](void* data, const XML_Char* name, const XML_Char**) {
            auto& s = *static_cast<State*>(data);
            const std::string element = name;
            if (s.depth++ == 0) s.out.root = element;
            if (element == "text") {
                s.in_text = true;
                s.text.clear();
            }
            if (element == "image") ++s.out.images;
            if (element == "path") ++s.out.paths;
        },
        [](void* data, const XML_Char* name) {
            auto& s = *static_cast<State*>(data);
            --s.depth;
            if (std::string(name) == "text") {
                s.out.texts.insert(s.text);
                s.in_text = false;
            }
        });
    XML_SetCharacterDataHandler(parser, [](void* data, const XML_Char* chars, int length) {
        auto& s = *static_cast<State*>(data);
        if (s.in_text) s.text.append(chars, std::size_t(length));
    });
    state.out.parsed = XML_Parse(parser, document.data(), int(document.size()), 1) == XML_STATUS_OK;
    if (!state.out.parsed)
        state.out.error = std::string(XML_ErrorString(XML_GetErrorCode(parser))) + " at line " +
                          std::to_string(XML_GetCurrentLineNumber(parser));
    XML_ParserFree(parser);
    return state.out;
}

// Every label a laid-out figure's data holds that its drawing shows, read from the spec's
// fields (not from the drawing code): titles, note, axis labels and ticks, legends, labels.
std::multiset<std::string> spec_labels(FigureSpec spec, int& tiles) {
    layout_figure(spec);
    std::multiset<std::string> out;
    tiles = 0;
    auto add = [&](const std::string& s) {
        if (!s.empty()) out.insert(s);
    };
    add(spec.title);
    add(spec.note);
    for (const auto& p : spec.panels) {
        add(p.title);
        if (p.xlabel_box.w > 0) add(p.x.label);
        if (p.ylabel_box.w > 0) add(p.y.label);
        if (p.x.visible)
            for (const auto& l : p.x.ticks.labels) add(l);
        if (p.y.visible)
            for (const auto& l : p.y.ticks.labels) add(l);
        if (p.legend_box.w > 0)
            for (const auto& e : legend_entries(p)) add(e.label);
        for (const auto& l : p.labels) add(l.text);
        for (const auto& b : p.bars)
            for (std::size_t i = 0; i < b.value_labels.size() && i < b.height.size(); ++i)
                add(b.value_labels[i]);
        tiles += int(p.tiles.size());
    }
    return out;
}

const TileShape k_small{24, 24, 3};

}  // namespace

TEST_CASE("every catalogue figure's SVG parses and carries its figure data's labels",
          "[figures][svg]") {
    auto run = make_synthetic_run(60, 3, 20, k_small, 7);
    run->inputs.grid_n = 6;
    const RunFigureSet set = build_run_figures(run->inputs, {{"revision", "test"}});
    REQUIRE(set.figures.size() >= 20);
    for (const auto& figure : set.figures) {
        INFO(figure.name);
        const std::string svg =
            render_figure_svg(figure.spec, figure.text.at("figure"), figure.text);
        const SvgContents parsed = parse_svg(svg);
        INFO(parsed.error);
        REQUIRE(parsed.parsed);
        CHECK(parsed.root == "svg");
        int tiles = 0;
        const auto expected = spec_labels(figure.spec, tiles);
        CHECK(!expected.empty());
        // The title element holds the figure id; every other <text> is one label of the data.
        CHECK(parsed.texts == expected);
        CHECK(parsed.images == tiles);
        CHECK(svg.find("<title>" + figure.text.at("figure") + "</title>") != std::string::npos);
    }
}

TEST_CASE("SVG text is escaped and invalid UTF-8 still parses", "[figures][svg]") {
    FigureSpec spec;
    spec.width = 300;
    spec.height = 200;
    spec.title = "a < b & \"c\" \xff";
    PanelSpec p;
    p.x.label = "x > 0";
    p.lines.push_back({{{0, 0}, {1, 1}}, palette::k_blue, 1.5, {4, 2}, 0, "line 'one'"});
    spec.panels = {p};
    const SvgContents parsed = parse_svg(render_figure_svg(spec, "t", {{"k", "v & w"}}));
    INFO(parsed.error);
    REQUIRE(parsed.parsed);
    CHECK(parsed.texts.count("a < b & \"c\" \xEF\xBF\xBD") == 1);
    CHECK(parsed.texts.count("x > 0") == 1);
    CHECK(parsed.texts.count("line 'one'") == 1);
    CHECK(parsed.paths > 0);
    CHECK(xml_escape("\x01ok") == "ok");
}

TEST_CASE("render_run_figures writes PNG and SVG from one spec, and removes a stale format",
          "[figures][svg]") {
    test::TempDir dir("svgfig");
    auto run = make_synthetic_run(60, 2, 12, k_small, 3);
    run->inputs.grid_n = 5;
    const auto both = render_run_figures(run->inputs, dir.path(), {}, {true, true});
    int written = 0;
    for (const auto& o : both) {
        if (!o.written) continue;
        ++written;
        const fs::path png = dir / o.name;
        fs::path svg = png;
        svg.replace_extension(".svg");
        INFO(o.name);
        CHECK(fs::is_regular_file(png));
        REQUIRE(fs::is_regular_file(svg));
        CHECK(parse_svg(read_file(svg)).parsed);
    }
    CHECK(written >= 15);
    render_run_figures(run->inputs, dir.path(), {}, {true, false});
    CHECK(fs::is_regular_file(dir / "loss.png"));
    CHECK_FALSE(fs::exists(dir / "loss.svg"));
    render_run_figures(run->inputs, dir.path(), {}, {false, true});
    CHECK(fs::is_regular_file(dir / "loss.svg"));
    CHECK_FALSE(fs::exists(dir / "loss.png"));
}

TEST_CASE("figures --format rejects an unknown format with exit 2", "[figures][svg]") {
    test::TempDir dir("svgcli");
    const auto cli = test::run_cli("figures --run '" + dir.path().string() + "' --format pdf");
    CHECK(cli.exit_code == 2);
    CHECK(cli.output.find("--format") != std::string::npos);
}

// The HTML report of a run: every figure its data allows, images that exist, balanced HTML,
// tables holding the numbers of benchmark.json and the plans, the manifest, single-file mode,
// and exit 2 naming a missing figure.
#include <catch2/catch.hpp>
#include "core/common/version.h"

#include <regex>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "report/html.h"
#include "report/report.h"
#include "tests/report_fixture.h"
#include "tests/support.h"

using namespace lm;
using lm::test::FixtureOptions;

namespace {

using test::contains;

// The numeric table cell the report writes for a value.
std::string num_td(double value) {
    return "<td class=\"num\">" + html::number(value) + "</td>";
}

}  // namespace

TEST_CASE("report of a fixture run shows every figure its data allows", "[report]") {
    test::TempDir dir("report");
    const FixtureOptions options;
    const auto run = test::make_fixture_run(dir.path(), options);
    const ReportResult result = write_report(run);
    const std::string page = read_file(result.index);

    CHECK(result.index == run / "report" / "index.html");
    CHECK(test::html_balance_error(page).empty());
    INFO(test::html_balance_error(page));
    for (const auto& name : test::fixture_figures(options)) {
        INFO(name);
        CHECK(contains(page, "src=\"img/" + name + "\""));
    }
    CHECK(result.figures.size() == test::fixture_figures(options).size());
    // Every image (figures and sample frames) exists next to the page.
    const auto sources = test::img_sources(page);
    CHECK(sources.size() > test::fixture_figures(options).size());
    for (const auto& src : sources) {
        INFO(src);
        REQUIRE(!src.empty());
        CHECK(src.rfind("img/", 0) == 0);
        CHECK(fs::is_regular_file(run / "report" / src));
    }
    // Every {name} marker of the catalogue's captions is filled, the overlay's step limit too.
    std::smatch marker;
    const bool unfilled = std::regex_search(page, marker, std::regex(R"(\{[a-z]+\})"));
    INFO("unfilled: " << (unfilled ? marker.str() : ""));
    CHECK_FALSE(unfilled);
    CHECK(contains(page, "steps over 0.5 m in red"));
    // Captions name the thesis figures.
    CHECK(contains(page, "Thesis: Fig 4.1"));
    CHECK(contains(page, "Thesis: Fig 4.2 (the last two dimensions)"));
    CHECK(contains(page, "Thesis: Fig 6.2"));
    CHECK(contains(page, "Thesis: Fig 6.7"));
    CHECK(contains(page, "Thesis: Fig A.1, A.2"));
    CHECK(contains(page, "Thesis: Fig 6.1"));
    // No script, no remote resources.
    CHECK_FALSE(contains(page, "<script"));
    CHECK_FALSE(contains(page, "http://"));
    CHECK_FALSE(contains(page, "https://"));
    CHECK(contains(page, "<style>"));
}

TEST_CASE("report tables hold the numbers of benchmark.json, the plans and history.csv",
          "[report]") {
    test::TempDir dir("report");
    const auto run = test::make_fixture_run(dir.path());
    const std::string page = read_file(write_report(run).index);
    const auto bench = read_json(run / "benchmark.json");
    auto percent_td = [](const char* text) {
        return std::string("<td class=\"num\">") + text + "</td>";
    };
    for (const auto& planner : bench["planners"]) {
        INFO(planner["method"]);
        for (const char* key : {"median_distinct_ratio", "median_length_ratio", "ms_per_plan"}) {
            INFO(key);
            CHECK(contains(page, num_td(planner[key].get<double>())));
        }
    }
    // Success, SPL and their shortcut-pair versions as percentages; the graph's precision.
    CHECK(contains(page, "<td>gd-energy</td>" + percent_td("90 %") + percent_td("75 %") +
                             percent_td("—") + percent_td("50 %") + percent_td("—")));
    CHECK(contains(page, "<td>graph</td>" + percent_td("65 %") + percent_td("55 %") +
                             percent_td("50 %") + percent_td("25 %") + percent_td("90 %") +
                             num_td(8)));
    // The headline: the best map planner (highest SPL) beside the tour; no tour here.
    CHECK(contains(
        page,
        "<span class=\"label\">best map planner</span><span class=\"value\">gd-energy</span>"));
    CHECK(contains(page, "<span class=\"label\">its SPL</span><span class=\"value\">75 %</span>"));
    for (const char* file : {"1-12-gd-length.json", "1-12-graph.json", "2-9-straight.json"}) {
        const auto plan = read_json(run / "plans" / file);
        const auto& m = plan["metrics"];
        INFO(file);
        CHECK(contains(page, "<td>" + plan["method"].get<std::string>() + "</td>" +
                                 num_td(m["distinct_frames"]) + num_td(m["distinct_ideal"]) +
                                 num_td(m["distinct_ratio"])));
        CHECK(contains(page, num_td(m["max_step_m"]) + num_td(m["max_heading_deg"]) +
                                 "<td class=\"no\">no</td>" + "<td class=\"num\">—</td>" +
                                 num_td(m["length_m"]) + num_td(m["length_ratio"]) +
                                 num_td(plan["seconds"])));
    }
    CHECK(contains(page, num_td(125)));    // final loss (200 - 75)
    CHECK(contains(page, num_td(112.5)));  // final reconstruction
    CHECK(contains(page, num_td(2.25)));   // 3 epochs x 0.75 s
    // Run card: parameters, seeds, hash, revision, library versions.
    CHECK(contains(page, "<td class=\"key\">model.latent</td>"));
    CHECK(contains(page, "ab12cd34ef564"));
    CHECK(contains(page, lm::source_revision()));
    for (const char* library : {"eigen", "opencv", "onednn", "libpng", "freetype"})
        CHECK(contains(page, std::string("<td>") + library + "</td>"));
    // Provenance from dataset.json.
    CHECK(contains(page, "<td class=\"key\">source.kind</td><td>house</td>"));
}

TEST_CASE("report writes summary.md and a manifest of every file with its SHA-256", "[report]") {
    test::TempDir dir("report");
    const auto run = test::make_fixture_run(dir.path());
    const ReportResult result = write_report(run);
    const std::string summary = read_file(result.summary);
    CHECK(contains(summary, "| case1 | gd-length | 3/5 | 0.6 | no | 2.5 | 1.25 |"));
    CHECK(contains(summary, "| gd-energy | 90 % | 75 % | — | 50 % | — | 0.8125 | 1.188 | 35.5 |"));
    CHECK(
        contains(summary, "| graph | 65 % | 55 % | 50 % | 25 % | 90 % | 0.9375 | 1.062 | 4.25 |"));
    const auto manifest = read_json(result.manifest);
    CHECK(manifest["revision"] == lm::source_revision());
    CHECK(manifest["parameters"]["lr"] == 0.001);
    CHECK(manifest["versions"].contains("opencv"));
    std::set<std::string> listed;
    for (const auto& file : manifest["files"]) {
        listed.insert(file["path"]);
        CHECK(file["sha256"] == sha256_file(run / file["path"].get<std::string>()));
        CHECK(file["bytes"] == fs::file_size(run / file["path"].get<std::string>()));
    }
    for (const auto& entry : fs::recursive_directory_iterator(run)) {
        if (!entry.is_regular_file()) continue;
        const std::string relative = fs::relative(entry.path(), run).generic_string();
        if (relative == "manifest.json") continue;
        INFO(relative);
        CHECK(listed.count(relative) == 1);
    }
    CHECK(listed.count("report/index.html") == 1);
    CHECK(listed.count("history.csv") == 1);
}

TEST_CASE("report without poses or floor plan leaves the overlays out and says so", "[report]") {
    test::TempDir dir("report");
    FixtureOptions options;
    options.poses = false;
    options.floorplan = false;
    const auto run = test::make_fixture_run(dir.path(), options);
    const ReportResult result = write_report(run);
    const std::string page = read_file(result.index);
    CHECK(test::html_balance_error(page).empty());
    CHECK_FALSE(contains(page, "overlay-"));
    CHECK_FALSE(contains(page, "floorplan.png"));
    CHECK(contains(page, "no poses: no overlay figures"));
    CHECK(contains(page, "no floorplan.json"));
    // Metrics that need poses are shown as missing, not as zero.
    CHECK(contains(page, "<td class=\"num\">—</td>"));
}

TEST_CASE("report fails with exit 2 naming a missing referenced figure", "[report]") {
    test::TempDir dir("report");
    const auto run = test::make_fixture_run(dir.path());
    fs::remove(run / "figures" / "neighbours-latent-case1.png");
    CHECK_THROWS_AS(write_report(run), InputError);
    CHECK_FALSE(fs::exists(run / "report" / "index.html"));
    const auto cli = test::run_cli("report --run '" + run.string() + "'");
    CHECK(cli.exit_code == 2);
    CHECK(contains(cli.output, "neighbours-latent-case1.png"));
    // A figure whose inputs are absent is not required: no benchmark.json, no benchmark.png.
    fs::remove(run / "benchmark.json");
    fs::remove(run / "figures" / "benchmark.png");
    write_png(run / "figures" / "neighbours-latent-case1.png", test::fixture_image(10, 10, 0));
    const auto ok = test::run_cli("report --run '" + run.string() + "'");
    INFO(ok.output);
    CHECK(ok.exit_code == 0);
    CHECK(contains(ok.output, (run / "report" / "index.html").string()));
    CHECK(contains(read_file(run / "report" / "index.html"), "No benchmark.json"));
}

TEST_CASE("report of a damaged run file exits 2 naming the file", "[report]") {
    test::TempDir dir("report");
    const auto run = test::make_fixture_run(dir.path());
    write_file_atomic(run / "history.csv", "epoch,loss\n1,2\n");
    const auto cli = test::run_cli("report --run '" + run.string() + "'");
    CHECK(cli.exit_code == 2);
    CHECK(contains(cli.output, "history.csv"));
    const auto none = test::run_cli("report --run '" + (dir.path() / "nope").string() + "'");
    CHECK(none.exit_code == 2);
    CHECK(contains(none.output, "nope"));
}

TEST_CASE("report --single-file embeds every image as a data URI", "[report]") {
    test::TempDir dir("report");
    const auto run = test::make_fixture_run(dir.path());
    const auto cli = test::run_cli("report --single-file --run '" + run.string() + "'");
    REQUIRE(cli.exit_code == 0);
    const std::string single = read_file(run / "report" / "report-single.html");
    const std::string index = read_file(run / "report" / "index.html");
    CHECK(test::html_balance_error(single).empty());
    const auto sources = test::img_sources(single);
    CHECK(sources.size() == test::img_sources(index).size());
    for (const auto& src : sources) CHECK(src.rfind("data:image/png;base64,", 0) == 0);
    // The loss figure's bytes round-trip through the data URI.
    const std::string loss_uri =
        "data:image/png;base64," + html::base64(read_file(run / "figures" / "loss.png"));
    CHECK(contains(single, "src=\"" + loss_uri + "\""));
}

TEST_CASE("base64 and number formatting give known answers", "[report]") {
    CHECK(html::base64("") == "");
    CHECK(html::base64("f") == "Zg==");
    CHECK(html::base64("fo") == "Zm8=");
    CHECK(html::base64("foo") == "Zm9v");
    CHECK(html::base64("foobar") == "Zm9vYmFy");
    CHECK(html::number(3) == "3");
    CHECK(html::number(0.08) == "0.08");
    CHECK(html::number(1.37) == "1.37");
    CHECK(html::number(-0.0) == "0");
    CHECK(html::number(1.0 / 3) == "0.3333");
    CHECK(html::escape("<a href=\"x\">&'") == "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    CHECK(test::html_balance_error("<p><b>x</p></b>") != "");
    CHECK(test::html_balance_error("<div><img src=\"a\"><br></div>") == "");
}

TEST_CASE("report does not demand real-frame figures when the frames do not fit the model",
          "[report]") {
    test::TempDir dir("report");
    const auto run = test::make_fixture_run(dir.path());
    auto config = read_json(run / "config.json");
    config["model"]["width"] =
        16;  // the fixture's frames are 8x8: `figures` would skip real-frame strips
    write_json_atomic(run / "config.json", config);
    fs::remove(run / "figures" / "route-case1-graph.png");
    fs::remove(run / "figures" / "route-case1-ideal.png");
    const ReportResult result = write_report(run);
    const std::string page = read_file(result.index);
    CHECK(contains(page, "not PNG files at the model&#39;s size"));
    CHECK_FALSE(contains(page, "route-case1-graph.png"));
    CHECK(contains(page, "route-case1-gd-length.png"));  // present files are still shown
}

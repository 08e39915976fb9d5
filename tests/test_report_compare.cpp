// `latentmap compare`: differing parameters, metric deltas, side-by-side figures, difference
// images (all zero for identical figures), figures in only some runs, warnings.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "core/common/files.h"
#include "render/gl/png.h"
#include "report/compare.h"
#include "report/html.h"
#include "tests/report_fixture.h"
#include "tests/support.h"

using namespace lm;
using lm::test::FixtureOptions;

namespace {

using test::contains;

}  // namespace

TEST_CASE("compare of two runs that differ in one parameter shows it and the deltas", "[report]") {
    test::TempDir dir("compare");
    FixtureOptions a, b;
    b.lr = 0.0005;
    b.loss_offset = 10;        // final loss 125 -> 135: +10 (+8%)
    b.followable_rate = 0.45;  // 0.9 -> 0.45: -0.45 (-50%)
    const auto run_a = test::make_fixture_run(dir.path() / "a", a);
    const auto run_b = test::make_fixture_run(dir.path() / "b", b);
    fs::rename(run_b, dir.path() / "b" / "run-b");
    const fs::path out = dir.path() / "cmp";
    const auto cli =
        test::run_cli("compare '" + run_a.string() + "' '" + (dir.path() / "b" / "run-b").string() +
                      "' --out '" + out.string() + "'");
    INFO(cli.output);
    REQUIRE(cli.exit_code == 0);
    const std::string page = read_file(out / "index.html");
    CHECK(test::html_balance_error(page).empty());
    // Only lr differs (the data paths differ too, since each fixture has its own data folder).
    CHECK(contains(page, "<td class=\"key differs\">lr</td><td>0.001</td><td>0.0005</td>"));
    CHECK_FALSE(
        contains(page, "<td class=\"key\">epochs</td>"));  // same in both: not listed without --all
    CHECK_FALSE(contains(page, "key differs\">model.latent<"));
    CHECK(contains(page, "Δ +10 (+8%)"));
    CHECK(contains(page, "Δ -0.45 (-50%)"));
    CHECK(contains(page, "3<span class=\"delta\">no change</span>"));
    CHECK_FALSE(contains(page, "class=\"warning\""));
    // Every image exists under DIR.
    for (const auto& src : test::img_sources(page)) {
        INFO(src);
        CHECK(fs::is_regular_file(out / src));
    }
    const std::string summary = read_file(out / "summary.md");
    CHECK(contains(summary, "| lr | 0.001 | 0.0005 |"));
    CHECK(contains(summary, "135 (Δ +10 (+8%))"));
    // --all lists parameters that agree too.
    const auto all =
        test::run_cli("compare '" + run_a.string() + "' '" + (dir.path() / "b" / "run-b").string() +
                      "' --out '" + out.string() + "' --all");
    REQUIRE(all.exit_code == 0);
    CHECK(contains(read_file(out / "index.html"),
                   "<td class=\"key\">epochs</td><td>3</td><td>3</td>"));
}

TEST_CASE("compare: identical figures give an all-zero difference image", "[report]") {
    test::TempDir dir("compare");
    const auto run_a = test::make_fixture_run(dir.path() / "a");
    const auto run_b = test::make_fixture_run(dir.path() / "b");
    const CompareResult result = write_comparison({run_a, run_b}, dir.path() / "cmp");
    REQUIRE(result.difference_images.size() == test::fixture_figures(FixtureOptions{}).size());
    for (const auto& file : result.difference_images) {
        const PngFile png = read_png(file);
        CHECK(std::all_of(png.image.data.begin(), png.image.data.end(),
                          [](std::uint8_t v) { return v == 0; }));
    }
    CHECK(contains(read_file(result.index), "identical: every pixel difference is zero."));
}

TEST_CASE("compare: differing figures, figures in only some runs, latent sizes warned",
          "[report]") {
    test::TempDir dir("compare");
    FixtureOptions b;
    b.latent = 2;
    b.figure_shade = 3;
    b.poses = false;
    const auto run_a = test::make_fixture_run(dir.path() / "a");
    const auto run_b = test::make_fixture_run(dir.path() / "b", b);
    write_png(run_b / "figures" / "loss.png", test::fixture_image(7, 7, 0));  // a different size
    const CompareResult result = write_comparison({run_a, run_b}, dir.path() / "cmp");
    const std::string page = read_file(result.index);
    CHECK(test::html_balance_error(page).empty());
    REQUIRE(result.warnings.size() == 2);  // latent sizes and data hashes differ
    CHECK(contains(page, "class=\"warning\""));
    CHECK(contains(page, "different latent sizes"));
    CHECK(contains(page, "sizes differ (7×7 vs 40×30)"));
    CHECK(contains(page, "<li><code>overlay-case1.png</code> — in run #1</li>"));
    CHECK(contains(page, "× 8 (clamped at 255); raw max 3/255"));
    // A shade of 3 in red gives |difference| 3 amplified to 24 on that channel only.
    const PngFile diff = read_png(dir.path() / "cmp" / "diff" / "samples.run2-vs-run1.png");
    bool red_24 = false;
    for (int y = 0; y < diff.image.height; ++y)
        for (int x = 0; x < diff.image.width; ++x) {
            red_24 = red_24 || diff.image.at(x, y, 0) == 24;
            CHECK(diff.image.at(x, y, 1) == 0);
        }
    CHECK(red_24);
    CHECK(contains(page, "model.latent"));
}

TEST_CASE("image_difference is the amplified absolute difference", "[report]") {
    Image8 a(2, 1, 3, 10), b(2, 1, 3, 10);
    b.at(0, 0, 0) = 14;   // +4
    b.at(1, 0, 2) = 0;    // -10
    b.at(1, 0, 1) = 250;  // +240, clamps
    const ImageDifference d = image_difference(a, b, 8);
    CHECK(d.image.at(0, 0, 0) == 32);
    CHECK(d.image.at(1, 0, 2) == 80);
    CHECK(d.image.at(1, 0, 1) == 255);
    CHECK(d.image.at(0, 0, 1) == 0);
    CHECK(d.max_difference == 240);
    CHECK(d.mean_difference == Approx((4 + 10 + 240) / 6.0));
    const Image8 gray(2, 1, 1, 10);
    CHECK(image_difference(gray, a).max_difference == 0);
}

TEST_CASE("compare needs two runs and names a bad one", "[report]") {
    test::TempDir dir("compare");
    const auto run_a = test::make_fixture_run(dir.path() / "a");
    const auto one = test::run_cli("compare '" + run_a.string() + "' --out '" +
                                   (dir.path() / "cmp").string() + "'");
    CHECK(one.exit_code == 2);
    const auto bad =
        test::run_cli("compare '" + run_a.string() + "' '" + (dir.path() / "missing").string() +
                      "' --out '" + (dir.path() / "cmp").string() + "'");
    CHECK(bad.exit_code == 2);
    CHECK(contains(bad.output, "missing"));
}

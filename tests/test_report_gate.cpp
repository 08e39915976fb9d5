// `latentmap compare --fail-on`: the regression gate. Two fixture runs that differ only in
// epochs (more epochs, lower loss) pass the gate one way and fail it the other with exit 3;
// a gated metric absent from a run fails as missing; a malformed SPEC exits 2 and writes
// nothing. Also the CI conventions: GITHUB_STEP_SUMMARY gets summary.md appended, and piped
// output holds no terminal escape codes.
#include <catch2/catch.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/run_folder.h"
#include "core/model/vaegan.h"
#include "report/cli/app.h"
#include "report/gate.h"
#include "tests/report_fixture.h"
#include "tests/support.h"

using namespace lm;

namespace {

using test::contains;

struct TwoRuns {
    test::TempDir dir{"gate"};
    fs::path short_run, long_run;
    TwoRuns() {
        test::FixtureOptions a, b;
        a.epochs = 3;  // final loss 125
        b.epochs = 6;  // final loss 50
        short_run = test::make_fixture_run(dir / "short", a);
        long_run = test::make_fixture_run(dir / "long", b);
    }
    test::CommandResult compare(const fs::path& baseline, const fs::path& run,
                                const std::string& spec, const std::string& prefix = "") const {
        return test::run_cli("compare '" + baseline.string() + "' '" + run.string() + "' --out '" +
                                 (dir / "cmp").string() + "' --fail-on '" + spec + "'",
                             prefix);
    }
};

}  // namespace

TEST_CASE("gate: more epochs pass a loss gate, fewer fail it with exit 3 naming the metric",
          "[report][gate]") {
    TwoRuns runs;
    const std::string spec = "loss:+1%,success:-2pt,spl:-0.02";
    const auto pass = runs.compare(runs.short_run, runs.long_run, spec);
    INFO(pass.output);
    CHECK(pass.exit_code == 0);
    CHECK_FALSE(contains(pass.output, "REGRESSION"));
    const std::string passed = read_file(runs.dir / "cmp" / "summary.md");
    CHECK(contains(passed, "passed"));

    const auto fail = runs.compare(runs.long_run, runs.short_run, spec);
    INFO(fail.output);
    CHECK(fail.exit_code == cli::k_exit_gate_failed);
    CHECK(fail.exit_code == 3);
    CHECK(contains(fail.output, "REGRESSION loss"));
    CHECK(test::error_lines(fail.output) == 1);
    const std::string summary = read_file(runs.dir / "cmp" / "summary.md");
    // The regression comes before every other table of the summary.
    const size_t regression = summary.find("| **regression** | `loss` |");
    REQUIRE(regression != std::string::npos);
    CHECK(regression < summary.find("| parameter |"));
    CHECK(regression < summary.find("\n| metric |"));
    CHECK(contains(summary, "50 → 125 (+150%; allowed +1%)"));
    CHECK(contains(summary, "| pass | `success/graph` |"));
    const std::string page = read_file(runs.dir / "cmp" / "index.html");
    CHECK(test::html_balance_error(page).empty());
    CHECK(contains(page, "<div class=\"gate failed\">"));
    CHECK(contains(page, "<tr class=\"regression\"><td>regression</td><td><code>loss</code>"));
    CHECK(contains(page, "<tr class=\"regression\"><td class=\"key metric\">loss</td>"));
}

TEST_CASE("gate: a gated metric absent from a run is named and fails", "[report][gate]") {
    TwoRuns runs;
    // The fixtures have no novel-view benchmark; gd-energy has no shortcut precision.
    const auto cli = runs.compare(runs.short_run, runs.long_run,
                                  "novel_spl:-1pt,shortcut_precision/gd-energy:-1pt");
    INFO(cli.output);
    CHECK(cli.exit_code == 3);
    CHECK(contains(cli.output, "MISSING novel_spl"));
    CHECK(contains(cli.output, "MISSING shortcut_precision/gd-energy"));
    const std::string summary = read_file(runs.dir / "cmp" / "summary.md");
    CHECK(contains(summary, "| **missing** | `novel_spl` |"));
    CHECK(contains(summary, "absent from both"));
}

TEST_CASE("gate: a malformed SPEC is one line and exit 2, nothing written", "[report][gate]") {
    TwoRuns runs;
    for (const std::string spec : {"", "success", "success:2pt", "loss:+1pt", "sucess:-2pt",
                                   "spl:-x", "loss:+1%,", "loss/graph:+1"}) {
        INFO(spec);
        const auto cli = runs.compare(runs.short_run, runs.long_run, spec);
        INFO(cli.output);
        CHECK(cli.exit_code == 2);
        CHECK(test::error_lines(cli.output) == 1);
        CHECK(contains(cli.output, "--fail-on"));
        CHECK_FALSE(fs::exists(runs.dir / "cmp"));
    }
}

TEST_CASE("gate rules: units and directions", "[report][gate]") {
    const auto rules = parse_fail_on("success:-2pt, spl:-0.02,loss:+1%,train_images_per_s:-10%");
    REQUIRE(rules.size() == 4);
    CHECK(rules[0].unit == GateUnit::points);
    CHECK(rules[0].worse == -1);
    CHECK(rules[1].unit == GateUnit::absolute);
    CHECK(rules[1].amount == Approx(0.02));
    CHECK(rules[2].unit == GateUnit::percent);
    CHECK(rules[2].worse == +1);
    std::vector<GateMetric> base = {{"success/graph", 0.90, true, ""},
                                    {"spl/graph", 0.50, true, ""},
                                    {"loss", 100, false, "bce"},
                                    {"train_images_per_s", 1000, false, ""}};
    std::vector<GateMetric> run = {{"success/graph", 0.885, true, ""},
                                   {"spl/graph", 0.47, true, ""},
                                   {"loss", 101.5, false, "bce"},
                                   {"train_images_per_s", 905, false, ""}};
    const auto findings = evaluate_gate(base, run, rules, "base", "run");
    REQUIRE(findings.size() == 4);
    // −1.5pt within −2pt; −0.03 beyond −0.02; +1.5% beyond +1%; −9.5% within −10%.
    CHECK(findings[0].metric == "spl/graph");
    CHECK(findings[0].status == GateStatus::regression);
    CHECK(findings[1].metric == "loss");
    CHECK(findings[1].status == GateStatus::regression);
    CHECK(findings[2].status == GateStatus::pass);
    CHECK(findings[3].status == GateStatus::pass);
    CHECK_FALSE(gate_passes(findings));
    CHECK_THROWS_AS(parse_fail_on("loss:+1pt"), InputError);

    // A loss of another objective is not a regression, nor a pass: not comparable.
    run[2].objective = "vae-gan {}";
    const auto other = evaluate_gate(base, run, parse_fail_on("loss:+1%"), "base", "run");
    REQUIRE(other.size() == 1);
    CHECK(other[0].status == GateStatus::missing);
    CHECK(other[0].detail == "not comparable: base and run were trained with different objectives");
}

TEST_CASE("what a run's loss and reconstruction measure, from its config.json", "[report][gate]") {
    RunFolder bce, old_gan, new_gan, other_gan, temporal;
    temporal.config = {{"temporal", {{"weight", 50}}}};
    // A vae-gan run written before --pixel existed reads as one at its default.
    old_gan.config = {{"loss", "vae-gan"}, {"vaegan", {{"gamma", 1e-5}}}};
    new_gan.config = {{"loss", "vae-gan"}, {"vaegan", to_json(VaeGanOptions{})}};
    other_gan.config = new_gan.config;
    other_gan.config["vaegan"]["pixel"] = 3.0;
    auto reconstruction = [](const RunFolder& r) { return run_objective(r).reconstruction; };
    auto loss = [](const RunFolder& r) { return run_objective(r).loss; };
    CHECK(reconstruction(bce) == "bce");
    CHECK(loss(bce) == "bce");
    CHECK(run_objective(bce).name == "bce");
    CHECK(reconstruction(old_gan) == reconstruction(new_gan));
    CHECK(reconstruction(other_gan) != reconstruction(new_gan));
    CHECK(run_objective(other_gan).name == "vae-gan");
    CHECK(reconstruction(bce) != reconstruction(new_gan));
    // The temporal term is in the loss only.
    CHECK(reconstruction(temporal) == reconstruction(bce));
    CHECK(loss(temporal) != loss(bce));
    CHECK(run_objective(temporal).name == "bce + temporal");
    temporal.config["vaegan"] = "not an object";  // a bce run ignores it
    CHECK(reconstruction(temporal) == "bce");
    other_gan.config["vaegan"]["pixel"] = "three";
    CHECK_THROWS_AS(run_objective(other_gan), InputError);
}

TEST_CASE("CI: GITHUB_STEP_SUMMARY gets summary.md appended, and piped output has no escape codes",
          "[report][gate]") {
    TwoRuns runs;
    const fs::path step = runs.dir / "step-summary.md";
    write_file_atomic(step, "earlier step\n");
    const std::string prefix =
        "GITHUB_STEP_SUMMARY='" + step.string() + "'; export GITHUB_STEP_SUMMARY;";
    const auto cli = runs.compare(runs.long_run, runs.short_run, "loss:+1%", prefix);
    INFO(cli.output);
    CHECK(cli.exit_code == 3);  // a failed gate still publishes its summary
    const std::string text = read_file(step);
    CHECK(text.rfind("earlier step\n", 0) == 0);
    CHECK(contains(text, read_file(runs.dir / "cmp" / "summary.md")));
    CHECK_FALSE(contains(cli.output, "\x1b"));
    CHECK_FALSE(contains(cli.output, "\r"));
    const auto report = test::run_cli("report --run '" + runs.short_run.string() + "'", prefix);
    INFO(report.output);
    REQUIRE(report.exit_code == 0);
    CHECK(contains(read_file(step), read_file(runs.short_run / "summary.md")));
    CHECK_FALSE(contains(report.output, "\x1b"));
}

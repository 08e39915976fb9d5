// `latentmap compare RUN_A RUN_B [RUN_C …] --out DIR [--all] [--fail-on SPEC]`: runs side by
// side (report/compare.h), optionally gated against the first run (report/gate.h).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "report/cli/app.h"
#include "report/cli/commands.h"
#include "report/cli/step_summary.h"
#include "report/compare.h"

namespace lm::cli {

namespace {

constexpr const char* k_fail_on_help =
    "Regression gate: exit 3 when a run after the first is worse than the first (the baseline) on "
    "a metric. "
    "SPEC is comma-separated NAME:CHANGE, e.g. "
    "success:-2pt,spl:-0.02,loss:+1%,train_images_per_s:-10%. "
    "NAME is a metric as DIR/summary.md shows it: loss, reconstruction, kl, epochs, train_seconds, "
    "train_images_per_s, localisation_rate, or per planner success, spl, success_shortcut, "
    "spl_shortcut, "
    "shortcut_precision, distinct_ratio, length_ratio, ms_per_plan, novel_success, novel_spl "
    "(alone: every planner; "
    "NAME/PLANNER: one, e.g. success/graph-verified or spl/straight@feature). CHANGE: the sign is "
    "the worse direction, then a size: absolute, % of the "
    "baseline, or pt "
    "(percentage points, rates only). A change worse by more than the size is a regression; a "
    "gated metric missing "
    "from either run also fails. Regressions head DIR/summary.md and are marked in DIR/index.html. "
    "A malformed SPEC exits 2 before anything is written.";

void print_gate(const CompareResult& result) {
    for (const auto& outcome : result.gate)
        for (const auto& f : outcome.findings)
            if (f.status != GateStatus::pass)
                std::printf("%s %s (%s, rule %s): %s\n",
                            f.status == GateStatus::regression ? "REGRESSION" : "MISSING",
                            f.metric.c_str(), outcome.run.c_str(), f.rule.c_str(),
                            f.detail.c_str());
}

}  // namespace

void add_compare_command(CLI::App& app) {
    struct Options {
        std::vector<std::string> runs;
        std::string out;
        bool all = false;
        std::string fail_on;
    };
    auto options = std::make_shared<Options>();
    auto* command = app.add_subcommand("compare",
                                       "Compare run folders: DIR/index.html and DIR/summary.md "
                                       "with differing parameters, metric deltas against the "
                                       "first run, figures side by side and difference images "
                                       "(DIR/diff/, amplified x8). Exit 0, or 3 when "
                                       "--fail-on finds a regression. With GITHUB_STEP_SUMMARY "
                                       "set, summary.md is appended to that file.");
    command
        ->add_option("runs", options->runs, "Run folders (the first is the reference / baseline)")
        ->required()
        ->expected(2, -1);
    command->add_option("--out", options->out, "Output folder")->required();
    command->add_flag("--all", options->all, "Show every parameter, not only those that differ");
    auto* fail_on = command->add_option("--fail-on", options->fail_on, k_fail_on_help);
    command->callback([options, fail_on] {
        std::vector<std::filesystem::path> runs(options->runs.begin(), options->runs.end());
        CompareOptions compare_options;
        compare_options.all_parameters = options->all;
        if (fail_on->count() > 0) compare_options.fail_on = parse_fail_on(options->fail_on);
        const CompareResult result = write_comparison(runs, options->out, compare_options);
        for (const auto& warning : result.warnings) std::printf("warning: %s\n", warning.c_str());
        std::printf("differing parameters: %zu; difference images: %zu\n",
                    result.differing_parameters.size(), result.difference_images.size());
        append_step_summary(result.summary);
        print_gate(result);
        std::printf("summary: %s\n%s\n", result.summary.c_str(), result.index.c_str());
        if (result.gate_failed) {
            std::fprintf(stderr, "latentmap: gate failed against %s; see %s\n",
                         options->runs.front().c_str(), result.summary.c_str());
            throw ExitCode{k_exit_gate_failed};
        }
    });
}

}  // namespace lm::cli

// `latentmap compare`: several run folders side by side in DIR/index.html and DIR/summary.md.
// Parameters that differ (all with `all`), metric tables with absolute and relative deltas
// against the first run, figures present in several runs side by side with a per-pixel
// absolute-difference PNG (DIR/diff/, amplified by k_diff_gain) for same-sized pairs, and
// the figures present in only some runs. Different latent sizes or data sets give a warning.
// With gate rules (report/gate.h), every run after the first is judged against the first: the
// regressions and missing metrics head DIR/summary.md and a marked gate section heads index.html.
// requires: at least two run folders. throws InputError naming a malformed run file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/image.h"
#include "report/gate.h"
#include "report/html.h"

namespace lm {

inline constexpr int k_diff_gain = 8;  // difference images show |a−b| × 8, clamped to 255

struct CompareOptions {
    bool all_parameters = false;
    std::vector<GateRule> fail_on;  // empty: no gate
};

// The gate's verdict on one run against the baseline (the first run).
struct GateOutcome {
    std::string run;                    // its name in the comparison
    std::vector<GateFinding> findings;  // regressions, then missing, then passes
};

struct CompareResult {
    std::filesystem::path index;                    // DIR/index.html
    std::filesystem::path summary;                  // DIR/summary.md
    std::vector<std::string> differing_parameters;  // dotted config keys
    std::vector<std::string> warnings;
    std::vector<std::filesystem::path> difference_images;
    std::vector<GateOutcome> gate;  // one per run after the first, when options.fail_on is set
    bool gate_failed = false;       // some finding is a regression or missing
};

CompareResult write_comparison(const std::vector<std::filesystem::path>& runs,
                               const std::filesystem::path& out,
                               const CompareOptions& options = {});

// The comparison as plain data: everything DIR/index.html and DIR/summary.md show, built once
// and written by two writers. Metrics sit in tables in compare.cpp (k_training_metrics,
// k_plan_metrics, k_benchmark_metrics): a new metric row is one line there.

struct ComparedRun {
    std::string name;  // folder name, with " #<i>" when several runs share it
    std::filesystem::path dir;
    nlohmann::json latent_size;
    std::size_t figures = 0, plans = 0;
};

// One config key across the runs.
struct ParameterRow {
    std::string key;                     // dotted config key
    std::vector<nlohmann::json> values;  // one per run, "(absent)" where a run lacks it
    bool differs = false;
};

// One metric across the runs, with its change against the first run.
struct MetricRow {
    std::string name;
    std::vector<nlohmann::json> values;  // one per run, null when absent
    std::vector<std::string> deltas;     // one per run: "Δ +10 (+8%)", "no change", or ""
                                         // (the first run, or values that are not numbers)
};

struct MetricTable {
    std::string caption;
    std::vector<MetricRow> rows;  // a table without rows is not shown
};

// One gate metric (the names --fail-on takes) across the runs.
struct GateMetricRow {
    std::string name;
    std::optional<GateStatus> mark;  // regression or missing in some run's gate outcome
    std::vector<std::string> texts;  // one per run: "0.45 (Δ -45pt (-50%))", "—" when absent
};

// A figure's copy under DIR, shown side by side with the other runs' copies.
struct FigureCopy {
    std::size_t run = 0;
    std::string path;  // "img/run<i>/<file>", relative to DIR
    std::optional<html::PixelSize> size;
};

// A run's figure against the base run's (the first run that has the figure).
struct FigureDifference {
    std::size_t run = 0;
    int width = 0, height = 0;            // this run's figure
    int base_width = 0, base_height = 0;  // the base run's
    std::string path;  // "diff/<stem>.run<i>-vs-run<j>.png"; empty when the sizes differ
    int max_difference = 0;
    double mean_difference = 0;
};

struct ComparedFigure {
    std::string file;
    std::vector<std::size_t> holders;           // the runs that have it
    std::vector<FigureCopy> copies;             // one per holder, when at least two hold it
    std::vector<FigureDifference> differences;  // one per holder after the base
};

struct Comparison {
    std::vector<ComparedRun> runs;  // the first is the reference and the gate's baseline
    std::vector<std::string> warnings;
    std::vector<GateOutcome> gate;         // one per run after the first, when gated
    bool all_parameters = false;           // show every parameter, not only those that differ
    std::vector<ParameterRow> parameters;  // every key of any config.json, first-seen order
    std::vector<GateMetricRow> gate_metrics;
    std::vector<MetricTable> metrics;     // training, plans, benchmark
    std::vector<ComparedFigure> figures;  // every figure of any run, natural order
    // "reconstructions-compare.png" (relative to DIR) when the runs hold a bce and a vae-gan
    // model: the same frames and each model's reconstructions; "" otherwise.
    std::string reconstructions;
};

// Reads the runs and builds the comparison; copies the figures held by several runs under
// DIR/img/ and writes their difference images under DIR/diff/ (both emptied first).
// throws InputError: fewer than two runs, or a malformed run file.
Comparison build_comparison(const std::vector<std::filesystem::path>& runs,
                            const std::filesystem::path& out, const CompareOptions& options);

// The two pages of a comparison (report/compare_html.cpp, report/compare_markdown.cpp).
std::string comparison_html(const Comparison& comparison);
std::string comparison_markdown(const Comparison& comparison);

// "regression", "missing" or "pass": the gate status as both pages name it.
const char* gate_status_word(GateStatus status);
// The gate's one-line verdict on a run: "passed: …" or "FAILED: …".
std::string gate_verdict(const GateOutcome& outcome);

// Per-pixel |a−b| × gain clamped to 255, RGB (alpha dropped, gray expanded).
// requires: same width and height. max_difference / mean_difference are unamplified.
struct ImageDifference {
    Image8 image;
    int max_difference = 0;
    double mean_difference = 0;
};
ImageDifference image_difference(const Image8& a, const Image8& b, int gain = k_diff_gain);

}  // namespace lm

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
#include <string>
#include <vector>

#include "core/common/image.h"
#include "report/gate.h"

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

// Per-pixel |a−b| × gain clamped to 255, RGB (alpha dropped, gray expanded).
// requires: same width and height. max_difference / mean_difference are unamplified.
struct ImageDifference {
    Image8 image;
    int max_difference = 0;
    double mean_difference = 0;
};
ImageDifference image_difference(const Image8& a, const Image8& b, int gain = k_diff_gain);

}  // namespace lm

// The regression gate of `latentmap compare --fail-on SPEC`: a run's gate metrics (the names
// compare's summary.md shows), a parsed SPEC, and the verdict of a run against its baseline.
//
// Metric names: run-wide `loss`, `reconstruction`, `kl` (last row of history.csv), `epochs`,
// `train_seconds`, `train_images_per_s` (frames × epochs / training time), `gradient_ratio` and
// `ssim` (sharpness.json, when the run has one); per planner of
// benchmark.json `success`, `spl`, `success_shortcut`, `spl_shortcut`, `shortcut_precision`,
// `distinct_ratio`, `length_ratio`, `ms_per_plan`, named `<metric>/<planner>`; from novel views
// `localisation_rate` and `novel_success/<planner>`, `novel_spl/<planner>`. <planner> is the
// entry's benchmark_entry_name (session.h): `straight@feature` for a decoded planner matched in
// features.
//
// `reconstruction` of runs trained with another loss or other vae-gan options does not
// compare, nor does `loss` of those or of runs whose time-contrastive settings differ: no delta
// is shown, and a gate on them reports them missing, as not comparable.
//
// SPEC: comma-separated `NAME:CHANGE`. NAME is a metric (`success/graph-verified`) or a
// per-planner base name (`success`: every planner). CHANGE is a sign (the direction that is
// worse), a non-negative number and a unit: none = absolute, `%` = relative to the baseline,
// `pt` = percentage points (rates only: 2pt = 0.02). A change worse than CHANGE by more than
// its size is a regression; a gated metric absent from either run fails the gate as missing.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace lm {

struct RunFolder;

struct GateMetric {
    std::string name;             // "loss", "success/graph"
    std::optional<double> value;  // absent: the run has no such number (null in its files)
    bool rate = false;            // a fraction in [0, 1], shown as a percentage
    // loss and reconstruction: what they measure (run_objective below); "" for the others. Two
    // runs' values of a metric compare only when these are equal.
    std::string objective;
};

// What a run's loss and reconstruction measure, from RUN/config.json. The options are read as
// the trainer reads them and written back, so a run from before an option existed matches a
// new run at that option's default.
struct RunObjective {
    std::string name;            // "bce" or "vae-gan", and " + temporal" when the run has the term
    std::string reconstruction;  // "bce", or "vae-gan" with its options (weights, discriminator)
    std::string loss;            // reconstruction, and the time-contrastive term's options
};
// throws InputError naming config.json and the field when an option has the wrong type.
RunObjective run_objective(const RunFolder& run);

// The run's gate metrics in summary order (run-wide first, then per planner).
std::vector<GateMetric> gate_metrics(const RunFolder& run);

enum class GateUnit { absolute, percent, points };

struct GateRule {
    std::string metric;  // as written: a full name or a per-planner base name
    int worse = -1;      // -1: a decrease is worse; +1: an increase
    double amount = 0;   // >= 0, in `unit`
    GateUnit unit = GateUnit::absolute;
    std::string text;  // the rule as written, e.g. "success:-2pt"
};

// throws InputError("--fail-on: '<item>': expected …") for an empty SPEC, an item without
// NAME:CHANGE, an unknown metric, a change without sign or number, or `pt` on a non-rate.
std::vector<GateRule> parse_fail_on(const std::string& spec);

enum class GateStatus { pass, regression, missing };

struct GateFinding {
    GateStatus status = GateStatus::pass;
    std::string metric;  // full metric name
    std::string rule;    // GateRule::text that judged it
    std::optional<double> baseline, value;
    std::string detail;  // "0.9 → 0.65 (−25pt; allowed −2pt)" or "absent from RUN"
};

// Every metric each rule matches in either run, judged; regressions and missing first.
// baseline_name / run_name name the runs in `detail`.
std::vector<GateFinding> evaluate_gate(const std::vector<GateMetric>& baseline,
                                       const std::vector<GateMetric>& run,
                                       const std::vector<GateRule>& rules,
                                       const std::string& baseline_name,
                                       const std::string& run_name);

// True when no finding is a regression or missing.
bool gate_passes(const std::vector<GateFinding>& findings);

}  // namespace lm

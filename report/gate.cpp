#include "report/gate.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/model/temporal.h"
#include "core/model/vaegan.h"
#include "core/nav/session.h"
#include "report/html.h"
#include "report/run_folder.h"

namespace lm {

using nlohmann::json;

namespace {

struct MetricKind {
    const char* name;
    bool rate;
    bool per_planner;
};

// Every gate metric name; per-planner ones are written "<name>/<planner>".
constexpr MetricKind k_metrics[] = {
    {"loss", false, false},
    {"reconstruction", false, false},
    {"kl", false, false},
    {"epochs", false, false},
    {"train_seconds", false, false},
    {"train_images_per_s", false, false},
    {"gradient_ratio", false, false},
    {"ssim", false, false},
    {"success", true, true},
    {"spl", true, true},
    {"success_shortcut", true, true},
    {"spl_shortcut", true, true},
    {"shortcut_precision", true, true},
    {"distinct_ratio", false, true},
    {"length_ratio", false, true},
    {"ms_per_plan", false, true},
    {"localisation_rate", true, false},
    {"novel_success", true, true},
    {"novel_spl", true, true},
};

const MetricKind* find_kind(const std::string& base) {
    for (const auto& k : k_metrics)
        if (base == k.name) return &k;
    return nullptr;
}

std::string base_name(const std::string& metric) {
    return metric.substr(0, metric.find('/'));
}

std::optional<double> number_of(const json& value) {
    if (value.is_number()) return value.get<double>();
    return std::nullopt;
}

void add(std::vector<GateMetric>& out, const std::string& name, std::optional<double> value,
         std::string objective = "") {
    const MetricKind* kind = find_kind(base_name(name));
    out.push_back({name, value, kind && kind->rate, std::move(objective)});
}

void add_training(const RunFolder& run, std::vector<GateMetric>& out) {
    const bool history = !run.history.empty();
    const auto& last = history ? run.history.back() : HistoryRow{};
    const RunObjective objective = run_objective(run);
    add(out, "loss", history ? std::optional(last.loss) : std::nullopt, objective.loss);
    add(out, "reconstruction", history ? std::optional(last.reconstruction) : std::nullopt,
        objective.reconstruction);
    add(out, "kl", history ? std::optional(last.kl) : std::nullopt);
    add(out, "epochs", history ? std::optional(double(last.epoch)) : std::nullopt);
    const double seconds = run.training_seconds();
    add(out, "train_seconds", history ? std::optional(seconds) : std::nullopt);
    std::optional<double> frames = number_of(json_field(run.config, "frames"));
    if (!frames && run.data_found && !run.frame_files.empty())
        frames = double(run.frame_files.size());
    std::optional<double> rate;
    if (history && frames && seconds > 0) rate = *frames * double(run.history.size()) / seconds;
    add(out, "train_images_per_s", rate);
    if (run.sharpness) {  // runs trained before sharpness.json existed have none
        add(out, "gradient_ratio", number_of(json_field(*run.sharpness, "gradient_ratio")));
        add(out, "ssim", number_of(json_field(*run.sharpness, "ssim")));
    }
}

void add_benchmark(const json& bench, std::vector<GateMetric>& out) {
    static const std::pair<const char*, const char*> k_fields[] = {
        {"success", "followable_rate"},
        {"spl", "spl"},
        {"success_shortcut", "success_shortcut"},
        {"spl_shortcut", "spl_shortcut"},
        {"distinct_ratio", "median_distinct_ratio"},
        {"length_ratio", "median_length_ratio"},
        {"ms_per_plan", "ms_per_plan"}};
    for (const auto& planner : json_field(bench, "planners")) {
        const std::string method = benchmark_entry_name(bench, planner);
        for (const auto& [name, key] : k_fields)
            add(out, std::string(name) + "/" + method, number_of(json_field(planner, key)));
        const json& graph = json_field(planner, "graph");
        if (graph.is_object())
            add(out, "shortcut_precision/" + method,
                number_of(json_field(graph, "shortcut_precision")));
    }
    const json& novel = json_field(bench, "novel");
    if (!novel.is_object()) return;
    add(out, "localisation_rate", number_of(json_field(novel, "localisation_rate")));
    for (const auto& planner : json_field(novel, "planners")) {
        const std::string method = benchmark_entry_name(bench, planner);
        add(out, "novel_success/" + method, number_of(json_field(planner, "success")));
        add(out, "novel_spl/" + method, number_of(json_field(planner, "spl")));
    }
}

std::string known_names() {
    std::string s;
    for (const auto& k : k_metrics)
        s += std::string(s.empty() ? "" : ", ") + k.name + (k.per_planner ? "[/PLANNER]" : "");
    return s;
}

GateRule parse_rule(const std::string& item) {
    auto fail = [&](const std::string& what) -> GateRule {
        throw_input_error("--fail-on: '" + item + "'", what);
    };
    const size_t colon = item.rfind(':');
    if (colon == std::string::npos || colon == 0)
        return fail("expected NAME:CHANGE, e.g. success:-2pt or loss:+1%");
    GateRule rule;
    rule.text = item;
    rule.metric = item.substr(0, colon);
    const std::string base = base_name(rule.metric);
    const MetricKind* kind = find_kind(base);
    if (!kind) return fail("expected a metric name, one of " + known_names());
    if (rule.metric.size() > base.size() &&
        (!kind->per_planner || rule.metric.size() == base.size() + 1))
        return fail("expected '" + base + "'" +
                    (kind->per_planner ? " or '" + base + "/PLANNER'" : " (not per planner)"));
    std::string change = item.substr(colon + 1);
    if (change.empty() || (change[0] != '-' && change[0] != '+'))
        return fail("expected the change to start with - (a drop is worse) or + (a rise is worse)");
    rule.worse = change[0] == '-' ? -1 : +1;
    change = change.substr(1);
    if (change.size() >= 2 && change.compare(change.size() - 2, 2, "pt") == 0) {
        if (!kind->rate)
            return fail(
                "expected an absolute or % change: 'pt' (percentage points) is for rates only");
        rule.unit = GateUnit::points;
        change.resize(change.size() - 2);
    } else if (!change.empty() && change.back() == '%') {
        rule.unit = GateUnit::percent;
        change.pop_back();
    }
    char* end = nullptr;
    rule.amount = change.empty() ? -1 : std::strtod(change.c_str(), &end);
    if (change.empty() || end != change.c_str() + change.size() || !(rule.amount >= 0) ||
        !std::isfinite(rule.amount))
        return fail("expected a non-negative number after the sign, then nothing, % or pt");
    return rule;
}

bool rule_matches(const GateRule& rule, const std::string& metric) {
    return metric == rule.metric ||
           (rule.metric.find('/') == std::string::npos && base_name(metric) == rule.metric &&
            metric.size() > rule.metric.size());
}

std::string change_text(double amount, GateUnit unit) {
    if (unit == GateUnit::percent) return html::number(amount) + "%";
    if (unit == GateUnit::points) return html::number(amount) + "pt";
    return html::number(amount);
}

// Judges one metric present in both runs.
GateFinding judge(const GateRule& rule, const std::string& metric, double base, double value) {
    GateFinding f;
    f.metric = metric;
    f.rule = rule.text;
    f.baseline = base;
    f.value = value;
    const double diff = value - base;
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
    auto signed_text = [](double v, const char* unit) {
        std::string text = v > 0 ? "+" : "";
        text += html::number(v);
        return text + unit;
    };
    double worse = rule.worse * diff;  // > 0: moved the bad way, in the metric's units
    std::string moved;
    if (rule.unit == GateUnit::percent) {
        const double relative = base != 0 ? 100.0 * diff / std::fabs(base)
                                          : (diff == 0 ? 0 : HUGE_VAL * (diff > 0 ? 1 : -1));
        worse = rule.worse * relative;
        moved = std::isfinite(relative) ? signed_text(relative, "%") : "from 0";
    } else if (rule.unit == GateUnit::points) {
        worse *= 100;
        moved = signed_text(100 * diff, "pt");
    } else {
        moved = signed_text(diff, "");
    }
    const double eps = 1e-9 * std::max(1.0, rule.amount);
    f.status = worse > rule.amount + eps ? GateStatus::regression : GateStatus::pass;
    f.detail = html::number(base) + " → " + html::number(value) + " (" + moved + "; allowed " +
               (rule.worse < 0 ? "−" : "+") + change_text(rule.amount, rule.unit) + ")";
    return f;
}

int status_rank(GateStatus s) {
    return s == GateStatus::regression ? 0 : s == GateStatus::missing ? 1 : 2;
}

}  // namespace

RunObjective run_objective(const RunFolder& run) {
    const std::string config = (run.dir / "config.json").string();
    RunObjective o{"bce", "bce", ""};  // no "loss": the thesis's
    if (const json& loss = json_field(run.config, "loss"); loss.is_string() && loss != "bce") {
        o.name = loss.get<std::string>();
        o.reconstruction =
            o.name + " " +
            to_json(vaegan_from_json(json_field(run.config, "vaegan"), config + ": vaegan")).dump();
    }
    o.loss = o.reconstruction;
    if (const json& temporal = json_field(run.config, "temporal"); temporal.is_object()) {
        o.name += " + temporal";
        o.loss +=
            " + temporal " + to_json(temporal_from_json(temporal, config + ": temporal")).dump();
    }
    return o;
}

std::vector<GateMetric> gate_metrics(const RunFolder& run) {
    std::vector<GateMetric> out;
    add_training(run, out);
    if (run.benchmark) add_benchmark(*run.benchmark, out);
    return out;
}

std::vector<GateRule> parse_fail_on(const std::string& spec) {
    std::vector<GateRule> rules;
    size_t start = 0;
    while (start <= spec.size()) {
        const size_t comma = std::min(spec.find(',', start), spec.size());
        std::string item = spec.substr(start, comma - start);
        item.erase(0, item.find_first_not_of(' '));
        item.erase(item.find_last_not_of(' ') + 1);
        if (item.empty())
            throw_input_error("--fail-on: '" + spec + "'",
                              "expected NAME:CHANGE items separated by commas, none empty");
        rules.push_back(parse_rule(item));
        start = comma + 1;
    }
    return rules;
}

std::vector<GateFinding> evaluate_gate(const std::vector<GateMetric>& baseline,
                                       const std::vector<GateMetric>& run,
                                       const std::vector<GateRule>& rules,
                                       const std::string& baseline_name,
                                       const std::string& run_name) {
    auto find = [](const std::vector<GateMetric>& metrics,
                   const std::string& name) -> const GateMetric* {
        for (const auto& m : metrics)
            if (m.name == name) return &m;
        return nullptr;
    };
    std::vector<GateFinding> out;
    for (const auto& rule : rules) {
        std::vector<std::string>
            names;  // every matching metric of either run, baseline order first
        for (const auto* metrics : {&baseline, &run})
            for (const auto& m : *metrics)
                if (rule_matches(rule, m.name) &&
                    std::find(names.begin(), names.end(), m.name) == names.end())
                    names.push_back(m.name);
        if (names.empty())
            names.push_back(rule.metric);  // matches nothing at all: named as missing
        for (const auto& name : names) {
            const GateMetric* b = find(baseline, name);
            const GateMetric* r = find(run, name);
            if (b && r && b->value && r->value && b->objective == r->objective) {
                out.push_back(judge(rule, name, *b->value, *r->value));
                continue;
            }
            GateFinding f;
            f.status = GateStatus::missing;
            f.metric = name;
            f.rule = rule.text;
            if (b && b->value) f.baseline = b->value;
            if (r && r->value) f.value = r->value;
            const bool in_base = b && b->value, in_run = r && r->value;
            f.detail = in_base && in_run ? "not comparable: " + baseline_name + " and " + run_name +
                                               " were trained with different objectives"
                       : !in_base && !in_run
                           ? "absent from both " + baseline_name + " and " + run_name
                       : !in_base ? "absent from " + baseline_name + " (the baseline)"
                                  : "absent from " + run_name;
            out.push_back(f);
        }
    }
    std::stable_sort(out.begin(), out.end(), [](const GateFinding& a, const GateFinding& b) {
        return status_rank(a.status) < status_rank(b.status);
    });
    return out;
}

bool gate_passes(const std::vector<GateFinding>& findings) {
    return std::all_of(findings.begin(), findings.end(),
                       [](const GateFinding& f) { return f.status == GateStatus::pass; });
}

}  // namespace lm

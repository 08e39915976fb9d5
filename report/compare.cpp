#include "report/compare.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/image.h"
#include "core/data/dataset.h"
#include "core/model/sharpness.h"
#include "core/model/vae.h"
#include "core/nav/session.h"
#include "render/figures/figures.h"
#include "render/gl/png.h"
#include "report/gate.h"
#include "report/html.h"
#include "report/run_folder.h"

namespace lm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const json& field(const json& object, const std::string& key) {
    return json_field(object, key);
}

// The last history row's member, null without history.
template <class T>
json last_epoch(const RunFolder& run, T HistoryRow::*member) {
    return run.history.empty() ? json(nullptr) : json(run.history.back().*member);
}

// Run-wide metrics, one row each in the training table: label, and the value of one run
// (null when absent).
struct RunMetric {
    const char* label;
    json (*value)(const RunFolder& run);
    std::string RunObjective::*objective = nullptr;  // what it measures (gate.h), when it varies
};
const RunMetric k_training_metrics[] = {
    {"final loss (−ELBO, nats)",
     [](const RunFolder& r) { return last_epoch(r, &HistoryRow::loss); }, &RunObjective::loss},
    {"final reconstruction",
     [](const RunFolder& r) { return last_epoch(r, &HistoryRow::reconstruction); },
     &RunObjective::reconstruction},
    {"final KL", [](const RunFolder& r) { return last_epoch(r, &HistoryRow::kl); }},
    {"epochs", [](const RunFolder& r) { return last_epoch(r, &HistoryRow::epoch); }},
    {"training time (s)",
     [](const RunFolder& r) {
         return r.history.empty() ? json(nullptr) : json(r.training_seconds());
     }},
};

// Fields of a plan's "metrics" (RUN/plans/*.json), one row per plan and field that some run has.
const char* const k_plan_metrics[] = {"distinct_frames", "distinct_ratio", "max_step_m",
                                      "max_heading_deg", "followable",     "length_ratio"};

// Fields of a benchmark.json planner, one row per planner and field.
const char* const k_benchmark_metrics[] = {"followable_rate", "median_distinct_ratio",
                                           "median_max_step_m", "median_length_ratio",
                                           "ms_per_plan"};

void flatten(const json& value, const std::string& prefix,
             std::vector<std::pair<std::string, json>>& out) {
    if (value.is_object() && !value.empty()) {
        for (auto it = value.begin(); it != value.end(); ++it)
            flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    } else {
        out.emplace_back(prefix, value);
    }
}

void add_unique(std::vector<std::string>& list, const std::string& item) {
    if (std::find(list.begin(), list.end(), item) == list.end()) list.push_back(item);
}

std::string signed_number(double value) {
    std::string out = value > 0 ? "+" : "";
    return out += html::number(value);
}

// Absolute and relative change of `value` against `base`, as text ("" when not comparable).
std::string delta_text(const json& base, const json& value) {
    auto as_number = [](const json& v, double& out) {
        if (v.is_number())
            out = v.get<double>();
        else if (v.is_boolean())
            out = v.get<bool>() ? 1 : 0;
        else
            return false;
        return true;
    };
    double a = 0, b = 0;
    if (!as_number(base, a) || !as_number(value, b)) return "";
    if (a == b) return "no change";
    std::string text = "Δ " + signed_number(b - a);
    if (a != 0) text += " (" + signed_number(100.0 * (b - a) / std::fabs(a)) + "%)";
    return text;
}

// A metric row from one value per run, with each value's change against the first run's.
MetricRow metric_row(const std::string& name, std::vector<json> values) {
    MetricRow row{name, std::move(values), {}};
    for (size_t i = 0; i < row.values.size(); ++i)
        row.deltas.push_back(i == 0 ? "" : delta_text(row.values[0], row.values[i]));
    return row;
}

Image8 as_rgb(const Image8& image) {
    if (image.channels == 3) return image;
    Image8 out(image.width, image.height, 3);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < 3; ++c)
                out.at(x, y, c) = image.at(x, y, image.channels == 1 ? 0 : c);
    return out;
}

// Each run under a name unique within the comparison.
std::vector<ComparedRun> compared_runs(const std::vector<RunFolder>& runs) {
    std::vector<ComparedRun> out;
    for (size_t i = 0; i < runs.size(); ++i) {
        ComparedRun run;
        run.name = runs[i].name;
        if (std::count_if(runs.begin(), runs.end(),
                          [&](const RunFolder& r) { return r.name == run.name; }) > 1)
            run.name += " #" + std::to_string(i + 1);
        run.dir = runs[i].dir;
        run.latent_size = runs[i].latent_size();
        run.figures = runs[i].figures.size();
        run.plans = runs[i].plans.size();
        out.push_back(run);
    }
    return out;
}

// Every run after the first judged against the first (empty without rules).
std::vector<GateOutcome> gate_outcomes(const std::vector<std::vector<GateMetric>>& values,
                                       const std::vector<ComparedRun>& runs,
                                       const std::vector<GateRule>& rules) {
    std::vector<GateOutcome> gate;
    if (rules.empty()) return gate;
    for (size_t i = 1; i < runs.size(); ++i)
        gate.push_back(
            {runs[i].name, evaluate_gate(values[0], values[i], rules, runs[0].name, runs[i].name)});
    return gate;
}

// What stands for a delta between values of different objectives (gate.h).
constexpr const char* k_other_objective = "another objective, no delta";

// "0.45 (Δ -45pt (-50%))" for rates, "135 (Δ +10 (+8%))" otherwise; "—" when absent.
std::string gate_value_text(const std::vector<std::optional<double>>& values,
                            const std::vector<std::string>& objectives, bool rate, size_t i) {
    if (!values[i]) return "—";
    std::string text = html::number(*values[i]);
    if (i == 0 || !values[0]) return text;
    if (objectives[i] != objectives[0]) return text + " (" + k_other_objective + ")";
    const double a = *values[0], b = *values[i];
    if (a == b) return text;
    std::string delta =
        rate ? "Δ " + std::string(b > a ? "+" : "") + html::number(100 * (b - a)) + "pt"
             : "Δ " + signed_number(b - a);
    if (a != 0) delta += " (" + signed_number(100.0 * (b - a) / std::fabs(a)) + "%)";
    return text + " (" + delta + ")";
}

// Gate metrics of every run as rows: names in first-seen order, marked where the gate failed.
std::vector<GateMetricRow> gate_metric_rows(const std::vector<std::vector<GateMetric>>& per_run,
                                            const std::vector<GateOutcome>& gate) {
    struct Values {
        std::string name;
        bool rate = false;
        std::vector<std::optional<double>> values;
        std::vector<std::string> objectives;
    };
    std::vector<Values> table;
    for (size_t i = 0; i < per_run.size(); ++i)
        for (const auto& m : per_run[i]) {
            auto it = std::find_if(table.begin(), table.end(),
                                   [&](const Values& r) { return r.name == m.name; });
            if (it == table.end()) {
                table.push_back({m.name, m.rate, std::vector<std::optional<double>>(per_run.size()),
                                 std::vector<std::string>(per_run.size())});
                it = table.end() - 1;
            }
            it->values[i] = m.value;
            it->objectives[i] = m.objective;
        }
    std::map<std::string, GateStatus> marks;
    for (const auto& outcome : gate)
        for (const auto& f : outcome.findings)
            if (f.status != GateStatus::pass && !marks.count(f.metric)) marks[f.metric] = f.status;
    std::vector<GateMetricRow> rows;
    for (const auto& entry : table) {
        GateMetricRow row;
        row.name = entry.name;
        if (const auto mark = marks.find(entry.name); mark != marks.end()) row.mark = mark->second;
        for (size_t i = 0; i < entry.values.size(); ++i)
            row.texts.push_back(gate_value_text(entry.values, entry.objectives, entry.rate, i));
        rows.push_back(row);
    }
    return rows;
}

// Runs that are not comparable like for like: different latent sizes or data sets.
std::vector<std::string> comparability_warnings(const std::vector<RunFolder>& runs,
                                                const std::vector<ComparedRun>& compared) {
    std::vector<json> latents, hashes;
    for (size_t i = 0; i < runs.size(); ++i) {
        latents.push_back(compared[i].latent_size);
        const json& hash = field(runs[i].config, "data_hash");
        hashes.push_back(hash.is_null() ? field(runs[i].config, "data") : hash);
    }
    auto all_same = [](const std::vector<json>& values) {
        return std::all_of(values.begin(), values.end(),
                           [&](const json& v) { return v == values.front(); });
    };
    std::vector<std::string> warnings;
    if (!all_same(latents)) {
        std::string text = "The runs have different latent sizes (";
        for (size_t i = 0; i < runs.size(); ++i)
            text += (i ? ", " : "") + compared[i].name + ": " + html::value_text(latents[i]);
        warnings.push_back(text +
                           "): latent-space figures and distances are not directly comparable.");
    }
    std::vector<json> names, losses, reconstructions;
    for (const auto& run : runs) {
        const RunObjective o = run_objective(run);
        names.push_back(o.name);
        losses.push_back(o.loss);
        reconstructions.push_back(o.reconstruction);
    }
    if (!all_same(losses)) {
        // Same names: the vae-gan weights or the temporal settings differ.
        std::string text = all_same(names) ? "The runs were trained with other settings of one "
                                             "objective ("
                                           : "The runs were trained with different objectives (";
        for (size_t i = 0; i < runs.size(); ++i)
            text += (i ? ", " : "") + compared[i].name + ": " + names[i].get<std::string>();
        // The temporal term is part of the loss only: with the same reconstruction term, the
        // reconstruction still compares.
        const std::string what =
            all_same(reconstructions) ? "loss measures" : "loss and reconstruction measure";
        warnings.push_back(text + "): their " + what +
                           " different sums, so no delta is shown between them and a gate on "
                           "them reports them not comparable.");
    }
    if (!all_same(hashes))
        warnings.push_back(
            "The runs were trained on different data sets (data hashes differ): frame numbers, "
            "routes and losses refer to different tours.");
    return warnings;
}

// Every config key of any run (first-seen order) with each run's value.
std::vector<ParameterRow> parameter_rows(const std::vector<RunFolder>& runs) {
    std::vector<std::string> keys;
    std::vector<std::map<std::string, json>> params(runs.size());
    for (size_t i = 0; i < runs.size(); ++i) {
        std::vector<std::pair<std::string, json>> items;
        flatten(runs[i].config, "", items);
        for (auto& [key, value] : items) {
            add_unique(keys, key);
            params[i][key] = value;
        }
    }
    std::vector<ParameterRow> rows;
    for (const auto& key : keys) {
        ParameterRow row{key, {}, false};
        for (size_t i = 0; i < runs.size(); ++i) {
            auto it = params[i].find(key);
            row.values.push_back(it == params[i].end() ? json("(absent)") : it->second);
            row.differs = row.differs || row.values[i] != row.values[0];
        }
        rows.push_back(row);
    }
    return rows;
}

MetricTable training_table(const std::vector<RunFolder>& runs) {
    MetricTable table{"Training (last row of history.csv)", {}};
    std::vector<RunObjective> objectives;
    for (const auto& run : runs) objectives.push_back(run_objective(run));
    for (const RunMetric& metric : k_training_metrics) {
        std::vector<json> values;
        for (const auto& run : runs) values.push_back(metric.value(run));
        MetricRow row = metric_row(metric.label, values);
        for (size_t i = 1; metric.objective && i < runs.size(); ++i)
            if (objectives[i].*metric.objective != objectives[0].*metric.objective &&
                !values[i].is_null() && !values[0].is_null())
                row.deltas[i] = k_other_objective;
        table.rows.push_back(row);
    }
    return table;
}

// The reconstructions' sharpness (RUN/sharpness.json) and a vae-gan run's discriminator loss:
// rows only for what some run has, so comparisons of runs without them are unchanged.
MetricTable sharpness_table(const std::vector<RunFolder>& runs) {
    MetricTable table{"Reconstruction sharpness (sharpness.json) and the discriminator", {}};
    for (const char* key : {"gradient_ratio", "ssim"}) {
        std::vector<json> values;
        bool any = false;
        for (const auto& run : runs) {
            values.push_back(run.sharpness ? field(*run.sharpness, key) : json(nullptr));
            any = any || !values.back().is_null();
        }
        if (any) table.rows.push_back(metric_row(key, values));
    }
    std::vector<json> values;
    bool any = false;
    for (const auto& run : runs) {
        const bool has = !run.history.empty() && run.history.back().discriminator;
        values.push_back(has ? json(*run.history.back().discriminator) : json(nullptr));
        any = any || has;
    }
    if (any) table.rows.push_back(metric_row("final discriminator loss", values));
    return table;
}

bool is_vaegan(const RunFolder& run) {
    return field(run.config, "loss") == json("vae-gan");
}

// DIR/reconstructions-compare.png when the runs hold a bce and a vae-gan model: the first bce
// run's frames (ten of the frames sharpness.json measures), under them the reconstructions of
// that run and of every vae-gan run of the same frame size. Returns "" when not drawn.
std::string reconstructions_compare(const std::vector<RunFolder>& runs,
                                    const std::vector<ComparedRun>& names, const fs::path& out,
                                    std::vector<std::string>& warnings) {
    const fs::path file = out / "reconstructions-compare.png";
    std::error_code ec;
    fs::remove(file, ec);
    std::optional<std::size_t> bce;
    std::vector<std::size_t> gans;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        if (!runs[i].has_model) continue;
        if (is_vaegan(runs[i]))
            gans.push_back(i);
        else if (!bce)
            bce = i;
    }
    if (!bce || gans.empty()) return "";
    const RunFolder& base = runs[*bce];
    if (!base.data_found || base.frame_files.empty()) {
        warnings.push_back("reconstructions-compare.png not drawn: " + base.name +
                           " has no data set frames");
        return "";
    }
    const Vae bce_vae = load_vae(base.model_file());
    const VaeConfig c = bce_vae.config();
    const int count = int(base.frame_files.size());
    const std::vector<int> measured = sharpness_frames(count);
    std::vector<int> picked;
    for (std::size_t i = 0; i < measured.size();
         i += std::max<std::size_t>(1, measured.size() / 10))
        if (picked.size() < 10) picked.push_back(measured[i]);
    MatrixRf frames(Eigen::Index(picked.size()), c.channels * c.width * c.height);
    std::vector<int> numbers;
    for (std::size_t i = 0; i < picked.size(); ++i) {
        const std::vector<float> chw =
            to_chw(load_image(base.frame_files[std::size_t(picked[i])], c.width, c.height));
        std::copy(chw.begin(), chw.end(), frames.row(Eigen::Index(i)).data());
        numbers.push_back(picked[i] + 1);
    }
    auto reconstruct = [&](const Vae& vae) {
        MatrixRf mu, logvar;
        vae.encode(frames, mu, logvar);
        return vae.decode(mu);
    };
    std::vector<ReconstructionRow> rows;
    rows.push_back({"bce: " + names[*bce].name, reconstruct(bce_vae)});
    for (std::size_t g : gans) {
        const Vae vae = load_vae(runs[g].model_file());
        const VaeConfig gc = vae.config();
        if (gc.width != c.width || gc.height != c.height || gc.channels != c.channels) {
            warnings.push_back("reconstructions-compare.png leaves out " + names[g].name +
                               ": its model sees another frame size");
            continue;
        }
        rows.push_back({"vae-gan: " + names[g].name, reconstruct(vae)});
    }
    if (rows.size() < 2) return "";
    save_figure(file,
                reconstructions_compare_figure(frames, rows, numbers,
                                               TileShape{c.width, c.height, c.channels}),
                {{"figure", "reconstructions-compare"}});
    return file.filename().string();
}

// The similarity a plan or benchmark matched its decoded points with: "euclidean", "feature
// (discriminator)", ...; null when the file does not say.
json similarity_of(const json& j) {
    const json name = field(j, "similarity");
    if (!name.is_string()) return nullptr;
    const json space = field(j, "feature_space");
    return space.is_string() ? json(name.get<std::string>() + " (" + space.get<std::string>() + ")")
                             : name;
}

// A benchmark's similarities: similarity_of for one, "euclidean, feature (discriminator)" for
// a benchmark that matched the decoded planners' routes under several.
json benchmark_similarity_of(const json& bench) {
    const json names = field(bench, "similarities");
    if (!names.is_array() || names.size() < 2) return similarity_of(bench);
    const json space = field(bench, "feature_space");
    std::string text;
    for (const auto& name : names) {
        if (!text.empty()) text += ", ";
        text += html::value_text(name);
        if (name == "feature" && space.is_string()) text += " (" + space.get<std::string>() + ")";
    }
    return text;
}

// A row of the similarities, when some run's is not the default euclidean (so runs planned
// with --similarity feature are labelled beside their metrics).
void add_similarity_row(MetricTable& table, const std::string& name, std::vector<json> values) {
    if (std::any_of(values.begin(), values.end(),
                    [](const json& v) { return v.is_string() && v != "euclidean"; }))
        table.rows.push_back(metric_row(name, std::move(values)));
}

// One row per plan ("key method", first-seen order) and plan metric that some run has.
MetricTable plan_table(const std::vector<RunFolder>& runs) {
    std::vector<std::string> plan_ids;
    for (const auto& run : runs)
        for (const auto& plan : run.plans) add_unique(plan_ids, plan.key + " " + plan.label);
    MetricTable table{"Plans (RUN/plans/*.json metrics)", {}};
    for (const auto& id : plan_ids) {
        std::vector<json> similarities;
        for (const auto& run : runs) {
            json value = nullptr;
            for (const auto& plan : run.plans)
                if (plan.key + " " + plan.label == id) value = similarity_of(plan.json);
            similarities.push_back(value);
        }
        add_similarity_row(table, id + ": similarity", similarities);
        for (const char* metric : k_plan_metrics) {
            std::vector<json> values;
            for (const auto& run : runs) {
                json value = nullptr;
                for (const auto& plan : run.plans)
                    if (plan.key + " " + plan.label == id)
                        value = field(field(plan.json, "metrics"), metric);
                values.push_back(value);
            }
            if (std::any_of(values.begin(), values.end(),
                            [](const json& v) { return !v.is_null(); }))
                table.rows.push_back(metric_row(id + ": " + metric, values));
        }
    }
    return table;
}

// One row per benchmarked planner (first-seen order) and benchmark metric.
MetricTable benchmark_table(const std::vector<RunFolder>& runs) {
    std::vector<std::string> planners;
    for (const auto& run : runs)
        if (run.benchmark)
            for (const auto& p : (*run.benchmark)["planners"])
                add_unique(planners, benchmark_entry_name(*run.benchmark, p));
    MetricTable table{"Benchmark (benchmark.json)", {}};
    std::vector<json> similarities;
    for (const auto& run : runs)
        similarities.push_back(run.benchmark ? benchmark_similarity_of(*run.benchmark)
                                             : json(nullptr));
    add_similarity_row(table, "similarity", similarities);
    for (const auto& method : planners)
        for (const char* metric : k_benchmark_metrics) {
            std::vector<json> values;
            for (const auto& run : runs) {
                json value = nullptr;
                if (run.benchmark)
                    for (const auto& p : (*run.benchmark)["planners"])
                        if (benchmark_entry_name(*run.benchmark, p) == method)
                            value = field(p, metric);
                values.push_back(value);
            }
            table.rows.push_back(metric_row(method + ": " + metric, values));
        }
    return table;
}

// One figure across the runs: copies under DIR/img/ and difference images under DIR/diff/
// when at least two runs have it.
ComparedFigure compare_figure(const std::string& file, const std::vector<RunFolder>& runs,
                              const fs::path& out) {
    ComparedFigure figure;
    figure.file = file;
    for (size_t i = 0; i < runs.size(); ++i)
        if (runs[i].has_figure(file)) figure.holders.push_back(i);
    if (figure.holders.size() < 2) return figure;
    const size_t base = figure.holders.front();
    const PngFile base_png = read_png(runs[base].figure_path(file));
    for (size_t i : figure.holders) {
        FigureCopy copy{i, "img/run" + std::to_string(i + 1) + "/" + file, std::nullopt};
        write_file_atomic(out / copy.path, read_file(runs[i].figure_path(file)));
        copy.size = html::png_size(out / copy.path);
        figure.copies.push_back(copy);
    }
    for (size_t i : figure.holders) {
        if (i == base) continue;
        const PngFile other = read_png(runs[i].figure_path(file));
        FigureDifference difference;
        difference.run = i;
        difference.width = other.image.width;
        difference.height = other.image.height;
        difference.base_width = base_png.image.width;
        difference.base_height = base_png.image.height;
        if (difference.width == difference.base_width &&
            difference.height == difference.base_height) {
            const ImageDifference diff = image_difference(base_png.image, other.image);
            difference.path = "diff/" + fs::path(file).stem().string() + ".run" +
                              std::to_string(i + 1) + "-vs-run" + std::to_string(base + 1) + ".png";
            PngOptions png_options;
            png_options.text["figure"] = "difference " + file;
            png_options.text["gain"] = std::to_string(k_diff_gain);
            write_png(out / difference.path, diff.image, png_options);
            difference.max_difference = diff.max_difference;
            difference.mean_difference = diff.mean_difference;
        }
        figure.differences.push_back(difference);
    }
    return figure;
}

// Every figure of any run, in natural order, compared across the runs that have it.
std::vector<ComparedFigure> compare_figures(const std::vector<RunFolder>& runs,
                                            const fs::path& out) {
    std::vector<std::string> files;
    for (const auto& run : runs)
        for (const auto& file : run.figures) add_unique(files, file);
    std::sort(files.begin(), files.end(), natural_less);
    std::error_code ec;
    fs::remove_all(out / "img", ec);
    fs::remove_all(out / "diff", ec);
    std::vector<ComparedFigure> figures;
    for (const auto& file : files) figures.push_back(compare_figure(file, runs, out));
    return figures;
}

}  // namespace

const char* gate_status_word(GateStatus s) {
    return s == GateStatus::regression ? "regression"
           : s == GateStatus::missing  ? "missing"
                                       : "pass";
}

std::string gate_verdict(const GateOutcome& outcome) {
    const auto count = [&](GateStatus s) {
        return std::count_if(outcome.findings.begin(), outcome.findings.end(),
                             [&](const GateFinding& f) { return f.status == s; });
    };
    const auto regressions = count(GateStatus::regression), missing = count(GateStatus::missing);
    if (regressions + missing == 0)
        return "passed: " + std::to_string(outcome.findings.size()) +
               " gated metrics, none regressed";
    return "FAILED: " + std::to_string(regressions) + " regressed, " + std::to_string(missing) +
           " missing";
}

ImageDifference image_difference(const Image8& a_in, const Image8& b_in, int gain) {
    LM_CHECK(a_in.width == b_in.width && a_in.height == b_in.height,
             "image_difference needs same-sized images");
    const Image8 a = as_rgb(a_in), b = as_rgb(b_in);
    ImageDifference result;
    result.image = Image8(a.width, a.height, 3);
    double total = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        const int d = std::abs(int(a.data[i]) - int(b.data[i]));
        result.max_difference = std::max(result.max_difference, d);
        total += d;
        result.image.data[i] = static_cast<std::uint8_t>(std::min(255, d * gain));
    }
    result.mean_difference = a.data.empty() ? 0 : total / double(a.data.size());
    return result;
}

Comparison build_comparison(const std::vector<fs::path>& run_dirs, const fs::path& out,
                            const CompareOptions& options) {
    if (run_dirs.size() < 2) throw_input_error("compare", "expected at least two run folders");
    std::vector<RunFolder> runs;
    for (const auto& dir : run_dirs) runs.push_back(read_run_folder(dir));
    Comparison comparison;
    comparison.runs = compared_runs(runs);
    std::vector<std::vector<GateMetric>> gate_values;
    for (const auto& run : runs) gate_values.push_back(gate_metrics(run));
    comparison.gate = gate_outcomes(gate_values, comparison.runs, options.fail_on);
    comparison.gate_metrics = gate_metric_rows(gate_values, comparison.gate);
    comparison.warnings = comparability_warnings(runs, comparison.runs);
    comparison.all_parameters = options.all_parameters;
    comparison.parameters = parameter_rows(runs);
    comparison.metrics = {training_table(runs), sharpness_table(runs), plan_table(runs),
                          benchmark_table(runs)};
    comparison.figures = compare_figures(runs, out);
    comparison.reconstructions =
        reconstructions_compare(runs, comparison.runs, out, comparison.warnings);
    return comparison;
}

CompareResult write_comparison(const std::vector<fs::path>& run_dirs, const fs::path& out,
                               const CompareOptions& options) {
    const Comparison comparison = build_comparison(run_dirs, out, options);
    CompareResult result;
    result.index = out / "index.html";
    write_file_atomic(result.index, comparison_html(comparison));
    result.summary = out / "summary.md";
    write_file_atomic(result.summary, comparison_markdown(comparison));
    for (const auto& row : comparison.parameters)
        if (row.differs) result.differing_parameters.push_back(row.key);
    result.warnings = comparison.warnings;
    for (const auto& figure : comparison.figures)
        for (const auto& difference : figure.differences)
            if (!difference.path.empty()) result.difference_images.push_back(out / difference.path);
    result.gate = comparison.gate;
    for (const auto& outcome : comparison.gate)
        result.gate_failed = result.gate_failed || !gate_passes(outcome.findings);
    return result;
}

}  // namespace lm

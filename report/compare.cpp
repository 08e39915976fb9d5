#include "report/compare.h"
#include "core/common/version.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "render/gl/png.h"
#include "report/gate.h"
#include "report/html.h"
#include "report/run_folder.h"

namespace lm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const json& k_null = json_null();

const json& field(const json& object, const std::string& key) {
    return json_field(object, key);
}

void flatten(const json& value, const std::string& prefix,
             std::vector<std::pair<std::string, json>>& out) {
    if (value.is_object() && !value.empty()) {
        for (auto it = value.begin(); it != value.end(); ++it)
            flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    } else {
        out.emplace_back(prefix, value);
    }
}

std::string signed_number(double value) {
    return (value > 0 ? "+" : "") + html::number(value);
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

// A metric row: the first run's value, then each other run's value with its delta.
struct MetricRow {
    std::string name;
    std::vector<json> values;  // one per run, null when absent
};

std::string metric_table(const std::vector<std::string>& run_names,
                         const std::vector<MetricRow>& rows, const std::string& caption) {
    std::vector<std::string> header = {"metric"};
    for (size_t i = 0; i < run_names.size(); ++i)
        header.push_back(run_names[i] + (i == 0 ? " (reference)" : ""));
    std::vector<std::vector<html::Cell>> cells;
    for (const auto& row : rows) {
        std::vector<html::Cell> line = {html::text_cell(row.name)};
        for (size_t i = 0; i < row.values.size(); ++i) {
            std::string content = html::escape(html::value_text(row.values[i]));
            if (i > 0) {
                const std::string delta = delta_text(row.values[0], row.values[i]);
                if (!delta.empty())
                    content += "<span class=\"delta\">" + html::escape(delta) + "</span>";
            }
            const json& v = row.values[i];
            line.push_back(html::raw_cell(content, v.is_number() || v.is_null() || v.is_boolean()));
        }
        cells.push_back(line);
    }
    return html::table(header, cells, caption);
}

json final_history(const RunFolder& run, const std::string& what) {
    if (run.history.empty()) return nullptr;
    const auto& last = run.history.back();
    if (what == "loss") return last.loss;
    if (what == "reconstruction") return last.reconstruction;
    if (what == "kl") return last.kl;
    if (what == "epochs") return last.epoch;
    return run.training_seconds();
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

std::string md_escape(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '|')
            out += "\\|";
        else
            out += c;
    }
    return out;
}

// Gate metrics of every run as rows: names in first-seen order, one value per run.
struct GateRow {
    std::string name;
    bool rate = false;
    std::vector<std::optional<double>> values;
};

std::vector<GateRow> gate_rows(const std::vector<std::vector<GateMetric>>& per_run) {
    std::vector<GateRow> rows;
    for (size_t i = 0; i < per_run.size(); ++i)
        for (const auto& m : per_run[i]) {
            auto it = std::find_if(rows.begin(), rows.end(),
                                   [&](const GateRow& r) { return r.name == m.name; });
            if (it == rows.end()) {
                rows.push_back(
                    {m.name, m.rate, std::vector<std::optional<double>>(per_run.size())});
                it = rows.end() - 1;
            }
            it->values[i] = m.value;
        }
    return rows;
}

// "0.45 (Δ -45pt (-50%))" for rates, "135 (Δ +10 (+8%))" otherwise; "—" when absent.
std::string gate_value_text(const GateRow& row, size_t i) {
    if (!row.values[i]) return "—";
    std::string text = html::number(*row.values[i]);
    if (i == 0 || !row.values[0]) return text;
    const double a = *row.values[0], b = *row.values[i];
    if (a == b) return text;
    std::string delta =
        row.rate ? "Δ " + std::string(b > a ? "+" : "") + html::number(100 * (b - a)) + "pt"
                 : "Δ " + signed_number(b - a);
    if (a != 0) delta += " (" + signed_number(100.0 * (b - a) / std::fabs(a)) + "%)";
    return text + " (" + delta + ")";
}

// The regressed and missing metric names of every outcome.
std::map<std::string, GateStatus> gate_marks(const std::vector<GateOutcome>& gate) {
    std::map<std::string, GateStatus> marks;
    for (const auto& outcome : gate)
        for (const auto& f : outcome.findings)
            if (f.status != GateStatus::pass && !marks.count(f.metric)) marks[f.metric] = f.status;
    return marks;
}

const char* status_word(GateStatus s) {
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

std::string gate_markdown(const std::vector<GateOutcome>& gate, const std::string& baseline) {
    std::string md;
    for (const auto& outcome : gate) {
        md += "**Gate `" + md_escape(outcome.run) + "` vs `" + md_escape(baseline) +
              "`: " + gate_verdict(outcome) + "**\n\n";
        md += "| status | metric | rule | change |\n|---|---|---|---|\n";
        for (const auto& f : outcome.findings)
            md += "| " +
                  std::string(f.status == GateStatus::pass      ? "pass"
                              : f.status == GateStatus::missing ? "**missing**"
                                                                : "**regression**") +
                  " | `" + md_escape(f.metric) + "` | `" + md_escape(f.rule) + "` | " +
                  md_escape(f.detail) + " |\n";
        md += "\n";
    }
    return md;
}

std::string gate_html(const std::vector<GateOutcome>& gate, const std::string& baseline) {
    std::string out = "<section id=\"gate\">\n<h2>Gate</h2>\n";
    for (const auto& outcome : gate) {
        const bool failed = !gate_passes(outcome.findings);
        out += "<div class=\"gate" + std::string(failed ? " failed" : "") +
               "\">\n<p class=\"verdict\">" + html::escape(outcome.run) + " against " +
               html::escape(baseline) + ": " + html::escape(gate_verdict(outcome)) + "</p>\n";
        out +=
            "<div "
            "class=\"table-wrap\"><table>\n<thead><tr><th>status</th><th>metric</th><th>rule</"
            "th><th>change</th></tr></thead>\n<tbody>\n";
        for (const auto& f : outcome.findings)
            out += "<tr class=\"" + std::string(status_word(f.status)) + "\"><td>" +
                   status_word(f.status) + "</td><td><code>" + html::escape(f.metric) +
                   "</code></td><td><code>" + html::escape(f.rule) + "</code></td><td>" +
                   html::escape(f.detail) + "</td></tr>\n";
        out += "</tbody>\n</table></div>\n</div>\n";
    }
    return out + "</section>\n";
}

// The gate-metric table of summary.md: the names `--fail-on` takes.
std::string gate_metrics_markdown(const std::vector<std::string>& names,
                                  const std::vector<GateRow>& rows,
                                  const std::map<std::string, GateStatus>& marks) {
    std::string md = "| metric |";
    for (const auto& name : names) md += " " + md_escape(name) + " |";
    md += "\n|---|";
    for (size_t i = 0; i < names.size(); ++i) md += "---:|";
    md += "\n";
    for (const auto& row : rows) {
        const auto mark = marks.find(row.name);
        md += "| `";
        md += md_escape(row.name) + "`";
        if (mark != marks.end()) md += std::string(" **") + status_word(mark->second) + "**";
        md += " |";
        for (size_t i = 0; i < names.size(); ++i) {
            md += " ";
            md += md_escape(gate_value_text(row, i)) + " |";
        }
        md += "\n";
    }
    return md;
}

std::string gate_metrics_html(const std::vector<std::string>& names,
                              const std::vector<GateRow>& rows,
                              const std::map<std::string, GateStatus>& marks) {
    std::string out =
        "<div class=\"table-wrap\"><table>\n<caption>Gate metrics (the names "
        "<code>--fail-on</code> takes)</caption>\n<thead><tr><th>metric</th>";
    for (const auto& name : names) out += "<th>" + html::escape(name) + "</th>";
    out += "</tr></thead>\n<tbody>\n";
    for (const auto& row : rows) {
        const auto mark = marks.find(row.name);
        out += mark == marks.end()
                   ? "<tr>"
                   : "<tr class=\"" + std::string(status_word(mark->second)) + "\">";
        out += "<td class=\"key metric\">" + html::escape(row.name) + "</td>";
        for (size_t i = 0; i < names.size(); ++i)
            out += "<td class=\"num\">" + html::escape(gate_value_text(row, i)) + "</td>";
        out += "</tr>\n";
    }
    return out + "</tbody>\n</table></div>\n";
}

}  // namespace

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

CompareResult write_comparison(const std::vector<fs::path>& run_dirs, const fs::path& out,
                               const CompareOptions& options) {
    if (run_dirs.size() < 2) throw_input_error("compare", "expected at least two run folders");
    std::vector<RunFolder> runs;
    for (const auto& dir : run_dirs) runs.push_back(read_run_folder(dir));
    std::vector<std::string> names;
    for (size_t i = 0; i < runs.size(); ++i) {
        std::string name = runs[i].name;
        if (std::count_if(runs.begin(), runs.end(),
                          [&](const RunFolder& r) { return r.name == name; }) > 1)
            name += " #" + std::to_string(i + 1);
        names.push_back(name);
    }
    CompareResult result;
    const size_t n = runs.size();
    std::vector<std::vector<GateMetric>> gate_values;
    for (const auto& run : runs) gate_values.push_back(gate_metrics(run));
    if (!options.fail_on.empty())
        for (size_t i = 1; i < n; ++i) {
            result.gate.push_back({names[i], evaluate_gate(gate_values[0], gate_values[i],
                                                           options.fail_on, names[0], names[i])});
            result.gate_failed = result.gate_failed || !gate_passes(result.gate.back().findings);
        }
    const std::vector<GateRow> gate_table = gate_rows(gate_values);
    const auto marks = gate_marks(result.gate);

    // Warnings: runs that are not comparable like for like.
    std::vector<json> latents, hashes;
    for (const auto& run : runs) {
        latents.push_back(run.latent_size());
        const json& hash = field(run.config, "data_hash");
        hashes.push_back(hash.is_null() ? field(run.config, "data") : hash);
    }
    auto all_same = [](const std::vector<json>& values) {
        return std::all_of(values.begin(), values.end(),
                           [&](const json& v) { return v == values.front(); });
    };
    if (!all_same(latents)) {
        std::string text = "The runs have different latent sizes (";
        for (size_t i = 0; i < n; ++i)
            text += (i ? ", " : "") + names[i] + ": " + html::value_text(latents[i]);
        result.warnings.push_back(
            text + "): latent-space figures and distances are not directly comparable.");
    }
    if (!all_same(hashes))
        result.warnings.push_back(
            "The runs were trained on different data sets (data hashes differ): frame numbers, "
            "routes and losses refer to different tours.");

    // Parameters.
    std::vector<std::string> keys;
    std::vector<std::map<std::string, json>> params(n);
    for (size_t i = 0; i < n; ++i) {
        std::vector<std::pair<std::string, json>> items;
        flatten(runs[i].config, "", items);
        for (auto& [key, value] : items) {
            if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
            params[i][key] = value;
        }
    }
    auto param = [&](size_t i, const std::string& key) {
        auto it = params[i].find(key);
        return it == params[i].end() ? json("(absent)") : it->second;
    };
    std::vector<std::vector<html::Cell>> param_rows;
    for (const auto& key : keys) {
        bool differs = false;
        for (size_t i = 1; i < n; ++i) differs = differs || param(i, key) != param(0, key);
        if (differs) result.differing_parameters.push_back(key);
        if (!differs && !options.all_parameters) continue;
        std::vector<html::Cell> row = {
            html::Cell{key, false, false, differs ? "key differs" : "key"}};
        for (size_t i = 0; i < n; ++i) row.push_back(html::json_cell(param(i, key)));
        param_rows.push_back(row);
    }

    // Metrics.
    std::vector<MetricRow> training;
    for (const auto& [label, what] : std::vector<std::pair<std::string, std::string>>{
             {"final loss (−ELBO, nats)", "loss"},
             {"final reconstruction", "reconstruction"},
             {"final KL", "kl"},
             {"epochs", "epochs"},
             {"training time (s)", "seconds"}}) {
        MetricRow row{label, {}};
        for (const auto& run : runs) row.values.push_back(final_history(run, what));
        training.push_back(row);
    }
    std::vector<std::string> plan_ids;  // "key method"
    for (const auto& run : runs)
        for (const auto& plan : run.plans) {
            const std::string id = plan.key + " " + plan.method;
            if (std::find(plan_ids.begin(), plan_ids.end(), id) == plan_ids.end())
                plan_ids.push_back(id);
        }
    std::vector<MetricRow> plan_rows;
    for (const auto& id : plan_ids) {
        for (const char* metric : {"distinct_frames", "distinct_ratio", "max_step_m",
                                   "max_heading_deg", "followable", "length_ratio"}) {
            MetricRow row{id + ": " + metric, {}};
            bool any = false;
            for (const auto& run : runs) {
                json value = nullptr;
                for (const auto& plan : run.plans)
                    if (plan.key + " " + plan.method == id)
                        value = field(field(plan.json, "metrics"), metric);
                any = any || !value.is_null();
                row.values.push_back(value);
            }
            if (any) plan_rows.push_back(row);
        }
    }
    std::vector<std::string> planners;
    for (const auto& run : runs)
        if (run.benchmark)
            for (const auto& p : (*run.benchmark)["planners"]) {
                const std::string method = html::value_text(field(p, "method"));
                if (std::find(planners.begin(), planners.end(), method) == planners.end())
                    planners.push_back(method);
            }
    std::vector<MetricRow> bench_rows;
    for (const auto& method : planners)
        for (const char* metric : {"followable_rate", "median_distinct_ratio", "median_max_step_m",
                                   "median_length_ratio", "ms_per_plan"}) {
            MetricRow row{method + ": " + metric, {}};
            for (const auto& run : runs) {
                json value = nullptr;
                if (run.benchmark)
                    for (const auto& p : (*run.benchmark)["planners"])
                        if (html::value_text(field(p, "method")) == method)
                            value = field(p, metric);
                row.values.push_back(value);
            }
            bench_rows.push_back(row);
        }

    // Figures.
    std::vector<std::string> figure_names;
    for (const auto& run : runs)
        for (const auto& file : run.figures)
            if (std::find(figure_names.begin(), figure_names.end(), file) == figure_names.end())
                figure_names.push_back(file);
    std::sort(figure_names.begin(), figure_names.end(), natural_less);
    std::error_code ec;
    fs::remove_all(out / "img", ec);
    fs::remove_all(out / "diff", ec);
    std::string figures_html, partial_html;
    for (const auto& file : figure_names) {
        std::vector<size_t> holders;
        for (size_t i = 0; i < n; ++i)
            if (runs[i].has_figure(file)) holders.push_back(i);
        if (holders.size() < n) {
            partial_html += "<li><code>" + html::escape(file) + "</code> — in ";
            for (size_t h = 0; h < holders.size(); ++h)
                partial_html += (h ? ", " : "") + html::escape(names[holders[h]]);
            partial_html += "</li>\n";
        }
        if (holders.size() < 2) continue;
        figures_html +=
            "<h3><code>" + html::escape(file) + "</code></h3>\n<div class=\"side-by-side\">\n";
        const size_t base = holders.front();
        const PngFile base_png = read_png(runs[base].figure_path(file));
        for (size_t i : holders) {
            const std::string copy = "img/run" + std::to_string(i + 1) + "/" + file;
            write_file_atomic(out / copy, read_file(runs[i].figure_path(file)));
            figures_html +=
                html::figure(copy, names[i] + ": " + file, "<b>" + html::escape(names[i]) + "</b>",
                             html::png_size(out / copy));
        }
        for (size_t i : holders) {
            if (i == base) continue;
            const PngFile other = read_png(runs[i].figure_path(file));
            std::string caption =
                "<b>|" + html::escape(names[i]) + " − " + html::escape(names[base]) + "|</b> ";
            if (other.image.width != base_png.image.width ||
                other.image.height != base_png.image.height) {
                figures_html +=
                    "<p class=\"note\">" + html::escape(names[i]) + ": sizes differ (" +
                    std::to_string(other.image.width) + "×" + std::to_string(other.image.height) +
                    " vs " + std::to_string(base_png.image.width) + "×" +
                    std::to_string(base_png.image.height) + "), no difference image.</p>\n";
                continue;
            }
            const ImageDifference diff = image_difference(base_png.image, other.image);
            const std::string stem = fs::path(file).stem().string();
            const std::string diff_name = "diff/" + stem + ".run" + std::to_string(i + 1) +
                                          "-vs-run" + std::to_string(base + 1) + ".png";
            PngOptions png_options;
            png_options.text["figure"] = "difference " + file;
            png_options.text["gain"] = std::to_string(k_diff_gain);
            write_png(out / diff_name, diff.image, png_options);
            result.difference_images.push_back(out / diff_name);
            if (diff.max_difference == 0) {
                caption += "identical: every pixel difference is zero.";
            } else {
                char stats[160];
                std::snprintf(stats, sizeof stats,
                              "per-pixel absolute difference × %d (clamped at 255); raw max "
                              "%d/255, mean %.3f.",
                              k_diff_gain, diff.max_difference, diff.mean_difference);
                caption += stats;
            }
            figures_html += html::figure(diff_name, "difference " + file, caption,
                                         html::PixelSize{diff.image.width, diff.image.height});
        }
        figures_html += "</div>\n";
    }

    // The page.
    std::string body = "<header>\n<h1>latentmap comparison</h1>\n<p class=\"subtitle\">" +
                       std::to_string(n) + " runs; deltas are against the first run, <b>" +
                       html::escape(names[0]) + "</b>.</p>\n</header>\n";
    if (!result.gate.empty()) body += gate_html(result.gate, names[0]);
    for (const auto& warning : result.warnings)
        body +=
            "<div class=\"warning\"><strong>Warning</strong>" + html::escape(warning) + "</div>\n";
    std::vector<std::vector<html::Cell>> run_rows;
    for (size_t i = 0; i < n; ++i)
        run_rows.push_back({html::text_cell(names[i]), html::text_cell(runs[i].dir.string()),
                            html::json_cell(latents[i]),
                            html::num_cell(double(runs[i].figures.size())),
                            html::num_cell(double(runs[i].plans.size()))});
    body += "<section id=\"runs\">\n<h2>Runs</h2>\n" +
            html::table({"run", "folder", "latent size", "figures", "plans"}, run_rows) +
            "</section>\n";
    body += "<section id=\"parameters\">\n<h2>Parameters</h2>\n";
    if (param_rows.empty())
        body += "<p class=\"note\">" +
                std::string(options.all_parameters ? "No parameters (no config.json)."
                                                   : "Every parameter is the same.") +
                "</p>\n";
    else {
        std::vector<std::string> header = {"parameter"};
        header.insert(header.end(), names.begin(), names.end());
        body += html::table(header, param_rows,
                            options.all_parameters ? "All parameters (differing ones marked)"
                                                   : "Parameters that differ",
                            false);
    }
    body += "</section>\n<section id=\"metrics\">\n<h2>Metrics</h2>\n";
    body += gate_metrics_html(names, gate_table, marks);
    body += metric_table(names, training, "Training (last row of history.csv)");
    if (!plan_rows.empty())
        body += metric_table(names, plan_rows, "Plans (RUN/plans/*.json metrics)");
    if (!bench_rows.empty()) body += metric_table(names, bench_rows, "Benchmark (benchmark.json)");
    body += "</section>\n<section id=\"figures\">\n<h2>Figures</h2>\n";
    body +=
        "<p>Each figure present in several runs, side by side, then the per-pixel absolute "
        "difference from the first "
        "run that has it (same-sized figures only), amplified ×" +
        std::to_string(k_diff_gain) +
        " and clamped at 255 so small changes show; black means equal.</p>\n";
    body += figures_html.empty()
                ? "<p class=\"note\">No figure is present in more than one run.</p>\n"
                : figures_html;
    if (!partial_html.empty())
        body += "<h3>Figures in only some runs</h3>\n<ul class=\"compact\">\n" + partial_html +
                "</ul>\n";
    body += "</section>\n";
    const std::string page =
        html::page_begin("latentmap comparison") + body +
        html::page_end("Written by <code>latentmap compare</code> " +
                       std::string(lm::program_version()) + " (" + lm::source_revision() + ").");
    result.index = out / "index.html";
    write_file_atomic(result.index, page);

    // summary.md: what differs and the headline deltas.
    std::string md = "### latentmap comparison (" + std::to_string(n) + " runs, reference `" +
                     names[0] + "`)\n\n";
    md += gate_markdown(result.gate,
                        names[0]);  // regressions first: what a reviewer reads before anything else
    for (const auto& warning : result.warnings) md += "> **Warning:** " + warning + "\n\n";
    if (!result.differing_parameters.empty()) {
        md += "| parameter |";
        for (const auto& name : names) md += " " + md_escape(name) + " |";
        md += "\n|---|";
        for (size_t i = 0; i < n; ++i) md += "---|";
        md += "\n";
        for (const auto& key : result.differing_parameters) {
            md += "| " + key + " |";
            for (size_t i = 0; i < n; ++i)
                md += " " + md_escape(html::value_text(param(i, key))) + " |";
            md += "\n";
        }
        md += "\n";
    } else {
        md += "Every parameter is the same.\n\n";
    }
    md += gate_metrics_markdown(names, gate_table, marks);
    md +=
        "\nMetric names are those `--fail-on` takes (`latentmap compare --help`); rates are "
        "fractions, their "
        "changes in percentage points (pt).\n";
    md += "\nFull comparison: `index.html`.\n";
    result.summary = out / "summary.md";
    write_file_atomic(result.summary, md);
    return result;
}

}  // namespace lm

// DIR/index.html of `latentmap compare`: the comparison model (report/compare.h) as a page.
#include <cstdio>

#include "core/common/version.h"
#include "report/compare.h"
#include "report/html.h"

namespace lm {

namespace {

std::string gate_section(const Comparison& c) {
    const std::string& baseline = c.runs.front().name;
    std::string out = "<section id=\"gate\">\n<h2>Gate</h2>\n";
    for (const auto& outcome : c.gate) {
        const bool failed = !gate_passes(outcome.findings);
        out += "<div class=\"gate" + std::string(failed ? " failed" : "") +
               "\">\n<p class=\"verdict\">" + html::escape(outcome.run) + " against " +
               html::escape(baseline) + ": " + html::escape(gate_verdict(outcome)) + "</p>\n";
        out +=
            "<div "
            "class=\"table-wrap\"><table>\n<thead><tr><th>status</th><th>metric</th><th>rule</"
            "th><th>change</th></tr></thead>\n<tbody>\n";
        for (const auto& f : outcome.findings)
            out += "<tr class=\"" + std::string(gate_status_word(f.status)) + "\"><td>" +
                   gate_status_word(f.status) + "</td><td><code>" + html::escape(f.metric) +
                   "</code></td><td><code>" + html::escape(f.rule) + "</code></td><td>" +
                   html::escape(f.detail) + "</td></tr>\n";
        out += "</tbody>\n</table></div>\n</div>\n";
    }
    return out + "</section>\n";
}

std::string warnings_html(const Comparison& c) {
    std::string out;
    for (const auto& warning : c.warnings)
        out +=
            "<div class=\"warning\"><strong>Warning</strong>" + html::escape(warning) + "</div>\n";
    return out;
}

std::string runs_section(const Comparison& c) {
    std::vector<std::vector<html::Cell>> rows;
    for (const auto& run : c.runs)
        rows.push_back({html::text_cell(run.name), html::text_cell(run.dir.string()),
                        html::json_cell(run.latent_size), html::num_cell(double(run.figures)),
                        html::num_cell(double(run.plans))});
    return "<section id=\"runs\">\n<h2>Runs</h2>\n" +
           html::table({"run", "folder", "latent size", "figures", "plans"}, rows) + "</section>\n";
}

std::string parameters_section(const Comparison& c) {
    std::vector<std::vector<html::Cell>> rows;
    for (const auto& parameter : c.parameters) {
        if (!parameter.differs && !c.all_parameters) continue;
        std::vector<html::Cell> row = {
            html::Cell{parameter.key, false, false, parameter.differs ? "key differs" : "key"}};
        for (const auto& value : parameter.values) row.push_back(html::json_cell(value));
        rows.push_back(row);
    }
    std::string out = "<section id=\"parameters\">\n<h2>Parameters</h2>\n";
    if (rows.empty()) {
        out += "<p class=\"note\">" +
               std::string(c.all_parameters ? "No parameters (no config.json)."
                                            : "Every parameter is the same.") +
               "</p>\n";
    } else {
        std::vector<std::string> header = {"parameter"};
        for (const auto& run : c.runs) header.push_back(run.name);
        out += html::table(
            header, rows,
            c.all_parameters ? "All parameters (differing ones marked)" : "Parameters that differ",
            false);
    }
    return out + "</section>\n";
}

std::string gate_metrics_table(const Comparison& c) {
    std::string out =
        "<div class=\"table-wrap\"><table>\n<caption>Gate metrics (the names "
        "<code>--fail-on</code> takes)</caption>\n<thead><tr><th>metric</th>";
    for (const auto& run : c.runs) out += "<th>" + html::escape(run.name) + "</th>";
    out += "</tr></thead>\n<tbody>\n";
    for (const auto& row : c.gate_metrics) {
        out +=
            row.mark ? "<tr class=\"" + std::string(gate_status_word(*row.mark)) + "\">" : "<tr>";
        out += "<td class=\"key metric\">" + html::escape(row.name) + "</td>";
        for (const auto& text : row.texts)
            out += "<td class=\"num\">" + html::escape(text) + "</td>";
        out += "</tr>\n";
    }
    return out + "</tbody>\n</table></div>\n";
}

// A metric table: the first run's value, then each other run's value with its delta.
std::string metric_table(const Comparison& c, const MetricTable& table) {
    std::vector<std::string> header = {"metric"};
    for (size_t i = 0; i < c.runs.size(); ++i)
        header.push_back(c.runs[i].name + (i == 0 ? " (reference)" : ""));
    std::vector<std::vector<html::Cell>> cells;
    for (const auto& row : table.rows) {
        std::vector<html::Cell> line = {html::text_cell(row.name)};
        for (size_t i = 0; i < row.values.size(); ++i) {
            std::string content = html::escape(html::value_text(row.values[i]));
            if (!row.deltas[i].empty())
                content += "<span class=\"delta\">" + html::escape(row.deltas[i]) + "</span>";
            const nlohmann::json& v = row.values[i];
            line.push_back(html::raw_cell(content, v.is_number() || v.is_null() || v.is_boolean()));
        }
        cells.push_back(line);
    }
    return html::table(header, cells, table.caption);
}

std::string metrics_section(const Comparison& c) {
    std::string out = "<section id=\"metrics\">\n<h2>Metrics</h2>\n" + gate_metrics_table(c);
    for (const auto& table : c.metrics)
        if (!table.rows.empty()) out += metric_table(c, table);
    return out + "</section>\n";
}

std::string difference_caption(const Comparison& c, const FigureDifference& d, size_t base) {
    std::string caption = "<b>|" + html::escape(c.runs[d.run].name) + " − " +
                          html::escape(c.runs[base].name) + "|</b> ";
    if (d.max_difference == 0) return caption + "identical: every pixel difference is zero.";
    char stats[160];
    std::snprintf(stats, sizeof stats,
                  "per-pixel absolute difference × %d (clamped at 255); raw max %d/255, mean %.3f.",
                  k_diff_gain, d.max_difference, d.mean_difference);
    return caption + stats;
}

// A figure held by several runs: the copies side by side, then each difference image.
std::string side_by_side(const Comparison& c, const ComparedFigure& figure) {
    const std::string& file = figure.file;
    std::string out =
        "<h3><code>" + html::escape(file) + "</code></h3>\n<div class=\"side-by-side\">\n";
    for (const auto& copy : figure.copies) {
        const std::string& name = c.runs[copy.run].name;
        out += html::figure(copy.path, name + ": " + file, "<b>" + html::escape(name) + "</b>",
                            copy.size);
    }
    for (const auto& d : figure.differences) {
        if (d.path.empty()) {
            out += "<p class=\"note\">" + html::escape(c.runs[d.run].name) + ": sizes differ (" +
                   std::to_string(d.width) + "×" + std::to_string(d.height) + " vs " +
                   std::to_string(d.base_width) + "×" + std::to_string(d.base_height) +
                   "), no difference image.</p>\n";
            continue;
        }
        out += html::figure(d.path, "difference " + file,
                            difference_caption(c, d, figure.holders.front()),
                            html::PixelSize{d.base_width, d.base_height});
    }
    return out + "</div>\n";
}

std::string figures_section(const Comparison& c) {
    std::string shared, partial;
    for (const auto& figure : c.figures) {
        if (figure.holders.size() < c.runs.size()) {
            partial += "<li><code>" + html::escape(figure.file) + "</code> — in ";
            for (size_t h = 0; h < figure.holders.size(); ++h)
                partial += (h ? ", " : "") + html::escape(c.runs[figure.holders[h]].name);
            partial += "</li>\n";
        }
        if (figure.holders.size() >= 2) shared += side_by_side(c, figure);
    }
    std::string out = "<section id=\"figures\">\n<h2>Figures</h2>\n";
    if (!c.reconstructions.empty())
        out +=
            "<p>The same frames and each model's reconstructions (the thesis's Fig 4.4 "
            "kind): the bce run against every vae-gan run.</p>\n<div class=\"figures "
            "wide\">\n" +
            html::figure(c.reconstructions, "reconstructions compared",
                         "Frames, then each model's reconstructions", std::nullopt) +
            "</div>\n";
    out +=
        "<p>Each figure present in several runs, side by side, then the per-pixel absolute "
        "difference from the first "
        "run that has it (same-sized figures only), amplified ×" +
        std::to_string(k_diff_gain) +
        " and clamped at 255 so small changes show; black means equal.</p>\n";
    out += shared.empty() ? "<p class=\"note\">No figure is present in more than one run.</p>\n"
                          : shared;
    if (!partial.empty())
        out += "<h3>Figures in only some runs</h3>\n<ul class=\"compact\">\n" + partial + "</ul>\n";
    return out + "</section>\n";
}

}  // namespace

std::string comparison_html(const Comparison& c) {
    std::string body = "<header>\n<h1>latentmap comparison</h1>\n<p class=\"subtitle\">" +
                       std::to_string(c.runs.size()) +
                       " runs; deltas are against the first run, <b>" +
                       html::escape(c.runs.front().name) + "</b>.</p>\n</header>\n";
    if (!c.gate.empty()) body += gate_section(c);
    body += warnings_html(c);
    body += runs_section(c);
    body += parameters_section(c);
    body += metrics_section(c);
    body += figures_section(c);
    return html::page_begin("latentmap comparison") + body +
           html::page_end("Written by <code>latentmap compare</code> " +
                          std::string(lm::program_version()) + " (" + lm::source_revision() + ").");
}

}  // namespace lm

// DIR/summary.md of `latentmap compare`: the gate's verdict first, then what differs and the
// gate metrics with their deltas, from the comparison model (report/compare.h).
#include "report/compare.h"

namespace lm {

namespace {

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

// One table cell after a "|": " text |", escaped.
std::string cell(const std::string& text) {
    std::string out = " ";
    out += md_escape(text);
    return out += " |";
}

std::string gate_markdown(const Comparison& c) {
    const std::string& baseline = c.runs.front().name;
    std::string md;
    for (const auto& outcome : c.gate) {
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

std::string warnings_markdown(const Comparison& c) {
    std::string md;
    for (const auto& warning : c.warnings) md += "> **Warning:** " + warning + "\n\n";
    return md;
}

std::string parameters_markdown(const Comparison& c) {
    std::string rows;
    for (const auto& parameter : c.parameters) {
        if (!parameter.differs) continue;
        rows += "| " + parameter.key + " |";
        for (const auto& value : parameter.values) rows += cell(html::value_text(value));
        rows += "\n";
    }
    if (rows.empty()) return "Every parameter is the same.\n\n";
    std::string md = "| parameter |";
    for (const auto& run : c.runs) md += cell(run.name);
    md += "\n|---|";
    for (size_t i = 0; i < c.runs.size(); ++i) md += "---|";
    return md + "\n" + rows + "\n";
}

// The gate-metric table: the names `--fail-on` takes.
std::string gate_metrics_markdown(const Comparison& c) {
    std::string md = "| metric |";
    for (const auto& run : c.runs) md += cell(run.name);
    md += "\n|---|";
    for (size_t i = 0; i < c.runs.size(); ++i) md += "---:|";
    md += "\n";
    for (const auto& row : c.gate_metrics) {
        md += "| `";
        md += md_escape(row.name);
        md += '`';
        if (row.mark) md += std::string(" **") + gate_status_word(*row.mark) + "**";
        md += " |";
        for (const auto& text : row.texts) md += cell(text);
        md += "\n";
    }
    return md;
}

}  // namespace

std::string comparison_markdown(const Comparison& c) {
    std::string md = "### latentmap comparison (" + std::to_string(c.runs.size()) +
                     " runs, reference `" + c.runs.front().name + "`)\n\n";
    md += gate_markdown(c);  // regressions first: what a reviewer reads before anything else
    md += warnings_markdown(c);
    md += parameters_markdown(c);
    md += gate_metrics_markdown(c);
    md +=
        "\nMetric names are those `--fail-on` takes (`latentmap compare --help`); rates are "
        "fractions, their changes in percentage points (pt).\n";
    if (!c.reconstructions.empty())
        md += "\nFrames and each model's reconstructions: `" + c.reconstructions + "`.\n";
    md += "\nFull comparison: `index.html`.\n";
    return md;
}

}  // namespace lm

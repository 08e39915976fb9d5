// `latentmap report`: turns a run folder into RUN/report/index.html (inline CSS, images copied
// into RUN/report/img/ and referenced relatively, no script), RUN/summary.md and
// RUN/manifest.json. Sections follow the thesis: data set, training, the map, navigation,
// benchmark, run card. requires: a run folder (docs/design.md "Run folder").
// ensures: every figure whose inputs exist is referenced; when one of them is missing from
// RUN/figures an InputError naming it is thrown before anything is written.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace lm {

struct ReportOptions {
    bool single_file = false;  // also write RUN/report/report-single.html with data-URI images
};

struct ReportResult {
    std::filesystem::path index;        // RUN/report/index.html
    std::filesystem::path single_file;  // RUN/report/report-single.html, or empty
    std::filesystem::path summary;      // RUN/summary.md
    std::filesystem::path manifest;     // RUN/manifest.json
    std::vector<std::string> figures;   // figure files the page shows (RUN/figures names)
    std::vector<std::string> notes;     // what was left out and why
};

ReportResult write_report(const std::filesystem::path& run_dir, const ReportOptions& options = {});

}  // namespace lm

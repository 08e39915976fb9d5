// The navigation study's ablation (docs/design.md "Ablation"), owner of RUN/ablation.json.
// For each house, four rows read from the benchmark.json of two runs on the same data set, one
// trained as the thesis did and one with --temporal: the thesis VAE's plain k-NN map
// (graph-tour), + verified shortcuts (graph-verified), + the temporal term (graph-tour on the
// temporal model), both (graph-verified on it). Each row: success, SPL, both over the shortcut
// pairs, shortcut precision, and, when the benchmark ran --novel, localisation and success and
// SPL from novel views.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lm {

struct AblationRow {
    const char* label;
    bool temporal;       // from the --temporal run, else the thesis run
    const char* method;  // the planner whose benchmark entry the row shows
};
// The rows, in the order every table and figure shows them.
const std::vector<AblationRow>& ablation_rows();

struct AblationSource {
    std::string house;  // a name for the table, e.g. "default"
    std::filesystem::path thesis_run, temporal_run;
};

// "default=RUN_A,RUN_B" -> {default, RUN_A, RUN_B}. throws InputError naming `option`.
AblationSource parse_ablation_source(const std::string& option, const std::string& text);

// Reads both runs' benchmark.json for every source. throws InputError naming the file that is
// missing or lacks a row's planner (run `latentmap benchmark` with it first), or when the two
// runs are not comparable: the first trained with --temporal or the second without, different
// data sets, or benchmarks of different pairs.
nlohmann::json build_ablation(const std::vector<AblationSource>& sources);

// RUN/ablation.json as read back: checks the shape; throws InputError naming the file.
nlohmann::json read_ablation(const std::filesystem::path& file);

}  // namespace lm

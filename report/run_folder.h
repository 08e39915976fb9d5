// A run folder read for reporting (docs/design.md "Run folder"; schemas in the CLI docs):
// config.json, history.csv, latent.csv, model.lmv, sharpness.json, plans/*.json, benchmark.json,
// figures/*.png
// and the data set folder that config.json names. config.json marks a run folder; every other
// file is optional; a file that exists but is malformed throws InputError naming it. This is
// the one reader of these files. Nothing here renders or writes.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/nav/latent_decoder.h"  // MatrixRf

namespace lm {

struct HistoryRow {
    int epoch = 0;
    double loss = 0, reconstruction = 0, kl = 0, seconds = 0;
    std::optional<double> temporal;  // the time-contrastive part (runs trained with --temporal)
    std::optional<double> discriminator;  // the discriminator's loss (runs trained with vae-gan)
};

struct PlanFile {
    std::filesystem::path file;  // RUN/plans/<from>-<to>-<method>.json
    std::string key;             // "case1".. when the plan names a case, else "<from>-<to>"
    std::string method;
    int from = 0, to = 0;
    nlohmann::json json;
};

struct RunFolder {
    std::filesystem::path dir;
    std::string name;       // folder name
    nlohmann::json config;  // {} when config.json is absent
    bool has_config = false;
    std::vector<HistoryRow> history;
    bool has_history = false;
    bool history_cumulative = false;  // seconds column grows like a clock rather than per epoch
    bool has_latent = false;
    int latent_dims = 0, latent_rows = 0;
    MatrixRf latent_mu;  // latent.csv means, frames x latent_dims
    bool has_model = false;
    std::vector<PlanFile> plans;  // ordered: thesis cases first, then natural order
    std::optional<nlohmann::json> benchmark;
    std::optional<nlohmann::json> ablation;  // RUN/ablation.json (report/ablation.h)
    // RUN/sharpness.json (core/model/sharpness.h): gradient_ratio, ssim, frames, ...
    std::optional<nlohmann::json> sharpness;
    // The data set named by config.json "data".
    std::filesystem::path data_dir;
    bool data_found = false;
    nlohmann::json provenance;  // dataset.json or {}
    bool has_floorplan = false, has_poses = false;
    std::vector<std::filesystem::path> frame_files;  // natural order
    // File names (not paths) in RUN/figures, natural order.
    std::vector<std::string> figures;

    bool has_figure(const std::string& name) const;
    std::filesystem::path figure_path(const std::string& name) const {
        return dir / "figures" / name;
    }
    // Grouping keys of the plans in order (case1, case2, case3, then others).
    std::vector<std::string> plan_keys() const;
    std::vector<const PlanFile*> plans_for(const std::string& key) const;
    int latent_size() const;  // config model.latent, else latent.csv width, else 0
    double training_seconds() const;
};

// throws InputError: RUN is not a folder, has no config.json (when config_required), or one
// of its files is malformed: a bad line, a non-finite number in a CSV, a JSON field of the
// wrong type (naming the file, the field and the line where there is one).
RunFolder read_run_folder(const std::filesystem::path& dir, bool config_required = true);

// RUN/latent.csv -> the means (frames x k); every value must be a finite number.
// throws InputError naming the file, the line and the column.
MatrixRf read_latent_means(const std::filesystem::path& file);

// Thesis wording and figure numbers of the three cases ("" / 0 for other keys).
std::string case_title(const std::string& key);
int case_index(const std::string& key);  // 1..3, or 0

// The member `key` of `object`, or a JSON null when object is not an object or lacks it.
const nlohmann::json& json_field(const nlohmann::json& object, const std::string& key);
const nlohmann::json& json_null();

}  // namespace lm

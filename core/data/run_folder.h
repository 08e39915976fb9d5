// A run folder (docs/design.md "Run folder"): the one place that knows the name and the format
// of every file a run holds. `train` writes through it, and plan, benchmark, figures, report
// and compare read through it; no other code spells a run file's name. The planning graph
// caches (graph-*.bin) are the exception: core/nav/graph.h names them inside RUN.
// Readers throw InputError naming the file (and the line or field) when a file that exists
// is malformed; writers are atomic (core/common/files.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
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

// A plan's name among the plans of one start/goal pair: its method, followed by
// "-<similarity>" when decoded points were matched by another similarity than euclidean
// ("gd-length-feature"). It names the plan's file and figures, so one method planned under
// two similarities keeps both plans.
std::string plan_label(const std::string& method, const std::string& similarity);

struct PlanFile {
    std::filesystem::path file;  // RUN/plans/<from>-<to>-<label>.json
    std::string key;             // "case1".. when the plan names a case, else "<from>-<to>"
    std::string method;
    std::string similarity;  // how decoded points met frames; "euclidean" when the file is silent
    std::string label;       // plan_label(method, similarity)
    int from = 0, to = 0;
    nlohmann::json json;
};

struct RunFolder {
    RunFolder() = default;
    explicit RunFolder(std::filesystem::path folder) : dir(std::move(folder)) {}

    std::filesystem::path dir;

    // Every file of a run. Paths only: nothing is read or checked.
    std::filesystem::path config_file() const { return dir / "config.json"; }
    std::filesystem::path model_file() const { return dir / "model.lmv"; }
    std::filesystem::path history_file() const { return dir / "history.csv"; }
    std::filesystem::path latent_file() const { return dir / "latent.csv"; }
    std::filesystem::path sharpness_file() const { return dir / "sharpness.json"; }
    std::filesystem::path benchmark_file() const { return dir / "benchmark.json"; }
    std::filesystem::path ablation_file() const { return dir / "ablation.json"; }
    std::filesystem::path plans_dir() const { return dir / "plans"; }
    // plans/<from>-<to>-<label>.json (frames numbered from 1; label: plan_label).
    std::filesystem::path plan_file(long long from, long long to, const std::string& label) const;
    std::filesystem::path latents_cache() const { return dir / "latents.bin"; }
    std::filesystem::path features_cache() const { return dir / "features.bin"; }
    std::filesystem::path figures_dir() const { return dir / "figures"; }
    std::filesystem::path figure_path(const std::string& name) const {
        return figures_dir() / name;
    }
    std::filesystem::path report_dir() const { return dir / "report"; }
    std::filesystem::path summary_file() const { return dir / "summary.md"; }
    std::filesystem::path manifest_file() const { return dir / "manifest.json"; }

    // What read_run_folder (report/run_folder.h) found; empty until then.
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
    std::optional<nlohmann::json> ablation;   // RUN/ablation.json (report/ablation.h)
    std::optional<nlohmann::json> sharpness;  // gradient_ratio, ssim, frames, ...
    // The data set named by config.json "data".
    std::filesystem::path data_dir;
    bool data_found = false;
    nlohmann::json provenance;  // dataset.json or {}
    bool has_floorplan = false, has_poses = false;
    std::vector<std::filesystem::path> frame_files;  // natural order
    std::vector<std::string> figures;                // file names in RUN/figures, natural order

    bool has_figure(const std::string& name) const;
    // Grouping keys of the plans in order (case1, case2, case3, then others).
    std::vector<std::string> plan_keys() const;
    std::vector<const PlanFile*> plans_for(const std::string& key) const;
    int latent_size() const;  // config model.latent, else latent.csv width, else 0
    double training_seconds() const;
};

// config.json: every parameter of the run plus "format" (k_run_format).
// write: ensures config["format"] is set. read: requires a JSON object whose format is not
// newer and whose known fields have their types.
void write_run_config(const RunFolder& run, nlohmann::json config);
nlohmann::json read_run_config(const std::filesystem::path& file);

// history.csv: epoch,loss,reconstruction,kl,seconds[,temporal][,discriminator].
// write: the optional columns when asked for (a row without the value writes 0).
// read: `cumulative` tells whether seconds rises like a clock rather than per epoch.
void write_history(const std::filesystem::path& file, const std::vector<HistoryRow>& rows,
                   bool temporal, bool discriminator);
std::vector<HistoryRow> read_history(const std::filesystem::path& file, bool& cumulative);

// latent.csv: frame,mu_1..mu_k,logvar_1..logvar_k (frames numbered from 1).
// write requires mu and logvar of one shape; read gives the means and requires every value
// to be a finite number.
void write_latent_csv(const std::filesystem::path& file, const MatrixRf& mu,
                      const MatrixRf& logvar);
MatrixRf read_latent_means(const std::filesystem::path& file);

// plans/*.json: read requires method, from and to, and typed metrics. read_plans: every plan
// in plans/ in file order, none when the folder is absent.
void write_plan(const std::filesystem::path& file, const nlohmann::json& plan);
PlanFile read_plan(const std::filesystem::path& file);
std::vector<PlanFile> read_plans(const RunFolder& run);

// benchmark.json: read requires a "planners" array and typed fields.
void write_benchmark(const RunFolder& run, const nlohmann::json& benchmark);
nlohmann::json read_benchmark(const std::filesystem::path& file);

// sharpness.json (written by core/model/sharpness.h): read requires gradient_ratio and ssim.
nlohmann::json read_sharpness(const std::filesystem::path& file);

// DATA/dataset.json as a run reads it: known fields typed.
nlohmann::json read_provenance(const std::filesystem::path& file);

}  // namespace lm

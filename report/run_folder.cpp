#include "report/run_folder.h"

#include "report/ablation.h"

#include <algorithm>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/nav/planner.h"

namespace lm {

namespace fs = std::filesystem;

namespace {

bool key_less(const std::string& a, const std::string& b) {
    const int ca = case_index(a), cb = case_index(b);
    if ((ca > 0) != (cb > 0)) return ca > 0;
    if (ca > 0) return ca < cb;
    return natural_less(a, b);
}

// Thesis cases first, then natural order of the keys; within a key, planner order.
void sort_plans(std::vector<PlanFile>& plans) {
    std::stable_sort(plans.begin(), plans.end(), [](const PlanFile& a, const PlanFile& b) {
        if (a.key != b.key) return key_less(a.key, b.key);
        if (planner_order(a.method) != planner_order(b.method))
            return planner_order(a.method) < planner_order(b.method);
        return a.label < b.label;
    });
}

// The data set named by config.json "data": provenance, floor plan and poses present, frames.
void read_data_set(RunFolder& run) {
    std::error_code ec;
    run.data_dir = run.config["data"].get<std::string>();
    if (run.data_dir.is_relative()) run.data_dir = run.dir / run.data_dir;
    run.data_found = fs::is_directory(run.data_dir, ec);
    if (!run.data_found) return;
    if (fs::exists(run.data_dir / "dataset.json"))
        run.provenance = read_provenance(run.data_dir / "dataset.json");
    run.has_floorplan = fs::exists(run.data_dir / "floorplan.json");
    run.has_poses = fs::exists(run.data_dir / "poses.csv");
    if (!fs::is_directory(run.data_dir / "frames")) return;
    for (const auto& entry : fs::directory_iterator(run.data_dir / "frames")) {
        if (!entry.is_regular_file()) continue;
        std::string ext = entry.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(),
                       [](unsigned char c) { return std::tolower(c); });
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg")
            run.frame_files.push_back(entry.path());
    }
    std::sort(run.frame_files.begin(), run.frame_files.end(),
              [](const fs::path& a, const fs::path& b) {
                  return natural_less(a.filename().string(), b.filename().string());
              });
}

}  // namespace

int case_index(const std::string& key) {
    if (key == "case1") return 1;
    if (key == "case2") return 2;
    if (key == "case3") return 3;
    return 0;
}

std::string case_title(const std::string& key) {
    switch (case_index(key)) {
        case 1:
            return "Case one";
        case 2:
            return "Case two";
        case 3:
            return "Case three";
        default:
            return "";
    }
}

RunFolder read_run_folder(const fs::path& dir, bool config_required) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw_input_error(dir.string(), "expected a run folder");
    RunFolder run;
    run.dir = dir;
    if (config_required && !fs::exists(run.config_file(), ec))
        throw_input_error(
            dir.string(),
            "not a run folder (no config.json; expected a folder written by latentmap train)");
    run.name = fs::weakly_canonical(dir, ec).filename().string();
    if (run.name.empty()) run.name = dir.filename().string();

    run.has_config = fs::exists(run.config_file());
    run.config = run.has_config ? read_run_config(run.config_file()) : nlohmann::json::object();
    if (fs::exists(run.history_file())) {
        run.history = read_history(run.history_file(), run.history_cumulative);
        run.has_history = true;
    }
    if (fs::exists(run.latent_file())) {
        run.latent_mu = read_latent_means(run.latent_file());
        run.has_latent = true;
        run.latent_dims = static_cast<int>(run.latent_mu.cols());
        run.latent_rows = static_cast<int>(run.latent_mu.rows());
    }
    run.has_model = fs::exists(run.model_file());
    run.plans = read_plans(run);
    sort_plans(run.plans);
    if (fs::exists(run.ablation_file())) run.ablation = read_ablation(run.ablation_file());
    if (fs::exists(run.sharpness_file())) run.sharpness = read_sharpness(run.sharpness_file());
    if (fs::exists(run.benchmark_file())) run.benchmark = read_benchmark(run.benchmark_file());
    if (run.config.contains("data") && run.config["data"].is_string()) read_data_set(run);
    if (run.provenance.is_null()) run.provenance = nlohmann::json::object();

    if (fs::is_directory(run.figures_dir())) {
        for (const auto& entry : fs::directory_iterator(run.figures_dir()))
            if (entry.is_regular_file() && entry.path().extension() == ".png")
                run.figures.push_back(entry.path().filename().string());
        std::sort(run.figures.begin(), run.figures.end(), natural_less);
    }
    return run;
}

const nlohmann::json& json_null() {
    static const nlohmann::json null_value = nullptr;
    return null_value;
}

const nlohmann::json& json_field(const nlohmann::json& object, const std::string& key) {
    if (!object.is_object()) return json_null();
    auto it = object.find(key);
    return it == object.end() ? json_null() : *it;
}

}  // namespace lm

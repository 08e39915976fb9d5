#include "report/run_folder.h"

#include "report/ablation.h"

#include <algorithm>

#include "core/common/csv.h"
#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/json_fields.h"
#include "core/nav/planner.h"

namespace lm {

namespace fs = std::filesystem;

namespace {

std::vector<HistoryRow> read_history(const fs::path& file, bool& cumulative) {
    const CsvTable table = read_csv(file);
    const std::vector<std::string> base = {"epoch", "loss", "reconstruction", "kl", "seconds"};
    bool temporal = false, discriminator = false, known = false;
    for (const bool t : {false, true})
        for (const bool d : {false, true}) {
            std::vector<std::string> header = base;
            if (t) header.push_back("temporal");
            if (d) header.push_back("discriminator");
            if (table.header == header) {
                temporal = t;
                discriminator = d;
                known = true;
            }
        }
    if (!known)
        throw_input_error(file.string() + ":1",
                          "expected the header 'epoch,loss,reconstruction,kl,seconds' "
                          "(with ',temporal' for a run trained with --temporal, then "
                          "',discriminator' for one trained with --loss vae-gan)");
    const std::size_t columns = table.header.size();
    std::vector<HistoryRow> rows;
    for (const CsvRow& cells : table.rows) {
        cells.expect_fields(columns, "one per header column");
        HistoryRow row;
        row.epoch = static_cast<int>(cells.number(0, "epoch"));
        row.loss = cells.number(1, "loss");
        row.reconstruction = cells.number(2, "reconstruction");
        row.kl = cells.number(3, "kl");
        row.seconds = cells.number(4, "seconds");
        if (temporal) row.temporal = cells.number(5, "temporal");
        if (discriminator) row.discriminator = cells.number(columns - 1, "discriminator");
        rows.push_back(row);
    }
    // The schema does not say whether "seconds" is per epoch or a clock; a column that rises
    // at every row and ends well above its start is read as a clock.
    cumulative = rows.size() >= 3;
    for (size_t i = 1; i < rows.size() && cumulative; ++i)
        cumulative = rows[i].seconds > rows[i - 1].seconds;
    if (cumulative) cumulative = rows.back().seconds > 1.9 * rows.front().seconds;
    return rows;
}

enum class Kind { number, integer, boolean, string, numbers, strings };

bool has_kind(const nlohmann::json& v, Kind kind) {
    auto all = [&](auto test) { return v.is_array() && std::all_of(v.begin(), v.end(), test); };
    switch (kind) {
        case Kind::number:
            return v.is_number();
        case Kind::integer:
            return v.is_number_integer();
        case Kind::boolean:
            return v.is_boolean();
        case Kind::string:
            return v.is_string();
        case Kind::numbers:
            return all([](const nlohmann::json& x) { return x.is_number() || x.is_null(); });
        case Kind::strings:
            return all([](const nlohmann::json& x) { return x.is_string(); });
    }
    return false;
}

const char* kind_text(Kind kind) {
    switch (kind) {
        case Kind::number:
            return "a number";
        case Kind::integer:
            return "an integer";
        case Kind::boolean:
            return "true or false";
        case Kind::string:
            return "a string";
        case Kind::numbers:
            return "an array of numbers";
        case Kind::strings:
            return "an array of strings";
    }
    return "";
}

// Each listed member of `object`, when present and not null, has its kind; else InputError
// "<file>: field '<prefix><key>': expected <kind>, found <json>".
void check_fields(const nlohmann::json& object,
                  const std::vector<std::pair<const char*, Kind>>& fields, const fs::path& file,
                  const std::string& prefix) {
    if (!object.is_object())
        throw_input_error(file.string() + ": field '" + prefix + "'", "expected an object");
    for (const auto& [key, kind] : fields) {
        const auto it = object.find(key);
        if (it == object.end() || it->is_null() || has_kind(*it, kind)) continue;
        throw_field_error(file.string(), prefix + key, kind_text(kind), &*it);
    }
}

void check_plan_types(const nlohmann::json& plan, const fs::path& file) {
    check_fields(plan,
                 {{"seconds", Kind::number},
                  {"sweeps", Kind::integer},
                  {"case", Kind::string},
                  {"similarity", Kind::string},
                  {"ideal_source", Kind::string}},
                 file, "");
    if (!plan.contains("metrics")) return;
    check_fields(plan["metrics"],
                 {{"distinct_frames", Kind::integer},
                  {"distinct_ideal", Kind::integer},
                  {"distinct_sampled", Kind::integer},
                  {"distinct_ratio", Kind::number},
                  {"distinct_rooms", Kind::integer},
                  {"rooms", Kind::strings},
                  {"step_m", Kind::numbers},
                  {"heading_deg", Kind::numbers},
                  {"max_step_m", Kind::number},
                  {"max_heading_deg", Kind::number},
                  {"followable", Kind::boolean},
                  {"shortest_m", Kind::number},
                  {"spl", Kind::number},
                  {"length_m", Kind::number},
                  {"ideal_length_m", Kind::number},
                  {"length_ratio", Kind::number},
                  {"tour_m", Kind::number}},
                 file, "metrics.");
}

void check_benchmark_types(const nlohmann::json& bench, const fs::path& file) {
    check_fields(bench,
                 {{"pairs", Kind::integer},
                  {"seed", Kind::integer},
                  {"points", Kind::integer},
                  {"similarity", Kind::string},
                  {"shortcut_pairs", Kind::integer},
                  {"shortcut_pair_ratio", Kind::number}},
                 file, "");
    const std::vector<std::pair<const char*, Kind>> planner = {
        {"method", Kind::string},
        {"followable_rate", Kind::number},
        {"spl", Kind::number},
        {"success_shortcut", Kind::number},
        {"spl_shortcut", Kind::number},
        {"median_distinct_ratio", Kind::number},
        {"median_max_step_m", Kind::number},
        {"median_length_ratio", Kind::number},
        {"ms_per_plan", Kind::number},
        {"failures", Kind::integer},
        {"success", Kind::number}};
    for (std::size_t i = 0; i < bench["planners"].size(); ++i)
        check_fields(bench["planners"][i], planner, file, "planners[" + std::to_string(i) + "].");
    if (!bench.contains("novel") || bench["novel"].is_null()) return;
    const auto& novel = bench["novel"];
    check_fields(novel,
                 {{"views", Kind::integer},
                  {"localisable", Kind::integer},
                  {"localised", Kind::integer},
                  {"localisation_rate", Kind::number},
                  {"pairs", Kind::integer},
                  {"seed", Kind::integer},
                  {"localise", Kind::string}},
                 file, "novel.");
    if (novel.contains("planners") && novel["planners"].is_array())
        for (std::size_t i = 0; i < novel["planners"].size(); ++i)
            check_fields(novel["planners"][i], planner, file,
                         "novel.planners[" + std::to_string(i) + "].");
}

void check_config_types(const nlohmann::json& config, const fs::path& file) {
    check_fields(config,
                 {{"data", Kind::string},
                  {"data_hash", Kind::string},
                  {"frames", Kind::integer},
                  {"seed", Kind::integer},
                  {"epochs", Kind::integer},
                  {"batch", Kind::integer},
                  {"optimizer", Kind::string},
                  {"lr", Kind::number},
                  {"decay", Kind::number},
                  {"threads", Kind::integer}},
                 file, "");
    if (config.contains("model"))
        check_fields(config["model"],
                     {{"latent", Kind::integer},
                      {"width", Kind::integer},
                      {"height", Kind::integer},
                      {"channels", Kind::integer},
                      {"filters", Kind::integer},
                      {"hidden", Kind::integer},
                      {"dropout", Kind::number}},
                     file, "model.");
}

bool key_less(const std::string& a, const std::string& b) {
    const int ca = case_index(a), cb = case_index(b);
    if ((ca > 0) != (cb > 0)) return ca > 0;
    if (ca > 0) return ca < cb;
    return natural_less(a, b);
}

PlanFile read_plan(const fs::path& file) {
    PlanFile plan;
    plan.file = file;
    plan.json = read_json(file);
    const auto& j = plan.json;
    const std::string where = file.string();
    if (!j.is_object()) throw_input_error(where, "expected a JSON object");
    if (!j.contains("method") || !j["method"].is_string())
        throw_input_error(where + ": method", "expected a string");
    if (!j.contains("from") || !j["from"].is_number_integer())
        throw_input_error(where + ": from", "expected a frame number");
    if (!j.contains("to") || !j["to"].is_number_integer())
        throw_input_error(where + ": to", "expected a frame number");
    if (j.contains("metrics") && !j["metrics"].is_object())
        throw_input_error(where + ": metrics", "expected an object");
    check_plan_types(j, file);
    plan.method = j["method"].get<std::string>();
    plan.from = j["from"].get<int>();
    plan.to = j["to"].get<int>();
    if (j.contains("case") && j["case"].is_string() && !j["case"].get<std::string>().empty())
        plan.key = j["case"].get<std::string>();
    else
        plan.key = std::to_string(plan.from) + "-" + std::to_string(plan.to);
    return plan;
}

}  // namespace

MatrixRf read_latent_means(const fs::path& file) {
    const CsvTable table = read_csv(file);
    const auto& header = table.header;
    if (header.empty())
        throw_input_error(file.string(), "expected a header line and one row per frame");
    if (header.size() < 3 || header[0] != "frame" || (header.size() - 1) % 2 != 0 ||
        header[1] != "mu_1")
        throw_input_error(file.string() + ":1",
                          "expected the header 'frame,mu_1..mu_k,logvar_1..logvar_k'");
    const std::size_t k = (header.size() - 1) / 2;
    MatrixRf out(Eigen::Index(table.rows.size()), Eigen::Index(k));
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
        const CsvRow& cells = table.rows[i];
        cells.expect_fields(2 * k + 1, "frame, " + std::to_string(k) + " means, " +
                                           std::to_string(k) + " log-variances");
        for (std::size_t j = 1; j < cells.fields.size(); ++j) {
            const double v = cells.number(j, header[j]);
            if (j <= k) out(Eigen::Index(i), Eigen::Index(j - 1)) = float(v);
        }
    }
    return out;
}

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

bool RunFolder::has_figure(const std::string& file) const {
    return std::find(figures.begin(), figures.end(), file) != figures.end();
}

std::vector<std::string> RunFolder::plan_keys() const {
    std::vector<std::string> keys;
    for (const auto& plan : plans)
        if (std::find(keys.begin(), keys.end(), plan.key) == keys.end()) keys.push_back(plan.key);
    return keys;
}

std::vector<const PlanFile*> RunFolder::plans_for(const std::string& key) const {
    std::vector<const PlanFile*> out;
    for (const auto& plan : plans)
        if (plan.key == key) out.push_back(&plan);
    return out;
}

int RunFolder::latent_size() const {
    if (config.contains("model") && config["model"].is_object() &&
        config["model"].contains("latent") && config["model"]["latent"].is_number_integer())
        return config["model"]["latent"].get<int>();
    return latent_dims;
}

double RunFolder::training_seconds() const {
    if (history.empty()) return 0;
    if (history_cumulative) return history.back().seconds;
    double total = 0;
    for (const auto& row : history) total += row.seconds;
    return total;
}

RunFolder read_run_folder(const fs::path& dir, bool config_required) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw_input_error(dir.string(), "expected a run folder");
    if (config_required && !fs::exists(dir / "config.json", ec))
        throw_input_error(
            dir.string(),
            "not a run folder (no config.json; expected a folder written by latentmap train)");
    RunFolder run;
    run.dir = dir;
    run.name = fs::weakly_canonical(dir, ec).filename().string();
    if (run.name.empty()) run.name = dir.filename().string();

    if (fs::exists(dir / "config.json")) {
        run.config = read_json(dir / "config.json");
        if (!run.config.is_object())
            throw_input_error((dir / "config.json").string(), "expected a JSON object");
        check_run_format(run.config, dir / "config.json");
        check_config_types(run.config, dir / "config.json");
        run.has_config = true;
    } else {
        run.config = nlohmann::json::object();
    }
    if (fs::exists(dir / "history.csv")) {
        run.history = read_history(dir / "history.csv", run.history_cumulative);
        run.has_history = true;
    }
    if (fs::exists(dir / "latent.csv")) {
        run.latent_mu = read_latent_means(dir / "latent.csv");
        run.has_latent = true;
        run.latent_dims = static_cast<int>(run.latent_mu.cols());
        run.latent_rows = static_cast<int>(run.latent_mu.rows());
    }
    run.has_model = fs::exists(dir / "model.lmv");

    if (fs::is_directory(dir / "plans")) {
        std::vector<fs::path> files;
        for (const auto& entry : fs::directory_iterator(dir / "plans"))
            if (entry.is_regular_file() && entry.path().extension() == ".json")
                files.push_back(entry.path());
        for (const auto& file : files) run.plans.push_back(read_plan(file));
        std::stable_sort(run.plans.begin(), run.plans.end(),
                         [](const PlanFile& a, const PlanFile& b) {
                             if (a.key != b.key) return key_less(a.key, b.key);
                             if (planner_order(a.method) != planner_order(b.method))
                                 return planner_order(a.method) < planner_order(b.method);
                             return a.method < b.method;
                         });
    }
    if (fs::exists(dir / "ablation.json")) run.ablation = read_ablation(dir / "ablation.json");
    if (fs::exists(dir / "sharpness.json")) {
        const fs::path file = dir / "sharpness.json";
        run.sharpness = read_json(file);
        for (const char* key : {"gradient_ratio", "ssim"})
            if (!run.sharpness->is_object() || !(*run.sharpness)[key].is_number())
                throw_input_error(file.string() + ": " + key, "expected a number");
    }
    if (fs::exists(dir / "benchmark.json")) {
        const fs::path file = dir / "benchmark.json";
        run.benchmark = read_json(file);
        if (!run.benchmark->is_object() || !run.benchmark->contains("planners") ||
            !(*run.benchmark)["planners"].is_array())
            throw_input_error(file.string() + ": planners", "expected an array of planner results");
        check_benchmark_types(*run.benchmark, file);
    }

    if (run.config.contains("data") && run.config["data"].is_string()) {
        run.data_dir = run.config["data"].get<std::string>();
        if (run.data_dir.is_relative()) run.data_dir = dir / run.data_dir;
        run.data_found = fs::is_directory(run.data_dir, ec);
    }
    if (run.data_found) {
        if (fs::exists(run.data_dir / "dataset.json")) {
            run.provenance = read_json(run.data_dir / "dataset.json");
            check_fields(
                run.provenance,
                {{"size", Kind::integer}, {"count", Kind::integer}, {"revision", Kind::string}},
                run.data_dir / "dataset.json", "");
        }
        run.has_floorplan = fs::exists(run.data_dir / "floorplan.json");
        run.has_poses = fs::exists(run.data_dir / "poses.csv");
        if (fs::is_directory(run.data_dir / "frames")) {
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
    }
    if (run.provenance.is_null()) run.provenance = nlohmann::json::object();

    if (fs::is_directory(dir / "figures")) {
        for (const auto& entry : fs::directory_iterator(dir / "figures"))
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

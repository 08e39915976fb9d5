#include "report/run_folder.h"

#include "report/ablation.h"

#include <algorithm>
#include <sstream>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/nav/planner.h"

namespace lm {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& line, char separator) {
    std::vector<std::string> out;
    std::string item;
    std::istringstream in(line);
    while (std::getline(in, item, separator)) out.push_back(item);
    if (!line.empty() && line.back() == separator) out.emplace_back();
    return out;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (!line.empty()) out.push_back(line);
    }
    return out;
}

double parse_double(const std::string& text, const std::string& where) {
    try {
        size_t used = 0;
        const double value = std::stod(text, &used);
        if (used != text.size()) throw std::invalid_argument(text);
        return value;
    } catch (const std::exception&) {
        throw_input_error(where, "expected a number, found '" + text + "'");
    }
}

std::vector<HistoryRow> read_history(const fs::path& file, bool& cumulative) {
    const auto lines = lines_of(read_file(file));
    const bool temporal = !lines.empty() && lines[0] == "epoch,loss,reconstruction,kl,seconds,temporal";
    if (lines.empty() || (lines[0] != "epoch,loss,reconstruction,kl,seconds" && !temporal))
        throw_input_error(file.string() + ":1", "expected the header 'epoch,loss,reconstruction,kl,seconds' "
                                                "(with ',temporal' for a run trained with --temporal)");
    const size_t columns = temporal ? 6 : 5;
    std::vector<HistoryRow> rows;
    for (size_t i = 1; i < lines.size(); ++i) {
        const std::string where = file.string() + ":" + std::to_string(i + 1);
        const auto cells = split(lines[i], ',');
        if (cells.size() != columns) throw_input_error(where, "expected " + std::to_string(columns) + " comma-separated values");
        HistoryRow row;
        row.epoch = static_cast<int>(parse_double(cells[0], where));
        row.loss = parse_double(cells[1], where);
        row.reconstruction = parse_double(cells[2], where);
        row.kl = parse_double(cells[3], where);
        row.seconds = parse_double(cells[4], where);
        if (temporal) row.temporal = parse_double(cells[5], where);
        rows.push_back(row);
    }
    // The schema does not say whether "seconds" is per epoch or a clock; a column that rises
    // at every row and ends well above its start is read as a clock.
    cumulative = rows.size() >= 3;
    for (size_t i = 1; i < rows.size() && cumulative; ++i) cumulative = rows[i].seconds > rows[i - 1].seconds;
    if (cumulative) cumulative = rows.back().seconds > 1.9 * rows.front().seconds;
    return rows;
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
    if (!j.contains("method") || !j["method"].is_string()) throw_input_error(where + ": method", "expected a string");
    if (!j.contains("from") || !j["from"].is_number_integer()) throw_input_error(where + ": from", "expected a frame number");
    if (!j.contains("to") || !j["to"].is_number_integer()) throw_input_error(where + ": to", "expected a frame number");
    if (j.contains("metrics") && !j["metrics"].is_object()) throw_input_error(where + ": metrics", "expected an object");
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

int case_index(const std::string& key) {
    if (key == "case1") return 1;
    if (key == "case2") return 2;
    if (key == "case3") return 3;
    return 0;
}

std::string case_title(const std::string& key) {
    switch (case_index(key)) {
        case 1: return "Case one";
        case 2: return "Case two";
        case 3: return "Case three";
        default: return "";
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
    if (config.contains("model") && config["model"].is_object() && config["model"].contains("latent") &&
        config["model"]["latent"].is_number_integer())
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

RunFolder read_run_folder(const fs::path& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw_input_error(dir.string(), "expected a run folder");
    RunFolder run;
    run.dir = dir;
    run.name = fs::weakly_canonical(dir, ec).filename().string();
    if (run.name.empty()) run.name = dir.filename().string();

    if (fs::exists(dir / "config.json")) {
        run.config = read_json(dir / "config.json");
        if (!run.config.is_object()) throw_input_error((dir / "config.json").string(), "expected a JSON object");
        check_run_format(run.config, dir / "config.json");
        run.has_config = true;
    } else {
        run.config = nlohmann::json::object();
    }
    if (fs::exists(dir / "history.csv")) {
        run.history = read_history(dir / "history.csv", run.history_cumulative);
        run.has_history = true;
    }
    if (fs::exists(dir / "latent.csv")) {
        const fs::path file = dir / "latent.csv";
        const auto lines = lines_of(read_file(file));
        if (lines.empty()) throw_input_error(file.string(), "expected a header line 'frame,mu_1..,logvar_1..'");
        const auto header = split(lines[0], ',');
        if (header.size() < 3 || header[0] != "frame" || (header.size() - 1) % 2 != 0 || header[1] != "mu_1")
            throw_input_error(file.string() + ":1", "expected the header 'frame,mu_1..mu_k,logvar_1..logvar_k'");
        run.has_latent = true;
        run.latent_dims = static_cast<int>((header.size() - 1) / 2);
        run.latent_rows = static_cast<int>(lines.size()) - 1;
    }
    run.has_model = fs::exists(dir / "model.lmv");

    if (fs::is_directory(dir / "plans")) {
        std::vector<fs::path> files;
        for (const auto& entry : fs::directory_iterator(dir / "plans"))
            if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
        for (const auto& file : files) run.plans.push_back(read_plan(file));
        std::stable_sort(run.plans.begin(), run.plans.end(), [](const PlanFile& a, const PlanFile& b) {
            if (a.key != b.key) return key_less(a.key, b.key);
            if (planner_order(a.method) != planner_order(b.method)) return planner_order(a.method) < planner_order(b.method);
            return a.method < b.method;
        });
    }
    if (fs::exists(dir / "ablation.json")) run.ablation = read_ablation(dir / "ablation.json");
    if (fs::exists(dir / "benchmark.json")) {
        const fs::path file = dir / "benchmark.json";
        run.benchmark = read_json(file);
        if (!run.benchmark->is_object() || !run.benchmark->contains("planners") || !(*run.benchmark)["planners"].is_array())
            throw_input_error(file.string() + ": planners", "expected an array of planner results");
    }

    if (run.config.contains("data") && run.config["data"].is_string()) {
        run.data_dir = run.config["data"].get<std::string>();
        if (run.data_dir.is_relative()) run.data_dir = dir / run.data_dir;
        run.data_found = fs::is_directory(run.data_dir, ec);
    }
    if (run.data_found) {
        if (fs::exists(run.data_dir / "dataset.json")) run.provenance = read_json(run.data_dir / "dataset.json");
        run.has_floorplan = fs::exists(run.data_dir / "floorplan.json");
        run.has_poses = fs::exists(run.data_dir / "poses.csv");
        if (fs::is_directory(run.data_dir / "frames")) {
            for (const auto& entry : fs::directory_iterator(run.data_dir / "frames")) {
                if (!entry.is_regular_file()) continue;
                std::string ext = entry.path().extension().string();
                std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
                if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") run.frame_files.push_back(entry.path());
            }
            std::sort(run.frame_files.begin(), run.frame_files.end(), [](const fs::path& a, const fs::path& b) {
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

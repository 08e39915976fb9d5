#include "core/data/run_folder.h"

#include <algorithm>
#include <iomanip>
#include <sstream>

#include "core/common/csv.h"
#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/json_fields.h"

namespace lm {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

std::string plan_label(const std::string& method, const std::string& similarity) {
    return similarity.empty() || similarity == "euclidean" ? method : method + "-" + similarity;
}

fs::path RunFolder::plan_file(long long from, long long to, const std::string& label) const {
    return plans_dir() / (std::to_string(from) + "-" + std::to_string(to) + "-" + label + ".json");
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

void write_run_config(const RunFolder& run, nlohmann::json config) {
    config["format"] = k_run_format;
    write_json_atomic(run.config_file(), config);
}

nlohmann::json read_run_config(const fs::path& file) {
    nlohmann::json config = read_json(file);
    if (!config.is_object()) throw_input_error(file.string(), "expected a JSON object");
    check_run_format(config, file);
    check_config_types(config, file);
    return config;
}

// The thesis's columns; a run with the time-contrastive term appends its part as "temporal", a
// vae-gan run the discriminator's loss as "discriminator".
void write_history(const fs::path& file, const std::vector<HistoryRow>& rows, bool temporal,
                   bool discriminator) {
    std::ostringstream out;
    out << "epoch,loss,reconstruction,kl,seconds" << (temporal ? ",temporal" : "")
        << (discriminator ? ",discriminator" : "") << "\n"
        << std::setprecision(10);
    for (const auto& r : rows) {
        out << r.epoch << "," << r.loss << "," << r.reconstruction << "," << r.kl << ","
            << r.seconds;
        if (temporal) out << "," << r.temporal.value_or(0.0);
        if (discriminator) out << "," << r.discriminator.value_or(0.0);
        out << "\n";
    }
    write_file_atomic(file, out.str());
}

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

void write_latent_csv(const fs::path& file, const MatrixRf& mu, const MatrixRf& logvar) {
    LM_CHECK(mu.rows() == logvar.rows() && mu.cols() == logvar.cols(),
             "write_latent_csv: means and log-variances differ in shape");
    std::ostringstream out;
    out << "frame";
    for (int j = 1; j <= mu.cols(); ++j) out << ",mu_" << j;
    for (int j = 1; j <= mu.cols(); ++j) out << ",logvar_" << j;
    out << "\n" << std::setprecision(9);
    for (Eigen::Index i = 0; i < mu.rows(); ++i) {
        out << (i + 1);
        for (Eigen::Index j = 0; j < mu.cols(); ++j) out << "," << mu(i, j);
        for (Eigen::Index j = 0; j < mu.cols(); ++j) out << "," << logvar(i, j);
        out << "\n";
    }
    write_file_atomic(file, out.str());
}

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

void write_plan(const fs::path& file, const nlohmann::json& plan) {
    write_json_atomic(file, plan);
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
    plan.similarity = j.value("similarity", std::string("euclidean"));
    plan.label = plan_label(plan.method, plan.similarity);
    plan.from = j["from"].get<int>();
    plan.to = j["to"].get<int>();
    if (j.contains("case") && j["case"].is_string() && !j["case"].get<std::string>().empty())
        plan.key = j["case"].get<std::string>();
    else
        plan.key = std::to_string(plan.from) + "-" + std::to_string(plan.to);
    return plan;
}

std::vector<PlanFile> read_plans(const RunFolder& run) {
    std::vector<PlanFile> plans;
    if (!fs::is_directory(run.plans_dir())) return plans;
    for (const auto& entry : fs::directory_iterator(run.plans_dir()))
        if (entry.is_regular_file() && entry.path().extension() == ".json")
            plans.push_back(read_plan(entry.path()));
    return plans;
}

void write_benchmark(const RunFolder& run, const nlohmann::json& benchmark) {
    write_json_atomic(run.benchmark_file(), benchmark);
}

nlohmann::json read_benchmark(const fs::path& file) {
    nlohmann::json benchmark = read_json(file);
    if (!benchmark.is_object() || !benchmark.contains("planners") ||
        !benchmark["planners"].is_array())
        throw_input_error(file.string() + ": planners", "expected an array of planner results");
    check_benchmark_types(benchmark, file);
    return benchmark;
}

nlohmann::json read_sharpness(const fs::path& file) {
    nlohmann::json sharpness = read_json(file);
    for (const char* key : {"gradient_ratio", "ssim"})
        if (!sharpness.is_object() || !sharpness[key].is_number())
            throw_input_error(file.string() + ": " + key, "expected a number");
    return sharpness;
}

nlohmann::json read_provenance(const fs::path& file) {
    nlohmann::json provenance = read_json(file);
    check_fields(provenance,
                 {{"size", Kind::integer}, {"count", Kind::integer}, {"revision", Kind::string}},
                 file, "");
    return provenance;
}

}  // namespace lm

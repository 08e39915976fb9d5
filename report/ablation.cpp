#include "report/ablation.h"

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/run_folder.h"

namespace lm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const json& member(const json& object, const char* key) {
    static const json null;
    return object.is_object() && object.contains(key) ? object[key] : null;
}

json benchmark_of(const fs::path& run) {
    const fs::path file = RunFolder{run}.benchmark_file();
    if (!fs::exists(file))
        throw_input_error(
            file.string(),
            "no benchmark in this run (run `latentmap benchmark --run " + run.string() + "`)");
    json bench = read_json(file);
    if (!member(bench, "planners").is_array())
        throw_input_error(file.string(), "field \"planners\": expected an array");
    return bench;
}

const json& planner_entry(const json& bench, const std::string& method, const fs::path& run) {
    for (const auto& p : bench["planners"])
        if (member(p, "method") == method) return p;
    throw_input_error(
        RunFolder{run}.benchmark_file().string(),
        "no \"" + method + "\" planner (benchmark it with --methods ..." + method + ")");
}

json row_json(const AblationRow& row, const fs::path& run, const json& bench) {
    const json& p = planner_entry(bench, row.method, run);
    json out = {{"row", row.label},
                {"run", run.string()},
                {"method", row.method},
                {"success", member(p, "followable_rate")},
                {"spl", member(p, "spl")},
                {"success_shortcut", member(p, "success_shortcut")},
                {"spl_shortcut", member(p, "spl_shortcut")},
                {"shortcut_precision", member(member(p, "graph"), "shortcut_precision")},
                {"localisation", nullptr},
                {"novel_success", nullptr},
                {"novel_spl", nullptr}};
    const json& novel = member(bench, "novel");
    if (novel.is_object()) {
        out["localisation"] = member(novel, "localisation_rate");
        out["localise"] = member(novel, "localise");
        for (const auto& q : member(novel, "planners"))
            if (member(q, "method") == row.method) {
                out["novel_success"] = member(q, "success");
                out["novel_spl"] = member(q, "spl");
            }
    }
    return out;
}

// The two runs of a house must differ in the temporal term alone: the same data set, one run
// with the term and one without, benchmarked on the same pairs.
void check_comparable(const AblationSource& source, const json& thesis, const json& temporal) {
    const RunFolder thesis_run{source.thesis_run}, temporal_run{source.temporal_run};
    const fs::path thesis_config = thesis_run.config_file(),
                   temporal_config = temporal_run.config_file();
    const json a = read_json(thesis_config), b = read_json(temporal_config);
    if (member(a, "temporal").is_object())
        throw_input_error(thesis_config.string(),
                          "this run was trained with --temporal; the first run must not be");
    if (!member(b, "temporal").is_object())
        throw_input_error(temporal_config.string(),
                          "this run was trained without --temporal; the second run must be");
    if (member(a, "data_hash") != member(b, "data_hash"))
        throw_input_error(temporal_config.string(),
                          "field \"data_hash\": the two runs were trained on different data sets");
    for (const char* key : {"pairs", "seed"})
        if (member(thesis, key) != member(temporal, key))
            throw_input_error(temporal_run.benchmark_file().string(),
                              std::string("field \"") + key + "\": differs from " +
                                  thesis_run.benchmark_file().string() +
                                  " (benchmark both on the same pairs)");
}

}  // namespace

const std::vector<AblationRow>& ablation_rows() {
    static const std::vector<AblationRow> rows = {{"thesis VAE", false, "graph-tour"},
                                                  {"+ verified shortcuts", false, "graph-verified"},
                                                  {"+ temporal term", true, "graph-tour"},
                                                  {"both", true, "graph-verified"}};
    return rows;
}

AblationSource parse_ablation_source(const std::string& option, const std::string& text) {
    const auto equals = text.find('='), comma = text.find(',');
    if (equals == std::string::npos || comma == std::string::npos || comma < equals ||
        equals == 0 || comma == equals + 1 || comma + 1 == text.size())
        throw_input_error(option, "expected HOUSE=THESIS_RUN,TEMPORAL_RUN, got '" + text + "'");
    return {text.substr(0, equals), text.substr(equals + 1, comma - equals - 1),
            text.substr(comma + 1)};
}

json build_ablation(const std::vector<AblationSource>& sources) {
    json houses = json::array();
    for (const auto& source : sources) {
        const json thesis = benchmark_of(source.thesis_run),
                   temporal = benchmark_of(source.temporal_run);
        check_comparable(source, thesis, temporal);
        json rows = json::array();
        for (const auto& row : ablation_rows())
            rows.push_back(row.temporal ? row_json(row, source.temporal_run, temporal)
                                        : row_json(row, source.thesis_run, thesis));
        houses.push_back({{"house", source.house},
                          {"pairs", member(thesis, "pairs")},
                          {"shortcut_pairs", member(thesis, "shortcut_pairs")},
                          {"rows", rows}});
    }
    json labels = json::array();
    for (const auto& row : ablation_rows()) labels.push_back(row.label);
    return {{"format", 1}, {"rows", labels}, {"houses", houses}};
}

json read_ablation(const fs::path& file) {
    json j = read_json(file);
    if (!member(j, "houses").is_array())
        throw_input_error(file.string(), "field \"houses\": expected an array");
    for (const auto& house : j["houses"]) {
        if (!member(house, "house").is_string() || !member(house, "rows").is_array())
            throw_input_error(file.string(),
                              "field \"houses[]\": expected a house name and its rows");
        for (const auto& row : house["rows"]) {
            if (!member(row, "row").is_string())
                throw_input_error(file.string(),
                                  "field \"houses[].rows[].row\": expected the row's name");
            for (const char* key :
                 {"success", "spl", "success_shortcut", "spl_shortcut", "shortcut_precision",
                  "localisation", "novel_success", "novel_spl"})
                if (!member(row, key).is_null() && !member(row, key).is_number())
                    throw_input_error(file.string(), std::string("field \"houses[].rows[].") + key +
                                                         "\": expected a number or null");
        }
    }
    return j;
}

}  // namespace lm

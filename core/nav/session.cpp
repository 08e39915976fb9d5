#include "core/nav/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <set>

#include "core/common/error.h"

namespace lm {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

nlohmann::json rows_to_frames(const std::vector<int>& rows) {
    nlohmann::json out = nlohmann::json::array();
    for (int r : rows) out.push_back(r + 1);
    return out;
}

nlohmann::json matrix_rows(const MatrixRf& m) {
    nlohmann::json out = nlohmann::json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
        nlohmann::json row = nlohmann::json::array();
        for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
        out.push_back(row);
    }
    return out;
}

nlohmann::json median_of(std::vector<double> values) {
    if (values.empty()) return nullptr;
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The start and goal frames are given, so a route begins and ends on them even when the
// decoded end points match other frames; the jump to the first matched frame is then measured.
void pin_ends(std::vector<int>& route, int from, int to) {
    if (route.empty()) return;
    route.front() = from;
    route.back() = to;
}

}  // namespace

std::pair<int, int> thesis_case(const std::string& name) {
    if (name == "case1") return {1, 300};
    if (name == "case2") return {300, 650};
    if (name == "case3") return {300, 750};
    throw_input_error("--case", "unknown case '" + name + "', expected case1, case2 or case3");
}

std::pair<int, int> thesis_case(const std::string& name, int count) {
    const auto [from, to] = thesis_case(name);
    if (count == 1000 || count < 1) return {from, to};
    // Frame k of N lies at tour time 1 + (k-1)*999/(N-1): invert that for the thesis frame.
    const auto scale = [count](int f) {
        return 1 + static_cast<int>(std::lround(static_cast<double>(f - 1) * (count - 1) / 999.0));
    };
    return {scale(from), scale(to)};
}

int frame_row(const std::string& option, long long frame, int count) {
    if (frame < 1 || frame > count)
        throw_input_error(option, "frame " + std::to_string(frame) + " is out of range, expected 1.." +
                                      std::to_string(count));
    return static_cast<int>(frame - 1);
}

NavSession::NavSession(NavData data)
    : data_(std::move(data)), matcher_(data_.frames, data_.width, data_.height, data_.channels, data_.latents) {
    LM_CHECK(data_.decoder != nullptr, "NavSession needs a decoder");
    LM_CHECK(data_.latents.rows() == data_.frames.rows(), "NavSession: one latent per frame");
    LM_CHECK(data_.poses.empty() || data_.poses.size() == static_cast<size_t>(data_.frames.rows()),
             "NavSession: one pose per frame");
}

NavSession::~NavSession() = default;

std::shared_ptr<const LatentGraph> NavSession::graph(const GraphOptions& options,
                                                     const std::function<void(const std::string&)>& progress) {
    const std::string name = graph_cache_name(options);
    if (auto found = graphs_.find(name); found != graphs_.end()) return found->second;
    const std::string key = graph_cache_key(options, data_.key);
    const auto file = data_.cache_folder.empty() ? std::filesystem::path() : data_.cache_folder / name;
    std::optional<LatentGraph> loaded;
    if (!file.empty()) loaded = load_graph(file, key);
    if (loaded && loaded->node_count() == count()) {
        if (progress) progress("graph: loaded " + file.string());
    } else {
        if (progress)
            progress("graph: building " + name + " over " + std::to_string(count()) + " frames (k=" +
                     std::to_string(options.k) + ")");
        const auto start = Clock::now();
        loaded = build_latent_graph(*data_.decoder, data_.latents, options);
        if (!file.empty()) save_graph(file, *loaded, key);
        if (progress)
            progress("graph: " + std::to_string(loaded->edge_count()) + " edges in " +
                     std::to_string(seconds_since(start)) + " s");
    }
    auto shared = std::make_shared<const LatentGraph>(std::move(*loaded));
    graphs_[name] = shared;
    return shared;
}

std::vector<int> NavSession::ideal_route(int from, int to, const PlanSettings& settings, std::string& source) const {
    const int points = settings.planner.points;
    if (!settings.ideal.empty()) {
        source = "list";
        return ideal_route_from_list(settings.ideal, points);
    }
    if (!data_.poses.empty()) {
        try {
            source = "poses";
            return ideal_route_from_poses(data_.poses, from, to, points);
        } catch (const InputError&) {
            // No followable chain joins the two frames: fall back to the tour between them.
        }
    }
    source = "tour";
    const auto rows = tour_segment(from, to);
    std::vector<double> lengths;
    for (size_t i = 0; i + 1 < rows.size(); ++i)
        lengths.push_back(data_.poses.empty() ? 1.0 : pose_distance_m(data_.poses[rows[i]], data_.poses[rows[i + 1]]));
    return resample_frames(rows, lengths, points);
}

nlohmann::json NavSession::plan(int from, int to, const std::string& method, const PlanSettings& settings) {
    LM_CHECK(from >= 0 && to >= 0 && from < count() && to < count(), "plan: rows out of range");
    PlannerOptions options = settings.planner;
    options.graph = graph_options_for(method, options.graph);
    std::shared_ptr<const LatentGraph> graph_ptr;
    check_planner_name(method);  // before any graph is built
    if (is_graph_planner(method)) graph_ptr = graph(options.graph);
    const auto planner = make_planner(method, options, graph_ptr);

    const auto start = Clock::now();
    PlanQuery query;
    query.from = data_.latents.row(from);
    query.to = data_.latents.row(to);
    query.from_node = from;
    query.to_node = to;
    const PlanResult result = planner->plan(*data_.decoder, query);
    std::vector<int> decoded = matcher_.route(*data_.decoder, result.path, settings.similarity);
    pin_ends(decoded, from, to);
    const double seconds = seconds_since(start);
    const std::vector<int>& route = result.graph_route.empty() ? decoded : result.graph_route;

    std::string source;
    const std::vector<int> ideal = ideal_route(from, to, settings, source);
    MatrixRf ideal_path(ideal.size(), data_.latents.cols());
    for (size_t i = 0; i < ideal.size(); ++i) ideal_path.row(i) = data_.latents.row(ideal[i]);

    nlohmann::json j;
    j["from"] = from + 1;
    j["to"] = to + 1;
    j["case"] = settings.case_name ? nlohmann::json(*settings.case_name) : nlohmann::json(nullptr);
    j["method"] = method;
    j["points"] = options.points;
    j["similarity"] = similarity_name(settings.similarity);
    j["path"] = matrix_rows(result.path);
    j["route"] = rows_to_frames(route);
    j["graph_route"] = result.graph_route.empty() ? nlohmann::json(nullptr) : rows_to_frames(result.graph_route);
    j["decoded_route"] = rows_to_frames(decoded);
    j["ideal_route"] = rows_to_frames(ideal);
    j["ideal_source"] = source;
    j["ideal_path"] = matrix_rows(ideal_path);
    j["metrics"] = to_json(route_metrics(route, ideal, data_.poses));
    j["distdiff"] = distance_differences(data_.frames, data_.latents, ideal, settings.seed);
    j["neighbours"] = neighbour_distances(data_.frames, route, result.path, ideal, ideal_path);
    j["history"] = {{"length", result.length_history}, {"energy", result.energy_history}};
    j["sweeps"] = result.sweeps;
    j["seconds"] = seconds;
    return j;
}

nlohmann::json NavSession::benchmark(int pairs, std::uint64_t seed, const std::vector<std::string>& methods,
                                     const PlanSettings& settings,
                                     const std::function<void(const std::string&)>& progress) {
    if (count() < 2) throw_input_error("benchmark", "needs at least two frames");
    if (pairs < 1) throw_input_error("--pairs", "expected at least 1");
    for (const auto& m : methods) check_planner_name(m);  // unknown names fail before any work
    std::mt19937_64 random(seed);
    std::uniform_int_distribution<int> pick(0, count() - 1);
    std::vector<std::pair<int, int>> list;
    while (static_cast<int>(list.size()) < pairs) {
        const int a = pick(random), b = pick(random);
        if (a != b) list.push_back({a, b});
    }
    PlanSettings quiet = settings;
    quiet.ideal.clear();
    std::vector<std::vector<int>> ideals;
    std::vector<std::string> sources;
    for (const auto& [a, b] : list) {
        std::string source;
        ideals.push_back(ideal_route(a, b, quiet, source));
        sources.push_back(source);
    }
    nlohmann::json planners = nlohmann::json::array();
    for (const auto& method : methods) {
        PlannerOptions options = settings.planner;
        options.graph = graph_options_for(method, options.graph);
        std::shared_ptr<const LatentGraph> graph_ptr;
        if (is_graph_planner(method)) graph_ptr = graph(options.graph, progress);
        const auto planner = make_planner(method, options, graph_ptr);
        nlohmann::json followable = nlohmann::json::array(), distinct = nlohmann::json::array(),
                       max_step = nlohmann::json::array(), length_ratio = nlohmann::json::array();
        std::vector<double> distinct_values, step_values, ratio_values;
        int followable_count = 0, judged = 0, failures = 0;
        double total_seconds = 0;
        for (size_t p = 0; p < list.size(); ++p) {
            const auto [a, b] = list[p];
            PlanQuery query;
            query.from = data_.latents.row(a);
            query.to = data_.latents.row(b);
            query.from_node = a;
            query.to_node = b;
            std::vector<int> route;
            const auto start = Clock::now();
            try {
                const PlanResult result = planner->plan(*data_.decoder, query);
                route = result.graph_route.empty() ? matcher_.route(*data_.decoder, result.path, settings.similarity)
                                                   : result.graph_route;
                pin_ends(route, a, b);
            } catch (const InputError&) {
                ++failures;  // disconnected graph: counted as not followable
            }
            total_seconds += seconds_since(start);
            if (route.empty()) {
                followable.push_back(data_.poses.empty() ? nlohmann::json(nullptr) : nlohmann::json(false));
                if (!data_.poses.empty()) ++judged;
                distinct.push_back(0.0);
                distinct_values.push_back(0.0);
                max_step.push_back(nullptr);
                length_ratio.push_back(nullptr);
                continue;
            }
            const RouteMetrics m = route_metrics(route, ideals[p], data_.poses);
            distinct.push_back(m.distinct_ratio);
            distinct_values.push_back(m.distinct_ratio);
            followable.push_back(m.followable ? nlohmann::json(*m.followable) : nlohmann::json(nullptr));
            if (m.followable) {
                ++judged;
                followable_count += *m.followable;
            }
            max_step.push_back(m.max_step_m ? nlohmann::json(*m.max_step_m) : nlohmann::json(nullptr));
            if (m.max_step_m) step_values.push_back(*m.max_step_m);
            length_ratio.push_back(m.length_ratio ? nlohmann::json(*m.length_ratio) : nlohmann::json(nullptr));
            if (m.length_ratio) ratio_values.push_back(*m.length_ratio);
            if (progress && (p + 1) % 25 == 0)
                progress(method + ": " + std::to_string(p + 1) + "/" + std::to_string(list.size()) + " pairs");
        }
        nlohmann::json entry;
        entry["method"] = method;
        entry["followable_rate"] = judged > 0 ? nlohmann::json(static_cast<double>(followable_count) / judged)
                                              : nlohmann::json(nullptr);
        entry["median_distinct_ratio"] = median_of(distinct_values);
        entry["median_max_step_m"] = median_of(step_values);
        entry["median_length_ratio"] = median_of(ratio_values);
        entry["ms_per_plan"] = 1000.0 * total_seconds / static_cast<double>(list.size());
        entry["failures"] = failures;
        entry["followable"] = followable;
        entry["distinct_ratio"] = distinct;
        entry["max_step_m"] = max_step;
        entry["length_ratio"] = length_ratio;
        planners.push_back(entry);
    }
    nlohmann::json pair_json = nlohmann::json::array();
    for (const auto& [a, b] : list) pair_json.push_back({a + 1, b + 1});
    int ideal_from_poses = 0;
    for (const auto& s : sources) ideal_from_poses += s == "poses";
    return {{"pairs", pairs},
            {"seed", seed},
            {"points", settings.planner.points},
            {"similarity", similarity_name(settings.similarity)},
            {"pair_frames", pair_json},
            {"ideal_from_poses", ideal_from_poses},
            {"planners", planners}};
}

}  // namespace lm

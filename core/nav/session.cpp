#include "core/nav/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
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
        throw_input_error(option, "frame " + std::to_string(frame) +
                                      " is out of range, expected 1.." + std::to_string(count));
    return static_cast<int>(frame - 1);
}

NavSession::NavSession(NavData data)
    : data_(std::move(data)),
      matcher_(data_.frames, data_.width, data_.height, data_.channels, data_.latents) {
    LM_CHECK(data_.decoder != nullptr, "NavSession needs a decoder");
    LM_CHECK(data_.latents.rows() == data_.frames.rows(), "NavSession: one latent per frame");
    LM_CHECK(data_.poses.empty() || data_.poses.size() == static_cast<size_t>(data_.frames.rows()),
             "NavSession: one pose per frame");
    if (data_.features) matcher_.use_features(data_.features, data_.frame_features);
}

NavSession::~NavSession() = default;

GraphOptions NavSession::with_learned_proximity(GraphOptions options) const {
    if (options.verified && data_.temporal_margin > 0)
        options.shortcuts.near_latent = 0.5 * data_.temporal_margin;
    return options;
}

std::vector<int> NavSession::localise_views(Localiser localiser, const MatrixRf& images,
                                            const MatrixRf& latents) const {
    switch (localiser) {
        case Localiser::latent:
            return matcher_.nearest_latent(latents);
        case Localiser::euclidean:
            return matcher_.nearest_euclidean(images);
        case Localiser::appearance:
            return nearest_shifted(data_.frames, images, data_.width, data_.height, data_.channels,
                                   shift_match_options(data_.width, data_.height));
    }
    return {};
}

const FeatureImages& NavSession::appearance(const ShortcutOptions& options) {
    const int pool = feature_pool(options, std::min(data_.width, data_.height));
    if (!appearance_ || appearance_patch_ != options.patch || appearance_pool_ != pool) {
        appearance_ = appearance_features(data_.frames, data_.width, data_.height, data_.channels,
                                          options.patch, pool);
        appearance_patch_ = options.patch;
        appearance_pool_ = pool;
    }
    return *appearance_;
}

std::shared_ptr<const LatentGraph> NavSession::graph(
    const GraphOptions& requested, const std::function<void(const std::string&)>& progress) {
    const GraphOptions options = with_learned_proximity(requested);
    const std::string name = graph_cache_name(options);
    if (auto found = graphs_.find(name); found != graphs_.end()) return found->second;
    const std::string key = graph_cache_key(options, data_.key);
    const auto file =
        data_.cache_folder.empty() ? std::filesystem::path() : data_.cache_folder / name;
    std::optional<LatentGraph> loaded;
    if (!file.empty()) loaded = load_graph(file, key);
    if (loaded && loaded->node_count() == count()) {
        if (progress) progress("graph: loaded " + file.string());
    } else {
        if (progress)
            progress("graph: building " + name + " over " + std::to_string(count()) + " frames (" +
                     (options.verified
                          ? "shortcuts verified over a window of " +
                                std::to_string(2 * options.shortcuts.window + 1) + " frames"
                          : "k=" + std::to_string(options.k)) +
                     ")");
        const auto start = Clock::now();
        loaded = build_latent_graph(*data_.decoder, data_.latents, options,
                                    options.verified ? &appearance(options.shortcuts) : nullptr);
        if (!file.empty()) save_graph(file, *loaded, key);
        if (progress)
            progress("graph: " + std::to_string(loaded->edge_count()) + " edges in " +
                     std::to_string(seconds_since(start)) + " s");
    }
    auto shared = std::make_shared<const LatentGraph>(std::move(*loaded));
    graphs_[name] = shared;
    return shared;
}

std::vector<int> NavSession::ideal_route(int from, int to, const PlanSettings& settings,
                                         std::string& source) const {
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
        lengths.push_back(data_.poses.empty()
                              ? 1.0
                              : pose_distance_m(data_.poses[rows[i]], data_.poses[rows[i + 1]]));
    return resample_frames(rows, lengths, points);
}

NavSession::MethodPlanner NavSession::planner_for(
    const std::string& method, const PlanSettings& settings,
    const std::function<void(const std::string&)>& progress) {
    check_planner_name(method);  // before any graph is built
    PlannerOptions options = settings.planner;
    options.graph = graph_options_for(method, options.graph);
    MethodPlanner out;
    if (is_graph_planner(method)) out.graph = graph(options.graph, progress);
    out.planner = make_planner(method, options, out.graph);
    return out;
}

PlanResult NavSession::plan_rows(const Planner& planner, int from, int to) const {
    return planner.plan(*data_.decoder, {data_.latents.row(from), data_.latents.row(to), from, to});
}

std::vector<int> NavSession::decoded_route(const PlanResult& result, int from, int to,
                                           Similarity similarity) const {
    std::vector<int> decoded = matcher_.route(*data_.decoder, result.path, similarity);
    pin_ends(decoded, from, to);
    return decoded;
}

std::vector<int> NavSession::route_of(const PlanResult& result, int from, int to,
                                      Similarity similarity) const {
    return result.graph_route.empty() ? decoded_route(result, from, to, similarity)
                                      : result.graph_route;
}

nlohmann::json NavSession::plan(int from, int to, const std::string& method,
                                const PlanSettings& settings) {
    LM_CHECK(from >= 0 && to >= 0 && from < count() && to < count(), "plan: rows out of range");
    const MethodPlanner chosen = planner_for(method, settings);

    const auto start = Clock::now();
    const PlanResult result = plan_rows(*chosen.planner, from, to);
    const std::vector<int> decoded = decoded_route(result, from, to, settings.similarity);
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
    j["points"] = settings.planner.points;
    j["similarity"] = similarity_name(settings.similarity);
    if (settings.similarity == Similarity::feature) j["feature_space"] = data_.feature_space;
    j["path"] = matrix_rows(result.path);
    j["route"] = rows_to_frames(route);
    j["graph_route"] =
        result.graph_route.empty() ? nlohmann::json(nullptr) : rows_to_frames(result.graph_route);
    j["decoded_route"] = rows_to_frames(decoded);
    j["ideal_route"] = rows_to_frames(ideal);
    j["ideal_source"] = source;
    j["ideal_path"] = matrix_rows(ideal_path);
    std::optional<double> shortest;
    if (!data_.poses.empty()) shortest = shortest_walk_m(data_.poses, from, to);
    j["metrics"] = to_json(route_metrics(route, ideal, data_.poses, {}, shortest));
    j["metrics"]["tour_m"] = data_.poses.empty()
                                 ? nlohmann::json(nullptr)
                                 : nlohmann::json(tour_walk_m(data_.poses, from, to));
    j["graph"] = chosen.graph ? graph_summary(*chosen.graph) : nlohmann::json(nullptr);
    j["distdiff"] = distance_differences(data_.frames, data_.latents, ideal, settings.seed);
    j["neighbours"] = neighbour_distances(data_.frames, route, result.path, ideal, ideal_path);
    j["history"] = {{"length", result.length_history}, {"energy", result.energy_history}};
    j["sweeps"] = result.sweeps;
    j["seconds"] = seconds;
    return j;
}

namespace {

// Mean of the values at the marked positions (all when `only` is empty); null when none.
nlohmann::json mean_of(const std::vector<double>& values, const std::vector<bool>& only = {}) {
    double sum = 0;
    int count = 0;
    for (size_t i = 0; i < values.size(); ++i)
        if (only.empty() || only[i]) {
            sum += values[i];
            ++count;
        }
    return count ? nlohmann::json(sum / count) : nlohmann::json(nullptr);
}

// count / of as a number; null when `of` is 0.
nlohmann::json rate_or_null(int count, int of) {
    return of ? nlohmann::json(double(count) / of) : nlohmann::json(nullptr);
}

nlohmann::json optional_json(const std::optional<double>& value) {
    return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

// How much of the limits each view's nearest tour pose uses (`share`, the least limit_share of
// any tour pose), and from it which views have a tour pose within both limits (`localisable`)
// and within half of each (`inside`): a view well inside them, or one near the limits' edge,
// where a frame a few centimetres along the tour decides the outcome.
struct ViewReach {
    std::vector<double> share;
    std::vector<bool> localisable, inside;
    int localisable_count = 0, inside_count = 0;
};

// Localisation by that share in quarters, each up to and including its upper end (so the first
// two are the `inside` views): views near the limits' edge depend on telling apart frames a
// few centimetres apart along the tour.
constexpr int k_share_bands = 4;
int share_band(double share) {
    return std::clamp(int(std::ceil(share * k_share_bands)) - 1, 0, k_share_bands - 1);
}

ViewReach reach_of(const std::vector<Pose>& views, const std::vector<Pose>& tour) {
    ViewReach r{std::vector<double>(views.size(), std::numeric_limits<double>::infinity()),
                std::vector<bool>(views.size()), std::vector<bool>(views.size())};
    for (size_t v = 0; v < views.size(); ++v) {
        for (const Pose& p : tour) r.share[v] = std::min(r.share[v], limit_share(views[v], p));
        r.localisable[v] = r.share[v] <= 1;
        r.inside[v] = r.share[v] <= 0.5;
    }
    r.localisable_count = int(std::count(r.localisable.begin(), r.localisable.end(), true));
    r.inside_count = int(std::count(r.inside.begin(), r.inside.end(), true));
    return r;
}

// One localiser's score: found[u] is the tour row it chose for view usable[u]. A miss within
// twice both limits found the right stretch of tour, if not the right frame; counting those
// apart tells a near miss from a look-alike elsewhere. `by_limit_share` splits the views by
// share_band, each with how many are localised.
nlohmann::json localiser_score(const std::vector<int>& found, const std::vector<int>& usable,
                               const std::vector<Pose>& views, const std::vector<Pose>& tour,
                               const ViewReach& reach) {
    PoseGraphOptions twice_the_limits;
    twice_the_limits.max_step_m *= 2;
    twice_the_limits.max_heading_deg *= 2;
    int localised = 0, near_misses = 0, localised_inside = 0;
    std::vector<int> band_views(k_share_bands, 0), band_localised(k_share_bands, 0);
    for (size_t u = 0; u < usable.size(); ++u) {
        const Pose& view = views[usable[u]];
        const Pose& node = tour[found[u]];
        const int band = share_band(reach.share[usable[u]]);
        ++band_views[band];
        if (within_limits(view, node)) {
            ++localised;
            ++band_localised[band];
            localised_inside += reach.inside[usable[u]];
        } else if (within_limits(view, node, twice_the_limits)) {
            ++near_misses;
        }
    }
    nlohmann::json bands = nlohmann::json::array();
    for (int b = 0; b < k_share_bands; ++b)
        bands.push_back({{"up_to", double(b + 1) / k_share_bands},
                         {"views", band_views[b]},
                         {"localised", band_localised[b]}});
    return {{"localised", localised},
            {"rate", rate_or_null(localised, reach.localisable_count)},
            {"near_misses", near_misses},
            {"localised_inside", localised_inside},
            {"rate_inside", rate_or_null(localised_inside, reach.inside_count)},
            {"by_limit_share", bands}};
}

// ℓ of each pair of views: through the pose graph with both views added after the tour.
std::vector<std::optional<double>> shortest_walks_between(
    const std::vector<std::pair<int, int>>& list, const std::vector<Pose>& views,
    const std::vector<Pose>& tour) {
    std::vector<std::optional<double>> shortest;
    std::vector<Pose> extended = tour;
    const int n = int(tour.size());
    extended.resize(n + 2);
    for (const auto& [va, vb] : list) {
        extended[n] = views[va];
        extended[n + 1] = views[vb];
        shortest.push_back(shortest_walk_m(extended, n, n + 1));
    }
    return shortest;
}

}  // namespace

std::vector<std::pair<int, int>> random_pairs(int count, int pairs, std::uint64_t seed) {
    LM_CHECK(count >= 2 && pairs >= 0, "random_pairs: needs two frames to pick from");
    std::mt19937_64 random(seed);
    std::uniform_int_distribution<int> pick(0, count - 1);
    std::vector<std::pair<int, int>> list;
    while (static_cast<int>(list.size()) < pairs) {
        const int a = pick(random), b = pick(random);
        if (a != b) list.push_back({a, b});
    }
    return list;
}

nlohmann::json NavSession::graph_summary(const LatentGraph& graph) const {
    std::vector<std::pair<int, int>> edges;
    for (int a = 0; a < graph.node_count(); ++a)
        for (const auto& [b, w] : graph.adjacency[a])
            if (a < b) edges.push_back({a, b});
    int shortcuts = 0;
    const std::optional<double> precision = shortcut_precision(edges, data_.poses, shortcuts);
    return {{"edges", edges.size()},
            {"shortcuts", shortcuts},
            {"shortcut_precision", optional_json(precision)}};
}

std::vector<BenchmarkPair> NavSession::benchmark_pairs(const std::vector<std::pair<int, int>>& rows,
                                                       const PlanSettings& settings) const {
    PlanSettings quiet = settings;
    quiet.ideal.clear();
    std::vector<BenchmarkPair> out;
    for (const auto& [a, b] : rows) {
        BenchmarkPair p;
        p.from = a;
        p.to = b;
        p.ideal = ideal_route(a, b, quiet, p.ideal_source);
        if (!data_.poses.empty()) {
            p.shortest_m = shortest_walk_m(data_.poses, a, b);
            p.tour_m = tour_walk_m(data_.poses, a, b);
            p.shortcut_pair = p.shortest_m && *p.tour_m >= k_shortcut_pair_ratio * *p.shortest_m;
        }
        out.push_back(std::move(p));
    }
    return out;
}

namespace {

// One planner's scores over the benchmark's pairs under one similarity, pair by pair.
class PairScores {
  public:
    // route: empty when the planner failed (a disconnected graph: not followable).
    void add(const BenchmarkPair& pair, const std::vector<int>& route,
             const std::vector<Pose>& poses, double seconds) {
        RouteMetrics m;
        if (!route.empty())
            m = route_metrics(route, pair.ideal, poses, {}, pair.shortest_m);
        else if (!poses.empty())
            m.followable = false;
        failures_ += route.empty();
        seconds_ += seconds;
        distinct_values_.push_back(m.distinct_ratio);
        followable_.push_back(m.followable ? nlohmann::json(*m.followable)
                                           : nlohmann::json(nullptr));
        max_step_.push_back(optional_json(m.max_step_m));
        length_ratio_.push_back(optional_json(m.length_ratio));
        if (m.max_step_m) step_values_.push_back(*m.max_step_m);
        if (m.length_ratio) ratio_values_.push_back(*m.length_ratio);
        if (m.followable) {
            success_values_.push_back(*m.followable ? 1.0 : 0.0);
            success_subset_.push_back(pair.shortcut_pair);
        }
        if (m.followable && pair.shortest_m) {  // SPL needs ℓ: pairs no walk joins are left out
            spl_values_.push_back(m.spl ? *m.spl : 0.0);
            spl_subset_.push_back(pair.shortcut_pair);
            spl_json_.push_back(spl_values_.back());
        } else {
            spl_json_.push_back(nullptr);
        }
    }

    // The benchmark.json entry, without "graph" and "similarity".
    nlohmann::json entry(const std::string& method) const {
        nlohmann::json e;
        e["method"] = method;
        e["followable_rate"] = mean_of(success_values_);
        e["spl"] = mean_of(spl_values_);
        e["success_shortcut"] = mean_of(success_values_, success_subset_);
        e["spl_shortcut"] = mean_of(spl_values_, spl_subset_);
        e["median_distinct_ratio"] = median_of(distinct_values_);
        e["median_max_step_m"] = median_of(step_values_);
        e["median_length_ratio"] = median_of(ratio_values_);
        e["ms_per_plan"] = 1000.0 * seconds_ / static_cast<double>(distinct_values_.size());
        e["failures"] = failures_;
        e["followable"] = followable_;
        e["spl_values"] = spl_json_;
        e["distinct_ratio"] = distinct_values_;  // one per pair, in pair order
        e["max_step_m"] = max_step_;
        e["length_ratio"] = length_ratio_;
        return e;
    }

  private:
    nlohmann::json followable_ = nlohmann::json::array(), max_step_ = nlohmann::json::array(),
                   length_ratio_ = nlohmann::json::array(), spl_json_ = nlohmann::json::array();
    std::vector<double> distinct_values_, step_values_, ratio_values_, success_values_, spl_values_;
    std::vector<bool> success_subset_, spl_subset_;  // aligned with success_values_, spl_values_
    int failures_ = 0;
    double seconds_ = 0;
};

// An entry's "similarity": null for graph planners, whose routes no similarity matches.
nlohmann::json entry_similarity(const std::string& method, Similarity similarity) {
    if (is_graph_planner(method)) return nullptr;
    return similarity_name(similarity);
}

}  // namespace

std::string benchmark_entry_name(const nlohmann::json& benchmark, const nlohmann::json& entry) {
    const auto text = [](const nlohmann::json& j, const char* key) {
        return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>()
                                                                      : std::string();
    };
    const std::string method = text(entry, "method");
    if (is_graph_planner(method)) return method;
    std::string similarity = text(entry, "similarity");
    if (similarity.empty()) similarity = text(benchmark, "similarity");
    return similarity.empty() || similarity == "euclidean" ? method : method + "@" + similarity;
}

std::vector<Similarity> NavSession::similarities_for(bool decoded, const PlanSettings& settings) {
    std::vector<Similarity> out = {settings.similarity};
    if (!decoded) return out;  // graph planners' routes are the graph's own frames
    for (const Similarity s : settings.more_similarities)
        if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
    return out;
}

std::vector<nlohmann::json> NavSession::benchmark_planner(
    const std::string& method, const std::vector<BenchmarkPair>& pairs,
    const PlanSettings& settings, const std::function<void(const std::string&)>& progress) {
    const MethodPlanner chosen = planner_for(method, settings, progress);
    const std::vector<Similarity> similarities =
        similarities_for(!is_graph_planner(method), settings);
    if (!is_graph_planner(method))
        for (const Similarity s : similarities) matcher_.prepare(s);  // not inside ms_per_plan
    // Each pair is planned once; every similarity matches the same path, and its time per plan
    // is the plan's plus its own matching.
    std::vector<PairScores> scores(similarities.size());
    for (size_t p = 0; p < pairs.size(); ++p) {
        const BenchmarkPair& pair = pairs[p];
        std::optional<PlanResult> result;
        const auto start = Clock::now();
        try {
            result = plan_rows(*chosen.planner, pair.from, pair.to);
        } catch (const InputError&) {
            // disconnected graph: not followable under any similarity
        }
        // Matching errors (a similarity the run cannot use) are the caller's, not the pair's:
        // they end the benchmark instead of counting every pair as failed.
        const double plan_seconds = seconds_since(start);
        for (size_t k = 0; k < similarities.size(); ++k) {
            const auto match_start = Clock::now();
            const std::vector<int> route =
                result ? route_of(*result, pair.from, pair.to, similarities[k])
                       : std::vector<int>{};
            scores[k].add(pair, route, data_.poses, plan_seconds + seconds_since(match_start));
        }
        if (progress && (p + 1) % 25 == 0)
            progress(method + ": " + std::to_string(p + 1) + "/" + std::to_string(pairs.size()) +
                     " pairs");
    }
    std::vector<nlohmann::json> entries;
    for (size_t k = 0; k < similarities.size(); ++k) {
        nlohmann::json entry = scores[k].entry(method);
        entry["similarity"] = entry_similarity(method, similarities[k]);
        entry["graph"] = chosen.graph ? graph_summary(*chosen.graph) : nlohmann::json(nullptr);
        entries.push_back(std::move(entry));
    }
    return entries;
}

std::vector<nlohmann::json> NavSession::novel_planner(
    const std::string& method, const std::vector<Pose>& views, const std::vector<int>& nodes,
    const std::vector<std::pair<int, int>>& pairs,
    const std::vector<std::optional<double>>& shortest, const PlanSettings& settings) {
    const MethodPlanner chosen = planner_for(method, settings);
    const std::vector<Similarity> similarities =
        similarities_for(!is_graph_planner(method), settings);
    // The pose graph with two extra poses, the pair's views, at rows n and n + 1.
    const int n = count();
    std::vector<Pose> extended = data_.poses;
    extended.resize(n + 2);
    std::vector<std::vector<double>> success(similarities.size()), spl_values(similarities.size());
    for (size_t p = 0; p < pairs.size(); ++p) {
        if (!shortest[p]) continue;  // no followable walk between the views: no episode to score
        const auto [va, vb] = pairs[p];
        extended[n] = views[va];
        extended[n + 1] = views[vb];
        const int a = nodes[va], b = nodes[vb];
        std::optional<PlanResult> result;
        if (a != b) {
            try {
                result = plan_rows(*chosen.planner, a, b);
            } catch (const InputError&) {
                // disconnected graph: not followable
            }
        }
        for (size_t k = 0; k < similarities.size(); ++k) {
            std::vector<int> route = {n, a};
            if (a != b && result) {
                const std::vector<int> middle = route_of(*result, a, b, similarities[k]);
                route.insert(route.end(), middle.begin() + 1, middle.end());
            } else if (a != b) {
                route.clear();
            }
            bool ok = false;
            double walked = 0;
            if (!route.empty()) {
                route.push_back(n + 1);
                const RouteMetrics m = route_metrics(route, {n, n + 1}, extended);
                ok = *m.followable;
                walked = *m.length_m;
            }
            success[k].push_back(ok ? 1.0 : 0.0);
            spl_values[k].push_back(spl(ok, *shortest[p], walked));
        }
    }
    std::vector<nlohmann::json> entries;
    for (size_t k = 0; k < similarities.size(); ++k)
        entries.push_back({{"method", method},
                           {"similarity", entry_similarity(method, similarities[k])},
                           {"success", mean_of(success[k])},
                           {"spl", mean_of(spl_values[k])}});
    return entries;
}

nlohmann::json NavSession::novel_benchmark(const MatrixRf& images, const MatrixRf& latents,
                                           const std::vector<Pose>& views, Localiser localise,
                                           int pairs, std::uint64_t seed,
                                           const std::vector<std::string>& methods,
                                           const PlanSettings& settings) {
    LM_CHECK(!data_.poses.empty() && images.rows() == latents.rows() &&
                 size_t(images.rows()) == views.size(),
             "novel_benchmark: one image, latent and pose per view");
    if (views.size() < 2) throw_input_error("--novel", "needs at least two novel views");
    if (pairs < 1) throw_input_error("--pairs", "expected at least 1");
    for (const auto& m : methods) check_planner_name(m);
    const ViewReach reach = reach_of(views, data_.poses);
    // Only the localisable views are localised: pairs are drawn among them (with one end that no
    // tour frame shows, no map could succeed, and such pairs would only dilute every planner).
    std::vector<int> usable;
    for (size_t v = 0; v < views.size(); ++v)
        if (reach.localisable[v]) usable.push_back(int(v));
    const Eigen::VectorXi rows = Eigen::Map<const Eigen::VectorXi>(usable.data(), usable.size());
    const MatrixRf usable_images = images(rows, Eigen::all);
    const MatrixRf usable_latents = latents(rows, Eigen::all);
    // Every localiser is scored, so one benchmark compares them; routes start from `localise`'s.
    std::vector<int> nodes(views.size(), -1);
    nlohmann::json localisers = nlohmann::json::object();
    for (const Localiser l : all_localisers()) {
        const std::vector<int> found =
            usable.empty() ? std::vector<int>{} : localise_views(l, usable_images, usable_latents);
        localisers[localiser_name(l)] = localiser_score(found, usable, views, data_.poses, reach);
        if (l == localise)
            for (size_t u = 0; u < usable.size(); ++u) nodes[usable[u]] = found[u];
    }
    std::vector<std::pair<int, int>> list;
    if (usable.size() >= 2)
        for (const auto& [a, b] : random_pairs(int(usable.size()), pairs, seed))
            list.push_back({usable[a], usable[b]});
    const auto shortest = shortest_walks_between(list, views, data_.poses);
    nlohmann::json planners = nlohmann::json::array();
    for (const auto& method : methods)
        for (auto& entry : novel_planner(method, views, nodes, list, shortest, settings))
            planners.push_back(std::move(entry));
    return {{"views", views.size()},
            {"localise", localiser_name(localise)},
            {"localisable", reach.localisable_count},
            {"localised", localisers[localiser_name(localise)]["localised"]},
            {"localisation_rate", localisers[localiser_name(localise)]["rate"]},
            {"inside_half_limits", reach.inside_count},
            {"localisation_rate_inside", localisers[localiser_name(localise)]["rate_inside"]},
            {"by_limit_share", localisers[localiser_name(localise)]["by_limit_share"]},
            {"localisers", localisers},
            {"pairs", list.size()},
            {"feasible_pairs", std::count_if(shortest.begin(), shortest.end(),
                                             [](const auto& l) { return l.has_value(); })},
            {"seed", seed},
            {"planners", planners}};
}

nlohmann::json NavSession::benchmark(int pairs, std::uint64_t seed,
                                     const std::vector<std::string>& methods,
                                     const PlanSettings& settings,
                                     const std::function<void(const std::string&)>& progress) {
    if (count() < 2) throw_input_error("benchmark", "needs at least two frames");
    if (pairs < 1) throw_input_error("--pairs", "expected at least 1");
    for (const auto& m : methods) check_planner_name(m);  // unknown names fail before any work
    const std::vector<BenchmarkPair> truth =
        benchmark_pairs(random_pairs(count(), pairs, seed), settings);
    nlohmann::json planners = nlohmann::json::array();
    for (const auto& method : methods)
        for (auto& entry : benchmark_planner(method, truth, settings, progress))
            planners.push_back(std::move(entry));
    nlohmann::json pair_json = nlohmann::json::array(), shortest = nlohmann::json::array(),
                   tour = nlohmann::json::array();
    int ideal_from_poses = 0, shortcut_count = 0;
    for (const auto& p : truth) {
        pair_json.push_back({p.from + 1, p.to + 1});
        shortest.push_back(optional_json(p.shortest_m));
        tour.push_back(optional_json(p.tour_m));
        ideal_from_poses += p.ideal_source == "poses";
        shortcut_count += p.shortcut_pair;
    }
    nlohmann::json out = {{"pairs", pairs},
                          {"seed", seed},
                          {"points", settings.planner.points},
                          {"similarity", similarity_name(settings.similarity)},
                          {"pair_frames", pair_json},
                          {"ideal_from_poses", ideal_from_poses},
                          {"shortest_m", shortest},
                          {"tour_m", tour},
                          {"shortcut_pairs", data_.poses.empty() ? nlohmann::json(nullptr)
                                                                 : nlohmann::json(shortcut_count)},
                          {"shortcut_pair_ratio", k_shortcut_pair_ratio},
                          {"planners", planners}};
    // The similarities the entries were matched under: with a decoded planner every one, else
    // only the first (graph planners' entries).
    const bool decoded = !std::all_of(methods.begin(), methods.end(), is_graph_planner);
    nlohmann::json names = nlohmann::json::array();
    bool feature = false;
    for (const Similarity s : similarities_for(decoded, settings)) {
        names.push_back(similarity_name(s));
        feature = feature || s == Similarity::feature;
    }
    out["similarities"] = names;
    if (feature) out["feature_space"] = data_.feature_space;
    return out;
}

}  // namespace lm

// One run's navigation: a decoder, its training frames and their encoder means, optional
// poses; plans (RUN/plans/*.json, docs/design.md "Run folder") and the random-pair
// benchmark (RUN/benchmark.json). Graphs are built on first use and cached under
// `cache_folder` keyed by `key` (model + data hash). Frame rows are 0-based inside, 1-based in
// JSON.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/data/poses.h"
#include "core/nav/evaluate.h"
#include "core/nav/localise.h"
#include "core/nav/planner.h"
#include "core/nav/route.h"

namespace lm {

// Pairs whose tour walk is at least this many times ℓ: where a map can beat the tour.
inline constexpr double k_shortcut_pair_ratio = 1.3;

struct NavData {
    const LatentDecoder* decoder = nullptr;  // must outlive the session
    MatrixRf frames;                         // training frames, CHW rows
    int width = 0, height = 0, channels = 0;
    MatrixRf latents;                    // encoder means, one row per frame
    std::vector<Pose> poses;             // empty, or one per frame
    std::string key;                     // identifies model + data for the graph cache
    std::filesystem::path cache_folder;  // empty: graphs are not cached on disk
    double temporal_margin = 0;  // the model's --temporal-margin; 0: trained without the term
    // For --similarity feature, or null: the space (must outlive the session) and what gives
    // the frames' features in it, asked on first use (FrameMatcher::use_features).
    const ImageFeatures* features = nullptr;
    FrameMatcher::FrameFeatures frame_features;
    std::string feature_space;  // its name in plan and benchmark JSON ("encoder", ...)
};

struct PlanSettings {
    PlannerOptions planner;
    Similarity similarity = Similarity::euclidean;
    std::vector<int> ideal;  // rows picked by hand; empty: pose graph, else the tour's own frames
    std::optional<std::string> case_name;
    std::uint64_t seed = 1;  // random frames of the distance differences
    // benchmark and novel_benchmark: the decoded planners' routes are matched again under each
    // of these besides `similarity`, on the same plans: one more entry per similarity.
    std::vector<Similarity> more_similarities;
};

// The name a benchmark.json planner entry (or a novel one) goes by in tables and gate metrics:
// its "method", with "@" and the similarity appended when a decoded planner's routes were
// matched under anything but euclidean (the entry's "similarity", else the benchmark's).
std::string benchmark_entry_name(const nlohmann::json& benchmark, const nlohmann::json& entry);

// What ground truth says about one benchmark pair (0-based rows).
struct BenchmarkPair {
    int from = 0, to = 0;
    std::vector<int> ideal;
    std::string ideal_source;                  // "poses", "tour"
    std::optional<double> shortest_m, tour_m;  // ℓ and the recorded tour's walk (with poses)
    bool shortcut_pair = false;                // tour walk >= k_shortcut_pair_ratio · ℓ
};

// `pairs` random distinct (from, to) rows of `count` frames, from the seed.
std::vector<std::pair<int, int>> random_pairs(int count, int pairs, std::uint64_t seed);

// Thesis cases as 1-based (from, to) on the thesis's 1000-frame tour; throws InputError("--case:
// ...") for an unknown name. With count frames (count != 1000) the tour is sampled at the same path
// positions, so frame f maps to 1 + round((f-1)(count-1)/999).
std::pair<int, int> thesis_case(const std::string& name);
std::pair<int, int> thesis_case(const std::string& name, int count);

class NavSession {
  public:
    explicit NavSession(NavData data);
    ~NavSession();

    int count() const { return static_cast<int>(data_.frames.rows()); }
    const NavData& data() const { return data_; }
    const FrameMatcher& matcher() const { return matcher_; }

    // Builds or loads the graph for these options; `progress` (may be empty) hears one line.
    // A verified graph of a temporal model also asks the learned proximity (half its margin).
    std::shared_ptr<const LatentGraph> graph(
        const GraphOptions& options, const std::function<void(const std::string&)>& progress = {});

    // A graph's edge count, its non-tour edges and, with poses, the share of those that join
    // places within the followable limits: {"edges", "shortcuts", "shortcut_precision"}.
    nlohmann::json graph_summary(const LatentGraph& graph) const;

    // One plan as the JSON of RUN/plans/<from>-<to>-<method>.json. from/to are 0-based rows.
    // throws InputError for rows out of range, an unknown method, a disconnected graph.
    nlohmann::json plan(int from, int to, const std::string& method, const PlanSettings& settings);

    // The ideal route (rows) for a pair, and where it came from ("list", "poses", "tour").
    std::vector<int> ideal_route(int from, int to, const PlanSettings& settings,
                                 std::string& source) const;

    // Random distinct pairs (seeded), every method; RUN/benchmark.json. With poses: success
    // (followable), SPL against ℓ, and both again over the shortcut subset (pairs whose tour
    // walk is at least 1.3 ℓ). `progress` hears one line per 25 pairs.
    nlohmann::json benchmark(int pairs, std::uint64_t seed, const std::vector<std::string>& methods,
                             const PlanSettings& settings,
                             const std::function<void(const std::string&)>& progress = {});

    // Starts and goals the tour has not seen (`house --novel` views): each view is localised
    // on the map (the nearest training frame by `localise`, localise.h), then `pairs` random
    // pairs of the localisable views are planned between their nodes with every method. The
    // walk is view → route → view; ℓ runs through the pose graph with both views added.
    // Reports localisation success (the node within both limits of its view) over the views
    // that have such a tour frame at all and over those with one within half both limits
    // ("inside_half_limits", "rate_inside"), for every localiser ("localisers"), and success and
    // SPL per planner over the feasible pairs (those with a followable walk between the views).
    // requires: poses; images, latents and poses of the same views.
    nlohmann::json novel_benchmark(const MatrixRf& images, const MatrixRf& latents,
                                   const std::vector<Pose>& poses, Localiser localise, int pairs,
                                   std::uint64_t seed, const std::vector<std::string>& methods,
                                   const PlanSettings& settings);

    // Ground truth for pairs of rows: ideal route, ℓ, the tour's walk, the shortcut subset.
    std::vector<BenchmarkPair> benchmark_pairs(const std::vector<std::pair<int, int>>& rows,
                                               const PlanSettings& settings) const;

  private:
    // A method's planner and, for graph planners, its graph (built or loaded).
    struct MethodPlanner {
        std::unique_ptr<Planner> planner;
        std::shared_ptr<const LatentGraph> graph;
    };
    MethodPlanner planner_for(const std::string& method, const PlanSettings& settings,
                              const std::function<void(const std::string&)>& progress = {});
    PlanResult plan_rows(const Planner& planner, int from, int to) const;
    // The frames nearest the decoded path, its ends pinned to from and to.
    std::vector<int> decoded_route(const PlanResult& result, int from, int to,
                                   Similarity similarity) const;
    // The route a robot is given: a graph planner's own frames, else decoded_route.
    std::vector<int> route_of(const PlanResult& result, int from, int to,
                              Similarity similarity) const;
    // A method's entries: one under settings.similarity, and for decoded planners one more
    // under each of settings.more_similarities.
    std::vector<nlohmann::json> novel_planner(const std::string& method,
                                              const std::vector<Pose>& views,
                                              const std::vector<int>& nodes,
                                              const std::vector<std::pair<int, int>>& pairs,
                                              const std::vector<std::optional<double>>& shortest,
                                              const PlanSettings& settings);
    std::vector<nlohmann::json> benchmark_planner(
        const std::string& method, const std::vector<BenchmarkPair>& pairs,
        const PlanSettings& settings, const std::function<void(const std::string&)>& progress);
    // The similarities routes are matched under, settings.similarity first: for a decoded
    // planner every one of the settings', for a graph planner that one alone.
    static std::vector<Similarity> similarities_for(bool decoded, const PlanSettings& settings);
    GraphOptions with_learned_proximity(GraphOptions options) const;
    // The training frame (row) each view is localised on.
    std::vector<int> localise_views(Localiser localiser, const MatrixRf& images,
                                    const MatrixRf& latents) const;
    const FeatureImages& appearance(const ShortcutOptions& options);

    NavData data_;
    FrameMatcher matcher_;
    std::map<std::string, std::shared_ptr<const LatentGraph>> graphs_;
    std::optional<FeatureImages> appearance_;  // appearance_features of the frames, on first use
    int appearance_patch_ = 0, appearance_pool_ = 0;
};

// Checks a 1-based frame number against the count; throws InputError naming the option.
int frame_row(const std::string& option, long long frame, int count);

}  // namespace lm

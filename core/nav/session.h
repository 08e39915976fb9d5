// One run's navigation: a decoder, its training frames and their encoder means, optional
// poses; plans (RUN/plans/*.json schema, see prompts/schemas.md) and the random-pair
// benchmark (RUN/benchmark.json). Graphs are built on first use and cached under
// `cache_folder` keyed by `key` (model + data hash). Frame rows are 0-based inside, 1-based in JSON.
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
#include "core/nav/planner.h"
#include "core/nav/route.h"

namespace lm {

struct NavData {
    const LatentDecoder* decoder = nullptr;  // must outlive the session
    MatrixRf frames;                          // training frames, CHW rows
    int width = 0, height = 0, channels = 0;
    MatrixRf latents;                         // encoder means, one row per frame
    std::vector<Pose> poses;                  // empty, or one per frame
    std::string key;                          // identifies model + data for the graph cache
    std::filesystem::path cache_folder;       // empty: graphs are not cached on disk
};

struct PlanSettings {
    PlannerOptions planner;
    Similarity similarity = Similarity::euclidean;
    std::vector<int> ideal;               // rows picked by hand; empty: pose graph, else the tour's own frames
    std::optional<std::string> case_name;
    std::uint64_t seed = 1;               // random frames of the distance differences
};

// Thesis cases as 1-based (from, to) on the thesis's 1000-frame tour; throws InputError("--case: ...")
// for an unknown name. With count frames (count != 1000) the tour is sampled at the same path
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
    std::shared_ptr<const LatentGraph> graph(const GraphOptions& options,
                                             const std::function<void(const std::string&)>& progress = {});

    // One plan as the JSON of RUN/plans/<from>-<to>-<method>.json. from/to are 0-based rows.
    // throws InputError for rows out of range, an unknown method, a disconnected graph.
    nlohmann::json plan(int from, int to, const std::string& method, const PlanSettings& settings);

    // The ideal route (rows) for a pair, and where it came from ("list", "poses", "tour").
    std::vector<int> ideal_route(int from, int to, const PlanSettings& settings, std::string& source) const;

    // Random distinct pairs (seeded), every method; RUN/benchmark.json. `progress` hears one line per pair.
    nlohmann::json benchmark(int pairs, std::uint64_t seed, const std::vector<std::string>& methods,
                             const PlanSettings& settings, const std::function<void(const std::string&)>& progress = {});

private:
    NavData data_;
    FrameMatcher matcher_;
    std::map<std::string, std::shared_ptr<const LatentGraph>> graphs_;
};

// Checks a 1-based frame number against the count; throws InputError naming the option.
int frame_row(const std::string& option, long long frame, int count);

}  // namespace lm

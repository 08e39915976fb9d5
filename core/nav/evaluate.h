// Ideal routes and the evaluation of a route (docs/design.md "Evaluation"; thesis §5.4).
// Frame indices here are 0-based training-frame rows; JSON writers convert to 1-based numbers.
// With poses, a route is followable when every step is ≤ 0.5 m and ≤ 30° (PoseGraphOptions).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/data/poses.h"
#include "core/nav/latent_decoder.h"

namespace lm {

struct PoseGraphOptions {
    double max_step_m = 0.5;
    double max_heading_deg = 30.0;
    double metres_per_degree =
        0.005;  // turn cost in the pose graph: equally short paths prefer fewer turns
};

// Shortest path through the pose graph (frames joined when within both limits), from..to
// inclusive. throws InputError naming both frames when the goal is unreachable.
std::vector<int> pose_graph_path(const std::vector<Pose>& poses, int from, int to,
                                 const PoseGraphOptions& options = {});

// Whether two poses are within both limits of a followable step.
bool within_limits(const Pose& a, const Pose& b, const PoseGraphOptions& options = {});

// The limits as text, each scaled by `times`: "0.5 m and 30°" (2: "1 m and 60°"); with
// `ascii`, "deg" for the degree sign, for terminals and logs.
std::string limits_text(double times = 1, bool ascii = false, const PoseGraphOptions& options = {});

// How much of the limits the step a -> b uses: the larger of distance / max_step_m and heading
// change / max_heading_deg; at most 1 when within_limits(a, b), at most a half when within
// half of each (up to rounding at those edges).
double limit_share(const Pose& a, const Pose& b, const PoseGraphOptions& options = {});

// ℓ of SPL: the length in metres of the shortest followable walk from..to through the pose
// graph (metres alone; among equal lengths, fewer hops). Nothing when no walk joins them.
std::optional<double> shortest_walk_m(const std::vector<Pose>& poses, int from, int to,
                                      const PoseGraphOptions& options = {});
// The recorded tour's walk from..to in metres (its consecutive steps).
double tour_walk_m(const std::vector<Pose>& poses, int from, int to);
// Success weighted by path length (Anderson et al. 2018): S · ℓ / max(p, ℓ).
double spl(bool success, double shortest_m, double walked_m);
// The share of a graph's non-tour edges (rows more than one step apart) that join places
// within both limits; nothing when it has none or there are no poses. Counts them either way.
std::optional<double> shortcut_precision(const std::vector<std::pair<int, int>>& edges,
                                         const std::vector<Pose>& poses, int& shortcuts,
                                         const PoseGraphOptions& options = {});

// Resamples a frame sequence to `points` by cumulative segment length; when the sequence has
// at most `points` frames every frame appears, in order (repeats fill the longest segments).
std::vector<int> resample_frames(const std::vector<int>& frames,
                                 const std::vector<double>& segment_lengths, int points);

// The ideal route: pose graph shortest path resampled by metres.
std::vector<int> ideal_route_from_poses(const std::vector<Pose>& poses, int from, int to,
                                        int points, const PoseGraphOptions& options = {});
// A hand-picked list (rows) resampled to `points` by index, or the tour's own frames from..to.
std::vector<int> ideal_route_from_list(const std::vector<int>& rows, int points);
std::vector<int> tour_segment(int from, int to);

struct RouteMetrics {
    int distinct_frames = 0, distinct_ideal = 0;
    // distinct_ratio: distinct frames of the route at the ideal's density over the ideal's. A
    // route of more frames than the ideal has distinct frames is first resampled to that many
    // points by arc length, so the ratio is at most 1 (but for an ideal of one frame, from ==
    // to) and a 300-frame tour segment compares like with like (1: as many distinct places as
    // the ideal route).
    int distinct_sampled = 0;
    double distinct_ratio = 0;
    std::vector<std::string> rooms;  // in order of first visit; empty without poses/rooms
    std::vector<double> step_m, heading_deg;
    std::optional<double> max_step_m, max_heading_deg, length_m, ideal_length_m, length_ratio;
    std::optional<bool> followable;         // success
    std::optional<double> shortest_m, spl;  // ℓ and SPL, when ℓ is given
};

// With poses, `shortest_m` (ℓ, shortest_walk_m) gives SPL against the route's walked length.
RouteMetrics route_metrics(const std::vector<int>& route, const std::vector<int>& ideal,
                           const std::vector<Pose>& poses, const PoseGraphOptions& options = {},
                           std::optional<double> shortest_m = {});
nlohmann::json to_json(const RouteMetrics& metrics);

// Thesis Fig 6.5 data: for each step of the ideal route, neighbour distance minus distance to
// a random training item, in image space (frames) and latent space (latents). Seeded.
nlohmann::json distance_differences(const MatrixRf& frames, const MatrixRf& latents,
                                    const std::vector<int>& ideal, std::uint64_t seed);
// Thesis Fig 6.6/6.7 data: consecutive distances of route and ideal, in image and latent space.
nlohmann::json neighbour_distances(const MatrixRf& frames, const std::vector<int>& route,
                                   const MatrixRf& path, const std::vector<int>& ideal,
                                   const MatrixRf& ideal_path);

}  // namespace lm

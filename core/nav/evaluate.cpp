#include "core/nav/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <random>
#include <set>

#include "core/common/error.h"
#include "core/nav/planner.h"
#include "core/nav/shortest_path.h"

namespace lm {

std::vector<int> pose_graph_path(const std::vector<Pose>& poses, int from, int to,
                                 const PoseGraphOptions& options) {
    const int n = static_cast<int>(poses.size());
    LM_CHECK(from >= 0 && to >= 0 && from < n && to < n, "pose_graph_path: frame out of range");
    // Edges found on the fly: O(n²) pair tests per query, cheap for thousands of frames.
    const ShortestPath path = dijkstra(n, from, to, [&](int u, auto&& visit) {
        for (int v = 0; v < n; ++v) {
            if (v == u) continue;
            const double m = pose_distance_m(poses[u], poses[v]);
            if (m > options.max_step_m) continue;
            const double deg = pose_heading_change_deg(poses[u], poses[v]);
            if (deg > options.max_heading_deg) continue;
            visit(v, m + options.metres_per_degree * deg + 1e-9);  // 1e-9: fewer hops on ties
        }
    });
    if (path.nodes.empty())
        throw_input_error("frames " + std::to_string(from + 1) + " and " + std::to_string(to + 1),
                          "no followable path joins them in the pose graph (steps within " +
                              limits_text(1, true, options) + ")");
    return path.nodes;
}

bool within_limits(const Pose& a, const Pose& b, const PoseGraphOptions& options) {
    return pose_distance_m(a, b) <= options.max_step_m &&
           pose_heading_change_deg(a, b) <= options.max_heading_deg;
}

std::string limits_text(double times, bool ascii, const PoseGraphOptions& options) {
    char text[64];
    std::snprintf(text, sizeof text, "%g m and %g%s", times * options.max_step_m,
                  times * options.max_heading_deg, ascii ? " deg" : "°");
    return text;
}

double limit_share(const Pose& a, const Pose& b, const PoseGraphOptions& options) {
    return std::max(pose_distance_m(a, b) / options.max_step_m,
                    pose_heading_change_deg(a, b) / options.max_heading_deg);
}

std::optional<double> shortest_walk_m(const std::vector<Pose>& poses, int from, int to,
                                      const PoseGraphOptions& options) {
    PoseGraphOptions metres_only = options;
    metres_only.metres_per_degree = 0;
    std::vector<int> path;
    try {
        path = pose_graph_path(poses, from, to, metres_only);
    } catch (const InputError&) {
        return std::nullopt;  // no followable walk joins them
    }
    double metres = 0;
    for (size_t i = 0; i + 1 < path.size(); ++i)
        metres += pose_distance_m(poses[path[i]], poses[path[i + 1]]);
    return metres;
}

double tour_walk_m(const std::vector<Pose>& poses, int from, int to) {
    LM_CHECK(from >= 0 && to >= 0 && from < int(poses.size()) && to < int(poses.size()),
             "tour_walk_m: frame out of range");
    double metres = 0;
    for (int r = std::min(from, to); r < std::max(from, to); ++r)
        metres += pose_distance_m(poses[r], poses[r + 1]);
    return metres;
}

double spl(bool success, double shortest_m, double walked_m) {
    if (!success) return 0;
    const double longest = std::max(walked_m, shortest_m);
    return longest > 0 ? shortest_m / longest : 1.0;
}

std::optional<double> shortcut_precision(const std::vector<std::pair<int, int>>& edges,
                                         const std::vector<Pose>& poses, int& shortcuts,
                                         const PoseGraphOptions& options) {
    shortcuts = 0;
    int good = 0;
    for (const auto& [a, b] : edges) {
        if (std::abs(a - b) <= 1) continue;
        ++shortcuts;
        if (!poses.empty()) good += within_limits(poses.at(a), poses.at(b), options);
    }
    if (shortcuts == 0 || poses.empty()) return std::nullopt;
    return static_cast<double>(good) / shortcuts;
}

std::vector<int> resample_frames(const std::vector<int>& frames,
                                 const std::vector<double>& segment_lengths, int points) {
    LM_CHECK(!frames.empty(), "resample_frames: empty route");
    const int top = *std::max_element(frames.begin(), frames.end()) + 1;
    std::vector<int> rows;
    resample_node_path(MatrixRf::Zero(top, 1), frames, segment_lengths, points, rows);
    return rows;
}

std::vector<int> ideal_route_from_poses(const std::vector<Pose>& poses, int from, int to,
                                        int points, const PoseGraphOptions& options) {
    const std::vector<int> path = pose_graph_path(poses, from, to, options);
    std::vector<double> lengths;
    for (size_t i = 0; i + 1 < path.size(); ++i)
        lengths.push_back(pose_distance_m(poses[path[i]], poses[path[i + 1]]));
    return resample_frames(path, lengths, points);
}

std::vector<int> ideal_route_from_list(const std::vector<int>& rows, int points) {
    LM_CHECK(!rows.empty(), "ideal_route_from_list: empty list");
    return resample_frames(rows, std::vector<double>(rows.size() - 1, 1.0), points);
}

std::vector<int> tour_segment(int from, int to) {
    std::vector<int> rows;
    const int direction = to >= from ? 1 : -1;
    for (int r = from;; r += direction) {
        rows.push_back(r);
        if (r == to) break;
    }
    return rows;
}

namespace {

// The route at the ideal's density: a route of more frames than the ideal route has distinct
// frames is resampled to that many points by arc length (metres with poses, frames without).
std::vector<int> route_at_ideal_sampling(const std::vector<int>& route, size_t points,
                                         const std::vector<Pose>& poses) {
    if (route.size() <= points || points < 2) return route;
    std::vector<double> lengths;
    for (size_t i = 0; i + 1 < route.size(); ++i)
        lengths.push_back(poses.empty()
                              ? 1.0
                              : pose_distance_m(poses.at(route[i]), poses.at(route[i + 1])) + 1e-9);
    return resample_frames(route, lengths, static_cast<int>(points));
}

int distinct_count(const std::vector<int>& rows) {
    return static_cast<int>(std::set<int>(rows.begin(), rows.end()).size());
}

}  // namespace

RouteMetrics route_metrics(const std::vector<int>& route, const std::vector<int>& ideal,
                           const std::vector<Pose>& poses, const PoseGraphOptions& options,
                           std::optional<double> shortest_m) {
    RouteMetrics m;
    m.distinct_frames = distinct_count(route);
    m.distinct_ideal = distinct_count(ideal);
    m.distinct_sampled =
        distinct_count(route_at_ideal_sampling(route, size_t(m.distinct_ideal), poses));
    m.distinct_ratio =
        m.distinct_ideal > 0 ? static_cast<double>(m.distinct_sampled) / m.distinct_ideal : 0.0;
    if (poses.empty()) return m;
    for (int r : route) {
        const std::string& room = poses.at(r).room;
        if (!room.empty() && std::find(m.rooms.begin(), m.rooms.end(), room) == m.rooms.end())
            m.rooms.push_back(room);
    }
    double length = 0, ideal_length = 0, max_step = 0, max_heading = 0;
    for (size_t i = 0; i + 1 < route.size(); ++i) {
        const double s = pose_distance_m(poses.at(route[i]), poses.at(route[i + 1]));
        const double h = pose_heading_change_deg(poses.at(route[i]), poses.at(route[i + 1]));
        m.step_m.push_back(s);
        m.heading_deg.push_back(h);
        length += s;
        max_step = std::max(max_step, s);
        max_heading = std::max(max_heading, h);
    }
    for (size_t i = 0; i + 1 < ideal.size(); ++i)
        ideal_length += pose_distance_m(poses.at(ideal[i]), poses.at(ideal[i + 1]));
    m.max_step_m = max_step;
    m.max_heading_deg = max_heading;
    m.followable = max_step <= options.max_step_m && max_heading <= options.max_heading_deg;
    m.length_m = length;
    m.ideal_length_m = ideal_length;
    if (ideal_length > 0)
        m.length_ratio = length / ideal_length;
    else if (length == 0)
        m.length_ratio = 1.0;
    if (shortest_m) {
        m.shortest_m = *shortest_m;
        m.spl = spl(*m.followable, *shortest_m, length);
    }
    return m;
}

nlohmann::json to_json(const RouteMetrics& m) {
    auto opt = [](const auto& value) {
        return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
    };
    nlohmann::json j;
    j["distinct_frames"] = m.distinct_frames;
    j["distinct_ideal"] = m.distinct_ideal;
    j["distinct_sampled"] = m.distinct_sampled;
    j["distinct_ratio"] = m.distinct_ratio;
    j["distinct_rooms"] = m.rooms.size();
    j["rooms"] = m.rooms;
    j["step_m"] = m.step_m;
    j["heading_deg"] = m.heading_deg;
    j["max_step_m"] = opt(m.max_step_m);
    j["max_heading_deg"] = opt(m.max_heading_deg);
    j["followable"] = opt(m.followable);
    j["shortest_m"] = opt(m.shortest_m);
    j["spl"] = opt(m.spl);
    j["length_m"] = opt(m.length_m);
    j["ideal_length_m"] = opt(m.ideal_length_m);
    j["length_ratio"] = opt(m.length_ratio);
    return j;
}

nlohmann::json distance_differences(const MatrixRf& frames, const MatrixRf& latents,
                                    const std::vector<int>& ideal, std::uint64_t seed) {
    std::mt19937_64 random(seed);
    std::uniform_int_distribution<int> pick(0, static_cast<int>(frames.rows()) - 1);
    std::vector<double> image, latent;
    for (size_t i = 0; i + 1 < ideal.size(); ++i) {
        const int a = ideal[i], b = ideal[i + 1], r = pick(random);
        image.push_back((frames.row(a) - frames.row(b)).norm() -
                        (frames.row(a) - frames.row(r)).norm());
        latent.push_back((latents.row(a) - latents.row(b)).norm() -
                         (latents.row(a) - latents.row(r)).norm());
    }
    return {{"image", image}, {"latent", latent}};
}

nlohmann::json neighbour_distances(const MatrixRf& frames, const std::vector<int>& route,
                                   const MatrixRf& path, const std::vector<int>& ideal,
                                   const MatrixRf& ideal_path) {
    auto frame_steps = [&](const std::vector<int>& rows) {
        std::vector<double> out;
        for (size_t i = 0; i + 1 < rows.size(); ++i)
            out.push_back((frames.row(rows[i + 1]) - frames.row(rows[i])).norm());
        return out;
    };
    auto latent_steps = [](const MatrixRf& z) {
        std::vector<double> out;
        for (Eigen::Index i = 0; i + 1 < z.rows(); ++i)
            out.push_back((z.row(i + 1) - z.row(i)).norm());
        return out;
    };
    return {{"route_image", frame_steps(route)},
            {"ideal_image", frame_steps(ideal)},
            {"route_latent", latent_steps(path)},
            {"ideal_latent", latent_steps(ideal_path)}};
}

}  // namespace lm

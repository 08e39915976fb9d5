// The camera tour through a house plan: the plan's keyframes (given for a 1000-frame tour)
// are joined by straight segments, smoothed by a Gaussian over time (a person walking does
// not turn on the spot) and shaken by a small seeded hand-held motion. Any frame count
// samples the same path at equal time steps, so frame k of N sits where frame
// 1 + (k-1)*999/(N-1) of the 1000-frame tour does.
// ensures: same plan, count and seed -> identical poses (no platform-dependent RNG).
#pragma once

#include <cstdint>
#include <vector>

#include "core/data/poses.h"
#include "render/scene/house_plan.h"

namespace lm {

// Frames 1..count of the tour; rooms named from the plan.
std::vector<Pose> tour_poses(const HousePlan& plan, int count, std::uint64_t seed);

// How far off the tour a novel view is drawn: at least this far from every tour pose, or
// turned at least this much from the nearest one.
inline constexpr double k_novel_off_tour_m = 0.3;
inline constexpr double k_novel_turn_deg = 30;

// `count` random views off the tour: free positions (0.3 m from walls and furniture), random
// heading, and off the tour by k_novel_off_tour_m or k_novel_turn_deg.
std::vector<Pose> novel_poses(const HousePlan& plan, const std::vector<Pose>& tour, int count,
                              std::uint64_t seed);

}  // namespace lm

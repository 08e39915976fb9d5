#include "render/scene/tour.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/common/error.h"

namespace lm {

namespace {

constexpr double k_smooth_sigma = 5.0;  // tour frames (of 1000)

// splitmix64: tiny, fully specified, identical everywhere.
struct Random {
    std::uint64_t state;
    std::uint64_t next() {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
};

struct Sample {
    double x, y, yaw, pitch;
};

Sample linear_at(const std::vector<TourKey>& keys, double t) {
    if (t <= keys.front().frame)
        return {keys.front().x, keys.front().y, keys.front().yaw_deg, keys.front().pitch_deg};
    if (t >= keys.back().frame)
        return {keys.back().x, keys.back().y, keys.back().yaw_deg, keys.back().pitch_deg};
    size_t i = 1;
    while (keys[i].frame < t) ++i;
    const TourKey &a = keys[i - 1], &b = keys[i];
    const double u = (t - a.frame) / (b.frame - a.frame);
    return {a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), a.yaw_deg + u * (b.yaw_deg - a.yaw_deg),
            a.pitch_deg + u * (b.pitch_deg - a.pitch_deg)};
}

Sample smoothed_at(const std::vector<TourKey>& keys, double t) {
    Sample sum{0, 0, 0, 0};
    double weight = 0;
    const int steps = 24;
    for (int k = -steps; k <= steps; ++k) {
        const double dt = 3.0 * k_smooth_sigma * k / steps;
        const double w = std::exp(-0.5 * dt * dt / (k_smooth_sigma * k_smooth_sigma));
        Sample s = linear_at(keys, t + dt);
        sum.x += w * s.x, sum.y += w * s.y, sum.yaw += w * s.yaw, sum.pitch += w * s.pitch;
        weight += w;
    }
    return {sum.x / weight, sum.y / weight, sum.yaw / weight, sum.pitch / weight};
}

// Smooth pseudo-random wobble: a few sinusoids with seeded periods and phases.
struct Wobble {
    double period[4], phase[4], weight[4];
    explicit Wobble(Random& r) {
        double total = 0;
        for (int k = 0; k < 4; ++k) {
            period[k] = r.uniform(14.0, 90.0);
            phase[k] = r.uniform(0, 2 * std::numbers::pi);
            weight[k] = r.uniform(0.4, 1.0);
            total += weight[k];
        }
        for (double& w : weight) w /= total;
    }
    double at(double t) const {
        double v = 0;
        for (int k = 0; k < 4; ++k)
            v += weight[k] * std::sin(2 * std::numbers::pi * t / period[k] + phase[k]);
        return v;
    }
};

double wrap_deg(double a) {
    a = std::fmod(a, 360.0);
    if (a <= -180) a += 360;
    if (a > 180) a -= 360;
    return a;
}

}  // namespace

std::vector<Pose> tour_poses(const HousePlan& plan, int count, std::uint64_t seed) {
    LM_CHECK(count >= 1, "tour needs at least one frame");
    LM_CHECK(plan.tour.size() >= 2, "tour needs keyframes");
    Random random{seed * 0x2545F4914F6CDD1Dull + 17};
    Wobble wx(random), wy(random), wz(random), wyaw(random), wpitch(random);
    const FloorPlan floor = plan.floorplan();
    const double first = plan.tour.front().frame, last = plan.tour.back().frame;
    std::vector<Pose> poses;
    for (int i = 0; i < count; ++i) {
        const double t = count == 1 ? first : first + (last - first) * i / double(count - 1);
        const Sample s = smoothed_at(plan.tour, t);
        Pose p;
        p.frame = i + 1;
        p.x = s.x + 0.02 * wx.at(t);
        p.y = s.y + 0.02 * wy.at(t);
        p.z = plan.eye_height + 0.015 * wz.at(t);
        p.yaw_deg = wrap_deg(s.yaw + 1.5 * wyaw.at(t));
        p.pitch_deg = s.pitch + 1.2 * wpitch.at(t);
        p.room = floor.room_at({p.x, p.y});
        poses.push_back(p);
    }
    return poses;
}

std::vector<Pose> novel_poses(const HousePlan& plan, const std::vector<Pose>& tour, int count,
                              std::uint64_t seed) {
    Random random{seed * 0x9E3779B97F4A7C15ull + 101};
    const FloorPlan floor = plan.floorplan();
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const HouseRoom& r : plan.rooms)
        x0 = std::min(x0, r.x0), y0 = std::min(y0, r.y0), x1 = std::max(x1, r.x1),
        y1 = std::max(y1, r.y1);
    std::vector<Pose> out;
    for (long attempt = 0; int(out.size()) < count; ++attempt) {
        if (attempt > 200000L + 1000L * count)
            throw_input_error(plan.name, "cannot find free poses off the tour");
        Pose p;
        p.x = random.uniform(x0, x1);
        p.y = random.uniform(y0, y1);
        p.yaw_deg = random.uniform(-180, 180);
        p.pitch_deg = random.uniform(-10, 3);
        p.z = plan.eye_height + random.uniform(-0.05, 0.05);
        if (!plan.is_free({p.x, p.y}, 0.3)) continue;
        const Pose* nearest = nullptr;
        double best = 1e9;
        for (const Pose& q : tour) {
            double d = pose_distance_m(p, q);
            if (d < best) best = d, nearest = &q;
        }
        if (nearest && best < k_novel_off_tour_m &&
            pose_heading_change_deg(p, *nearest) < k_novel_turn_deg)
            continue;
        p.frame = int(out.size()) + 1;
        p.room = floor.room_at({p.x, p.y});
        out.push_back(p);
    }
    return out;
}

}  // namespace lm

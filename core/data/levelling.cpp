#include "core/data/levelling.h"

#include <Eigen/Dense>

#include <cmath>
#include <numbers>

#include "core/common/error.h"

namespace lm {

namespace {

// The floor normal is trusted when the middle spread (variance) is at least this many times
// the smallest; a tour along a line has two alike small spreads and no defined normal.
constexpr double k_min_plane_ratio = 4.0;

Eigen::Vector3d vec(const Vec3d& v) {
    return {v[0], v[1], v[2]};
}

double tilt_of(const Eigen::Vector3d& up) {
    return std::acos(std::clamp(up.normalized().z(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

// The smallest rotation taking unit `up` to +z (Rodrigues about up × z).
Eigen::Matrix3d rotation_to_z(const Eigen::Vector3d& up) {
    const Eigen::Vector3d z(0, 0, 1);
    const Eigen::Vector3d axis = up.cross(z);
    const double s = axis.norm(), c = up.dot(z);
    if (s < 1e-12) {
        // Already +z, or exactly -z: a half turn about x.
        return c > 0 ? Eigen::Matrix3d::Identity()
                     : Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal());
    }
    return Eigen::AngleAxisd(std::atan2(s, c), axis / s).toRotationMatrix();
}

}  // namespace

Levelling estimate_up(const std::vector<Pose>& poses, const std::vector<Vec3d>& camera_up) {
    LM_CHECK(camera_up.empty() || camera_up.size() == poses.size(), "one camera up per pose");
    Levelling out;
    if (poses.size() < 3) {
        out.note = "fewer than 3 poses";
        return out;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Pose& p : poses) mean += Eigen::Vector3d(p.x, p.y, p.z);
    mean /= double(poses.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Pose& p : poses) {
        const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - mean;
        cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov / double(poses.size()));
    const Eigen::Vector3d spread = solver.eigenvalues();  // ascending
    // The second spread must also be more than rounding next to the largest (an exact line).
    if (!(spread(1) > k_min_plane_ratio * std::max(spread(0), 0.0) &&
          spread(1) > 1e-6 * spread(2))) {
        out.note = "the camera positions do not span a plane (a tour along a line?)";
        return out;
    }
    Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
    Eigen::Vector3d reference(0, 0, 1);
    if (!camera_up.empty()) {
        reference.setZero();
        for (const Vec3d& u : camera_up) reference += vec(u);
    }
    if (normal.dot(reference) < 0) normal = -normal;
    out.source = "estimated";
    out.up = {normal.x(), normal.y(), normal.z()};
    out.tilt_deg = tilt_of(normal);
    return out;
}

bool given_up(const Vec3d& up, Levelling& out) {
    const Eigen::Vector3d v = vec(up);
    if (!v.allFinite() || !(v.norm() > 1e-9)) return false;
    const Eigen::Vector3d u = v.normalized();
    out.source = "given";
    out.up = {u.x(), u.y(), u.z()};
    out.tilt_deg = tilt_of(u);
    out.note.clear();
    return true;
}

void level_poses(std::vector<Pose>& poses, const Vec3d& up) {
    const Eigen::Matrix3d r = rotation_to_z(vec(up).normalized());
    for (Pose& p : poses) {
        const Eigen::Vector3d at = r * Eigen::Vector3d(p.x, p.y, p.z);
        const double yaw = p.yaw_deg * std::numbers::pi / 180,
                     pitch = p.pitch_deg * std::numbers::pi / 180;
        const Eigen::Vector3d view =
            r * Eigen::Vector3d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                                std::sin(pitch));
        p.x = at.x();
        p.y = at.y();
        p.z = at.z();
        yaw_pitch_from_view(view.x(), view.y(), view.z(), p.yaw_deg, p.pitch_deg);
    }
}

}  // namespace lm

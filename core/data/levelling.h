// Levelling imported poses: the floor's normal ("up") of a camera tour, estimated from the
// trajectory or given by the user, and the rotation that turns it to +z so that ground
// distances and headings (poses.h) are measured in the horizontal plane.
#pragma once

#include <string>
#include <vector>

#include "core/data/poses.h"

namespace lm {

struct Levelling {
    // "estimated": the normal of the plane fitted to the camera positions;
    // "given": --up; "assumed": the pose format's own up kept (the trajectory does not span a
    // plane well enough to fit one; `note` says why).
    std::string source = "assumed";
    Vec3d up{0, 0, 1};    // unit vector in our axes (before levelling)
    double tilt_deg = 0;  // angle between `up` and +z
    std::string note;
};

// The positions' least-variance direction, signed to agree with the mean camera up (or with
// +z when camera_up is empty). Falls back to "assumed" when fewer than 3 poses, or when the
// two smallest spreads are too alike for the normal to be defined (a straight-line tour).
// requires: camera_up empty or one per pose.
Levelling estimate_up(const std::vector<Pose>& poses, const std::vector<Vec3d>& camera_up);

// A user's up (any length > 0) as a Levelling; returns false when it has no direction.
bool given_up(const Vec3d& up, Levelling& out);

// Turns every position and viewing direction by the smallest rotation taking `up` to +z;
// yaw and pitch are recomputed from the turned direction.
// requires: up is a unit vector.
void level_poses(std::vector<Pose>& poses, const Vec3d& up);

}  // namespace lm

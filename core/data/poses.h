// Ground-truth camera poses, one per frame, and their file forms:
//   poses.csv   frame,x,y,z,yaw_deg,pitch_deg,room   (metres, degrees; header line required)
//   TUM         groundtruth.txt: "timestamp tx ty tz qx qy qz qw", '#' comments
//   7-Scenes    a folder of frame-NNNNNN.pose.txt, each a 4x4 camera-to-world matrix
// Readers throw InputError naming the file and line number of the first bad line.
//
// Axes: world x and y span the floor (the floor plan's axes), z points up; metres.
// yaw_deg = atan2(d_y, d_x) of the viewing direction d (0 = looking along +x, 90 = along
// +y, counter-clockwise seen from above, in (-180, 180]); pitch_deg = elevation of d above
// the floor (positive = looking up). Imported rotations use the optical convention: the
// camera looks along its own +z axis, so d = R * (0,0,1).
//   TUM:      the world frame is taken as z-up as is (motion-capture frame).
//   7-Scenes: the world frame is y-down/z-forward; it is turned to ours by
//             (x, y, z)_ours = (x, z, -y)_file. frame-000000 is frame 1.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace lm {

struct Pose {
    int frame = 0;  // 1-based frame number
    double x = 0, y = 0, z = 0;
    double yaw_deg = 0, pitch_deg = 0;
    std::string room;  // may be empty when unknown
};

std::vector<Pose> read_poses_csv(const std::filesystem::path& file);
void write_poses_csv(const std::filesystem::path& file, const std::vector<Pose>& poses);

// A direction in our axes (x, y, z); camera up = minus the camera's own +y axis (optical
// convention: image rows grow along +y), the direction the top of the image points to.
using Vec3d = std::array<double, 3>;

struct TimedPose {
    double time = 0;
    Pose pose;  // frame unset
    Vec3d camera_up{0, 0, 1};
};
std::vector<TimedPose> read_tum_poses(const std::filesystem::path& file);
// camera_up, when given, gets one camera up per returned pose (in our axes).
std::vector<Pose> read_7scenes_poses(const std::filesystem::path& folder,
                                     std::vector<Vec3d>* camera_up = nullptr);
// The 7-Scenes axis turn above, both ways: (x, y, z)_file -> (x, z, -y)_ours and back.
Vec3d from_7scenes_axes(const Vec3d& file);
Vec3d to_7scenes_axes(const Vec3d& ours);

// Yaw and pitch (degrees, conventions above) of a viewing direction (dx, dy, dz).
void yaw_pitch_from_view(double dx, double dy, double dz, double& yaw_deg, double& pitch_deg);

// Ground distance (x,y) in metres and absolute yaw difference in degrees (wrapped to [0,180]).
double pose_distance_m(const Pose& a, const Pose& b);
double pose_heading_change_deg(const Pose& a, const Pose& b);

}  // namespace lm

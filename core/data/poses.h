// Ground-truth camera poses, one per frame, and their file forms:
//   poses.csv   frame,x,y,z,yaw_deg,pitch_deg,room   (metres, degrees; header line required)
//   TUM         groundtruth.txt: "timestamp tx ty tz qx qy qz qw", '#' comments
//   7-Scenes    a folder of frame-NNNNNN.pose.txt, each a 4x4 camera-to-world matrix
// Readers throw InputError naming the file and line number of the first bad line.
#pragma once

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

struct TimedPose {
    double time = 0;
    Pose pose;  // frame unset
};
std::vector<TimedPose> read_tum_poses(const std::filesystem::path& file);
std::vector<Pose> read_7scenes_poses(const std::filesystem::path& folder);

// Ground distance (x,y) in metres and absolute yaw difference in degrees (wrapped to [0,180]).
double pose_distance_m(const Pose& a, const Pose& b);
double pose_heading_change_deg(const Pose& a, const Pose& b);

}  // namespace lm

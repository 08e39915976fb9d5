// Real input for `latentmap frames`: frames from a video at equal time intervals (OpenCV),
// or from an image folder in natural order, resized to size x size with area interpolation;
// and ground-truth poses matched to those frames (TUM by nearest timestamp, 7-Scenes and
// CSV by frame number). Nothing here writes files; every failure is an InputError naming
// the input (and the line for pose files), so callers can validate before writing.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/common/image.h"
#include "core/data/poses.h"

namespace lm {

struct ImportedFrames {
    std::vector<Image8> images;  // RGB, size x size
    std::vector<double> times;   // video: seconds from the video's start; images: the
                                 // file stem as a number (TUM names) or NaN
    std::vector<int>
        source_index;  // 1-based index in the video's sampled frames / the folder's order
    std::vector<std::string> names;  // source file name (images) or "t=<seconds>" (video)
    std::vector<long> name_numbers;  // images: the frame number in the name
                                     // (frame-000500.color.jpg, 000500.png -> 500) or -1; video: -1
    int skipped = 0;                 // images: depth, mask and other non-colour images left out
    std::vector<std::string> warnings;  // e.g. the folder mixes image sizes or kinds
};

// "37", "37.5", "0:37", "3:57", "1:02:03" -> seconds. throws InputError naming `where`.
double parse_clock_time(const std::string& text, const std::string& where);

// count frames at times from + k (to - from) / count, k = 0..count-1; to < 0 means the end.
// throws InputError: unreadable video, unknown frame rate, to beyond the video's length, from >=
// to.
ImportedFrames import_video(const std::filesystem::path& file, double from_s, double to_s,
                            int count, int size);

// Every colour image of the folder in natural order; count > 0 keeps count images at equal
// steps. A folder holding frame-*.pose.txt files is a 7-Scenes sequence: its frames are the
// frame-NNNNNN.color.{png,jpg,jpeg} files. Anywhere, an image whose name says depth, mask,
// label, segmentation, normals, disparity or infrared is never a frame (counted in `skipped`).
// Frames of more than one size or kind (8-bit colour, 16-bit grey, ...) add a warning.
// throws InputError: no images, unreadable image, count larger than the folder.
ImportedFrames import_images(const std::filesystem::path& folder, int count, int size);

// One pose per imported frame, numbered 1..n. `file` is a TUM groundtruth.txt, a 7-Scenes
// folder, or a poses.csv (recognised by its header). For a video, TUM times count from the
// first pose. A frame matches a TUM pose within k_pose_time_tolerance_s, a 7-Scenes pose by
// the number in its name (frame-000500.pose.txt for frame-000500.color.jpg), a CSV row by
// the frame's position in the folder (1-based).
// throws InputError: bad lines (with line number), a frame without a pose (naming the
// frame), no frame matched.
constexpr double k_pose_time_tolerance_s = 0.1;
struct MatchedPoses {
    std::vector<Pose> poses;       // one per frame, frame = 1..n
    std::vector<Vec3d> camera_up;  // one per pose, our axes; empty for poses.csv
    std::string format;            // "tum", "7scenes" or "csv"
};
MatchedPoses import_poses(const std::filesystem::path& file, const ImportedFrames& frames,
                          bool from_video);
// import_poses(...).poses.
std::vector<Pose> match_poses(const std::filesystem::path& file, const ImportedFrames& frames,
                              bool from_video);

}  // namespace lm

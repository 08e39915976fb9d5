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
    std::vector<Image8> images;     // RGB, size x size
    std::vector<double> times;      // video: seconds from the video's start; images: the
                                    // file stem as a number (TUM names) or NaN
    std::vector<int> source_index;  // 1-based index in the video's sampled frames / the folder's order
    std::vector<std::string> names; // source file name (images) or "t=<seconds>" (video)
};

// "37", "37.5", "0:37", "3:57", "1:02:03" -> seconds. throws InputError naming `where`.
double parse_clock_time(const std::string& text, const std::string& where);

// count frames at times from + k (to - from) / count, k = 0..count-1; to < 0 means the end.
// throws InputError: unreadable video, unknown frame rate, to beyond the video's length, from >= to.
ImportedFrames import_video(const std::filesystem::path& file, double from_s, double to_s, int count, int size);

// Every image of the folder in natural order (only *.color.png when the folder is a 7-Scenes
// sequence); count > 0 keeps count images at equal steps. throws InputError: no images,
// unreadable image, count larger than the folder.
ImportedFrames import_images(const std::filesystem::path& folder, int count, int size);

// One pose per imported frame, numbered 1..n. `file` is a TUM groundtruth.txt, a 7-Scenes
// folder, or a poses.csv (recognised by its header). For a video, TUM times count from the
// first pose. A frame matches a TUM pose within k_pose_time_tolerance_s.
// throws InputError: bad lines (with line number), a frame without a pose, no frame matched.
constexpr double k_pose_time_tolerance_s = 0.1;
std::vector<Pose> match_poses(const std::filesystem::path& file, const ImportedFrames& frames, bool from_video);

}  // namespace lm

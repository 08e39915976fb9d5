#include "core/data/import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/silenced_stderr.h"
#include "core/data/dataset.h"

namespace lm {

namespace {

Image8 to_image8(const cv::Mat& bgr, int size, const std::string& where) {
    if (bgr.empty()) throw_input_error(where, "cannot decode the image");
    cv::Mat rgb, resized;
    if (bgr.channels() == 1)
        cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
    else if (bgr.channels() == 4)
        cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
    else
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U, rgb.depth() == CV_16U ? 1.0 / 257 : 1.0);
    cv::resize(rgb, resized, cv::Size(size, size), 0, 0, cv::INTER_AREA);
    Image8 out(size, size, 3);
    for (int y = 0; y < size; ++y)
        std::copy_n(resized.ptr<std::uint8_t>(y), size * 3, &out.data[size_t(y) * size * 3]);
    return out;
}

bool ends_with(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() &&
           std::equal(tail.rbegin(), tail.rend(), s.rbegin(), [](char a, char b) {
               return std::tolower(static_cast<unsigned char>(a)) ==
                      std::tolower(static_cast<unsigned char>(b));
           });
}

}  // namespace

double parse_clock_time(const std::string& text, const std::string& where) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    for (std::string p; std::getline(in, p, ':');) parts.push_back(p);
    if (parts.empty() || parts.size() > 3)
        throw_input_error(where,
                          "expected a time like 37, 0:37 or 1:02:03, found \"" + text + "\"");
    double total = 0;
    for (size_t i = 0; i < parts.size(); ++i) {
        char* end = nullptr;
        const double v = std::strtod(parts[i].c_str(), &end);
        if (parts[i].empty() || end != parts[i].c_str() + parts[i].size() || !std::isfinite(v) ||
            v < 0 || (i > 0 && v >= 60))
            throw_input_error(where,
                              "expected a time like 37, 0:37 or 1:02:03, found \"" + text + "\"");
        total = total * 60 + v;
    }
    return total;
}

ImportedFrames import_video(const fs::path& file, double from_s, double to_s, int count, int size) {
    const std::string where = file.string();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw_input_error(where, "no such video file");
    if (count < 1) throw_input_error("--count", "expected a positive number of frames");
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    cv::VideoCapture capture;
    {
        lm::SilencedStderr quiet;
        capture.open(file.string(), cv::CAP_FFMPEG);
    }
    if (!capture.isOpened()) throw_input_error(where, "cannot open as a video");
    const double fps = capture.get(cv::CAP_PROP_FPS);
    const double frames = capture.get(cv::CAP_PROP_FRAME_COUNT);
    if (!(fps > 0) || !(frames > 0))
        throw_input_error(where, "cannot read the video's frame rate and length");
    const double duration = frames / fps;
    if (to_s < 0) to_s = duration;
    if (to_s > duration + 0.5 / fps)
        throw_input_error(where, "video is " + std::to_string(duration) +
                                     " s long, shorter than --to " + std::to_string(to_s) + " s");
    if (!(from_s < to_s)) throw_input_error("--from", "expected --from before --to");
    // Wanted frame indices, in order; decode sequentially (seeking is unreliable in many codecs).
    std::vector<long> wanted;
    for (int k = 0; k < count; ++k) {
        const double t = from_s + (to_s - from_s) * k / count;
        wanted.push_back(std::min(long(frames) - 1, long(std::floor(t * fps + 1e-6))));
    }
    ImportedFrames out;
    cv::Mat frame;
    long index = -1;
    for (size_t k = 0; k < wanted.size(); ++k) {
        while (index < wanted[k]) {
            if (!capture.grab())
                throw_input_error(where, "video ended at frame " + std::to_string(index + 1) +
                                             " of " + std::to_string(long(frames)) +
                                             " (truncated or unreadable)");
            ++index;
        }
        if (k == 0 || wanted[k] != wanted[k - 1]) {
            if (!capture.retrieve(frame) || frame.empty())
                throw_input_error(where, "cannot decode frame " + std::to_string(index + 1));
        }
        const double t = index / fps;
        out.images.push_back(to_image8(frame, size, where));
        out.times.push_back(t);
        out.source_index.push_back(int(k) + 1);
        out.names.push_back("t=" + std::to_string(t));
    }
    return out;
}

namespace {

bool is_image_name(const std::string& name) {
    return ends_with(name, ".png") || ends_with(name, ".jpg") || ends_with(name, ".jpeg");
}

// Words of a file name (split at . _ - and spaces, lower case), e.g. "frame", "000500", "depth".
std::vector<std::string> name_words(const std::string& name) {
    std::vector<std::string> words(1);
    for (const char c : name) {
        if (c == '.' || c == '_' || c == '-' || c == ' ') {
            if (!words.back().empty()) words.emplace_back();
        } else {
            words.back() += char(std::tolower(static_cast<unsigned char>(c)));
        }
    }
    if (words.back().empty()) words.pop_back();
    return words;
}

// Images that are not camera colour: RGB-D depth, masks, labels, normals, infrared.
bool is_non_colour_name(const std::string& name) {
    static const std::set<std::string> words = {"depth",  "disparity", "mask", "masks",
                                                "label",  "labels",    "seg",  "segmentation",
                                                "normal", "normals",   "ir",   "infrared"};
    const auto parts = name_words(name);
    return std::any_of(parts.begin(), parts.end(),
                       [](const std::string& w) { return words.count(w) > 0; });
}

// The frame number in a name: the digits ending its first dot-separated part
// ("frame-000500.color.jpg" -> 500, "000012.png" -> 12), or -1.
long name_number(const std::string& name) {
    const std::string first = name.substr(0, name.find('.'));
    std::size_t digits = first.size();
    while (digits > 0 && std::isdigit(static_cast<unsigned char>(first[digits - 1]))) --digits;
    const std::string number = first.substr(digits);
    if (number.empty() || number.size() > 9) return -1;
    return std::stol(number);
}

// The frame files of a folder (natural order) and how many images were left out.
std::vector<std::string> frame_files(const fs::path& folder, int& skipped) {
    static const std::regex seven_scenes_colour(R"(frame-\d+\.color\.(png|jpg|jpeg))",
                                                std::regex::icase);
    static const std::regex seven_scenes_pose(R"(frame-\d+\.pose\.txt)");
    std::error_code ec;
    std::vector<std::string> images;
    bool seven_scenes = false;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
        if (!entry.is_regular_file()) continue;
        const std::string name = entry.path().filename().string();
        if (is_image_name(name)) images.push_back(name);
        if (std::regex_match(name, seven_scenes_pose)) seven_scenes = true;
    }
    std::vector<std::string> names;
    for (const std::string& name : images)
        if (seven_scenes ? std::regex_match(name, seven_scenes_colour) : !is_non_colour_name(name))
            names.push_back(name);
    skipped = int(images.size() - names.size());
    std::sort(names.begin(), names.end(), natural_less);
    return names;
}

cv::Mat decode_image(const fs::path& file) {
    const std::string bytes = read_file(file);
    check_jpeg_complete(bytes, file);
    cv::Mat decoded;
    try {
        const cv::Mat raw(1, int(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
        lm::SilencedStderr quiet;
        decoded = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
        decoded.release();
    }
    return decoded;
}

std::string image_kind(const cv::Mat& image) {
    const std::string bits = image.depth() == CV_16U  ? "16-bit "
                             : image.depth() == CV_8U ? "8-bit "
                                                      : "other-depth ";
    const int c = image.channels();
    return bits + (c == 1   ? "grey"
                   : c == 3 ? "colour"
                   : c == 4 ? "colour with alpha"
                            : std::to_string(c) + "-channel");
}

// "640x480 (998 images, e.g. frame-000000.color.jpg), 320x240 (2, e.g. …)" when more than one.
std::string mix_of(const std::map<std::string, std::pair<int, std::string>>& seen) {
    std::string out;
    for (const auto& [what, count_example] : seen) {
        if (!out.empty()) out += ", ";
        out += what + " (" + std::to_string(count_example.first) + ", e.g. " +
               count_example.second + ")";
    }
    return out;
}

}  // namespace

ImportedFrames import_images(const fs::path& folder, int count, int size) {
    const std::string where = folder.string();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw_input_error(where, "expected a folder of PNG/JPEG images");
    ImportedFrames out;
    const std::vector<std::string> names = frame_files(folder, out.skipped);
    if (names.empty())
        throw_input_error(where, out.skipped > 0
                                     ? "expected colour PNG or JPEG images, found only " +
                                           std::to_string(out.skipped) + " depth/mask/other images"
                                     : "expected PNG or JPEG images, found none");
    const int n = int(names.size());
    if (count > n)
        throw_input_error(
            "--count", "expected at most " + std::to_string(n) + " (the images in " + where + ")");
    if (count <= 0) count = n;
    std::map<std::string, std::pair<int, std::string>> sizes, kinds;
    for (int k = 0; k < count; ++k) {
        const int i = int((long long)(k)*n / count);
        const fs::path file = folder / names[i];
        const cv::Mat decoded = decode_image(file);
        out.images.push_back(to_image8(decoded, size, file.string()));
        auto note = [&](std::map<std::string, std::pair<int, std::string>>& seen,
                        const std::string& what) {
            ++seen.try_emplace(what, 0, names[i]).first->second.first;
        };
        note(sizes, std::to_string(decoded.cols) + "x" + std::to_string(decoded.rows));
        note(kinds, image_kind(decoded));
        // TUM names images by their timestamp ("1305031102.175304.png"); 7-Scenes by number.
        std::string stem = names[i].substr(0, names[i].find_last_of('.'));
        char* end = nullptr;
        const double t = std::strtod(stem.c_str(), &end);
        out.times.push_back(!stem.empty() && end == stem.c_str() + stem.size() ? t : std::nan(""));
        out.source_index.push_back(i + 1);
        out.names.push_back(names[i]);
        out.name_numbers.push_back(name_number(names[i]));
    }
    if (sizes.size() > 1)
        out.warnings.push_back(where + ": the frames mix image sizes: " + mix_of(sizes));
    if (kinds.size() > 1)
        out.warnings.push_back(where + ": the frames mix image kinds: " + mix_of(kinds));
    return out;
}

namespace {

// Frame k's key into poses numbered by frame: the number in its name (7-Scenes, where
// frame-000000 is pose frame 1) or its 1-based position in the folder (CSV).
int frame_key(const ImportedFrames& frames, std::size_t k, bool by_name, const fs::path& file) {
    if (!by_name) return frames.source_index[k];
    const long number = k < frames.name_numbers.size() ? frames.name_numbers[k] : -1;
    if (number < 0)
        throw_input_error(file.string(),
                          "frame " + frames.names[k] +
                              " has no frame number in its name to match a frame-NNNNNN.pose.txt");
    return int(number) + 1;
}

void match_by_frame(const fs::path& file, const ImportedFrames& frames,
                    const std::vector<Pose>& poses, const std::vector<Vec3d>& ups, bool by_name,
                    MatchedPoses& out) {
    std::map<int, std::size_t> index;
    for (std::size_t i = 0; i < poses.size(); ++i) index[poses[i].frame] = i;
    const std::string what = by_name ? "7-Scenes" : "CSV";
    int matched = 0;
    for (size_t k = 0; k < frames.images.size(); ++k)
        if (index.count(frame_key(frames, k, by_name, file))) ++matched;
    if (matched == 0)
        throw_input_error(file.string(),
                          "no " + what + " pose matches any frame (frames " +
                              (by_name ? frames.names.front() + ".." + frames.names.back()
                                       : "1.." + std::to_string(frames.source_index.back())) +
                              ")");
    for (size_t k = 0; k < frames.images.size(); ++k) {
        const int key = frame_key(frames, k, by_name, file);
        auto it = index.find(key);
        if (it == index.end()) {
            char expected[40];
            std::snprintf(expected, sizeof expected, "frame-%06d.pose.txt", key - 1);
            throw_input_error(file.string(),
                              "no pose for frame " + std::to_string(k + 1) + " (" +
                                  frames.names[k] +
                                  (by_name ? "; expected " + std::string(expected) : "") + ")");
        }
        Pose p = poses[it->second];
        p.frame = int(k) + 1;
        out.poses.push_back(p);
        if (!ups.empty()) out.camera_up.push_back(ups[it->second]);
    }
}

void match_by_time(const fs::path& file, const ImportedFrames& frames, std::vector<TimedPose> poses,
                   bool from_video, MatchedPoses& out) {
    std::sort(poses.begin(), poses.end(),
              [](const TimedPose& a, const TimedPose& b) { return a.time < b.time; });
    const double offset = from_video ? poses.front().time : 0.0;
    int matched = 0;
    std::vector<const TimedPose*> nearest(frames.images.size(), nullptr);
    for (size_t k = 0; k < frames.images.size(); ++k) {
        const double t = frames.times[k];
        if (std::isnan(t)) continue;
        auto it = std::lower_bound(poses.begin(), poses.end(), t + offset,
                                   [](const TimedPose& p, double v) { return p.time < v; });
        const TimedPose* best = nullptr;
        if (it != poses.end()) best = &*it;
        if (it != poses.begin() && (!best || std::fabs(std::prev(it)->time - t - offset) <
                                                 std::fabs(best->time - t - offset)))
            best = &*std::prev(it);
        if (best && std::fabs(best->time - t - offset) <= k_pose_time_tolerance_s) {
            nearest[k] = best;
            ++matched;
        }
    }
    if (matched == 0)
        throw_input_error(file.string(),
                          from_video
                              ? "no TUM pose matches any frame's time"
                              : "no TUM pose matches any frame (image names must be timestamps)");
    for (size_t k = 0; k < frames.images.size(); ++k) {
        if (!nearest[k])
            throw_input_error(file.string(), "no pose within " +
                                                 std::to_string(k_pose_time_tolerance_s) +
                                                 " s of frame " + std::to_string(k + 1) + " (" +
                                                 frames.names[k] + ")");
        Pose p = nearest[k]->pose;
        p.frame = int(k) + 1;
        out.poses.push_back(p);
        out.camera_up.push_back(nearest[k]->camera_up);
    }
}

}  // namespace

MatchedPoses import_poses(const fs::path& file, const ImportedFrames& frames, bool from_video) {
    std::error_code ec;
    MatchedPoses out;
    if (fs::is_directory(file, ec)) {
        out.format = "7scenes";
        std::vector<Vec3d> ups;
        const std::vector<Pose> poses = read_7scenes_poses(file, &ups);
        match_by_frame(file, frames, poses, ups, !from_video, out);
        return out;
    }
    const std::string text = read_file(file);
    if (text.rfind("frame,", 0) == 0) {
        out.format = "csv";
        match_by_frame(file, frames, read_poses_csv(file), {}, false, out);
        return out;
    }
    out.format = "tum";
    match_by_time(file, frames, read_tum_poses(file), from_video, out);
    return out;
}

std::vector<Pose> match_poses(const fs::path& file, const ImportedFrames& frames, bool from_video) {
    return import_poses(file, frames, from_video).poses;
}

}  // namespace lm

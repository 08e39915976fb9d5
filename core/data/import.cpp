#include "core/data/import.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/utils/logger.hpp>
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
    for (int y = 0; y < size; ++y) std::copy_n(resized.ptr<std::uint8_t>(y), size * 3, &out.data[size_t(y) * size * 3]);
    return out;
}

bool ends_with(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && std::equal(tail.rbegin(), tail.rend(), s.rbegin(), [](char a, char b) {
               return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
           });
}

}  // namespace

double parse_clock_time(const std::string& text, const std::string& where) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    for (std::string p; std::getline(in, p, ':');) parts.push_back(p);
    if (parts.empty() || parts.size() > 3) throw_input_error(where, "expected a time like 37, 0:37 or 1:02:03, found \"" + text + "\"");
    double total = 0;
    for (size_t i = 0; i < parts.size(); ++i) {
        char* end = nullptr;
        const double v = std::strtod(parts[i].c_str(), &end);
        if (parts[i].empty() || end != parts[i].c_str() + parts[i].size() || !std::isfinite(v) || v < 0 ||
            (i > 0 && v >= 60))
            throw_input_error(where, "expected a time like 37, 0:37 or 1:02:03, found \"" + text + "\"");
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
    if (!(fps > 0) || !(frames > 0)) throw_input_error(where, "cannot read the video's frame rate and length");
    const double duration = frames / fps;
    if (to_s < 0) to_s = duration;
    if (to_s > duration + 0.5 / fps)
        throw_input_error(where, "video is " + std::to_string(duration) + " s long, shorter than --to " + std::to_string(to_s) + " s");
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
            if (!capture.grab()) throw_input_error(where, "video ended at frame " + std::to_string(index + 1) + " of " +
                                                               std::to_string(long(frames)) + " (truncated or unreadable)");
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

ImportedFrames import_images(const fs::path& folder, int count, int size) {
    const std::string where = folder.string();
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) throw_input_error(where, "expected a folder of PNG/JPEG images");
    std::vector<std::string> names;
    bool seven_scenes = false;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
        if (!entry.is_regular_file()) continue;
        const std::string name = entry.path().filename().string();
        if (ends_with(name, ".png") || ends_with(name, ".jpg") || ends_with(name, ".jpeg")) names.push_back(name);
        if (ends_with(name, ".color.png")) seven_scenes = true;
    }
    if (seven_scenes)
        names.erase(std::remove_if(names.begin(), names.end(), [](const std::string& n) { return !ends_with(n, ".color.png"); }),
                    names.end());
    if (names.empty()) throw_input_error(where, "expected PNG or JPEG images, found none");
    std::sort(names.begin(), names.end(), natural_less);
    const int n = int(names.size());
    if (count > n) throw_input_error("--count", "expected at most " + std::to_string(n) + " (the images in " + where + ")");
    if (count <= 0) count = n;
    ImportedFrames out;
    for (int k = 0; k < count; ++k) {
        const int i = int((long long)(k) * n / count);
        const fs::path file = folder / names[i];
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
        out.images.push_back(to_image8(decoded, size, file.string()));
        // TUM names images by their timestamp ("1305031102.175304.png"); 7-Scenes by number.
        std::string stem = names[i].substr(0, names[i].find_last_of('.'));
        char* end = nullptr;
        const double t = std::strtod(stem.c_str(), &end);
        out.times.push_back(!stem.empty() && end == stem.c_str() + stem.size() ? t : std::nan(""));
        out.source_index.push_back(i + 1);
        out.names.push_back(names[i]);
    }
    return out;
}

std::vector<Pose> match_poses(const fs::path& file, const ImportedFrames& frames, bool from_video) {
    std::error_code ec;
    std::vector<Pose> out;
    auto by_frame = [&](const std::vector<Pose>& poses, const std::string& what) {
        std::map<int, const Pose*> index;
        for (const Pose& p : poses) index[p.frame] = &p;
        int matched = 0;
        for (size_t k = 0; k < frames.images.size(); ++k)
            if (index.count(frames.source_index[k])) ++matched;
        if (matched == 0) throw_input_error(file.string(), "no " + what + " pose matches any frame (frames 1.." +
                                                               std::to_string(frames.source_index.back()) + ")");
        for (size_t k = 0; k < frames.images.size(); ++k) {
            auto it = index.find(frames.source_index[k]);
            if (it == index.end())
                throw_input_error(file.string(), "no pose for frame " + std::to_string(frames.source_index[k]) + " (" +
                                                     frames.names[k] + ")");
            Pose p = *it->second;
            p.frame = int(k) + 1;
            out.push_back(p);
        }
    };
    if (fs::is_directory(file, ec)) {
        by_frame(read_7scenes_poses(file), "7-Scenes");
        return out;
    }
    const std::string text = read_file(file);
    if (text.rfind("frame,", 0) == 0) {
        by_frame(read_poses_csv(file), "CSV");
        return out;
    }
    std::vector<TimedPose> poses = read_tum_poses(file);
    std::sort(poses.begin(), poses.end(), [](const TimedPose& a, const TimedPose& b) { return a.time < b.time; });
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
        if (it != poses.begin() && (!best || std::fabs(std::prev(it)->time - t - offset) < std::fabs(best->time - t - offset)))
            best = &*std::prev(it);
        if (best && std::fabs(best->time - t - offset) <= k_pose_time_tolerance_s) {
            nearest[k] = best;
            ++matched;
        }
    }
    if (matched == 0)
        throw_input_error(file.string(), from_video ? "no TUM pose matches any frame's time"
                                                    : "no TUM pose matches any frame (image names must be timestamps)");
    for (size_t k = 0; k < frames.images.size(); ++k) {
        if (!nearest[k])
            throw_input_error(file.string(), "no pose within " + std::to_string(k_pose_time_tolerance_s) + " s of frame " +
                                                 std::to_string(k + 1) + " (" + frames.names[k] + ")");
        Pose p = nearest[k]->pose;
        p.frame = int(k) + 1;
        out.push_back(p);
    }
    return out;
}

}  // namespace lm

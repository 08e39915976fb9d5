// `latentmap frames`: a data set folder from a video (equal time intervals) or an image
// folder (natural order), with optional ground-truth poses. Everything is read and checked
// first, written into a temporary sibling folder, and renamed into place at the end, so bad
// input leaves nothing half-written.
#include <unistd.h>
#include "core/common/version.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/import.h"
#include "core/data/levelling.h"
#include "core/data/poses.h"
#include "render/gl/png.h"
#include "report/cli/commands.h"
#include "report/cli/progress_line.h"

namespace lm::cli {

namespace {

struct FramesFlags {
    std::string video, images, out, from, to, poses, up;
    int count = 0;
    int size = 60;
};

// "--up x,y,z" -> three finite numbers with a direction.
Vec3d parse_up(const std::string& text) {
    Vec3d v{};
    std::stringstream in(text);
    std::string item;
    int n = 0;
    while (std::getline(in, item, ',')) {
        char* end = nullptr;
        const double x = std::strtod(item.c_str(), &end);
        if (n >= 3 || item.empty() || end != item.c_str() + item.size() || !std::isfinite(x))
            throw_input_error("--up \"" + text + "\"",
                              "expected three comma-separated numbers x,y,z");
        v[std::size_t(n++)] = x;
    }
    if (n != 3)
        throw_input_error("--up \"" + text + "\"", "expected three comma-separated numbers x,y,z");
    return v;
}

// Levels the poses (levelling.h): --up in the pose file's axes, else the estimated floor
// normal. Returns dataset.json's "levelling" record, the up in the pose file's axes.
nlohmann::json level(MatchedPoses& matched, const std::string& up_text) {
    const bool seven_scenes = matched.format == "7scenes";
    Levelling l;
    if (!up_text.empty()) {
        const Vec3d file_up = parse_up(up_text);
        if (!given_up(seven_scenes ? from_7scenes_axes(file_up) : file_up, l))
            throw_input_error("--up \"" + up_text + "\"", "expected a direction (not all zero)");
    } else {
        l = estimate_up(matched.poses, matched.camera_up);
    }
    if (l.source != "assumed") level_poses(matched.poses, l.up);
    const Vec3d file_up = seven_scenes ? to_7scenes_axes(l.up) : l.up;
    nlohmann::json record = {{"source", l.source},
                             {"up", {file_up[0], file_up[1], file_up[2]}},
                             {"axes", "the pose file's"},
                             {"tilt_deg", l.tilt_deg}};
    if (!l.note.empty()) record["note"] = l.note;
    if (l.source == "assumed")
        std::fprintf(
            stderr,
            "frames: warning: poses not levelled: %s; give --up x,y,z if the floor is tilted\n",
            l.note.c_str());
    else
        std::printf("frames: levelled the poses (%s up, %.1f deg from the pose file's up axis)\n",
                    l.source.c_str(), l.tilt_deg);
    return record;
}

// The flags' combinations and ranges. throws InputError naming the flag.
void check_flags(const FramesFlags& f) {
    if (f.video.empty() == f.images.empty())
        throw_input_error("frames", "expected exactly one of --video FILE or --images DIR");
    if (f.size < 8 || f.size > 1024)
        throw_input_error("--size", "expected a size from 8 to 1024 pixels");
    if (f.count < 0 || f.count > 100000)
        throw_input_error("--count", "expected a number of frames in 1..100000");
    if (f.video.empty() && (!f.from.empty() || !f.to.empty()))
        throw_input_error("--from/--to", "only apply to --video");
}

// dataset.json's "source": the video (path, times, hash) or the image folder (first and last
// names), and the pose file when there is one.
nlohmann::json source_record(const FramesFlags& f, const ImportedFrames& frames, double from,
                             double to) {
    nlohmann::json source;
    if (!f.video.empty())
        source = {{"kind", "video"},
                  {"path", fs::absolute(f.video).string()},
                  {"from_s", from},
                  {"to_s", to},
                  {"sha256", sha256_file(f.video)}};
    else
        source = {{"kind", "images"},
                  {"folder", fs::absolute(f.images).string()},
                  {"first", frames.names.front()},
                  {"last", frames.names.back()}};
    if (!f.poses.empty()) source["poses"] = fs::absolute(f.poses).string();
    if (frames.skipped > 0) source["skipped_non_colour"] = frames.skipped;
    return source;
}

// The data set folder's files (frames/NNNNNN.png, poses.csv, dataset.json) under `folder`.
void write_data_folder(const fs::path& folder, const ImportedFrames& frames,
                       const std::vector<Pose>& poses, const nlohmann::json& dataset) {
    ProgressLine progress("frames: writing", int(frames.images.size()));
    for (size_t k = 0; k < frames.images.size(); ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "%06d.png", int(k) + 1);
        PngOptions options;
        options.text = {{"Source", frames.names[k]}};
        write_png(folder / "frames" / name, frames.images[k], options);
        progress.step(int(k) + 1);
    }
    if (!poses.empty()) write_poses_csv(folder / "poses.csv", poses);
    write_json_atomic(folder / "dataset.json", dataset);
}

// Swaps the finished folder into place; an old one at `out` is moved aside first, then
// removed. On failure the old one is put back and the temporary removed.
void swap_into_place(const fs::path& temporary, const fs::path& out, const std::string& pid) {
    std::error_code ec;
    const fs::path old = out.parent_path() / ("." + out.filename().string() + ".old." + pid);
    const bool had_old = fs::exists(out, ec);
    if (had_old) {
        fs::rename(out, old, ec);
        if (ec) {
            fs::remove_all(temporary, ec);
            throw_input_error(out.string(), "cannot replace the existing folder");
        }
    }
    fs::rename(temporary, out, ec);
    if (ec) {
        if (had_old) fs::rename(old, out, ec);
        fs::remove_all(temporary, ec);
        throw_input_error(out.string(), "cannot move the finished data set into place");
    }
    if (had_old) fs::remove_all(old, ec);
}

void run_frames(const FramesFlags& f) {
    check_flags(f);
    const bool video = !f.video.empty();
    const double from = f.from.empty() ? 0.0 : parse_clock_time(f.from, "--from");
    const double to = f.to.empty() ? -1.0 : parse_clock_time(f.to, "--to");

    if (!f.up.empty() && f.poses.empty()) throw_input_error("--up", "only applies with --poses");
    ImportedFrames frames =
        video ? import_video(f.video, from, to, f.count > 0 ? f.count : 1000, f.size)
              : import_images(f.images, f.count, f.size);
    if (frames.skipped > 0)
        std::printf("frames: skipped %d depth, mask or other non-colour images in %s\n",
                    frames.skipped, f.images.c_str());
    for (const std::string& warning : frames.warnings)
        std::fprintf(stderr, "frames: warning: %s\n", warning.c_str());
    std::vector<Pose> poses;
    nlohmann::json levelling;
    if (!f.poses.empty()) {
        MatchedPoses matched = import_poses(f.poses, frames, video);
        levelling = level(matched, f.up);
        poses = std::move(matched.poses);
    }

    nlohmann::json dataset = {{"source", source_record(f, frames, from, to)},
                              {"size", f.size},
                              {"count", int(frames.images.size())},
                              {"revision", lm::source_revision()}};
    if (!levelling.is_null()) dataset["levelling"] = levelling;
    const fs::path out = fs::absolute(f.out).lexically_normal();
    const std::string pid = std::to_string(::getpid());
    const fs::path temporary = out.parent_path() / ("." + out.filename().string() + ".tmp." + pid);
    std::error_code ec;
    fs::remove_all(temporary, ec);
    write_data_folder(temporary, frames, poses, dataset);
    swap_into_place(temporary, out, pid);
    std::printf("frames: wrote %d frames (%dx%d)%s to %s\n", int(frames.images.size()), f.size,
                f.size, poses.empty() ? "" : " with poses", out.string().c_str());
}

}  // namespace

void add_frames_command(CLI::App& app) {
    auto flags = std::make_shared<FramesFlags>();
    auto* command = app.add_subcommand(
        "frames", "Make a data set folder from a video or an image folder (and poses)");
    command->add_option("--video", flags->video,
                        "Video file; frames at equal time intervals between --from and --to");
    command->add_option("--images", flags->images,
                        "Folder of PNG/JPEG images, taken in natural order");
    command->add_option("--out", flags->out, "Data set folder to write")->required();
    command->add_option("--from", flags->from,
                        "Start time in the video (37, 0:37, 1:02:03; default 0)");
    command->add_option("--to", flags->to, "End time in the video (default: its end)");
    command->add_option("--count", flags->count,
                        "Number of frames (video: default 1000; images: default all)");
    command->add_option("--size", flags->size, "Frame width and height in pixels")
        ->capture_default_str();
    command->add_option("--poses", flags->poses,
                        "Ground truth: TUM groundtruth.txt, 7-Scenes folder, or poses.csv");
    command->add_option(
        "--up", flags->up,
        "Up direction x,y,z in the pose file's axes (7-Scenes: 0,-1,0); default: the normal of the "
        "plane fitted to the camera positions");
    command->callback([flags] { run_frames(*flags); });
}

}  // namespace lm::cli

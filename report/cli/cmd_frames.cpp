// `latentmap frames`: a data set folder from a video (equal time intervals) or an image
// folder (natural order), with optional ground-truth poses. Everything is read and checked
// first, written into a temporary sibling folder, and renamed into place at the end, so bad
// input leaves nothing half-written.
#include "core/common/version.h"
#include <unistd.h>

#include <cstdio>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/import.h"
#include "core/data/poses.h"
#include "render/gl/png.h"
#include "report/cli/commands.h"
#include "report/cli/progress_line.h"

namespace lm::cli {

namespace {

struct FramesFlags {
    std::string video, images, out, from, to, poses;
    int count = 0;
    int size = 60;
};

void run_frames(const FramesFlags& f) {
    if (f.video.empty() == f.images.empty()) throw_input_error("frames", "expected exactly one of --video FILE or --images DIR");
    if (f.size < 8 || f.size > 1024) throw_input_error("--size", "expected a size from 8 to 1024 pixels");
    if (f.count < 0) throw_input_error("--count", "expected a positive number of frames");
    const bool video = !f.video.empty();
    if (!video && (!f.from.empty() || !f.to.empty())) throw_input_error("--from/--to", "only apply to --video");
    const double from = f.from.empty() ? 0.0 : parse_clock_time(f.from, "--from");
    const double to = f.to.empty() ? -1.0 : parse_clock_time(f.to, "--to");

    ImportedFrames frames = video ? import_video(f.video, from, to, f.count > 0 ? f.count : 1000, f.size)
                                  : import_images(f.images, f.count, f.size);
    std::vector<Pose> poses;
    if (!f.poses.empty()) poses = match_poses(f.poses, frames, video);

    nlohmann::json source;
    if (video)
        source = {{"kind", "video"}, {"path", fs::absolute(f.video).string()}, {"from_s", from},
                  {"to_s", to}, {"sha256", sha256_file(f.video)}};
    else
        source = {{"kind", "images"}, {"folder", fs::absolute(f.images).string()}, {"first", frames.names.front()},
                  {"last", frames.names.back()}};
    if (!f.poses.empty()) source["poses"] = fs::absolute(f.poses).string();

    const fs::path out = fs::absolute(f.out).lexically_normal();
    const fs::path parent = out.parent_path();
    const std::string pid = std::to_string(::getpid());
    const fs::path temporary = parent / ("." + out.filename().string() + ".tmp." + pid);
    std::error_code ec;
    fs::remove_all(temporary, ec);
    ProgressLine progress("frames: writing", int(frames.images.size()));
    for (size_t k = 0; k < frames.images.size(); ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "%06d.png", int(k) + 1);
        PngOptions options;
        options.text = {{"Source", frames.names[k]}};
        write_png(temporary / "frames" / name, frames.images[k], options);
        progress.step(int(k) + 1);
    }
    if (!poses.empty()) write_poses_csv(temporary / "poses.csv", poses);
    write_json_atomic(temporary / "dataset.json",
                      {{"source", source}, {"size", f.size}, {"count", int(frames.images.size())}, {"revision", lm::source_revision()}});
    // Swap the finished folder into place; an old DATA is moved aside first, then removed.
    const fs::path old = parent / ("." + out.filename().string() + ".old." + pid);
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
    std::printf("frames: wrote %d frames (%dx%d)%s to %s\n", int(frames.images.size()), f.size, f.size,
                poses.empty() ? "" : " with poses", out.string().c_str());
}

}  // namespace

void add_frames_command(CLI::App& app) {
    auto flags = std::make_shared<FramesFlags>();
    auto* command = app.add_subcommand("frames", "Make a data set folder from a video or an image folder (and poses)");
    command->add_option("--video", flags->video, "Video file; frames at equal time intervals between --from and --to");
    command->add_option("--images", flags->images, "Folder of PNG/JPEG images, taken in natural order");
    command->add_option("--out", flags->out, "Data set folder to write")->required();
    command->add_option("--from", flags->from, "Start time in the video (37, 0:37, 1:02:03; default 0)");
    command->add_option("--to", flags->to, "End time in the video (default: its end)");
    command->add_option("--count", flags->count, "Number of frames (video: default 1000; images: default all)");
    command->add_option("--size", flags->size, "Frame width and height in pixels")->capture_default_str();
    command->add_option("--poses", flags->poses, "Ground truth: TUM groundtruth.txt, 7-Scenes folder, or poses.csv");
    command->callback([flags] { run_frames(*flags); });
}

}  // namespace lm::cli

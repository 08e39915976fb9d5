// `latentmap house`: renders the built-in house tour into a data set folder
// (frames/000001.png ..., poses.csv, floorplan.json, dataset.json; novel/ with --novel N).
#include <cstdio>
#include <regex>
#include "core/common/version.h"

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/floorplan.h"
#include "core/data/poses.h"
#include "render/gl/png.h"
#include "render/scene/house_plan.h"
#include "render/scene/house_renderer.h"
#include "render/scene/tour.h"
#include "report/cli/commands.h"
#include "report/cli/progress_line.h"

namespace lm::cli {

namespace {

struct HouseFlags {
    std::string out;
    std::string plan;
    int frames = 1000;
    int size = 60;
    std::uint64_t seed = 1;
    int novel = 0;
};

std::string frame_name(int number) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%06d.png", number);
    return buffer;
}

// Frames from an earlier run with more frames would otherwise linger in the folder.
void remove_numbered_frames(const fs::path& folder) {
    static const std::regex numbered(R"(\d{6}\.png)");
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) return;
    for (const auto& entry : fs::directory_iterator(folder, ec))
        if (std::regex_match(entry.path().filename().string(), numbered))
            fs::remove(entry.path(), ec);
}

void render_set(HouseRenderer& renderer, const std::vector<Pose>& poses, const fs::path& folder,
                const std::string& source, const std::string& what) {
    remove_numbered_frames(folder / "frames");
    ProgressLine progress(what, int(poses.size()));
    for (size_t i = 0; i < poses.size(); ++i) {
        PngOptions options;
        options.text = {
            {"Source", source}, {"Frame", std::to_string(poses[i].frame)}, {"Room", poses[i].room}};
        write_png(folder / "frames" / frame_name(poses[i].frame), renderer.render(poses[i]),
                  options);
        progress.step(int(i) + 1);
    }
    write_poses_csv(folder / "poses.csv", poses);
}

void run_house(const HouseFlags& f) {
    if (f.frames < 2 || f.frames > 100000)
        throw_input_error("--frames", "expected a count from 2 to 100000");
    if (f.size < 8 || f.size > 1024)
        throw_input_error("--size", "expected a size from 8 to 1024 pixels");
    if (f.novel < 0 || f.novel > 100000)
        throw_input_error("--novel", "expected a count from 0 to 100000");
    const fs::path plan_path = f.plan.empty() ? default_house_plan_path() : fs::path(f.plan);
    const HousePlan plan = load_house_plan(plan_path);
    const fs::path out(f.out);
    const std::vector<Pose> poses = tour_poses(plan, f.frames, f.seed);
    const std::string source = "house " + plan.name + " seed " + std::to_string(f.seed);

    HouseRenderer renderer(plan, f.size);
    render_set(renderer, poses, out, source, "house: frames");
    write_floorplan(out / "floorplan.json", plan.floorplan());
    nlohmann::json provenance = {{"source",
                                  {{"kind", "house"},
                                   {"plan", plan_path.string()},
                                   {"plan_name", plan.name},
                                   {"plan_sha256", sha256_file(plan_path)},
                                   {"seed", f.seed}}},
                                 {"size", f.size},
                                 {"count", f.frames},
                                 {"novel", f.novel},
                                 {"revision", lm::source_revision()}};
    if (f.novel > 0) {
        const std::vector<Pose> novel = novel_poses(plan, poses, f.novel, f.seed);
        render_set(renderer, novel, out / "novel", source + " novel", "house: novel views");
        write_json_atomic(out / "novel" / "dataset.json", {{"source", provenance["source"]},
                                                           {"size", f.size},
                                                           {"count", f.novel},
                                                           {"kind", "novel views off the tour"}});
    }
    write_json_atomic(out / "dataset.json", provenance);
    std::printf("house: wrote %d frames (%dx%d) and %d novel views to %s\n", f.frames, f.size,
                f.size, f.novel, out.string().c_str());
}

}  // namespace

void add_house_command(CLI::App& app) {
    auto flags = std::make_shared<HouseFlags>();
    auto* command =
        app.add_subcommand("house", "Render the built-in 3-D house tour into a data set folder");
    command
        ->add_option("--out", flags->out,
                     "Data set folder to write (frames/, poses.csv, floorplan.json, dataset.json)")
        ->required();
    command->add_option("--frames", flags->frames, "Number of tour frames")->capture_default_str();
    command->add_option("--size", flags->size, "Frame width and height in pixels")
        ->capture_default_str();
    command->add_option("--seed", flags->seed, "Seed of the hand-held camera motion")
        ->capture_default_str();
    command
        ->add_option("--novel", flags->novel,
                     "Also render N views from random free poses off the tour (novel/)")
        ->capture_default_str();
    command->add_option("--plan", flags->plan,
                        "House plan JSON (default: assets/houses/default.json)");
    command->callback([flags] { run_house(*flags); });
}

}  // namespace lm::cli

// `latentmap bench render`: frames per second of the default 1000-frame tour at 60x60
// (rendering and downsampling only; PNG writing excluded).
#include <chrono>
#include <cstdio>

#include "render/scene/house_plan.h"
#include "render/scene/house_renderer.h"
#include "render/scene/tour.h"
#include "report/cli/commands.h"

namespace lm::cli {

nlohmann::json bench_render_scene(bool json) {
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    const HousePlan plan = load_house_plan(default_house_plan_path());
    const auto poses = tour_poses(plan, 1000, 1);
    HouseRenderer renderer(plan, 60);
    const auto ready = clock::now();
    std::uint64_t checksum = 0;
    for (const Pose& p : poses) {
        const Image8 image = renderer.render(p);
        checksum += image.data[image.data.size() / 2];
    }
    const auto end = clock::now();
    const double seconds = std::chrono::duration<double>(end - ready).count();
    const double setup = std::chrono::duration<double>(ready - start).count();
    nlohmann::json result = {{"frames", 1000},         {"size", 60},
                             {"supersample", 4},       {"seconds", seconds},
                             {"setup_seconds", setup}, {"frames_per_s", 1000 / seconds},
                             {"checksum", checksum}};
    if (!json)
        std::printf(
            "render scene: 1000 frames 60x60 (4x supersampled) in %.2f s = %.1f frames/s (setup "
            "%.2f s)\n",
            seconds, 1000 / seconds, setup);
    return result;
}

}  // namespace lm::cli

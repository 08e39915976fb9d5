// Loads a run folder for the navigation commands (plan, benchmark): RUN/model.lmv, the data
// set named by RUN/config.json's "data", the encoder means of every frame, and a NavSession
// whose graphs are cached in RUN/. throws InputError naming the missing or bad file.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/nav/session.h"

namespace lm::cli {

struct NavRun;  // owns the model and data set behind the session
std::shared_ptr<NavRun> load_nav_run(const std::filesystem::path& run);
NavSession& session_of(NavRun& run);

// The first `count` views of the run's DATA/novel/ (rendered by `latentmap house --novel N`),
// with their poses and the run's encoder means of them. throws InputError naming the folder
// when it is missing, has fewer views or no poses.
struct NovelViews {
    MatrixRf images, latents;
    std::vector<Pose> poses;
};
NovelViews load_novel_views(NavRun& run, int count);

// The planner options of plan and benchmark within their documented bounds (docs/bad-input.md):
// --points 2..10000, --sweeps 0..100000, --k 1..1000, --samples 0..1000, --window 0..1000.
// throws InputError naming the option.
void check_planner_bounds(int points, int sweeps, int k, int samples, int window);

// "1,2,5" -> rows {0,1,4}; throws InputError naming `option` on a bad or out-of-range number.
std::vector<int> parse_frame_list(const std::string& option, const std::string& text, int count);
std::vector<std::string> parse_name_list(const std::string& text);

// A JSON number times `scale`, printed with a printf format ("%.2f m"), or "-" when it is null.
std::string number_or_dash(const nlohmann::json& value, const char* format, double scale = 1.0);

}  // namespace lm::cli

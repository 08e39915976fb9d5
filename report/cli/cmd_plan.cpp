// `latentmap plan --run RUN --from I --to J | --case caseN [--method M] [--points 50]
// [--ideal LIST] [--similarity S]`: one plan, written to RUN/plans/<from>-<to>-<label>.json
// (RunFolder::plan_file, docs/design.md), with a one-screen summary on stdout.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/run_folder.h"
#include "report/cli/commands.h"
#include "report/cli/nav_run.h"

namespace lm::cli {

namespace {

struct PlanFlags {
    std::string run, case_name, method = "gd-length", ideal, similarity = "euclidean";
    long long from = 0, to = 0;
    bool has_from = false, has_to = false;  // given (--from 0 is out of range, not missing)
    int points = 50, sweeps = 50, k = 10, samples = 1, window = ShortcutOptions{}.window;
    double step = 0.5, tolerance = 1e-5;
    bool jvp = false;
    unsigned long long seed = 1;
};

// "12 12 12 13 40 41 42 43 9" -> "12x3 13 40-43 9": a route on one line; runs of three or
// more consecutive frames (either way along the tour) shown by their ends.
std::string compact_route(const nlohmann::json& route) {
    std::vector<std::pair<int, int>> items;  // (frame, repeats)
    for (size_t i = 0; i < route.size();) {
        size_t j = i;
        while (j < route.size() && route[j] == route[i]) ++j;
        items.push_back({route[i].get<int>(), int(j - i)});
        i = j;
    }
    std::ostringstream out;
    for (size_t i = 0; i < items.size();) {
        size_t j = i + 1;
        const int direction = j < items.size() ? items[j].first - items[i].first : 0;
        if (direction == 1 || direction == -1)
            while (j < items.size() && items[j].first - items[j - 1].first == direction &&
                   items[j - 1].second == 1 && items[j].second == 1)
                ++j;
        out << (i ? " " : "");
        if (j - i >= 3 && items[i].second == 1) {
            out << items[i].first << "-" << items[j - 1].first;
        } else {
            j = i + 1;
            out << items[i].first;
            if (items[i].second > 1) out << "x" << items[i].second;
        }
        i = j;
    }
    return out.str();
}

void run_plan(const PlanFlags& flags) {
    check_planner_name(flags.method);
    const Similarity similarity = parse_similarity(flags.similarity);
    if (flags.case_name.empty() && !(flags.has_from && flags.has_to))
        throw_input_error("plan", "expected --from and --to, or --case case1|case2|case3");
    long long from = flags.from, to = flags.to;
    if (!flags.case_name.empty())
        thesis_case(flags.case_name);  // unknown name fails before loading
    check_planner_bounds(flags.points, flags.sweeps, flags.k, flags.samples, flags.window);

    auto run = load_nav_run(flags.run);
    NavSession& session = session_of(*run);
    if (!flags.case_name.empty())
        std::tie(from, to) = thesis_case(flags.case_name, session.count());
    const int a = frame_row(flags.case_name.empty() ? "--from" : "--case", from, session.count());
    const int b = frame_row(flags.case_name.empty() ? "--to" : "--case", to, session.count());
    PlanSettings settings;
    settings.planner.points = flags.points;
    settings.planner.sweeps = flags.sweeps;
    settings.planner.step = flags.step;
    settings.planner.tolerance = flags.tolerance;
    settings.planner.graph.k = flags.k;
    settings.planner.graph.samples = flags.samples;
    settings.planner.graph.jvp = flags.jvp;
    settings.planner.graph.shortcuts.window = flags.window;
    settings.similarity = similarity;
    settings.seed = flags.seed;
    if (!flags.case_name.empty()) settings.case_name = flags.case_name;
    if (!flags.ideal.empty())
        settings.ideal = parse_frame_list("--ideal", flags.ideal, session.count());
    if (is_graph_planner(flags.method)) {
        session.graph(graph_options_for(flags.method, settings.planner.graph),
                      [](const std::string& line) { std::cerr << line << std::endl; });
    }
    const nlohmann::json plan = session.plan(a, b, flags.method, settings);
    const auto file =
        RunFolder{flags.run}.plan_file(from, to, plan_label(flags.method, flags.similarity));
    write_plan(file, plan);

    const auto& m = plan["metrics"];
    std::printf("plan %lld -> %lld  method %s  points %d  similarity %s%s\n", from, to,
                flags.method.c_str(), flags.points, flags.similarity.c_str(),
                flags.case_name.empty() ? "" : ("  (" + flags.case_name + ")").c_str());
    const auto& lengths = plan["history"]["length"];
    if (!lengths.empty())
        std::printf("  sweeps %d  decoded length %.3f -> %.3f\n", plan["sweeps"].get<int>(),
                    lengths.front().get<double>(), lengths.back().get<double>());
    std::printf("  route        %s\n", compact_route(plan["route"]).c_str());
    if (!plan["graph_route"].is_null())
        std::printf("  decoded      %s\n", compact_route(plan["decoded_route"]).c_str());
    std::printf("  ideal (%s)  %s\n", plan["ideal_source"].get<std::string>().c_str(),
                compact_route(plan["ideal_route"]).c_str());
    std::printf("  distinct frames %d (%d at the ideal's density) / %d (%.2f)  rooms %s\n",
                m["distinct_frames"].get<int>(), m["distinct_sampled"].get<int>(),
                m["distinct_ideal"].get<int>(), m["distinct_ratio"].get<double>(),
                m["rooms"].empty() ? "-" : std::to_string(m["rooms"].size()).c_str());
    if (plan["graph"].is_object())
        std::printf("  graph: %s edges, %s non-tour (shortcut precision %s)\n",
                    number_or_dash(plan["graph"]["edges"], "%.0f").c_str(),
                    number_or_dash(plan["graph"]["shortcuts"], "%.0f").c_str(),
                    number_or_dash(plan["graph"]["shortcut_precision"], "%.1f%%", 100.0).c_str());
    if (!m["followable"].is_null()) {
        std::printf(
            "  max step %s m, %s deg  length %s m / ideal %s m (ratio %s)  followable: %s\n",
            number_or_dash(m["max_step_m"], "%.2f").c_str(),
            number_or_dash(m["max_heading_deg"], "%.0f").c_str(),
            number_or_dash(m["length_m"], "%.2f").c_str(),
            number_or_dash(m["ideal_length_m"], "%.2f").c_str(),
            number_or_dash(m["length_ratio"], "%.2f").c_str(),
            m["followable"].get<bool>() ? "yes" : "no");
        std::printf("  success %s  SPL %s (shortest walk %s m; the tour walks %s m)\n",
                    m["followable"].get<bool>() ? "1" : "0",
                    number_or_dash(m["spl"], "%.3f").c_str(),
                    number_or_dash(m["shortest_m"], "%.2f").c_str(),
                    number_or_dash(m["tour_m"], "%.2f").c_str());
    } else
        std::printf("  no poses: step lengths and followability not measured\n");
    std::printf("  %.3f s  -> %s\n", plan["seconds"].get<double>(), file.string().c_str());
}

}  // namespace

void add_plan_command(CLI::App& app) {
    auto flags = std::make_shared<PlanFlags>();
    auto* command = app.add_subcommand("plan", "Plan a route between two frames on the latent map");
    command->add_option("--run", flags->run, "Run folder (with model.lmv and config.json)")
        ->required();
    auto* from_option = command->add_option("--from", flags->from, "Start frame number (1-based)");
    auto* to_option = command->add_option("--to", flags->to, "Destination frame number (1-based)");
    command->add_option(
        "--case", flags->case_name,
        "Thesis pair: case1 (1->300), case2 (300->650), case3 (300->750) of the 1000-frame tour; "
        "with N frames each frame f becomes 1 + round((f-1)(N-1)/999), e.g. 300->73 at N=240");
    command
        ->add_option(
            "--method", flags->method,
            "straight | gd-length | gd-energy | graph | graph-tour | graph-verified | tour")
        ->capture_default_str();
    command->add_option("--points", flags->points, "Points on the path")->capture_default_str();
    command->add_option("--ideal", flags->ideal,
                        "Ideal route as frame numbers, e.g. 1,2,5 (default: pose graph)");
    command
        ->add_option("--similarity", flags->similarity,
                     "euclidean | ssim | latent | feature (a vae-gan run's discriminator features, "
                     "else the encoder's)")
        ->capture_default_str();
    command->add_option("--sweeps", flags->sweeps, "Descent sweeps")->capture_default_str();
    command->add_option("--step", flags->step, "First trial step, fraction of the latent spacing")
        ->capture_default_str();
    command
        ->add_option("--tolerance", flags->tolerance,
                     "Stop when a sweep gains less than this fraction")
        ->capture_default_str();
    command->add_option("--k", flags->k, "Graph neighbours per frame")->capture_default_str();
    command->add_option("--samples", flags->samples, "Interior samples per graph edge")
        ->capture_default_str();
    command
        ->add_option("--window", flags->window,
                     "graph-verified: a shortcut must match over frames i-W..i+W")
        ->capture_default_str();
    command->add_flag("--jvp", flags->jvp,
                      "Weight graph edges by |J(z_mid) dz| instead of sampled length");
    command->add_option("--seed", flags->seed, "Seed of the distance-difference random frames")
        ->capture_default_str();
    command->callback([flags, from_option, to_option] {
        flags->has_from = from_option->count() > 0;
        flags->has_to = to_option->count() > 0;
        run_plan(*flags);
    });
}

}  // namespace lm::cli

// `latentmap benchmark --run RUN [--pairs 200] [--seed S] [--methods LIST] [--novel N]
// [--similarity S[,S...]] [--localise latent|euclidean|appearance] [--window W]`: every planner on
// the same random start/goal pairs, and with --novel on pairs of novel views; RUN/benchmark.json
// and a table on stdout.
#include <cstdio>
#include <iostream>
#include <optional>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/run_folder.h"
#include "core/nav/evaluate.h"
#include "report/cli/commands.h"
#include "report/cli/nav_run.h"

namespace lm::cli {

namespace {

struct BenchmarkFlags {
    std::string run, methods, similarity = "euclidean";
    int pairs = 200, points = 50, sweeps = 50, k = 10, samples = 1,
        window = ShortcutOptions{}.window, novel = 0;
    std::string localise = "latent";
    unsigned long long seed = 1;
};

void print_novel(const nlohmann::json& result) {
    const nlohmann::json& novel = result["novel"];
    std::printf("novel views: %d, %d with a tour frame within %s; localised (%s): %d (%s)\n",
                novel["views"].get<int>(), novel["localisable"].get<int>(),
                limits_text(1, true).c_str(), novel["localise"].get<std::string>().c_str(),
                novel["localised"].get<int>(),
                number_or_dash(novel["localisation_rate"], "%.1f%%", 100.0).c_str());
    std::printf("localised by");
    for (const auto& [name, l] : novel["localisers"].items())
        std::printf(" %s %d (%s, %d near misses)", name.c_str(), l["localised"].get<int>(),
                    number_or_dash(l["rate"], "%.1f%%", 100.0).c_str(), l.value("near_misses", 0));
    std::printf("\n(a near miss: the node found is within %s of the view)\n",
                limits_text(2, true).c_str());
    if (novel.contains("inside_half_limits"))
        std::printf("of the %d views with a tour frame within %s: localised %s\n",
                    novel["inside_half_limits"].get<int>(), limits_text(0.5, true).c_str(),
                    number_or_dash(novel["localisation_rate_inside"], "%.1f%%", 100.0).c_str());
    if (novel.contains("by_limit_share")) {
        std::printf("by the share of the limits the nearest tour frame uses:");
        double from = 0;
        const char* separator = " ";
        for (const auto& band : novel["by_limit_share"]) {
            const double to = band["up_to"].get<double>();
            std::printf("%s%.2f-%.2f %d of %d", separator, from, to, band["localised"].get<int>(),
                        band["views"].get<int>());
            from = to;
            separator = ", ";
        }
        std::printf("\n");
    }
    std::printf(
        "%-19s %8s %6s   (%d random pairs of localisable views, %d with a followable walk; view -> "
        "route -> view)\n",
        "planner", "success", "SPL", novel["pairs"].get<int>(), novel["feasible_pairs"].get<int>());
    for (const auto& p : novel["planners"])
        std::printf("%-19s %8s %6s\n", benchmark_entry_name(result, p).c_str(),
                    number_or_dash(p["success"], "%.1f%%", 100.0).c_str(),
                    number_or_dash(p["spl"], "%.3f").c_str());
}

void run_benchmark(const BenchmarkFlags& flags) {
    std::vector<std::string> methods =
        flags.methods.empty() ? planner_names() : parse_name_list(flags.methods);
    if (methods.empty())
        throw_input_error("--methods", "expected planner names separated by commas");
    for (const auto& m : methods) check_planner_name(m);
    const std::vector<Similarity> similarities = parse_similarities(flags.similarity);
    const Localiser localise = parse_localiser(flags.localise);
    if (flags.novel < 0 || flags.novel == 1 || flags.novel > 100000)
        throw_input_error("--novel",
                          "expected 0 or 2..100000 views, got " + std::to_string(flags.novel));
    if (flags.pairs < 1 || flags.pairs > 100000)
        throw_input_error("--pairs",
                          "expected 1..100000 pairs, got " + std::to_string(flags.pairs));
    check_planner_bounds(flags.points, flags.sweeps, flags.k, flags.samples, flags.window);
    auto run = load_nav_run(flags.run);
    NavSession& session = session_of(*run);
    PlanSettings settings;
    settings.planner.points = flags.points;
    settings.planner.sweeps = flags.sweeps;
    settings.planner.graph.k = flags.k;
    settings.planner.graph.samples = flags.samples;
    settings.planner.graph.shortcuts.window = flags.window;
    settings.similarity = similarities.front();
    settings.more_similarities.assign(similarities.begin() + 1, similarities.end());
    // Novel views are checked before the benchmark's work, so bad ones fail at once.
    std::optional<NovelViews> views;
    if (flags.novel > 0) {
        if (session.data().poses.empty())
            throw_input_error("--novel", "the run's data set has no poses to score on");
        views = load_novel_views(*run, flags.novel);
    }
    nlohmann::json result =
        session.benchmark(flags.pairs, flags.seed, methods, settings,
                          [](const std::string& line) { std::cerr << line << std::endl; });
    if (views)
        result["novel"] =
            session.novel_benchmark(views->images, views->latents, views->poses, localise,
                                    flags.pairs, flags.seed, methods, settings);
    const RunFolder folder{flags.run};
    const auto file = folder.benchmark_file();
    write_benchmark(folder, result);
    std::printf(
        "benchmark: %d random pairs, seed %llu, %d points, %s matching (ideal from poses: %d "
        "pairs)\n",
        flags.pairs, flags.seed, flags.points, flags.similarity.c_str(),
        result["ideal_from_poses"].get<int>());
    std::printf("%-19s %8s %6s %14s %10s %9s %9s %9s %10s\n", "planner", "success", "SPL",
                "SPL shortcut", "precision", "distinct", "max step", "length", "ms/plan");
    for (const auto& p : result["planners"]) {
        const double ms = p["ms_per_plan"].get<double>();
        const nlohmann::json& graph = p["graph"];
        const nlohmann::json precision =
            graph.is_object() ? graph["shortcut_precision"] : nlohmann::json(nullptr);
        // A graph query takes a tenth of a millisecond: three decimals, so it does not read 0.0.
        std::printf(ms < 1 ? "%-19s %8s %6s %14s %10s %9s %9s %9s %10.3f\n"
                           : "%-19s %8s %6s %14s %10s %9s %9s %9s %10.1f\n",
                    benchmark_entry_name(result, p).c_str(),
                    number_or_dash(p["followable_rate"], "%.1f%%", 100.0).c_str(),
                    number_or_dash(p["spl"], "%.3f").c_str(),
                    number_or_dash(p["spl_shortcut"], "%.3f").c_str(),
                    number_or_dash(precision, "%.1f%%", 100.0).c_str(),
                    number_or_dash(p["median_distinct_ratio"], "%.2f").c_str(),
                    number_or_dash(p["median_max_step_m"], "%.2f m").c_str(),
                    number_or_dash(p["median_length_ratio"], "%.2f").c_str(), ms);
    }
    std::printf(
        "(success = every step within %s; SPL = success x shortest walk / max(walked, shortest), "
        "mean over pairs;\n SPL shortcut: the %s pairs whose tour walk is >= 1.3 x the shortest; "
        "precision: non-tour graph edges joining places within both limits; medians of the "
        "rest)\n",
        limits_text(1, true).c_str(), number_or_dash(result["shortcut_pairs"], "%.0f").c_str());
    if (result.contains("novel")) print_novel(result);
    std::printf("-> %s\n", file.string().c_str());
}

}  // namespace

void add_benchmark_command(CLI::App& app) {
    auto flags = std::make_shared<BenchmarkFlags>();
    auto* command = app.add_subcommand(
        "benchmark", "Every planner on random start/goal pairs, scored on ground truth");
    command->add_option("--run", flags->run, "Run folder")->required();
    command->add_option("--pairs", flags->pairs, "Random start/goal pairs")->capture_default_str();
    command->add_option("--seed", flags->seed, "Seed of the pairs")->capture_default_str();
    command->add_option("--methods", flags->methods, "Planners, comma separated (default: all)");
    command->add_option("--points", flags->points, "Points on each path")->capture_default_str();
    command
        ->add_option("--similarity", flags->similarity,
                     "euclidean | ssim | latent | feature (a vae-gan run's discriminator features, "
                     "else the encoder's), or several separated by commas: the decoded planners "
                     "are scored under each, on the same plans (listed as PLANNER@SIMILARITY)")
        ->capture_default_str();
    command->add_option("--sweeps", flags->sweeps, "Descent sweeps")->capture_default_str();
    command->add_option("--k", flags->k, "Graph neighbours per frame")->capture_default_str();
    command->add_option("--samples", flags->samples, "Interior samples per graph edge")
        ->capture_default_str();
    command
        ->add_option(
            "--novel", flags->novel,
            "Also plan between N novel views (DATA/novel/, from `latentmap house --novel N`)")
        ->capture_default_str();
    command
        ->add_option(
            "--localise", flags->localise,
            "How novel views find their node: latent (encoder means) | euclidean (pixels) | "
            "appearance (thumbnails, shift-tolerant); every one is scored")
        ->capture_default_str();
    command
        ->add_option("--window", flags->window,
                     "graph-verified: a shortcut must match over frames i-W..i+W")
        ->capture_default_str();
    command->callback([flags] { run_benchmark(*flags); });
}

}  // namespace lm::cli

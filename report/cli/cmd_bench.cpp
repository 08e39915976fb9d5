// `latentmap bench train|plan|render [--json]`: heavy checks, run by hand or in CI as a
// separate step, never as timed tests.
#include <iostream>

#include "core/model/vaegan.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_bench_command(CLI::App& app) {
    auto* bench = app.add_subcommand("bench", "Benchmarks: train, plan or render throughput");
    bench->require_subcommand(1);
    struct Flags {
        bool json = false;
    };
    auto flags = std::make_shared<Flags>();
    auto add = [&](const char* name, const char* help, auto run) {
        auto* sub = bench->add_subcommand(name, help);
        sub->add_flag("--json", flags->json, "Print one JSON object instead of a table");
        sub->callback([flags, run] {
            nlohmann::json result = run(flags->json);
            if (flags->json) std::cout << result.dump() << std::endl;
        });
    };
    auto loss = std::make_shared<std::string>("bce");
    add("train", "Train the thesis network on synthetic frames; images/s, GFLOP/s, per-layer times",
        [loss](bool json) {
            validate_loss_name(*loss);
            return bench_train(json, *loss);
        });
    bench->get_subcommand("train")
        ->add_option("--loss", *loss,
                     "vae-gan: also time thesis and vae-gan epochs side by side (bce: the thesis "
                     "alone)")
        ->capture_default_str();
    add("plan", "Planner, graph and matching timings on the thesis network",
        [](bool json) { return bench_plan(json); });
    add("render", "House tour frames/s and figure timings", [](bool json) {
        nlohmann::json result = bench_render_scene(json);
        result["figures"] = bench_render_figures(json);
        return result;
    });
}

}  // namespace lm::cli

// `latentmap figures --run RUN [--format png|svg|both]`: every catalogue figure the run's files
// allow, into RUN/figures/ as PNG and/or SVG drawn from the same figure data. Figures whose
// inputs are absent are listed as skipped with the reason; damaged inputs exit 2.
#include <chrono>
#include <cstdio>
#include "core/common/version.h"

#include "core/common/error.h"
#include "report/cli/commands.h"
#include "report/figures_run.h"

namespace lm::cli {

void add_figures_command(CLI::App& app) {
    auto* command =
        app.add_subcommand("figures", "Render every figure a run's data allows into RUN/figures/");
    auto run = std::make_shared<std::string>();
    auto format = std::make_shared<std::string>("png");
    command->add_option("--run", *run, "Run folder (from `latentmap train`)")->required();
    command
        ->add_option("--format", *format,
                     "png (default), svg, or both: SVG figures carry text as <text>, lines as "
                     "paths and image tiles "
                     "as embedded PNG; a figure's file in a format not asked for is removed")
        ->check(CLI::IsMember({"png", "svg", "both"}));
    command->callback([run, format] {
        const auto start = std::chrono::steady_clock::now();
        const std::filesystem::path dir = *run;
        if (!std::filesystem::is_directory(dir))
            throw_input_error(dir.string(), "expected a run folder");
        auto loaded = load_figures_run(dir);
        for (const auto& note : loaded->notes) std::printf("note: %s\n", note.c_str());
        const PngText text = {{"revision", lm::source_revision()}};
        const FigureFormats formats{*format != "svg", *format != "png"};
        const auto outcomes =
            render_run_figures(loaded->inputs, RunFolder{dir}.figures_dir(), text, formats);
        int written = 0, skipped = 0;
        for (const auto& o : outcomes) {
            if (o.written) {
                ++written;
                const std::string stem = o.name.substr(0, o.name.size() - 4);
                const std::string files = formats.png && formats.svg ? stem + ".png, .svg"
                                          : formats.png              ? o.name
                                                                     : stem + ".svg";
                std::printf("wrote   figures/%s (%.2f s)\n", files.c_str(), o.seconds);
            } else {
                ++skipped;
                std::printf("skipped %s: %s\n", o.name.c_str(), o.reason.c_str());
            }
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("%d figures written to %s, %d skipped, %.2f s\n", written,
                    RunFolder{dir}.figures_dir().string().c_str(), skipped, seconds);
    });
}

}  // namespace lm::cli

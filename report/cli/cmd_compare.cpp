// `latentmap compare RUN_A RUN_B [RUN_C …] --out DIR [--all]`: runs side by side (report/compare.h).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "report/cli/commands.h"
#include "report/compare.h"

namespace lm::cli {

void add_compare_command(CLI::App& app) {
    struct Options {
        std::vector<std::string> runs;
        std::string out;
        bool all = false;
    };
    auto options = std::make_shared<Options>();
    auto* command = app.add_subcommand(
        "compare",
        "Compare run folders: DIR/index.html and DIR/summary.md with differing parameters, metric deltas against the "
        "first run, figures side by side and difference images (DIR/diff/, amplified x8).");
    command->add_option("runs", options->runs, "Run folders (the first is the reference)")->required()->expected(2, -1);
    command->add_option("--out", options->out, "Output folder")->required();
    command->add_flag("--all", options->all, "Show every parameter, not only those that differ");
    command->callback([options] {
        std::vector<std::filesystem::path> runs(options->runs.begin(), options->runs.end());
        CompareOptions compare_options;
        compare_options.all_parameters = options->all;
        const CompareResult result = write_comparison(runs, options->out, compare_options);
        for (const auto& warning : result.warnings) std::printf("warning: %s\n", warning.c_str());
        std::printf("differing parameters: %zu; difference images: %zu\n", result.differing_parameters.size(),
                    result.difference_images.size());
        std::printf("summary: %s\n%s\n", result.summary.c_str(), result.index.c_str());
    });
}

}  // namespace lm::cli

// `latentmap report --run RUN [--single-file]`: the HTML report of a run (report/report.h).
#include <cstdio>
#include <memory>
#include <string>

#include "report/cli/commands.h"
#include "report/cli/step_summary.h"
#include "report/report.h"

namespace lm::cli {

void add_report_command(CLI::App& app) {
    struct Options {
        std::string run;
        bool single_file = false;
    };
    auto options = std::make_shared<Options>();
    auto* command = app.add_subcommand("report",
                                       "Write RUN/report/index.html (images copied to "
                                       "RUN/report/img/), RUN/summary.md and RUN/manifest.json. "
                                       "Fails (exit 2) when a figure the report needs is missing "
                                       "from RUN/figures. With GITHUB_STEP_SUMMARY set, "
                                       "RUN/summary.md is appended to that file.");
    command->add_option("--run", options->run, "Run folder")->required();
    command->add_flag(
        "--single-file", options->single_file,
        "Also write RUN/report/report-single.html with every image embedded as a data URI");
    command->callback([options] {
        ReportOptions report_options;
        report_options.single_file = options->single_file;
        const ReportResult result = write_report(options->run, report_options);
        for (const auto& note : result.notes) std::printf("note: %s\n", note.c_str());
        std::printf("report: %zu figures\n", result.figures.size());
        std::printf("summary: %s\nmanifest: %s\n", result.summary.c_str(), result.manifest.c_str());
        if (!result.single_file.empty())
            std::printf("single file: %s\n", result.single_file.c_str());
        append_step_summary(result.summary);
        std::printf("%s\n", result.index.c_str());
    });
}

}  // namespace lm::cli

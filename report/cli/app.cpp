#include "report/cli/app.h"
#include "core/common/version.h"

#include <algorithm>
#include <cstdio>
#include <exception>

#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

std::unique_ptr<CLI::App> make_app() {
    auto app = std::make_unique<CLI::App>(
        "latentmap: learned maps of a camera tour, routes planned on them, and reports",
        "latentmap");
    app->require_subcommand(1);
    app->set_version_flag("--version",
                          std::string(lm::program_version()) + " (" + lm::source_revision() + ")");
    add_house_command(*app);
    add_frames_command(*app);
    add_train_command(*app);
    add_encode_command(*app);
    add_decode_command(*app);
    add_plan_command(*app);
    add_benchmark_command(*app);
    add_figures_command(*app);
    add_report_command(*app);
    add_compare_command(*app);
    add_ablation_command(*app);
    add_demo_command(*app);
    add_bench_command(*app);
    return app;
}

int run_command_line(const std::vector<std::string>& arguments) {
    auto app = make_app();
    // CLI11 consumes a vector from the back.
    std::vector<std::string> reversed(arguments.rbegin(), arguments.rend());
    try {
        app->parse(reversed);
    } catch (const CLI::ParseError& e) {
        const int code = app->exit(e);  // prints help/version or the usage error
        return code == 0 ? 0 : 2;
    } catch (const ExitCode& e) {
        return e.code;
    } catch (const lm::InputError& e) {
        std::fprintf(stderr, "latentmap: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "latentmap: internal error: %s\n", e.what());
        return 1;
    }
    return 0;
}

}  // namespace lm::cli

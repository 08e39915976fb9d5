// latentmap: learn a map of an indoor environment from a camera tour, plan routes on it,
// and render the study into figures and an HTML report. See README.md.
#include <cstdio>
#include <exception>

#include "core/common/error.h"
#include "report/cli/commands.h"

int main(int argc, char** argv) {
    CLI::App app{"latentmap: learned maps of a camera tour, routes planned on them, and reports"};
    app.require_subcommand(1);
    app.set_version_flag("--version", LATENTMAP_VERSION " (" LATENTMAP_REVISION ")");
    lm::cli::add_house_command(app);
    lm::cli::add_frames_command(app);
    lm::cli::add_train_command(app);
    lm::cli::add_encode_command(app);
    lm::cli::add_decode_command(app);
    lm::cli::add_plan_command(app);
    lm::cli::add_benchmark_command(app);
    lm::cli::add_figures_command(app);
    lm::cli::add_report_command(app);
    lm::cli::add_compare_command(app);
    lm::cli::add_demo_command(app);
    lm::cli::add_bench_command(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // Help and version exit 0; every other usage error exits 2.
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    } catch (const lm::InputError& e) {
        std::fprintf(stderr, "latentmap: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "latentmap: internal error: %s\n", e.what());
        return 1;
    }
    return 0;
}

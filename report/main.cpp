// latentmap: learn a map of an indoor environment from a camera tour, plan routes on it,
// and render the study into figures and an HTML report. See README.md.
#include "report/cli/app.h"

int main(int argc, char** argv) {
    std::vector<std::string> arguments(argv + 1, argv + argc);
    return lm::cli::run_command_line(arguments);
}

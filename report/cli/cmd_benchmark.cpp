// Placeholder: registers `latentmap benchmark` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_benchmark_command(CLI::App& app) {
    auto* command = app.add_subcommand("benchmark", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("benchmark: not implemented yet"); });
}

}  // namespace lm::cli

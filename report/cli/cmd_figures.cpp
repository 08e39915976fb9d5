// Placeholder: registers `latentmap figures` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_figures_command(CLI::App& app) {
    auto* command = app.add_subcommand("figures", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("figures: not implemented yet"); });
}

}  // namespace lm::cli

// Placeholder: registers `latentmap plan` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_plan_command(CLI::App& app) {
    auto* command = app.add_subcommand("plan", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("plan: not implemented yet"); });
}

}  // namespace lm::cli

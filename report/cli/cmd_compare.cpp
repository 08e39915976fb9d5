// Placeholder: registers `latentmap compare` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_compare_command(CLI::App& app) {
    auto* command = app.add_subcommand("compare", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("compare: not implemented yet"); });
}

}  // namespace lm::cli

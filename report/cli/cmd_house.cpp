// Placeholder: registers `latentmap house` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_house_command(CLI::App& app) {
    auto* command = app.add_subcommand("house", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("house: not implemented yet"); });
}

}  // namespace lm::cli

// Placeholder: registers `latentmap train` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_train_command(CLI::App& app) {
    auto* command = app.add_subcommand("train", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("train: not implemented yet"); });
}

}  // namespace lm::cli

// Placeholder: registers `latentmap demo` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_demo_command(CLI::App& app) {
    auto* command = app.add_subcommand("demo", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("demo: not implemented yet"); });
}

}  // namespace lm::cli

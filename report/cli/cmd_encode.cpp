// Placeholder: registers `latentmap encode` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_encode_command(CLI::App& app) {
    auto* command = app.add_subcommand("encode", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("encode: not implemented yet"); });
}

}  // namespace lm::cli

// Placeholder: registers `latentmap decode` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_decode_command(CLI::App& app) {
    auto* command = app.add_subcommand("decode", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("decode: not implemented yet"); });
}

}  // namespace lm::cli

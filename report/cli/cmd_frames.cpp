// Placeholder: registers `latentmap frames` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_frames_command(CLI::App& app) {
    auto* command = app.add_subcommand("frames", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("frames: not implemented yet"); });
}

}  // namespace lm::cli

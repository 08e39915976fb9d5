// Placeholder: registers `latentmap report` until its real implementation lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_report_command(CLI::App& app) {
    auto* command = app.add_subcommand("report", "(not implemented yet)");
    command->allow_extras();
    command->callback([] { throw InputError("report: not implemented yet"); });
}

}  // namespace lm::cli

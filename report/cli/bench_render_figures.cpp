// Placeholder until the real benchmark lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

nlohmann::json bench_render_figures(bool) { throw InputError("bench: render_figures not implemented yet"); }

}  // namespace lm::cli

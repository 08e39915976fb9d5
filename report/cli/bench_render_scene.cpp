// Placeholder until the real benchmark lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

nlohmann::json bench_render_scene(bool) { throw InputError("bench: render_scene not implemented yet"); }

}  // namespace lm::cli

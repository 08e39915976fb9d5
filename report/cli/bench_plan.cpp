// Placeholder until the real benchmark lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

nlohmann::json bench_plan(bool) { throw InputError("bench: plan not implemented yet"); }

}  // namespace lm::cli

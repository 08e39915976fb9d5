// Placeholder until the real benchmark lands.
#include "core/common/error.h"
#include "report/cli/commands.h"

namespace lm::cli {

nlohmann::json bench_train(bool) { throw InputError("bench: train not implemented yet"); }

}  // namespace lm::cli

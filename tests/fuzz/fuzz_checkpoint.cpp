// libFuzzer target: model.lmv checkpoints.
#include "core/model/checkpoint.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
    return lm::fuzz::read_expecting_input_errors(data, size, ".lmv", [](const auto& path) { lm::read_checkpoint(path); });
}

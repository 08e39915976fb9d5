// libFuzzer target: TUM groundtruth.txt.
#include "core/data/poses.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
    return lm::fuzz::read_expecting_input_errors(data, size, ".txt", [](const auto& path) { lm::read_tum_poses(path); });
}

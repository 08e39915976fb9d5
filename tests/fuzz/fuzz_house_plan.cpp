// libFuzzer target: house plans (assets/houses/*.json, `latentmap house --plan FILE`).
#include "render/scene/house_plan.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
    return lm::fuzz::read_expecting_input_errors(data, size, ".json", [](const auto& path) { lm::load_house_plan(path); });
}

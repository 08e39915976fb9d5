// libFuzzer target: one 7-Scenes frame-000000.pose.txt in a folder of its own.
#include <filesystem>

#include "core/data/poses.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
    static const auto folder = lm::fuzz::scratch_path("-7scenes");
    std::filesystem::create_directories(folder);
    lm::fuzz::write_scratch(folder / "frame-000000.pose.txt", data, size);
    try {
        lm::read_7scenes_poses(folder);
    } catch (const lm::InputError&) {
    }
    return 0;
}

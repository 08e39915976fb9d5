// libFuzzer target: the run-folder files a report reads. The first byte picks which file the
// rest of the input becomes (config.json, history.csv, latent.csv, a plan, benchmark.json).
#include <filesystem>

#include "report/run_folder.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
    if (size == 0) return 0;
    static const char* names[] = {"config.json", "history.csv", "latent.csv", "plans/1-300-gd-length.json",
                                  "benchmark.json"};
    static const auto run = lm::fuzz::scratch_path("-run");
    std::filesystem::remove_all(run);
    std::filesystem::create_directories(run / "plans");
    lm::fuzz::write_scratch(run / names[data[0] % 5], data + 1, size - 1);
    try {
        lm::read_run_folder(run);
    } catch (const lm::InputError&) {
    }
    return 0;
}

// libFuzzer target "cache": see tests/fuzz/fuzz_readers.h for the reader it feeds.
#include "tests/fuzz/fuzz_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
    lm::fuzz::feed("cache", data, size);
    return 0;
}

// The fuzz corpora as regression tests: every file in tests/fuzz/corpus/<target>/ (seeds, and
// the inputs that once crashed a reader) goes through the same reader as its libFuzzer
// target, in the normal build. A reader may refuse bad bytes only with an InputError.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/fuzz/fuzz_readers.h"

namespace fs = std::filesystem;

TEST_CASE("every fuzz corpus input is read or refused with an InputError", "[fuzz][common]") {
    const fs::path corpus = fs::path(LATENTMAP_SOURCE_DIR) / "tests/fuzz/corpus";
    REQUIRE(fs::is_directory(corpus));
    int targets = 0, inputs = 0;
    for (const auto& target : fs::directory_iterator(corpus)) {
        if (!target.is_directory()) continue;
        ++targets;
        for (const auto& file : fs::directory_iterator(target.path())) {
            INFO(file.path().string());
            std::ifstream in(file.path(), std::ios::binary);
            const std::string bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
            CHECK_NOTHROW(lm::fuzz::feed(target.path().filename().string(),
                                         reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                         bytes.size()));
            ++inputs;
        }
    }
    CHECK(targets == 8);
    CHECK(inputs >= 8);
    const std::string prefix = "latentmap-fuzz-" + std::to_string(::getpid());
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
        if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove_all(e.path());
}

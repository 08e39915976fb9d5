// Shared by the libFuzzer targets: feed bytes to a reader that takes a path, and treat
// InputError as the expected outcome for bad bytes. Any other exception escapes and
// aborts the fuzzer: a reader must turn every malformed input into an InputError.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/common/error.h"

namespace lm::fuzz {

// A per-process scratch file, reused for every input.
inline const std::filesystem::path& scratch_path(const char* suffix) {
    static const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                              ("latentmap-fuzz-" + std::to_string(::getpid()) + suffix);
    return path;
}

inline void write_scratch(const std::filesystem::path& path, const std::uint8_t* data, size_t size) {
    FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) std::abort();
    if (size) std::fwrite(data, 1, size, file);
    std::fclose(file);
}

template <typename Reader>
int read_expecting_input_errors(const std::uint8_t* data, size_t size, const char* suffix, Reader reader) {
    const auto& path = scratch_path(suffix);
    write_scratch(path, data, size);
    try {
        reader(path);
    } catch (const lm::InputError&) {
    }
    return 0;
}

}  // namespace lm::fuzz

// Scratch files for the fuzz readers (fuzz_readers.h): one per process and suffix, reused
// for every input.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "core/common/error.h"

namespace lm::fuzz {

// A per-process scratch path for `suffix`, the same on every call.
inline const std::filesystem::path& scratch_path(const std::string& suffix) {
    static std::map<std::string, std::filesystem::path> paths;
    auto [it, added] = paths.try_emplace(suffix);
    if (added)
        it->second = std::filesystem::temp_directory_path() /
                     ("latentmap-fuzz-" + std::to_string(::getpid()) + suffix);
    return it->second;
}

inline void write_scratch(const std::filesystem::path& path, const std::uint8_t* data,
                          size_t size) {
    FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) std::abort();
    if (size) std::fwrite(data, 1, size, file);
    std::fclose(file);
}

}  // namespace lm::fuzz

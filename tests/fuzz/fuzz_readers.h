// Every reader of outside data (and of the run folder's caches), by fuzz-target name: feed(target,
// bytes) hands the bytes to that reader (through a scratch file, as users give files) and swallows
// InputError, the expected answer to bad bytes. Any other exception or a crash is a bug in the
// reader. Used by the libFuzzer targets (tests/fuzz/fuzz_*.cpp) and by the normal test suite, which
// replays every file of tests/fuzz/corpus/<target>/ (test_fuzz_corpus.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/floorplan.h"
#include "core/data/poses.h"
#include "core/model/checkpoint.h"
#include "core/nav/graph.h"
#include "render/scene/house_plan.h"
#include "report/run_folder.h"
#include "tests/fuzz/fuzz_support.h"

namespace lm::fuzz {

// The bytes as the file `suffix` names, handed to `read`.
template <typename Reader>
void through_file(const std::string& suffix, const std::uint8_t* data, std::size_t size,
                  Reader read) {
    write_scratch(scratch_path(suffix), data, size);
    read(scratch_path(suffix));
}

// requires: target is one of the corpus folder names.
inline void feed(const std::string& target, const std::uint8_t* data, std::size_t size) {
    try {
        if (target == "checkpoint") {
            through_file(".lmv", data, size, [](const auto& f) { read_checkpoint(f); });
        } else if (target == "poses_csv") {
            through_file(".csv", data, size, [](const auto& f) { read_poses_csv(f); });
        } else if (target == "tum") {
            through_file(".txt", data, size, [](const auto& f) { read_tum_poses(f); });
        } else if (target == "7scenes") {
            const auto& folder = scratch_path("-7scenes");
            std::filesystem::create_directories(folder);
            write_scratch(folder / "frame-000000.pose.txt", data, size);
            read_7scenes_poses(folder);
        } else if (target == "floorplan") {
            through_file(".json", data, size, [](const auto& f) { read_floorplan(f); });
        } else if (target == "house_plan") {
            through_file("-house.json", data, size, [](const auto& f) { load_house_plan(f); });
        } else if (target == "run_folder") {
            // The first byte picks which run-folder file the rest becomes.
            if (size == 0) return;
            static const char* names[] = {"config.json", "history.csv", "latent.csv",
                                          "plans/1-300-gd-length.json", "benchmark.json"};
            const auto& run = scratch_path("-run");
            std::filesystem::remove_all(run);
            std::filesystem::create_directories(run / "plans");
            write_scratch(run / names[data[0] % 5], data + 1, size - 1);
            read_run_folder(run, false);
        } else if (target == "cache") {
            // The first byte picks the cache reader; both must answer bad bytes with nothing. The
            // CRC-32 is appended here, so the fuzzer explores the parser behind the checksum.
            if (size == 0) return;
            std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
            const auto crc = static_cast<std::uint32_t>(crc32_of(bytes));
            bytes.append(reinterpret_cast<const char*>(&crc), sizeof(crc));
            const auto& file = scratch_path(".bin");
            write_scratch(file, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
            if (data[0] % 2 == 0)
                load_graph(file, "fuzz-key");
            else
                load_latents(file, "fuzz-key");
        } else {
            LM_CHECK(false, "fuzz::feed: unknown target");
        }
    } catch (const InputError&) {
    }
}

}  // namespace lm::fuzz

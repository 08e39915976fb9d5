// A small built-in data set for tests, benchmarks and the first demo: a "tour" of smooth
// coloured blobs drifting along a closed path over a shaded background. Frame i depends
// smoothly on i, so neighbouring frames look alike, as along a camera tour.
// Deterministic: the same (count, size, seed) gives the same pixels everywhere.
#pragma once

#include <cstdint>
#include <filesystem>

#include "core/nav/latent_decoder.h"

namespace lm {

// count x (3*size*size): one frame per row, CHW flattened, values in [0,1].
MatrixRf synthetic_frames(int count, int size, std::uint64_t seed);

// Writes DATA/frames/000001.png … and DATA/dataset.json (atomically, via OpenCV encoding).
void write_synthetic_dataset(const std::filesystem::path& folder, int count, int size,
                             std::uint64_t seed);

}  // namespace lm

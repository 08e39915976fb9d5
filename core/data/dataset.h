// A data set folder (see docs/design.md, "Data set folder"):
//   DATA/frames/000001.png …   frames in tour order, numbered from 1
//   DATA/poses.csv             optional ground truth (core/data/poses.h)
//   DATA/floorplan.json        optional floor plan   (core/data/floorplan.h)
//   DATA/dataset.json          provenance
// load_dataset reads it into memory at the model's size.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/image.h"
#include "core/data/floorplan.h"
#include "core/data/poses.h"
#include "core/nav/latent_decoder.h"

namespace lm {

struct Dataset {
    std::filesystem::path folder;
    int width = 0, height = 0, channels = 0;
    MatrixRf frames;                       // one frame per row, CHW flattened, values in [0,1]
    std::vector<std::string> frame_files;  // file name of each row, natural order
    std::vector<Pose> poses;               // empty when the data set has none; else one per frame
    std::optional<FloorPlan> floorplan;
    nlohmann::json provenance;  // dataset.json, or {} when absent
    std::string hash;           // SHA-256 over the frames' bytes and poses

    int count() const { return static_cast<int>(frames.rows()); }
    bool has_poses() const { return !poses.empty(); }
    Image frame_image(int row) const {
        return from_chw(frames.row(row).data(), width, height, channels);
    }
};

// Lists the image files (png/jpg/jpeg, any case) of a folder in natural order.
// throws InputError: missing folder, no images.
std::vector<std::filesystem::path> list_image_files(const std::filesystem::path& folder);

// throws InputError naming `file` when `bytes` start a JPEG that has no end-of-image marker:
// libjpeg decodes a truncated JPEG with a warning and fills the missing rows with grey.
void check_jpeg_complete(std::string_view bytes, const std::filesystem::path& file);

// Reads an image file as float HWC RGB, resized with area interpolation to width x height
// (no resize when width == 0). throws InputError naming the file when unreadable.
Image load_image(const std::filesystem::path& file, int width, int height);

// Loads DATA at size x size x 3. throws InputError naming the file on: missing or empty
// frames folder, an unreadable or non-image file, frames of mixed sizes, bad poses/floor plan,
// frames that would take more than k_max_dataset_bytes as floats.
constexpr double k_max_dataset_bytes = 8.0 * (1 << 30);
Dataset load_dataset(const std::filesystem::path& folder, int size);

}  // namespace lm

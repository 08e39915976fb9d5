// PNG files through libpng: 8-bit gray/RGB/RGBA, written atomically, with tEXt chunks
// (run name, figure id, revision, parameters) so a figure says where it came from.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "core/common/image.h"

namespace lm {

using PngText = std::map<std::string, std::string>;

struct PngOptions {
    int compression_level = 6;  // zlib level 0..9
    PngText text;               // written as tEXt chunks, keys at most 79 Latin-1 characters
};

// Encodes to PNG bytes in memory. requires: channels in {1,3,4}.
std::string encode_png(const Image8& image, const PngOptions& options = {});
// Writes atomically (temporary file then rename). throws InputError naming the path.
void write_png(const std::filesystem::path& path, const Image8& image,
               const PngOptions& options = {});

struct PngFile {
    Image8 image;
    PngText text;
};
// throws InputError naming the path for a missing, truncated or non-PNG file.
PngFile read_png(const std::filesystem::path& path);
PngFile decode_png(const std::string& bytes, const std::string& where);

}  // namespace lm

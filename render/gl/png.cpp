#include "render/gl/png.h"

#include <png.h>

#include <csetjmp>
#include <cstring>

#include "core/common/error.h"
#include "core/common/files.h"

namespace lm {

namespace {

// libpng's default handlers print to stderr; ours stay quiet (the caller reports one line).
[[noreturn]] void quiet_error(png_structp png, png_const_charp) {
    png_longjmp(png, 1);
}
void quiet_warning(png_structp, png_const_charp) {}

// Owns a png_struct and its info struct, for either direction.
class PngWriteHandle {
  public:
    PngWriteHandle() {
        png_ = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, quiet_error, quiet_warning);
        if (png_) info_ = png_create_info_struct(png_);
    }
    ~PngWriteHandle() { png_destroy_write_struct(&png_, info_ ? &info_ : nullptr); }
    PngWriteHandle(const PngWriteHandle&) = delete;
    PngWriteHandle& operator=(const PngWriteHandle&) = delete;
    png_structp png() const { return png_; }
    png_infop info() const { return info_; }

  private:
    png_structp png_ = nullptr;
    png_infop info_ = nullptr;
};

class PngReadHandle {
  public:
    PngReadHandle() {
        png_ = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, quiet_error, quiet_warning);
        if (png_) info_ = png_create_info_struct(png_);
    }
    ~PngReadHandle() { png_destroy_read_struct(&png_, info_ ? &info_ : nullptr, nullptr); }
    PngReadHandle(const PngReadHandle&) = delete;
    PngReadHandle& operator=(const PngReadHandle&) = delete;
    png_structp png() const { return png_; }
    png_infop info() const { return info_; }

  private:
    png_structp png_ = nullptr;
    png_infop info_ = nullptr;
};

struct ReadCursor {
    const std::string* bytes;
    size_t offset;
};

void write_to_string(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::string*>(png_get_io_ptr(png));
    out->append(reinterpret_cast<const char*>(data), length);
}

void read_from_string(png_structp png, png_bytep data, png_size_t length) {
    auto* cursor = static_cast<ReadCursor*>(png_get_io_ptr(png));
    if (cursor->offset + length > cursor->bytes->size()) png_error(png, "truncated file");
    std::memcpy(data, cursor->bytes->data() + cursor->offset, length);
    cursor->offset += length;
}

int color_type_for(int channels) {
    switch (channels) {
        case 1:
            return PNG_COLOR_TYPE_GRAY;
        case 3:
            return PNG_COLOR_TYPE_RGB;
        case 4:
            return PNG_COLOR_TYPE_RGBA;
    }
    return -1;
}

// libpng reports errors by longjmp, which skips C++ destructors. So every C++ object is made
// before and outside these two functions, whose own locals are all trivially destructible.
bool png_write_rows(png_structp png, png_infop info, std::string* out, const PngOptions& options,
                    const Image8& image, png_text* chunks, int chunk_count, png_bytep* rows) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_write_fn(png, out, write_to_string, nullptr);
    png_set_compression_level(png, options.compression_level);
    // SUB/UP only: libpng's adaptive choice among all five filters cost ~10% of a figure run,
    // and on flat chart colours and photo tiles these two compress as well or better.
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB | PNG_FILTER_UP);
    png_set_IHDR(png, info, image.width, image.height, 8, color_type_for(image.channels),
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (chunk_count > 0) png_set_text(png, info, chunks, chunk_count);
    png_set_rows(png, info, rows);
    png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
    return true;
}

}  // namespace

std::string encode_png(const Image8& image, const PngOptions& options) {
    LM_CHECK(color_type_for(image.channels) >= 0, "PNG needs 1, 3 or 4 channels");
    LM_CHECK(image.width > 0 && image.height > 0, "PNG needs a non-empty image");
    LM_CHECK(image.data.size() == size_t(image.width) * image.height * image.channels,
             "image size mismatch");
    std::string out;
    PngWriteHandle handle;
    LM_CHECK(handle.png() && handle.info(), "libpng: out of memory");
    // Text chunks must outlive png_write_png; keep their storage here.
    std::vector<std::string> keys, values;
    for (const auto& [key, value] : options.text) {
        keys.push_back(key.substr(0, 79));
        values.push_back(value);
    }
    std::vector<png_text> chunks(keys.size());
    for (size_t i = 0; i < keys.size(); ++i) {
        std::memset(&chunks[i], 0, sizeof(png_text));
        chunks[i].compression = PNG_TEXT_COMPRESSION_NONE;
        chunks[i].key = keys[i].data();
        chunks[i].text = values[i].data();
        chunks[i].text_length = values[i].size();
    }
    std::vector<png_bytep> rows(image.height);
    for (int y = 0; y < image.height; ++y)
        rows[y] =
            const_cast<png_bytep>(image.data.data() + size_t(y) * image.width * image.channels);
    if (!png_write_rows(handle.png(), handle.info(), &out, options, image, chunks.data(),
                        static_cast<int>(chunks.size()), rows.data()))
        throw std::runtime_error("libpng: cannot encode image");
    return out;
}

void write_png(const std::filesystem::path& path, const Image8& image, const PngOptions& options) {
    write_file_atomic(path, encode_png(image, options));
}

namespace {

// Reads the header and sets up 8-bit output; see png_write_rows for why this is apart.
bool png_read_header(png_structp png, png_infop info, ReadCursor* cursor, png_uint_32* width,
                     png_uint_32* height, int* channels) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_read_fn(png, cursor, read_from_string);
    png_read_info(png, info);
    int bit_depth = 0, color_type = 0;
    png_get_IHDR(png, info, width, height, &bit_depth, &color_type, nullptr, nullptr, nullptr);
    if (bit_depth == 16) png_set_strip_16(png);
    if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (color_type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_strip_alpha(png);
    png_read_update_info(png, info);
    *channels = png_get_channels(png, info);
    return true;
}

bool png_read_pixels(png_structp png, png_infop info, png_bytep* rows, png_textp* text,
                     int* text_count) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_read_image(png, rows);
    png_read_end(png, info);
    png_get_text(png, info, text, text_count);
    return true;
}

}  // namespace

PngFile decode_png(const std::string& bytes, const std::string& where) {
    if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
        throw_input_error(where, "not a PNG file");
    PngReadHandle handle;
    LM_CHECK(handle.png() && handle.info(), "libpng: out of memory");
    ReadCursor cursor{&bytes, 0};
    png_uint_32 width = 0, height = 0;
    int channels = 0;
    if (!png_read_header(handle.png(), handle.info(), &cursor, &width, &height, &channels))
        throw_input_error(where, "damaged PNG file");
    if (width == 0 || height == 0 || width > 65535 || height > 65535 || channels < 1 ||
        channels > 4)
        throw_input_error(where, "damaged PNG file (size " + std::to_string(width) + "x" +
                                     std::to_string(height) + ")");
    PngFile result;
    result.image = Image8(static_cast<int>(width), static_cast<int>(height), channels);
    std::vector<png_bytep> rows(height);
    for (png_uint_32 y = 0; y < height; ++y)
        rows[y] = result.image.data.data() + size_t(y) * width * channels;
    png_textp text = nullptr;
    int count = 0;
    if (!png_read_pixels(handle.png(), handle.info(), rows.data(), &text, &count))
        throw_input_error(where, "damaged PNG file");
    for (int i = 0; i < count; ++i)
        result.text[text[i].key] = std::string(text[i].text, text[i].text_length);
    return result;
}

PngFile read_png(const std::filesystem::path& path) {
    return decode_png(read_file(path), path.string());
}

}  // namespace lm

#include "render/gl/png.h"

#include <png.h>

#include <csetjmp>
#include <cstring>

#include "core/common/error.h"
#include "core/common/files.h"

namespace lm {

namespace {

// libpng's default handlers print to stderr; ours stay quiet (the caller reports one line).
[[noreturn]] void quiet_error(png_structp png, png_const_charp) { png_longjmp(png, 1); }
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
        case 1: return PNG_COLOR_TYPE_GRAY;
        case 3: return PNG_COLOR_TYPE_RGB;
        case 4: return PNG_COLOR_TYPE_RGBA;
    }
    return -1;
}

}  // namespace

std::string encode_png(const Image8& image, const PngOptions& options) {
    LM_CHECK(color_type_for(image.channels) >= 0, "PNG needs 1, 3 or 4 channels");
    LM_CHECK(image.width > 0 && image.height > 0, "PNG needs a non-empty image");
    LM_CHECK(image.data.size() == size_t(image.width) * image.height * image.channels, "image size mismatch");
    std::string out;
    PngWriteHandle handle;
    LM_CHECK(handle.png() && handle.info(), "libpng: out of memory");
    // Text chunks must outlive png_write_png; keep their storage here.
    std::vector<std::string> keys, values;
    std::vector<png_text> chunks;
    if (setjmp(png_jmpbuf(handle.png()))) {
        throw std::runtime_error("libpng: cannot encode image");
    }
    png_set_write_fn(handle.png(), &out, write_to_string, nullptr);
    png_set_compression_level(handle.png(), options.compression_level);
    // SUB/UP only: libpng's adaptive choice among all five filters cost ~10% of a figure run,
    // and on flat chart colours and photo tiles these two compress as well or better.
    png_set_filter(handle.png(), PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB | PNG_FILTER_UP);
    png_set_IHDR(handle.png(), handle.info(), image.width, image.height, 8, color_type_for(image.channels),
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    for (const auto& [key, value] : options.text) {
        keys.push_back(key.substr(0, 79));
        values.push_back(value);
    }
    chunks.resize(keys.size());
    for (size_t i = 0; i < keys.size(); ++i) {
        std::memset(&chunks[i], 0, sizeof(png_text));
        chunks[i].compression = PNG_TEXT_COMPRESSION_NONE;
        chunks[i].key = keys[i].data();
        chunks[i].text = values[i].data();
        chunks[i].text_length = values[i].size();
    }
    if (!chunks.empty()) png_set_text(handle.png(), handle.info(), chunks.data(), static_cast<int>(chunks.size()));
    std::vector<png_bytep> rows(image.height);
    for (int y = 0; y < image.height; ++y)
        rows[y] = const_cast<png_bytep>(image.data.data() + size_t(y) * image.width * image.channels);
    png_set_rows(handle.png(), handle.info(), rows.data());
    png_write_png(handle.png(), handle.info(), PNG_TRANSFORM_IDENTITY, nullptr);
    return out;
}

void write_png(const std::filesystem::path& path, const Image8& image, const PngOptions& options) {
    write_file_atomic(path, encode_png(image, options));
}

PngFile decode_png(const std::string& bytes, const std::string& where) {
    if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
        throw_input_error(where, "not a PNG file");
    PngReadHandle handle;
    LM_CHECK(handle.png() && handle.info(), "libpng: out of memory");
    ReadCursor cursor{&bytes, 0};
    PngFile result;
    if (setjmp(png_jmpbuf(handle.png()))) {
        throw_input_error(where, "damaged PNG file");
    }
    png_set_read_fn(handle.png(), &cursor, read_from_string);
    png_read_info(handle.png(), handle.info());
    png_uint_32 width = 0, height = 0;
    int bit_depth = 0, color_type = 0;
    png_get_IHDR(handle.png(), handle.info(), &width, &height, &bit_depth, &color_type, nullptr, nullptr, nullptr);
    if (bit_depth == 16) png_set_strip_16(handle.png());
    if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(handle.png());
    if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(handle.png());
    if (png_get_valid(handle.png(), handle.info(), PNG_INFO_tRNS)) png_set_tRNS_to_alpha(handle.png());
    if (color_type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_strip_alpha(handle.png());
    png_read_update_info(handle.png(), handle.info());
    const int channels = png_get_channels(handle.png(), handle.info());
    result.image = Image8(static_cast<int>(width), static_cast<int>(height), channels);
    std::vector<png_bytep> rows(height);
    for (png_uint_32 y = 0; y < height; ++y) rows[y] = result.image.data.data() + size_t(y) * width * channels;
    png_read_image(handle.png(), rows.data());
    png_read_end(handle.png(), handle.info());
    png_textp text = nullptr;
    int count = 0;
    png_get_text(handle.png(), handle.info(), &text, &count);
    for (int i = 0; i < count; ++i) result.text[text[i].key] = std::string(text[i].text, text[i].text_length);
    return result;
}

PngFile read_png(const std::filesystem::path& path) { return decode_png(read_file(path), path.string()); }

}  // namespace lm

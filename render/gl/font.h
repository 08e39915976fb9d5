// Text metrics and glyph bitmaps from a TrueType font through FreeType (DejaVu Sans by
// default). No GL here: the chart layout measures text with it and the canvas uploads the
// bitmaps into its glyph atlas. Sizes are integer pixel heights (the em size).
// Font::shared() is one instance per thread; glyphs are cached per (code point, size).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/text.h"  // decode_utf8

namespace lm {

struct GlyphBitmap {
    int width = 0, height = 0;  // bitmap size in pixels
    int left = 0, top = 0;  // bitmap origin relative to the pen: x offset, rows above the baseline
    int advance = 0;        // pen advance in 1/64 pixel
    std::vector<std::uint8_t> coverage;  // width*height, row-major, top row first
};

struct TextExtent {
    double width = 0;    // advance width of the whole string, pixels
    double ascent = 0;   // font ascender above the baseline, pixels (positive)
    double descent = 0;  // font descender below the baseline, pixels (positive)
    double height() const { return ascent + descent; }
};

class Font {
  public:
    // throws InputError naming the file when it cannot be opened as a font.
    explicit Font(const std::filesystem::path& file);
    ~Font();
    Font(const Font&) = delete;
    Font& operator=(const Font&) = delete;

    // $LATENTMAP_FONT, else assets/fonts/DejaVuSans.ttf, else the Debian fonts-dejavu-core path.
    static std::filesystem::path default_path();
    static Font& shared();

    TextExtent measure(std::string_view utf8, int size_px) const;
    const GlyphBitmap& glyph(char32_t code, int size_px) const;
    // Kerning adjustment between two glyphs in 1/64 pixel (0 when the font has none).
    int kerning(char32_t left, char32_t right, int size_px) const;
    double ascent(int size_px) const;
    double descent(int size_px) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lm

#include "render/gl/font.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <cstdlib>
#include <map>
#include <mutex>

#include "core/common/error.h"

namespace lm {

struct Font::Impl {
    FT_Library library = nullptr;
    FT_Face face = nullptr;
    int current_size = 0;
    std::map<std::pair<char32_t, int>, GlyphBitmap> cache;

    ~Impl() {
        if (face) FT_Done_Face(face);
        if (library) FT_Done_FreeType(library);
    }
    void set_size(int size) {
        if (size == current_size) return;
        FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(size));
        current_size = size;
    }
};

Font::Font(const std::filesystem::path& file) : impl_(std::make_unique<Impl>()) {
    if (FT_Init_FreeType(&impl_->library) != 0)
        throw std::runtime_error("FreeType: cannot initialise");
    if (FT_New_Face(impl_->library, file.c_str(), 0, &impl_->face) != 0)
        throw_input_error(
            file.string(),
            "cannot open as a TrueType font (install fonts-dejavu-core or set LATENTMAP_FONT)");
}

Font::~Font() = default;

std::filesystem::path Font::default_path() {
    if (const char* env = std::getenv("LATENTMAP_FONT"); env && *env) return env;
    const std::filesystem::path shipped =
        std::filesystem::path(LATENTMAP_ASSET_DIR) / "fonts" / "DejaVuSans.ttf";
    if (std::filesystem::exists(shipped)) return shipped;
    return "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
}

Font& Font::shared() {
    thread_local Font font(default_path());
    return font;
}

const GlyphBitmap& Font::glyph(char32_t code, int size_px) const {
    const auto key = std::make_pair(code, size_px);
    if (auto it = impl_->cache.find(key); it != impl_->cache.end()) return it->second;
    impl_->set_size(size_px);
    GlyphBitmap g;
    // Light hinting keeps stems crisp at small sizes without distorting widths much.
    if (FT_Load_Char(impl_->face, code, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT) == 0) {
        const FT_GlyphSlot slot = impl_->face->glyph;
        const FT_Bitmap& bitmap = slot->bitmap;
        g.width = static_cast<int>(bitmap.width);
        g.height = static_cast<int>(bitmap.rows);
        g.left = slot->bitmap_left;
        g.top = slot->bitmap_top;
        g.advance = static_cast<int>(slot->advance.x);
        g.coverage.resize(std::size_t(g.width) * g.height);
        for (int y = 0; y < g.height; ++y)
            for (int x = 0; x < g.width; ++x)
                g.coverage[std::size_t(y) * g.width + x] = bitmap.buffer[y * bitmap.pitch + x];
    }
    return impl_->cache.emplace(key, std::move(g)).first->second;
}

int Font::kerning(char32_t left, char32_t right, int size_px) const {
    if (!FT_HAS_KERNING(impl_->face)) return 0;
    impl_->set_size(size_px);
    FT_Vector delta{};
    FT_Get_Kerning(impl_->face, FT_Get_Char_Index(impl_->face, left),
                   FT_Get_Char_Index(impl_->face, right), FT_KERNING_DEFAULT, &delta);
    return static_cast<int>(delta.x);
}

double Font::ascent(int size_px) const {
    impl_->set_size(size_px);
    return impl_->face->size->metrics.ascender / 64.0;
}

double Font::descent(int size_px) const {
    impl_->set_size(size_px);
    return -impl_->face->size->metrics.descender / 64.0;
}

TextExtent Font::measure(std::string_view utf8, int size_px) const {
    TextExtent extent;
    extent.ascent = ascent(size_px);
    extent.descent = descent(size_px);
    const std::u32string codes = decode_utf8(utf8);
    long pen = 0;
    for (std::size_t i = 0; i < codes.size(); ++i) {
        pen += glyph(codes[i], size_px).advance;
        if (i + 1 < codes.size()) pen += kerning(codes[i], codes[i + 1], size_px);
    }
    extent.width = pen / 64.0;
    return extent;
}

}  // namespace lm

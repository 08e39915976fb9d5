// Helpers shared by the figure builders (internal to render/figures).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "render/figures/chart.h"

namespace lm {

std::string thousands(std::int64_t v);      // 1234567 → "1,234,567"
std::string fixed(double v, int decimals);  // no "-0.00"
std::string subscript(int v);               // 12 → "₁₂"

// A panel of tiles in a fixed pixel grid: data units are pixels, y grows downwards.
struct TileGridLayout {
    int tile_w = 120, tile_h = 120;
    int pad = 4;      // pixels between tiles
    int caption = 0;  // pixels reserved under each tile for a caption
};
// A panel whose data units are pixels, y downwards, with no axes or frame: for tile grids and
// box diagrams that place their content by layout rather than by data.
PanelSpec pixel_panel(double width, double height);
PanelSpec tile_grid_panel(const std::vector<Image8>& tiles, int columns,
                          const TileGridLayout& layout);

}  // namespace lm

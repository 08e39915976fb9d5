// Procedural textures for the house, generated at start-up (no image files): each is a
// 256x256 RGBA8 layer whose red channel selects between a material's two colours and whose
// green channel modulates brightness (0.5 = neutral). Deterministic: no seed involved.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lm {

constexpr int k_texture_size = 256;

// Layer names in order; a material's `texture` is an index into this list.
const std::vector<std::string>& texture_names();
// How many pattern units (tiles, stripes, ...) one layer holds along each axis.
float texture_units(const std::string& name);
// All layers, concatenated: layers * 256 * 256 * 4 bytes.
std::vector<std::uint8_t> make_texture_layers();

}  // namespace lm

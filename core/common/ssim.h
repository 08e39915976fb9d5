// SSIM's window and constants (Wang et al. 2004), one set for every place that measures or
// trains it: the report's SSIM (core/nav/route.cpp) and the vae-gan --ssim term
// (core/model/vaegan.h). For data in [0, 1].
#pragma once

namespace lm {

inline constexpr int k_ssim_window = 11;          // Gaussian window, pixels across
inline constexpr double k_ssim_sigma = 1.5;       // its spread, pixels
inline constexpr double k_ssim_c1 = 0.01 * 0.01;  // (K1 · L)², L = 1
inline constexpr double k_ssim_c2 = 0.03 * 0.03;  // (K2 · L)²

}  // namespace lm

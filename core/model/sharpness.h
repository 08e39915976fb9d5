// How sharp a model's reconstructions are (issue: VAE-GAN against the thesis's VAE), measured on
// the same frames for every run of a data set: sharpness_frames(count) picks up to 100 frames
// spread evenly over the tour. Reconstructions decode the encoder means (dropout off).
//   gradient_ratio  mean image-gradient magnitude of the reconstructions over that of the
//                   frames: per channel, √(Δx² + Δy²) of forward differences at every pixel
//                   that has a right and a lower neighbour (1 = as sharp as the frames)
//   ssim            mean SSIM of each reconstruction against its frame (FrameMatcher::ssim)
// RUN/sharpness.json holds these and the frames (numbered from 1); train writes it at the end.
#pragma once

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/model/vae.h"

namespace lm {

constexpr int k_sharpness_frames = 100;

// 0-based rows: all of them when count <= 100, else floor(i · count / 100), i = 0..99.
std::vector<int> sharpness_frames(int count);

// Mean √(Δx² + Δy²) over the pixels and channels of the CHW rows of `images`.
double mean_gradient_magnitude(const MatrixRf& images, int width, int height, int channels);

struct Sharpness {
    std::vector<int> frames;  // 0-based data set rows
    double gradient_frames = 0, gradient_reconstructions = 0, gradient_ratio = 0, ssim = 0;
};
// requires: frames.rows() >= 1, frames of the model's size.
Sharpness measure_sharpness(const Vae& vae, const MatrixRf& frames);
nlohmann::json to_json(const Sharpness& sharpness);
void write_sharpness(const std::filesystem::path& file, const Sharpness& sharpness);

}  // namespace lm

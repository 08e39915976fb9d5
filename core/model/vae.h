// The thesis's convolutional VAE (docs/design.md "The model"; thesis §4.2, Appendix A).
// Contract shared with planners (LatentDecoder), figures (describe) and the CLI.
// Images are rows of a MatrixRf: CHW flattened, values in [0,1].
// Inference calls run in evaluation mode (dropout off) and are const and thread-compatible.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/nav/image_features.h"
#include "core/nav/latent_decoder.h"

namespace lm {

namespace nn {
struct Param;
}

// A model's weights and biases by checkpoint name ("z_mean/weight", …).
using NamedParams = std::vector<std::pair<std::string, nn::Param*>>;

struct VaeConfig {
    int width = 60, height = 60, channels = 3;
    int filters = 32;  // convolution channels
    int hidden = 256;  // dense width
    int latent = 4;    // latent dimension
    float dropout = 0.5f;
};
nlohmann::json to_json(const VaeConfig& config);
VaeConfig vae_config_from_json(const nlohmann::json& j,
                               const std::string& where);  // InputError naming field

// One row of the architecture figure, read off the model object.
struct LayerSummary {
    std::string part;  // "encoder" or "decoder"
    std::string name;  // e.g. "conv2d_2"
    std::string
        description;  // the layer's one-line description, e.g. "Conv2D 3→32 k2 s2 same, ReLU"
    std::vector<int> output_shape;  // per image, e.g. {32, 30, 30} or {256}
    std::int64_t parameters = 0;
};

class Vae : public LatentDecoder, public ImageFeatures {
  public:
    Vae(const VaeConfig& config, std::uint64_t seed);  // Glorot-uniform weights, zero biases
    // Every weight zero: for readers that then fill each parameter (checkpoints), without
    // drawing 14.8 M random numbers first.
    static Vae with_zero_weights(const VaeConfig& config);
    ~Vae() override;
    Vae(Vae&&) noexcept;
    Vae& operator=(Vae&&) noexcept;

    const VaeConfig& config() const;
    int latent_dim() const override;
    int output_dim() const override;
    std::int64_t parameter_count() const;
    std::vector<LayerSummary> describe() const;

    // x: batch x (C*H*W). Writes mu and logvar: batch x latent.
    void encode(const MatrixRf& x, MatrixRf& mu, MatrixRf& logvar) const;
    // The encoder's last convolution (after its ReLU), averaged over a 5 x 5 grid of cells
    // and scaled to unit length: batch x (filters * 25). Dropout off, as at inference.
    MatrixRf features(const MatrixRf& x) const override;
    MatrixRf decode(const MatrixRf& z) const override;                  // batch x (C*H*W)
    MatrixRf vjp(const MatrixRf& z, const MatrixRf& u) const override;  // rows J(z_i)^T u_i
    MatrixRf jvp(const MatrixRf& z, const MatrixRf& v) const override;  // rows J(z_i) v_i
    // Forward-pass reuse (LatentDecoder): a slot keeps the point, the ReLU masks and the image,
    // about 0.25 MB in the thesis VAE. The rows of a decode's last 64-row chunk can be kept.
    int max_kept_rows() const override;  // 64
    std::unique_ptr<ForwardCache> make_forward_cache(int slots) const override;
    // Through the cache's table of the dense head's affine pieces (core/model/affine_pieces.h),
    // up to 128 patterns (74 MB in the thesis VAE); vjp_kept then uses them too.
    MatrixRf decode_cached(ForwardCache* cache, const MatrixRf& z) const override;
    bool keep_decoded(ForwardCache& cache, int row, int slot) const override;
    MatrixRf vjp_kept(const ForwardCache* cache, const std::vector<int>& slots, const MatrixRf& z,
                      const MatrixRf& u) const override;

    // Every weight and bias, by name and in checkpoint order, for code that changes them
    // (checkpoints, optimiser steps). Like impl(), drops the inference copies of the weights:
    // take them anew for every change of weights that follows an inference call.
    NamedParams named_parameters();
    std::vector<nn::Param*> parameters();

    struct Impl;
    // The layers themselves, for the training passes in core/model (trainer, vaegan) and the
    // per-layer profile of `bench train`. Drops the inference copies of the weights, so take it
    // anew for every change of weights that follows an inference call.
    Impl& impl();

  private:
    explicit Vae(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// Loads RUN/model.lmv (or any checkpoint path). throws InputError naming the file and the
// problem: missing, truncated, corrupted (CRC), foreign (magic), newer format version.
Vae load_vae(const std::filesystem::path& checkpoint);

}  // namespace lm

// The thesis's convolutional VAE (docs/design.md "The model"; thesis §4.2, Appendix A).
// Contract shared with planners (LatentDecoder), figures (describe) and the CLI.
// Images are rows of a MatrixRf: CHW flattened, values in [0,1].
// Inference calls run in evaluation mode (dropout off) and are const and thread-compatible.
#pragma once

#include <cstddef>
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
class Layer;
struct Param;
class Rng;
struct Tensor;
}  // namespace nn

struct EncoderStepBuffers;  // a training step's encoder activations (core/model/step_buffers.h)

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
// throws InputError naming `where` and the field. Also bounds the model's size: each dense layer
// at most k_max_dense_weights weights.
constexpr double k_max_dense_weights = 1e8;
void validate_vae_config(const VaeConfig& config, const std::string& where);

// One row of the architecture figure, read off the model object.
struct LayerSummary {
    std::string part;  // "encoder" or "decoder"
    std::string name;  // e.g. "conv2d_2"
    std::string
        description;  // the layer's one-line description, e.g. "Conv2D 3→32 k2 s2 same, ReLU"
    std::vector<int> output_shape;  // per image, e.g. {32, 30, 30} or {256}
    std::int64_t parameters = 0;
};

// One layer of a model under its checkpoint name, for per-layer profiles (bench train).
struct NamedLayer {
    std::string part;  // "encoder" (the heads z_mean and z_log_var too) or "decoder"
    std::string name;  // e.g. "conv2d_2"
    const nn::Layer* layer = nullptr;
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
    // (checkpoints, optimiser steps). Drops the inference copies of the weights: take them anew
    // for every change of weights that follows an inference call.
    NamedParams named_parameters();
    std::vector<nn::Param*> parameters();
    std::vector<nn::Param*> decoder_parameters();  // the decoder's share of parameters()

    // Every layer in checkpoint order: the encoder's trunk, its heads, the decoder.
    std::vector<NamedLayer> layers() const;

    // Training passes, for the objectives in core/model (trainer.cpp, vaegan.cpp). Dropout is
    // on, its masks drawn from rng. Activations live in caller-owned buffers reused across steps:
    // acts[i] is the input of layer i, grads one scratch tensor per layer boundary. Each pass
    // drops the inference copies of the weights, as named_parameters() does.
    // requires: x holds n images (rows, CHW flattened). ensures: b.enc holds them and the
    // trunk's activations, b.mu and b.logvar the heads' outputs (n x latent).
    void forward_encoder(EncoderStepBuffers& b, const float* x, int n, nn::Rng& rng);
    // requires: b as forward_encoder left it, b.dmu and b.dlogvar the loss's gradients in mu and
    // logvar. ensures: the heads' and the trunk's parameter gradients written (b.dh, b.dh2,
    // b.enc_grads: scratch).
    void backward_encoder(EncoderStepBuffers& b);
    // The decoder's layer count; its last layer is the sigmoid, so decoder_layers() - 1 ends
    // at the logits.
    std::size_t decoder_layers() const;
    // requires: acts[0] holds the codes, end <= decoder_layers(). ensures: acts[i + 1] is the
    // output of layer i, i < end.
    void forward_decoder(std::vector<nn::Tensor>& acts, std::size_t end, nn::Rng& rng);
    // Layers [begin, end) backward from dy, the gradient in acts[end]. requires: acts from
    // forward_decoder. ensures: dx (when non-null) is the gradient in acts[begin]; with
    // param_grads, those layers' parameter gradients are written.
    void backward_decoder(std::vector<nn::Tensor>& acts, std::vector<nn::Tensor>& grads,
                          std::size_t begin, std::size_t end, const nn::Tensor& dy, nn::Tensor* dx,
                          bool param_grads);

    struct Impl;  // the layers (core/model/vae_impl.h), reached through the members above only

  private:
    explicit Vae(std::unique_ptr<Impl> impl);
    // The layers for a change: drops the inference copies of the weights and makes every kept
    // forward state stale.
    Impl& mutable_impl();
    std::unique_ptr<Impl> impl_;
};

// Loads RUN/model.lmv (or any checkpoint path). throws InputError naming the file and the
// problem: missing, truncated, corrupted (CRC), foreign (magic), newer format version.
Vae load_vae(const std::filesystem::path& checkpoint);

}  // namespace lm

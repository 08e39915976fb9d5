// The VAE-GAN's discriminator (docs/design.md "The model", `train --loss vae-gan`; Larsen et
// al. 2016): a small convolutional network that scores an image as real (logit > 0) or made by
// the decoder, and whose intermediate features Dis_l are the learned similarity the VAE's
// reconstruction term is measured in. Images are rows of a MatrixRf: CHW flattened, in [0,1].
//   Conv2D C→f/2 k4 s2 same, LeakyReLU 0.2 → Conv2D f/2→f k4 s2 same, LeakyReLU 0.2 →
//   Conv2D f→f k3 s2 same (its output is Dis_l) → LeakyReLU 0.2 → Flatten → Dense 1 (the logit).
// As an ImageFeatures, its features are Dis_l unpooled and unscaled, so the nearest frame under
// them is the one L_llike, the VAE-GAN's reconstruction term, calls closest (--similarity feature).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/model/vae.h"
#include "core/nav/image_features.h"

namespace lm {

struct DiscriminatorConfig {
    int width = 60, height = 60, channels = 3;
    int filters = 32;    // channels of the last two convolutions (the first has half)
    float slope = 0.2f;  // LeakyReLU slope
};
nlohmann::json to_json(const DiscriminatorConfig& config);
// throws InputError naming `where` and the field.
DiscriminatorConfig discriminator_config_from_json(const nlohmann::json& j,
                                                   const std::string& where);
void validate_discriminator_config(const DiscriminatorConfig& config, const std::string& where);

class Discriminator : public ImageFeatures {
  public:
    Discriminator(const DiscriminatorConfig& config, std::uint64_t seed);  // Glorot, zero biases
    static Discriminator with_zero_weights(const DiscriminatorConfig& config);
    ~Discriminator() override;
    Discriminator(Discriminator&&) noexcept;
    Discriminator& operator=(Discriminator&&) noexcept;

    const DiscriminatorConfig& config() const;
    int feature_dim() const;  // size of Dis_l per image
    std::int64_t parameter_count() const;
    std::vector<LayerSummary> describe() const;  // part "discriminator"

    // Evaluation passes (no state stored; safe from several threads; any number of rows, run in
    // chunks): the logits (rows x 1) and Dis_l (rows x feature_dim).
    MatrixRf logits(const MatrixRf& x) const;
    MatrixRf features(const MatrixRf& x) const override;

    // Every weight and bias, by name and in checkpoint order (checkpoints, optimiser steps).
    NamedParams named_parameters();
    std::vector<nn::Param*> parameters();

    // Training passes, for the vae-gan objective (core/model/vaegan.cpp), over caller-owned
    // buffers as Vae's are: acts[i] the input of layer i, grads one scratch tensor per layer
    // boundary. Layers [0, feature_end()) give Dis_l, [feature_end(), layer_count()) the logit.
    std::size_t layer_count() const;
    std::size_t feature_end() const;
    // requires: acts[0] holds the images. ensures: acts[i + 1] is the output of layer i, every
    // layer run (the evaluation passes' arithmetic: the network has no dropout).
    void forward_layers(std::vector<nn::Tensor>& acts);
    // Layers [begin, end) backward from dy, the gradient in acts[end]. requires: acts from
    // forward_layers. ensures: dx (when non-null) is the gradient in acts[begin]; with
    // param_grads, those layers' parameter gradients are written.
    void backward_layers(std::vector<nn::Tensor>& acts, std::vector<nn::Tensor>& grads,
                         std::size_t begin, std::size_t end, const nn::Tensor& dy, nn::Tensor* dx,
                         bool param_grads);

    struct Impl;  // the layers (core/model/discriminator_impl.h), reached through the members above

  private:
    explicit Discriminator(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace lm

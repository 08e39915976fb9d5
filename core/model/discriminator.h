// The VAE-GAN's discriminator (docs/design.md "The model", `train --loss vae-gan`; Larsen et
// al. 2016): a small convolutional network that scores an image as real (logit > 0) or made by
// the decoder, and whose intermediate features Dis_l are the learned similarity the VAE's
// reconstruction term is measured in. Images are rows of a MatrixRf: CHW flattened, in [0,1].
//   Conv2D C→f/2 k4 s2 same, LeakyReLU 0.2 → Conv2D f/2→f k4 s2 same, LeakyReLU 0.2 →
//   Conv2D f→f k3 s2 same (its output is Dis_l) → LeakyReLU 0.2 → Flatten → Dense 1 (the logit).
// As an ImageFeatures, its features are Dis_l unpooled and unscaled, so the nearest frame under
// them is the one L_llike, the VAE-GAN's reconstruction term, calls closest (--similarity feature).
#pragma once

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

    // Evaluation passes (no state kept; safe from several threads; any number of rows, run in
    // chunks): the logits (rows x 1) and Dis_l (rows x feature_dim).
    MatrixRf logits(const MatrixRf& x) const;
    MatrixRf features(const MatrixRf& x) const override;

    // Every weight and bias, by name and in checkpoint order (checkpoints, optimiser steps).
    NamedParams named_parameters();
    std::vector<nn::Param*> parameters();

    struct Impl;
    Impl& impl();  // the layers themselves, for the vae-gan training passes in core/model

  private:
    explicit Discriminator(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace lm

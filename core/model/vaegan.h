// `train --loss vae-gan` (docs/design.md "The model"; Larsen et al. 2016, "Autoencoding beyond
// pixels using a learned similarity metric"): the VAE trained together with a discriminator
// (core/model/discriminator.h). Per batch of n images x, with x̃ = Dec(z), z ~ Enc(x), and
// x_p = Dec(z_p), z_p ~ N(0, I), the per-image terms are
//   L_prior = KL(q(z|x) ‖ N(0, I))                                   (the thesis's KL)
//   L_llike = ½ ‖Dis_l(x) − Dis_l(x̃)‖²     (Gaussian log-likelihood of Dis_l(x) around Dis_l(x̃),
//                                          unit variance, without its constant)
//   L_GAN   = −log D(x) − log(1 − D(x̃)) − log(1 − D(x_p))             (the discriminator's loss)
// and each network descends its own objective, all from the same forward pass:
//   encoder        L_prior + L_llike   (+ the temporal term when on)
//   decoder        γ · L_llike − L_GAN
//   discriminator  L_GAN
// The encoder gets no gradient of L_GAN; the discriminator none of L_llike.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace lm {

struct VaeGanOptions {
    // γ, the weight of the decoder's reconstruction against fooling the discriminator: the
    // authors' published CelebA setting.
    double gamma = 1e-5;
    int filters = 32;  // the discriminator's convolution channels
};

// throws InputError naming the option.
void validate(const VaeGanOptions& options);
nlohmann::json to_json(const VaeGanOptions& options);
// Missing fields keep the defaults; throws InputError "<where>: field '<f>': expected ..." for a
// field of the wrong type.
VaeGanOptions vaegan_from_json(const nlohmann::json& j, const std::string& where);

// "bce" (the thesis) or "vae-gan"; anything else: InputError naming --loss.
void validate_loss_name(const std::string& loss);

}  // namespace lm

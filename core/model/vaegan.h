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
// Options beyond the paper's objective, each off by default:
//   pixel    adds pixel · BCE(x, x̃), the thesis's reconstruction term, to the encoder's and the
//            decoder's objective (and to L_llike as history.csv reports it)
//   edges    adds edges · GDL(x, x̃), the image-gradient difference of Mathieu et al. 2016:
//            over every pair of horizontally or vertically adjacent pixels p, q of a channel,
//            (|x̃_p − x̃_q| − |x_p − x_q|)², so the reconstruction's edges are as strong as the
//            frame's where a blurred mean would flatten them; added like pixel
//   ssim     adds ssim · Σ (1 − SSIM), the structural dissimilarity of every 11 × 11 Gaussian
//            window (σ 1.5) that fits in a channel of x̃ against x (Wang et al. 2004, as a loss
//            in Snell et al. 2017): the local means, contrasts and correlations the report's
//            SSIM measures, asked for directly; added like pixel
//   balance  the equilibrium rule of the authors' code: a batch whose discriminator cost on
//            the real images (mean −log D(x)) or on the prior samples (mean −log(1 − D(x_p)))
//            is below k_equilibrium − k_equilibrium_margin does not step the discriminator;
//            one above k_equilibrium + k_equilibrium_margin does not step the decoder (its
//            gradient is zeroed, so with RMSprop it stays where it is); both step when both
//            would pause
//   dis_lr_scale  the discriminator's learning rate over the run's --lr
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/common/ssim.h"

namespace lm {

struct VaeGanOptions {
    // γ, the weight of the decoder's reconstruction against fooling the discriminator: the
    // authors' published CelebA setting.
    double gamma = 1e-5;
    int filters = 32;         // the discriminator's convolution channels
    double pixel = 0;         // weight of the pixel BCE added to L_llike (0: the paper's objective)
    double edges = 0;         // weight of the image-gradient difference added likewise
    double ssim = 0;          // weight of the structural dissimilarity added likewise
    bool balance = false;     // pause the network that is ahead (the equilibrium rule)
    double dis_lr_scale = 1;  // the discriminator's learning rate over the run's --lr
};

// The train options that set VaeGanOptions: a bce run refuses them, a resumed run must not
// contradict them.
inline constexpr const char* k_vaegan_options[] = {
    "--gamma", "--dis-filters", "--pixel", "--edges", "--ssim", "--balance", "--dis-lr-scale"};

// The equilibrium band of the authors' code, on the discriminator's per-image costs (nats).
inline constexpr double k_equilibrium = 0.68, k_equilibrium_margin = 0.35;

// The equilibrium rule: which networks a batch steps, from the discriminator's mean cost on the
// real images and on the prior samples.
struct EquilibriumSteps {
    bool discriminator = true, decoder = true;
};
EquilibriumSteps equilibrium_steps(double real_cost, double sampled_cost);

// throws InputError naming the option.
void validate(const VaeGanOptions& options);
nlohmann::json to_json(const VaeGanOptions& options);
// Missing fields keep the defaults; throws InputError "<where>: field '<f>': expected ..." for a
// field of the wrong type.
VaeGanOptions vaegan_from_json(const nlohmann::json& j, const std::string& where);

// The edges term of n CHW images y against x: the sum over images, channels and every pair of
// horizontally or vertically adjacent pixels p, q of (|y_p − y_q| − |x_p − x_q|)². With dy, adds
// its gradient in y there. requires: y, x (and dy) hold n · channels · height · width floats.
double edge_difference(const float* y, const float* x, int n, int channels, int height, int width,
                       float* dy = nullptr);

// The ssim term of n CHW images y against x: the sum over images, channels and every
// k_ssim_window-wide window that fits in the plane (core/common/ssim.h) of 1 − SSIM. With dy, adds
// its gradient in y there. requires: y, x (and dy) hold n · channels · height · width floats,
// height and width at least k_ssim_window.
double structural_dissimilarity(const float* y, const float* x, int n, int channels, int height,
                                int width, float* dy = nullptr);

// "bce" (the thesis) or "vae-gan"; anything else: InputError naming --loss.
void validate_loss_name(const std::string& loss);

}  // namespace lm

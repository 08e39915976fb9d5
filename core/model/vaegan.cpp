// VAE-GAN training (core/model/vaegan.h): one forward pass of encoder, decoder (reconstructions
// and prior samples in one batch) and discriminator (real, reconstructed and sampled images in
// one batch), then each network's gradient from its own objective.
#include "core/model/vaegan.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/common/error.h"
#include "core/common/json_fields.h"
#include "core/model/encoder_backward.h"
#include "core/model/trainer.h"

namespace lm {

using nn::Tensor;

void validate(const VaeGanOptions& o) {
    if (!(std::isfinite(o.gamma) && o.gamma >= 0 && o.gamma <= 1e6))
        throw_input_error("--gamma", "expected a weight in 0..1e6");
    if (o.filters < 2 || o.filters > 1024)
        throw_input_error("--dis-filters", "expected an integer in 2..1024");
    if (!(std::isfinite(o.pixel) && o.pixel >= 0 && o.pixel <= 1e6))
        throw_input_error("--pixel", "expected a weight in 0..1e6");
    if (!(std::isfinite(o.edges) && o.edges >= 0 && o.edges <= 1e6))
        throw_input_error("--edges", "expected a weight in 0..1e6");
    if (!(std::isfinite(o.ssim) && o.ssim >= 0 && o.ssim <= 1e6))
        throw_input_error("--ssim", "expected a weight in 0..1e6");
    if (!(std::isfinite(o.dis_lr_scale) && o.dis_lr_scale > 0 && o.dis_lr_scale <= 1e3))
        throw_input_error("--dis-lr-scale", "expected a factor in (0, 1000]");
}

nlohmann::json to_json(const VaeGanOptions& o) {
    return {{"gamma", o.gamma},
            {"filters", o.filters},
            {"pixel", o.pixel},
            {"edges", o.edges},
            {"ssim", o.ssim},
            {"balance", o.balance},
            {"dis_lr_scale", o.dis_lr_scale}};
}

VaeGanOptions vaegan_from_json(const nlohmann::json& j, const std::string& where) {
    VaeGanOptions o;
    if (!j.is_object()) return o;
    const JsonFields f(j, where);
    o.gamma = f.number_or("gamma", o.gamma);
    o.filters = f.integer_or("filters", o.filters);
    o.pixel = f.number_or("pixel", o.pixel);
    o.edges = f.number_or("edges", o.edges);
    o.ssim = f.number_or("ssim", o.ssim);
    o.balance = f.boolean_or("balance", o.balance);
    o.dis_lr_scale = f.number_or("dis_lr_scale", o.dis_lr_scale);
    return o;
}

EquilibriumSteps equilibrium_steps(double real_cost, double sampled_cost) {
    const double low = k_equilibrium - k_equilibrium_margin,
                 high = k_equilibrium + k_equilibrium_margin;
    EquilibriumSteps out;
    out.discriminator = !(real_cost < low || sampled_cost < low);  // not when it is too good
    out.decoder = !(real_cost > high || sampled_cost > high);      // not when it is too weak
    if (!out.discriminator && !out.decoder) out.discriminator = out.decoder = true;
    return out;
}

void validate_loss_name(const std::string& loss) {
    if (loss != "bce" && loss != "vae-gan")
        throw_input_error("--loss", "expected bce or vae-gan, got \"" + loss + "\"");
}

double edge_difference(const float* y, const float* x, int n, int channels, int height, int width,
                       float* dy) {
    LM_CHECK(n >= 0 && channels >= 1 && height >= 1 && width >= 1, "edge_difference: sizes");
    const std::size_t plane = std::size_t(width) * height;
    double sum = 0;
    for (std::size_t p0 = 0; p0 < std::size_t(n) * channels * plane; p0 += plane) {
        const float* yp = y + p0;
        const float* xp = x + p0;
        auto add_pair = [&](std::size_t a, std::size_t b) {
            const float step = yp[a] - yp[b];
            const float e = std::fabs(step) - std::fabs(xp[a] - xp[b]);
            sum += double(e) * e;
            if (!dy) return;
            const float g = step > 0 ? 2.f * e : (step < 0 ? -2.f * e : 0.f);
            dy[p0 + a] += g;
            dy[p0 + b] -= g;
        };
        for (int r = 0; r < height; ++r)
            for (int col = 0; col < width; ++col) {
                const std::size_t i = std::size_t(r) * width + col;
                if (col + 1 < width) add_pair(i, i + 1);     // the right neighbour
                if (r + 1 < height) add_pair(i, i + width);  // the lower neighbour
            }
    }
    return sum;
}

namespace {

// The window's separable Gaussian weights, summing to 1.
std::array<double, k_ssim_window> ssim_weights() {
    std::array<double, k_ssim_window> g{};
    double sum = 0;
    for (int i = 0; i < k_ssim_window; ++i) {
        const double t = i - (k_ssim_window - 1) / 2.0;
        sum += g[std::size_t(i)] = std::exp(-t * t / (2 * k_ssim_sigma * k_ssim_sigma));
    }
    for (double& v : g) v /= sum;
    return g;
}

// A plane's windowed means: out(r, c) = Σ g_i g_j in(r + i, c + j) over the windows that fit
// (out is (height − 10) × (width − 10)); `scatter` is its transpose. In double: a variance is a
// difference of two such means, which float would leave off by more than SSIM's C2 allows.
struct WindowFilter {
    int height, width, oh, ow;
    std::array<double, k_ssim_window> g = ssim_weights();
    std::vector<double> rows;  // the horizontal pass, height x ow

    WindowFilter(int h, int w)
        : height(h),
          width(w),
          oh(h - k_ssim_window + 1),
          ow(w - k_ssim_window + 1),
          rows(std::size_t(h) * ow) {}

    void gather(const double* in, double* out) {
        for (int r = 0; r < height; ++r)
            for (int c = 0; c < ow; ++c) {
                double s = 0;
                for (int j = 0; j < k_ssim_window; ++j)
                    s += g[std::size_t(j)] * in[r * width + c + j];
                rows[std::size_t(r) * ow + c] = s;
            }
        for (int r = 0; r < oh; ++r)
            for (int c = 0; c < ow; ++c) {
                double s = 0;
                for (int i = 0; i < k_ssim_window; ++i)
                    s += g[std::size_t(i)] * rows[std::size_t(r + i) * ow + c];
                out[r * ow + c] = s;
            }
    }
    // in[q] += scale[q] · Σ_p g(q − p) out[p]; no scale means 1.
    void scatter(const double* out, const double* scale, double* in) {
        std::fill(rows.begin(), rows.end(), 0.0);
        for (int r = 0; r < oh; ++r)
            for (int i = 0; i < k_ssim_window; ++i)
                for (int c = 0; c < ow; ++c)
                    rows[std::size_t(r + i) * ow + c] += g[std::size_t(i)] * out[r * ow + c];
        for (int r = 0; r < height; ++r)
            for (int c = 0; c < ow; ++c) {
                const double v = rows[std::size_t(r) * ow + c];
                for (int j = 0; j < k_ssim_window; ++j) {
                    const int q = r * width + c + j;
                    in[q] += (scale ? scale[q] : 1.0) * g[std::size_t(j)] * v;
                }
            }
    }
};

}  // namespace

double structural_dissimilarity(const float* y, const float* x, int n, int channels, int height,
                                int width, float* dy) {
    LM_CHECK(n >= 0 && channels >= 1 && height >= k_ssim_window && width >= k_ssim_window,
             "structural_dissimilarity: sizes");
    const std::size_t plane = std::size_t(width) * height;
    WindowFilter filter(height, width);
    const std::size_t windows = std::size_t(filter.oh) * filter.ow;
    std::vector<double> xs(plane), ys(plane), products(plane), grad(plane), mx(windows),
        my(windows), exx(windows), eyy(windows), exy(windows), da(windows), db(windows),
        dc(windows);
    double sum = 0;
    for (std::size_t p0 = 0; p0 < std::size_t(n) * channels * plane; p0 += plane) {
        std::copy(x + p0, x + p0 + plane, xs.begin());
        std::copy(y + p0, y + p0 + plane, ys.begin());
        filter.gather(xs.data(), mx.data());
        filter.gather(ys.data(), my.data());
        auto moment = [&](const std::vector<double>& a, const std::vector<double>& b,
                          std::vector<double>& out) {
            for (std::size_t q = 0; q < plane; ++q) products[q] = a[q] * b[q];
            filter.gather(products.data(), out.data());
        };
        moment(xs, xs, exx);
        moment(ys, ys, eyy);
        moment(xs, ys, exy);
        for (std::size_t p = 0; p < windows; ++p) {
            const double ux = mx[p], uy = my[p];
            const double n1 = 2 * ux * uy + k_ssim_c1, n2 = 2 * (exy[p] - ux * uy) + k_ssim_c2;
            const double d1 = ux * ux + uy * uy + k_ssim_c1,
                         d2 = (exx[p] - ux * ux) + (eyy[p] - uy * uy) + k_ssim_c2;
            const double s = n1 * n2 / (d1 * d2);
            sum += 1 - s;
            // −∂SSIM over the window's mean of y, mean of y², and mean of x·y.
            da[p] = -s * (2 * ux / n1 - 2 * uy / d1 - 2 * ux / n2 + 2 * uy / d2);
            db[p] = s / d2;
            dc[p] = -2 * s / n2;
        }
        if (!dy) continue;
        std::fill(grad.begin(), grad.end(), 0.0);
        filter.scatter(da.data(), nullptr, grad.data());
        for (std::size_t q = 0; q < plane; ++q) products[q] = 2 * ys[q];
        filter.scatter(db.data(), products.data(), grad.data());
        filter.scatter(dc.data(), xs.data(), grad.data());
        for (std::size_t q = 0; q < plane; ++q) dy[p0 + q] += float(grad[q]);
    }
    return sum;
}

namespace {

// Scratch buffers reused between steps of one pair of networks (training is single-caller).
struct GanBuffers : EncoderStepBuffers {
    std::vector<Tensor> dec, dis, dec_grads, dis_grads;
    Tensor dlogit, dfeature, dimage_enc, dimage_gan, dy_dec, dlogits;
    std::vector<float> edge_grad;  // the edge difference's gradient in the reconstructions
    std::vector<float> ssim_grad;  // the structural dissimilarity's gradient likewise
};

GanBuffers& gan_buffers_for(const Vae& vae, const Discriminator& dis) {
    thread_local const Vae* owner = nullptr;
    thread_local const Discriminator* owner_dis = nullptr;
    thread_local GanBuffers buffers;
    if (owner != &vae || owner_dis != &dis) {
        buffers = GanBuffers{};
        owner = &vae;
        owner_dis = &dis;
    }
    return buffers;
}

// log(1 + e^v), stable for any v.
double softplus(double v) {
    return std::max(v, 0.0) + std::log1p(std::exp(-std::fabs(v)));
}

double sigmoid(double v) {
    return v >= 0 ? 1.0 / (1.0 + std::exp(-v)) : std::exp(v) / (1.0 + std::exp(v));
}

}  // namespace

namespace {

// Encoder, z = μ + σ ⊙ ε, the decoder on the n reconstructions' z and n prior draws (rows
// [0, n) of b.dec are x̃, [n, 2n) x_p), and the discriminator on x, x̃ and x_p (rows [0, n),
// [n, 2n), [2n, 3n) of b.dis).
void forward_all(Vae& vae, Discriminator& dis, GanBuffers& b, const float* x, int n, nn::Rng& rng) {
    const int k = vae.latent_dim();
    vae.forward_encoder(b, x, n, rng);
    const nn::Shape image = b.enc[0].shape;
    const std::size_t d = std::size_t(image.size());
    b.eps.resize(n, b.mu.shape);
    for (float& e : b.eps.data) e = float(rng.normal());
    if (b.dec.empty()) b.dec.resize(1);
    b.dec[0].resize(2 * n, b.mu.shape);
    const auto mu = b.mu.array(), lv = b.logvar.array();
    const std::size_t nk = std::size_t(n) * k;
    Eigen::Map<Eigen::ArrayXf>(b.dec[0].ptr(), Eigen::Index(nk)) =
        mu + (0.5f * lv).exp() * b.eps.array();
    for (std::size_t i = nk; i < 2 * nk; ++i) b.dec[0].data[i] = float(rng.normal());
    vae.forward_decoder(b.dec, vae.decoder_layers(), rng);
    const Tensor& decoded = b.dec.back();
    if (b.dis.empty()) b.dis.resize(1);
    b.dis[0].resize(3 * n, image);
    std::copy(x, x + n * d, b.dis[0].ptr());
    std::copy(decoded.ptr(), decoded.ptr() + 2 * n * d, b.dis[0].ptr() + n * d);
    dis.forward_layers(b.dis);
}

// L_GAN with its logit gradients (b.dlogit for the discriminator, `dlogit_dec` for the
// decoder's −L_GAN), and L_llike with its gradient in Dis_l(x̃) (b.dfeature).
void gan_terms(const Discriminator& dis, GanBuffers& b, int n, Tensor& dlogit_dec, BatchLoss& out) {
    const Tensor& features = b.dis[dis.feature_end()];
    const Tensor& logits = b.dis.back();
    LM_CHECK(!features.channel_blocks, "vae-gan: Dis_l left channel-blocked");
    const std::size_t fd = std::size_t(features.shape.size());
    const double inv_n = 1.0 / n;
    b.dlogit.resize(3 * n, logits.shape);
    dlogit_dec.resize(3 * n, logits.shape);
    for (int i = 0; i < 3 * n; ++i) {
        const double a = logits.data[std::size_t(i)], s = sigmoid(a);
        const bool real = i < n;
        const double cost = real ? softplus(-a) : softplus(a);  // −log D(x), −log(1 − D(·))
        out.discriminator += cost;
        if (real) out.dis_real += cost * inv_n;
        if (i >= 2 * n) out.dis_sampled += cost * inv_n;
        b.dlogit.data[std::size_t(i)] = float((real ? s - 1.0 : s) * inv_n);
        dlogit_dec.data[std::size_t(i)] = real ? 0.f : float(-s * inv_n);
    }
    b.dfeature.resize(3 * n, features.shape);
    b.dfeature.zero();
    for (int i = 0; i < n; ++i) {
        const float* real = features.ptr() + std::size_t(i) * fd;
        const float* recon = features.ptr() + std::size_t(n + i) * fd;
        float* g = b.dfeature.ptr() + std::size_t(n + i) * fd;
        double sum = 0;
        for (std::size_t j = 0; j < fd; ++j) {
            const double diff = double(recon[j]) - double(real[j]);
            sum += diff * diff;
            g[j] = float(diff * inv_n);
        }
        out.reconstruction += 0.5 * sum;
    }
}

// The pixel BCE of the n reconstructions, summed (from the decoder's logits, stably).
double pixel_bce(const Vae& vae, const GanBuffers& b, const float* x, int n) {
    const Tensor& a = b.dec[vae.decoder_layers() - 1];
    const std::size_t nd = std::size_t(n) * std::size_t(vae.output_dim());
    double sum = 0;
    for (std::size_t i = 0; i < nd; ++i) {
        const float v = a.data[i];
        sum += double(std::max(v, 0.f) - x[i] * v + std::log1p(std::exp(-std::fabs(v))));
    }
    return sum;
}

// An image term (edge_difference, structural_dissimilarity) of the n reconstructions against x,
// summed, its gradient in them kept in `grad` for both of the decoder's backward passes.
template <class Term>
double image_term(const VaeConfig& c, const GanBuffers& b, const float* x, int n, Term term,
                  std::vector<float>& grad) {
    const Tensor& decoded = b.dec.back();
    LM_CHECK(!decoded.channel_blocks, "vae-gan: reconstructions left channel-blocked");
    grad.assign(std::size_t(n) * c.channels * c.height * c.width, 0.f);
    return term(decoded.ptr(), x, n, c.channels, c.height, c.width, grad.data());
}

// Adds `scale` times such a gradient in the reconstructions at the decoder's logits, through the
// sigmoid.
void add_image_gradient(GanBuffers& b, const std::vector<float>& grad, float scale) {
    const Tensor& decoded = b.dec.back();
    for (std::size_t i = 0; i < grad.size(); ++i) {
        const float y = decoded.data[i];
        b.dlogits.data[i] += scale * grad[i] * y * (1.f - y);
    }
}

// The weights of the terms added in pixels to the reconstruction term (vaegan.h), each already
// scaled for the pass it is used in.
struct PixelTerms {
    float pixel = 0, edges = 0, ssim = 0;
    bool any() const { return pixel != 0.f || edges != 0.f || ssim != 0.f; }
    PixelTerms times(float f) const { return {f * pixel, f * edges, f * ssim}; }
};

// The decoder's backward pass from image gradients `dy` (2n rows) plus, at the logits, the
// `terms`-weighted gradients of the batch-mean pixel BCE and image terms on its first n
// rows: parameter gradients, or the gradient in z (`dz`).
void decoder_backward(Vae& vae, GanBuffers& b, const float* x, int n, PixelTerms terms,
                      const Tensor& dy, Tensor* dz, bool param_grads) {
    const std::size_t end = vae.decoder_layers();
    if (!terms.any()) {
        vae.backward_decoder(b.dec, b.dec_grads, 0, end, dy, dz, param_grads);
        return;
    }
    vae.backward_decoder(b.dec, b.dec_grads, end - 1, end, dy, &b.dlogits, false);
    const Tensor& decoded = b.dec.back();
    const std::size_t nd = std::size_t(n) * std::size_t(vae.output_dim());
    const float scale = terms.pixel / float(n);
    if (terms.pixel != 0.f)
        for (std::size_t i = 0; i < nd; ++i) b.dlogits.data[i] += scale * (decoded.data[i] - x[i]);
    if (terms.edges != 0.f) add_image_gradient(b, b.edge_grad, terms.edges / float(n));
    if (terms.ssim != 0.f) add_image_gradient(b, b.ssim_grad, terms.ssim / float(n));
    vae.backward_decoder(b.dec, b.dec_grads, 0, end - 1, b.dlogits, dz, param_grads);
}

// Gradients in the images x, x̃ and x_p through the discriminator: its parameter gradients of
// L_GAN, then, its parameters untouched, the image gradients of L_llike (b.dimage_enc) and of
// the decoder's −L_GAN (b.dimage_gan, from `dlogit_dec`).
void discriminator_backward(Discriminator& dis, GanBuffers& b, const Tensor& dlogit_dec) {
    const std::size_t fe = dis.feature_end(), end = dis.layer_count();
    dis.backward_layers(b.dis, b.dis_grads, 0, end, b.dlogit, nullptr, true);
    dis.backward_layers(b.dis, b.dis_grads, 0, fe, b.dfeature, &b.dimage_enc, false);
    Tensor dfeature_gan;
    dis.backward_layers(b.dis, b.dis_grads, fe, end, dlogit_dec, &dfeature_gan, false);
    dis.backward_layers(b.dis, b.dis_grads, 0, fe, dfeature_gan, &b.dimage_gan, false);
}

// The decoder's two passes from the discriminator's image gradients: its parameter gradients
// of γ·(L_llike + pixel·BCE + image terms) − L_GAN on x̃ and x_p, then the encoder's path,
// L_llike + pixel·BCE + image terms alone back to z (b.dz, no parameter gradients).
void decoder_gradients(Vae& vae, GanBuffers& b, const float* x, int n, float gamma,
                       PixelTerms terms) {
    const std::size_t d = std::size_t(vae.output_dim());
    b.dy_dec.resize(2 * n, b.enc[0].shape);
    for (std::size_t i = 0; i < 2 * n * d; ++i)
        b.dy_dec.data[i] =
            b.dimage_gan.data[n * d + i] + (i < n * d ? gamma * b.dimage_enc.data[n * d + i] : 0.f);
    decoder_backward(vae, b, x, n, terms.times(gamma), b.dy_dec, nullptr, true);
    std::copy(b.dimage_enc.ptr() + n * d, b.dimage_enc.ptr() + 2 * n * d, b.dy_dec.ptr());
    std::fill(b.dy_dec.ptr() + n * d, b.dy_dec.ptr() + 2 * n * d, 0.f);
    decoder_backward(vae, b, x, n, terms, b.dy_dec, &b.dz, false);
}

// The KL term of the step's n codes (n x k means and log variances in b), summed.
double kl_term(const GanBuffers& b, int n, int k) {
    double kl = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < k; ++j) {
            const double mv = b.mu.data[std::size_t(i) * k + j],
                         lvv = b.logvar.data[std::size_t(i) * k + j];
            kl += -0.5 * (1 + lvv - mv * mv - std::exp(lvv));
        }
    return kl;
}

}  // namespace

BatchLoss vaegan_gradients(Vae& vae, Discriminator& discriminator, const float* x, int n,
                           nn::Rng& rng, const VaeGanOptions& options,
                           const TemporalBatch& temporal) {
    auto& b = gan_buffers_for(vae, discriminator);
    const VaeConfig& vc = vae.config();
    const DiscriminatorConfig& dc = discriminator.config();
    LM_CHECK(dc.channels == vc.channels && dc.height == vc.height && dc.width == vc.width,
             "vae-gan: discriminator and VAE image sizes differ");
    forward_all(vae, discriminator, b, x, n, rng);
    BatchLoss out;
    Tensor dlogit_dec;
    gan_terms(discriminator, b, n, dlogit_dec, out);
    const PixelTerms terms{float(options.pixel), float(options.edges), float(options.ssim)};
    if (terms.pixel > 0.f) out.reconstruction += options.pixel * pixel_bce(vae, b, x, n);
    if (terms.edges > 0.f)
        out.reconstruction += options.edges * image_term(vc, b, x, n, edge_difference, b.edge_grad);
    if (terms.ssim > 0.f)
        out.reconstruction +=
            options.ssim * image_term(vc, b, x, n, structural_dissimilarity, b.ssim_grad);
    discriminator_backward(discriminator, b, dlogit_dec);
    decoder_gradients(vae, b, x, n, float(options.gamma), terms);
    // Encoder: KL + L_llike (+ the temporal term), as in elbo_gradients.
    out.kl = kl_term(b, n, vae.latent_dim());
    out.loss = out.reconstruction + out.kl;
    out.temporal = encoder_backward(vae, b, n, float(1.0 / n), temporal, "vaegan_gradients");
    out.loss += out.temporal;
    return out;
}

BatchLoss vaegan_train_step(Vae& vae, Discriminator& discriminator, nn::Optimizer& optimizer,
                            nn::Optimizer& discriminator_optimizer, const float* x, int n,
                            nn::Rng& rng, const VaeGanOptions& options,
                            const TemporalBatch& temporal) {
    BatchLoss loss = vaegan_gradients(vae, discriminator, x, n, rng, options, temporal);
    if (!std::isfinite(loss.loss) || !std::isfinite(loss.discriminator)) return loss;
    const EquilibriumSteps steps =
        options.balance ? equilibrium_steps(loss.dis_real, loss.dis_sampled) : EquilibriumSteps{};
    const bool step_dis = steps.discriminator, step_dec = steps.decoder;
    if (!step_dec)
        for (nn::Param* p : vae.decoder_parameters()) p->grad.zero();
    optimizer.step(vae.parameters());
    if (step_dis) discriminator_optimizer.step(discriminator.parameters());
    loss.paused_discriminator = !step_dis;
    loss.paused_decoder = !step_dec;
    return loss;
}

}  // namespace lm

// The thesis VAE (docs/design.md "The model"): layer lists, inference API, describe().
#include "core/model/vae.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/common/error.h"
#include "core/common/json_fields.h"
#include "core/model/affine_pieces.h"
#include "core/model/layer_profile.h"
#include "core/model/step_buffers.h"
#include "core/model/vae_impl.h"

namespace lm {

using nn::Pass;
using nn::Shape;
using nn::Tensor;

nlohmann::json to_json(const VaeConfig& c) {
    return {{"width", c.width},     {"height", c.height}, {"channels", c.channels},
            {"filters", c.filters}, {"hidden", c.hidden}, {"latent", c.latent},
            {"dropout", c.dropout}};
}

VaeConfig vae_config_from_json(const nlohmann::json& j, const std::string& where) {
    const JsonFields f(j, where, "", "a JSON object with the model's sizes");
    VaeConfig c;
    c.width = f.integer("width");
    c.height = f.integer("height");
    c.channels = f.integer("channels");
    c.filters = f.integer("filters");
    c.hidden = f.integer("hidden");
    c.latent = f.integer("latent");
    c.dropout = float(f.number("dropout", "a number in [0,1)"));
    validate_vae_config(c, where);
    return c;
}

void validate_vae_config(const VaeConfig& c, const std::string& where) {
    auto bad = [&](const std::string& field, const std::string& what) {
        throw_input_error(where + ": " + field, what);
    };
    if (c.width < 4 || c.width > 4096 || c.width % 2)
        bad("width", "expected an even number in 4..4096");
    if (c.height < 4 || c.height > 4096 || c.height % 2)
        bad("height", "expected an even number in 4..4096");
    if (c.channels < 1 || c.channels > 4) bad("channels", "expected 1..4");
    if (c.filters < 1 || c.filters > 1024) bad("filters", "expected 1..1024");
    if (c.hidden < 1 || c.hidden > 65536) bad("hidden", "expected 1..65536");
    if (c.latent < 1 || c.latent > 1024) bad("latent", "expected 1..1024");
    if (!(c.dropout >= 0.f && c.dropout < 1.f)) bad("dropout", "expected a number in [0,1)");
    // The dense layers hold filters x (width/2) x (height/2) x hidden weights each.
    const double dense = double(c.filters) * (c.width / 2) * (c.height / 2) * c.hidden;
    if (dense > k_max_dense_weights)
        bad("size", "filters x (width/2) x (height/2) x hidden = " +
                        std::to_string((long long)dense) + " dense weights, expected at most " +
                        std::to_string((long long)k_max_dense_weights) +
                        " (use a smaller --size, --filters or --hidden)");
}

namespace {
std::atomic<std::uint64_t> g_next_model_id{1};
}  // namespace

namespace {

// The recorded head must be the layers the fast path assumes: a programmer's mistake otherwise.
void check_decoder_head(const std::vector<std::unique_ptr<nn::Layer>>& layers,
                        const DecoderHead& h) {
    auto is = [&](std::size_t i, const char* kind) {
        return i < layers.size() && layers[i]->kind() == kind;
    };
    LM_CHECK(is(0, "dense") && is(h.hidden_relu, "relu") && h.hidden_relu + 1 < h.affine_end &&
                 is(h.affine_end - 1, "dense") && h.fused_end == h.affine_end + 2 &&
                 is(h.affine_end, "relu") && is(h.affine_end + 1, "reshape") &&
                 h.fused_end < layers.size(),
             "decoder head: the recorded layers are not Dense, ReLU, ..., Dense, ReLU, Reshape");
    for (std::size_t i = h.hidden_relu + 1; i + 1 < h.affine_end; ++i)
        LM_CHECK(is(i, "dropout"),
                 "decoder head: only Dropout may sit between the head's ReLU and Dense");
}

}  // namespace

Vae::Impl::Impl(const VaeConfig& c) : config(c), id(g_next_model_id++) {
    validate_vae_config(c, "model");
    int counts[16] = {};
    auto name_of = [&](const nn::Layer& layer) {
        static const char* kinds[] = {"conv2d",  "conv2d_transpose", "dense",   "relu",
                                      "sigmoid", "dropout",          "flatten", "reshape"};
        const std::string kind = layer.kind();
        int index = 0;
        for (int i = 0; i < 8; ++i)
            if (kind == kinds[i]) index = i;
        return kind + "_" + std::to_string(++counts[index]);
    };
    auto add = [&](std::vector<std::unique_ptr<nn::Layer>>& list, std::vector<std::string>& names,
                   std::unique_ptr<nn::Layer> layer) {
        names.push_back(name_of(*layer));
        list.push_back(std::move(layer));
        return list.back()->output_shape();
    };
    using nn::Padding;
    const int f = c.filters;
    Shape s = input_shape();
    s = add(encoder, encoder_names,
            std::make_unique<nn::Conv2D>(s, c.channels, 2, 1, Padding::same));
    s = add(encoder, encoder_names, std::make_unique<nn::ReLU>(s));
    s = add(encoder, encoder_names, std::make_unique<nn::Conv2D>(s, f, 2, 2, Padding::same));
    s = add(encoder, encoder_names, std::make_unique<nn::ReLU>(s));
    s = add(encoder, encoder_names, std::make_unique<nn::Conv2D>(s, f, 3, 1, Padding::same));
    s = add(encoder, encoder_names, std::make_unique<nn::ReLU>(s));
    s = add(encoder, encoder_names, std::make_unique<nn::Conv2D>(s, f, 3, 1, Padding::same));
    s = add(encoder, encoder_names, std::make_unique<nn::ReLU>(s));
    const Shape conv_shape = s;
    s = add(encoder, encoder_names, std::make_unique<nn::Reshape>(s, Shape{s.size(), 1, 1}, true));
    s = add(encoder, encoder_names, std::make_unique<nn::Dense>(s, c.hidden));
    s = add(encoder, encoder_names, std::make_unique<nn::ReLU>(s));
    s = add(encoder, encoder_names, std::make_unique<nn::Dropout>(s, c.dropout));
    mu_head = std::make_unique<nn::Dense>(s, c.latent);
    logvar_head = std::make_unique<nn::Dense>(s, c.latent);
    counts[2] += 2;  // the heads are dense layers too (named z_mean, z_log_var)

    s = latent_shape();
    s = add(decoder, decoder_names, std::make_unique<nn::Dense>(s, c.hidden));
    s = add(decoder, decoder_names, std::make_unique<nn::ReLU>(s));
    head.hidden_relu = decoder.size() - 1;
    s = add(decoder, decoder_names, std::make_unique<nn::Dropout>(s, c.dropout));
    s = add(decoder, decoder_names, std::make_unique<nn::Dense>(s, conv_shape.size()));
    head.affine_end = decoder.size();
    s = add(decoder, decoder_names, std::make_unique<nn::ReLU>(s));
    s = add(decoder, decoder_names, std::make_unique<nn::Reshape>(s, conv_shape, false));
    head.fused_end = decoder.size();
    s = add(decoder, decoder_names,
            std::make_unique<nn::ConvTranspose2D>(s, f, 3, 1, Padding::same));
    s = add(decoder, decoder_names, std::make_unique<nn::ReLU>(s));
    s = add(decoder, decoder_names,
            std::make_unique<nn::ConvTranspose2D>(s, f, 3, 1, Padding::same));
    s = add(decoder, decoder_names, std::make_unique<nn::ReLU>(s));
    s = add(decoder, decoder_names,
            std::make_unique<nn::ConvTranspose2D>(s, f, 3, 2, Padding::valid));
    s = add(decoder, decoder_names, std::make_unique<nn::ReLU>(s));
    s = add(decoder, decoder_names,
            std::make_unique<nn::Conv2D>(s, c.channels, 2, 1, Padding::valid));
    s = add(decoder, decoder_names, std::make_unique<nn::Sigmoid>(s));
    LM_CHECK(s == input_shape(), "decoder output shape differs from the input shape");
    check_decoder_head(decoder, head);
    nn::block_conv_chains(encoder);
    nn::block_conv_chains(decoder);
}

std::vector<std::pair<std::string, nn::Param*>> Vae::Impl::named_parameters() {
    std::vector<std::pair<std::string, nn::Param*>> out;
    auto add_layer = [&](const std::string& name, nn::Layer& layer) {
        for (nn::Param* p : layer.parameters()) out.emplace_back(name + "/" + p->name, p);
    };
    for (std::size_t i = 0; i < encoder.size(); ++i) add_layer(encoder_names[i], *encoder[i]);
    add_layer("z_mean", *mu_head);
    add_layer("z_log_var", *logvar_head);
    for (std::size_t i = 0; i < decoder.size(); ++i) add_layer(decoder_names[i], *decoder[i]);
    return out;
}

std::vector<nn::Param*> Vae::Impl::parameters() {
    std::vector<nn::Param*> out;
    for (auto& [name, p] : named_parameters()) out.push_back(p);
    return out;
}

namespace {
LayerProfile* g_profile = nullptr;
double now_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}
}  // namespace

void set_layer_profile(LayerProfile* profile) {
    g_profile = profile;
}

LayerProfile* active_layer_profile() {
    return g_profile;
}

double profile_seconds() {
    return now_seconds();
}

void profile_forward(const nn::Layer* layer, double t0) {
    if (!g_profile) return;
    auto& e = g_profile->layers[layer];
    e.forward += now_seconds() - t0;
    ++e.calls;
}

void Vae::Impl::forward(std::vector<std::unique_ptr<nn::Layer>>& layers, std::size_t begin,
                        std::size_t end, std::vector<Tensor>& acts, const Pass& pass) {
    if (acts.size() < end + 1) acts.resize(end + 1);
    for (std::size_t i = begin; i < end; ++i) {
        const double t0 = g_profile ? now_seconds() : 0;
        // At inference a transposed convolution and its ReLU run as one pass over the output,
        // saving a pass over the decoder's largest activations. Training keeps them apart, so
        // that its numbers stay those of the layers as written.
        auto* transposed = dynamic_cast<nn::ConvTranspose2D*>(layers[i].get());
        const bool fused =
            !pass.train && transposed && i + 1 < end && layers[i + 1]->kind() == "relu";
        if (fused)
            transposed->forward_relu(acts[i], acts[i + 1], acts[i + 2]);
        else
            layers[i]->forward(acts[i], acts[i + 1], pass);
        profile_forward(layers[i].get(), t0);
        if (g_profile && fused) ++g_profile->layers[layers[i + 1].get()].calls;
        i += fused;
    }
}

void Vae::Impl::backward(std::vector<std::unique_ptr<nn::Layer>>& layers, std::size_t begin,
                         std::size_t end, std::vector<Tensor>& acts, std::vector<Tensor>& bufs,
                         const Tensor& dy, Tensor* dx, bool param_grads,
                         const BackwardReplacement& replace) {
    if (bufs.size() < end + 1) bufs.resize(end + 1);
    const Tensor* grad = &dy;
    for (std::size_t i = end; i-- > begin;) {
        const bool need_dx = i > begin || dx;
        const double t0 = g_profile ? now_seconds() : 0;
        if (!(replace && need_dx && !param_grads && replace(i, *grad, bufs[i])))
            layers[i]->backward(acts[i], acts[i + 1], *grad, need_dx ? &bufs[i] : nullptr,
                                param_grads);
        if (g_profile) g_profile->layers[layers[i].get()].backward += now_seconds() - t0;
        if (need_dx) grad = &bufs[i];
    }
    if (dx && dx != grad) *dx = *grad;
}

void Vae::Impl::reserve_vjp_buffers(int rows) {
    if (vjp_buffers_reserved) return;
    vjp_buffers_reserved = true;
    if (inference_grads.size() < decoder.size() + 1) inference_grads.resize(decoder.size() + 1);
    if (inference_acts.size() < decoder.size() + 1) inference_acts.resize(decoder.size() + 1);
    for (std::size_t i = 0; i < decoder.size(); ++i) {
        inference_grads[i].data.reserve(std::size_t(rows) * decoder[i]->input_shape().size());
        inference_acts[i + 1].data.reserve(std::size_t(rows) * decoder[i]->output_shape().size());
    }
}

void Vae::Impl::encode_pass(std::vector<Tensor>& acts, Tensor& mu, Tensor& logvar,
                            const Pass& pass) {
    forward(encoder, encoder.size(), acts, pass);
    mu_head->forward(acts.back(), mu, pass);
    logvar_head->forward(acts.back(), logvar, pass);
}

void Vae::forward_encoder(EncoderStepBuffers& b, const float* x, int n, nn::Rng& rng) {
    Impl& m = mutable_impl();
    if (b.enc.empty()) b.enc.resize(1);
    b.enc[0].resize(n, m.input_shape());
    std::copy(x, x + b.enc[0].size(), b.enc[0].ptr());
    m.encode_pass(b.enc, b.mu, b.logvar, Pass{true, &rng});
}

void Vae::backward_encoder(EncoderStepBuffers& b) {
    Impl& m = mutable_impl();
    m.mu_head->backward(b.enc.back(), b.mu, b.dmu, &b.dh, true);
    m.logvar_head->backward(b.enc.back(), b.logvar, b.dlogvar, &b.dh2, true);
    b.dh.array() += b.dh2.array();
    Impl::backward(m.encoder, m.encoder.size(), b.enc, b.enc_grads, b.dh, nullptr, true);
}

std::size_t Vae::decoder_layers() const {
    return impl_->decoder.size();
}

void Vae::forward_decoder(std::vector<Tensor>& acts, std::size_t end, nn::Rng& rng) {
    Impl& m = mutable_impl();
    LM_CHECK(end <= m.decoder.size(), "forward_decoder: past the decoder's last layer");
    Impl::forward(m.decoder, end, acts, Pass{true, &rng});
}

void Vae::backward_decoder(std::vector<Tensor>& acts, std::vector<Tensor>& grads, std::size_t begin,
                           std::size_t end, const Tensor& dy, Tensor* dx, bool param_grads) {
    Impl& m = mutable_impl();
    LM_CHECK(begin <= end && end <= m.decoder.size(), "backward_decoder: layer range");
    Impl::backward(m.decoder, begin, end, acts, grads, dy, dx, param_grads);
}

// ---------------------------------------------------------------------------------------

Vae::Vae(const VaeConfig& config, std::uint64_t seed) : impl_(std::make_unique<Impl>(config)) {
    nn::Rng rng(seed);  // make_param zero-filled every value; initialise draws the weights
    for (auto& layer : impl_->encoder) layer->initialise(rng);
    impl_->mu_head->initialise(rng);
    impl_->logvar_head->initialise(rng);
    for (auto& layer : impl_->decoder) layer->initialise(rng);
}

Vae::Vae(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Vae Vae::with_zero_weights(const VaeConfig& config) {
    return Vae(std::make_unique<Impl>(config));
}

Vae::~Vae() = default;
Vae::Vae(Vae&&) noexcept = default;
Vae& Vae::operator=(Vae&&) noexcept = default;

const VaeConfig& Vae::config() const {
    return impl_->config;
}
int Vae::latent_dim() const {
    return impl_->config.latent;
}
int Vae::output_dim() const {
    return impl_->input_shape().size();
}
Vae::Impl& Vae::mutable_impl() {
    std::lock_guard lock(impl_->mutex);
    impl_->drop_inference_weights();
    ++impl_->weights_version;
    impl_->decoded_rows = 0;  // a decode before this access ran on the old weights
    return *impl_;
}
NamedParams Vae::named_parameters() {
    return mutable_impl().named_parameters();
}
std::vector<nn::Param*> Vae::parameters() {
    return mutable_impl().parameters();
}
std::vector<nn::Param*> Vae::decoder_parameters() {
    std::vector<nn::Param*> out;
    for (auto& layer : mutable_impl().decoder)
        for (nn::Param* p : layer->parameters()) out.push_back(p);
    return out;
}

std::vector<NamedLayer> Vae::layers() const {
    std::vector<NamedLayer> out;
    for (std::size_t i = 0; i < impl_->encoder.size(); ++i)
        out.push_back({"encoder", impl_->encoder_names[i], impl_->encoder[i].get()});
    out.push_back({"encoder", "z_mean", impl_->mu_head.get()});
    out.push_back({"encoder", "z_log_var", impl_->logvar_head.get()});
    for (std::size_t i = 0; i < impl_->decoder.size(); ++i)
        out.push_back({"decoder", impl_->decoder_names[i], impl_->decoder[i].get()});
    return out;
}

namespace {
void each_dense(std::vector<std::unique_ptr<nn::Layer>>& layers, void (nn::Dense::*action)()) {
    for (auto& layer : layers)
        if (auto* dense = dynamic_cast<nn::Dense*>(layer.get())) (dense->*action)();
}
}  // namespace

// Dense::ensure_inference_weights returns at once when the copy exists, so every call may ask.
void Vae::Impl::ensure_encoder_weights() {
    each_dense(encoder, &nn::Dense::ensure_inference_weights);
    mu_head->ensure_inference_weights();
    logvar_head->ensure_inference_weights();
}

void Vae::Impl::ensure_decoder_weights() {
    each_dense(decoder, &nn::Dense::ensure_inference_weights);
}

void Vae::Impl::drop_inference_weights() {
    each_dense(encoder, &nn::Dense::drop_inference_weights);
    mu_head->drop_inference_weights();
    logvar_head->drop_inference_weights();
    each_dense(decoder, &nn::Dense::drop_inference_weights);
}

std::int64_t Vae::parameter_count() const {
    std::int64_t count = 0;
    for (nn::Param* p : impl_->parameters()) count += std::int64_t(p->value.size());
    return count;
}

std::vector<LayerSummary> Vae::describe() const {
    std::vector<LayerSummary> rows;
    auto list = [&](const char* part, std::vector<std::unique_ptr<nn::Layer>>& layers,
                    const std::vector<std::string>& names) {
        for (std::size_t i = 0; i < layers.size(); ++i) {
            nn::Layer& layer = *layers[i];
            const std::string kind = layer.kind();
            if ((kind == "relu" || kind == "sigmoid") && !rows.empty() &&
                rows.back().part == part && rows.back().name.rfind("input", 0) != 0) {
                rows.back().description +=
                    ", " + layer.describe();  // activation of the layer above
                continue;
            }
            rows.push_back({part, names[i], layer.describe(), layer.output_shape().dims(),
                            layer.parameter_count()});
        }
    };
    const Shape in = impl_->input_shape();
    rows.push_back({"encoder", "input", "Input " + in.str(), in.dims(), 0});
    list("encoder", impl_->encoder, impl_->encoder_names);
    rows.push_back({"encoder", "z_mean", impl_->mu_head->describe() + " (μ)",
                    impl_->mu_head->output_shape().dims(), impl_->mu_head->parameter_count()});
    rows.push_back({"encoder", "z_log_var", impl_->logvar_head->describe() + " (log σ²)",
                    impl_->logvar_head->output_shape().dims(),
                    impl_->logvar_head->parameter_count()});
    rows.push_back({"decoder", "z",
                    "Latent input " + std::to_string(impl_->config.latent) + " (z = μ + σ⊙ε)",
                    impl_->latent_shape().dims(), 0});
    list("decoder", impl_->decoder, impl_->decoder_names);
    return rows;
}

void Vae::encode(const MatrixRf& x, MatrixRf& mu, MatrixRf& logvar) const {
    LM_CHECK(x.cols() == output_dim(), "encode: x.cols() != C*H*W");
    std::lock_guard lock(impl_->mutex);
    impl_->ensure_encoder_weights();
    const int k = impl_->config.latent;
    mu.resize(x.rows(), k);
    logvar.resize(x.rows(), k);
    std::vector<Tensor> acts(1);  // the encoder is used once per run: no reused buffers
    Tensor m, lv;
    for (Eigen::Index begin = 0; begin < x.rows(); begin += k_chunk) {
        const int n = int(std::min<Eigen::Index>(k_chunk, x.rows() - begin));
        load_rows(acts[0], x, begin, n, impl_->input_shape());
        impl_->encode_pass(acts, m, lv, Pass{});
        mu.middleRows(begin, n) = m.matrix();
        logvar.middleRows(begin, n) = lv.matrix();
    }
}

namespace {

constexpr int k_feature_grid = 5;  // Vae::features: cells per side

// Average of each channel of `t` (either layout) over a grid × grid partition of its plane,
// written as row `row` of `out` and scaled to unit length.
void pool_features(const Tensor& t, int sample, int grid, float* out) {
    const Shape s = t.shape;
    const std::size_t plane = std::size_t(s.h) * s.w;
    std::fill(out, out + std::size_t(s.c) * grid * grid, 0.f);
    for (int c = 0; c < s.c; ++c)
        for (int y = 0; y < s.h; ++y)
            for (int x = 0; x < s.w; ++x) {
                const std::size_t at =
                    t.channel_blocks
                        ? ((std::size_t(sample) * (s.c / 16) + c / 16) * plane +
                           std::size_t(y) * s.w + x) *
                                  16 +
                              c % 16
                        : (std::size_t(sample) * s.c + c) * plane + std::size_t(y) * s.w + x;
                out[(c * grid + y * grid / s.h) * grid + x * grid / s.w] += t.ptr()[at];
            }
    double norm = 0;
    for (int i = 0; i < s.c * grid * grid; ++i) norm += double(out[i]) * out[i];
    if (norm > 0)
        for (int i = 0; i < s.c * grid * grid; ++i) out[i] = float(out[i] / std::sqrt(norm));
}

}  // namespace

MatrixRf Vae::features(const MatrixRf& x) const {
    LM_CHECK(x.cols() == output_dim(), "features: x.cols() != C*H*W");
    std::lock_guard lock(impl_->mutex);
    auto& encoder = impl_->encoder;
    std::size_t end = 0;  // the convolutions: every layer before the flatten into the dense part
    while (end < encoder.size() && encoder[end]->kind() != "flatten") ++end;
    LM_CHECK(end > 0 && end < encoder.size(),
             "features: the encoder has no convolutions before a flatten");
    const Shape out_shape = encoder[end - 1]->output_shape();
    MatrixRf out(x.rows(), Eigen::Index(out_shape.c) * k_feature_grid * k_feature_grid);
    std::vector<Tensor> acts(1);
    for (Eigen::Index begin = 0; begin < x.rows(); begin += k_chunk) {
        const int n = int(std::min<Eigen::Index>(k_chunk, x.rows() - begin));
        load_rows(acts[0], x, begin, n, impl_->input_shape());
        Impl::forward(encoder, 0, end, acts, Pass{});
        for (int r = 0; r < n; ++r)
            pool_features(acts[end], r, k_feature_grid, out.row(begin + r).data());
    }
    return out;
}

MatrixRf Vae::decode(const MatrixRf& z) const {
    LM_CHECK(z.cols() == latent_dim(), "decode: z.cols() != latent");
    std::lock_guard lock(impl_->mutex);
    impl_->ensure_decoder_weights();
    return decode_chunks(*impl_, z, nullptr);
}

MatrixRf Vae::vjp(const MatrixRf& z, const MatrixRf& u) const {
    LM_CHECK(z.cols() == latent_dim() && u.rows() == z.rows() && u.cols() == output_dim(),
             "vjp: shapes");
    std::lock_guard lock(impl_->mutex);
    impl_->ensure_decoder_weights();
    MatrixRf out(z.rows(), latent_dim());
    std::vector<Tensor>& acts = impl_->inference_acts;
    if (acts.empty()) acts.resize(1);
    impl_->decoded_rows = 0;
    impl_->reserve_vjp_buffers(k_chunk);
    Tensor dz;
    Tensor& du = impl_->inference_grad;
    for (Eigen::Index begin = 0; begin < z.rows(); begin += k_chunk) {
        const int n = int(std::min<Eigen::Index>(k_chunk, z.rows() - begin));
        load_rows(acts[0], z, begin, n, impl_->latent_shape());
        Impl::forward(impl_->decoder, impl_->decoder.size(), acts, Pass{});
        load_rows(du, u, begin, n, impl_->input_shape());
        Impl::backward(impl_->decoder, impl_->decoder.size(), acts, impl_->inference_grads, du, &dz,
                       false);
        out.middleRows(begin, n) = dz.matrix();
    }
    return out;
}

MatrixRf Vae::jvp(const MatrixRf& z, const MatrixRf& v) const {
    LM_CHECK(z.cols() == latent_dim() && v.rows() == z.rows() && v.cols() == latent_dim(),
             "jvp: shapes");
    std::lock_guard lock(impl_->mutex);
    impl_->ensure_decoder_weights();
    MatrixRf out(z.rows(), output_dim());
    std::vector<Tensor>& acts = impl_->inference_acts;
    if (acts.empty()) acts.resize(1);
    impl_->decoded_rows = 0;
    Tensor& t = impl_->inference_tangent;
    Tensor& next = impl_->inference_next;
    for (Eigen::Index begin = 0; begin < z.rows(); begin += k_chunk) {
        const int n = int(std::min<Eigen::Index>(k_chunk, z.rows() - begin));
        load_rows(acts[0], z, begin, n, impl_->latent_shape());
        Impl::forward(impl_->decoder, impl_->decoder.size(), acts, Pass{});
        // Forward mode: push the tangent through each layer at the point just computed.
        load_rows(t, v, begin, n, impl_->latent_shape());
        for (std::size_t i = 0; i < impl_->decoder.size(); ++i) {
            impl_->decoder[i]->tangent(acts[i], acts[i + 1], t, next);
            std::swap(t, next);
        }
        out.middleRows(begin, n) = t.matrix();
    }
    return out;
}

}  // namespace lm

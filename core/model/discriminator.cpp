// The VAE-GAN discriminator: layer list, evaluation passes, describe().
#include "core/model/discriminator.h"

#include <algorithm>

#include "core/common/error.h"
#include "core/common/json_fields.h"
#include "core/model/discriminator_impl.h"
#include "core/model/vae_impl.h"

namespace lm {

using nn::Pass;
using nn::Shape;
using nn::Tensor;

nlohmann::json to_json(const DiscriminatorConfig& c) {
    return {{"width", c.width},
            {"height", c.height},
            {"channels", c.channels},
            {"filters", c.filters},
            {"slope", c.slope}};
}

void validate_discriminator_config(const DiscriminatorConfig& c, const std::string& where) {
    auto bad = [&](const std::string& field, const std::string& what) {
        throw_input_error(where + ": " + field, what);
    };
    if (c.width < 4 || c.width > 4096) bad("width", "expected 4..4096");
    if (c.height < 4 || c.height > 4096) bad("height", "expected 4..4096");
    if (c.channels < 1 || c.channels > 4) bad("channels", "expected 1..4");
    if (c.filters < 2 || c.filters > 1024) bad("filters", "expected 2..1024");
    if (!(c.slope >= 0.f && c.slope < 1.f)) bad("slope", "expected a number in [0,1)");
}

DiscriminatorConfig discriminator_config_from_json(const nlohmann::json& j,
                                                   const std::string& where) {
    const JsonFields f(j, where, "", "a JSON object with the sizes");
    DiscriminatorConfig c;
    c.width = f.integer("width");
    c.height = f.integer("height");
    c.channels = f.integer("channels");
    c.filters = f.integer("filters");
    c.slope = float(f.number("slope", "a number in [0,1)"));
    validate_discriminator_config(c, where);
    return c;
}

Discriminator::Impl::Impl(const DiscriminatorConfig& c) : config(c) {
    validate_discriminator_config(c, "discriminator");
    int convs = 0, activations = 0;
    auto add = [&](std::unique_ptr<nn::Layer> layer) {
        const std::string kind = layer->kind();
        names.push_back(kind == "conv2d"       ? "dis_conv2d_" + std::to_string(++convs)
                        : kind == "leaky_relu" ? "dis_leaky_relu_" + std::to_string(++activations)
                                               : "dis_" + kind);
        layers.push_back(std::move(layer));
        return layers.back()->output_shape();
    };
    using nn::Padding;
    const float a = c.slope;
    Shape s = input_shape();
    s = add(std::make_unique<nn::Conv2D>(s, c.filters / 2, 4, 2, Padding::same));
    s = add(std::make_unique<nn::LeakyReLU>(s, a));
    s = add(std::make_unique<nn::Conv2D>(s, c.filters, 4, 2, Padding::same));
    s = add(std::make_unique<nn::LeakyReLU>(s, a));
    s = add(std::make_unique<nn::Conv2D>(s, c.filters, 3, 2, Padding::same));
    feature_end = layers.size();
    s = add(std::make_unique<nn::LeakyReLU>(s, a));
    s = add(std::make_unique<nn::Reshape>(s, Shape{s.size(), 1, 1}, true));
    s = add(std::make_unique<nn::Dense>(s, 1));
    nn::block_conv_chains(layers);
}

std::vector<std::pair<std::string, nn::Param*>> Discriminator::Impl::named_parameters() {
    std::vector<std::pair<std::string, nn::Param*>> out;
    for (std::size_t i = 0; i < layers.size(); ++i)
        for (nn::Param* p : layers[i]->parameters()) out.emplace_back(names[i] + "/" + p->name, p);
    return out;
}

std::vector<nn::Param*> Discriminator::Impl::parameters() {
    std::vector<nn::Param*> out;
    for (auto& [name, p] : named_parameters()) out.push_back(p);
    return out;
}

Discriminator::Discriminator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Discriminator::Discriminator(const DiscriminatorConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(config)) {
    nn::Rng rng(seed ^ 0x646973);
    for (auto& layer : impl_->layers) layer->initialise(rng);
}

Discriminator Discriminator::with_zero_weights(const DiscriminatorConfig& config) {
    auto impl = std::make_unique<Impl>(config);
    for (auto& [name, p] : impl->named_parameters()) p->value.zero();
    return Discriminator(std::move(impl));
}

Discriminator::~Discriminator() = default;
Discriminator::Discriminator(Discriminator&&) noexcept = default;
Discriminator& Discriminator::operator=(Discriminator&&) noexcept = default;

const DiscriminatorConfig& Discriminator::config() const {
    return impl_->config;
}

int Discriminator::feature_dim() const {
    return impl_->layers[impl_->feature_end - 1]->output_shape().size();
}

std::int64_t Discriminator::parameter_count() const {
    std::int64_t total = 0;
    for (auto& layer : impl_->layers) total += layer->parameter_count();
    return total;
}

std::vector<LayerSummary> Discriminator::describe() const {
    std::vector<LayerSummary> out;
    for (std::size_t i = 0; i < impl_->layers.size(); ++i) {
        auto& layer = *impl_->layers[i];
        out.push_back({"discriminator", impl_->names[i], layer.describe(),
                       layer.output_shape().dims(), layer.parameter_count()});
    }
    return out;
}

namespace {

constexpr int k_chunk = 64;  // rows per evaluation pass: bounds memory whatever the row count

// Layers [0, end) on the rows of x, a chunk at a time; one output row per image.
MatrixRf run_to(Discriminator::Impl& m, const MatrixRf& x, std::size_t end) {
    LM_CHECK(x.cols() == m.input_shape().size(), "discriminator: image size");
    std::lock_guard lock(m.mutex);
    MatrixRf out(x.rows(), m.layers[end - 1]->output_shape().size());
    std::vector<Tensor> acts(1);
    for (Eigen::Index begin = 0; begin < x.rows(); begin += k_chunk) {
        const int n = int(std::min<Eigen::Index>(k_chunk, x.rows() - begin));
        acts.resize(1);
        acts[0].resize(n, m.input_shape());
        std::copy(x.row(begin).data(), x.row(begin).data() + acts[0].size(), acts[0].ptr());
        Vae::Impl::forward(m.layers, end, acts, Pass{});
        const Tensor& y = acts[end];
        LM_CHECK(!y.channel_blocks, "discriminator: an output left channel-blocked");
        std::copy(y.ptr(), y.ptr() + y.size(), out.row(begin).data());
    }
    return out;
}

}  // namespace

MatrixRf Discriminator::logits(const MatrixRf& x) const {
    return run_to(*impl_, x, impl_->layers.size());
}

MatrixRf Discriminator::features(const MatrixRf& x) const {
    return run_to(*impl_, x, impl_->feature_end);
}

NamedParams Discriminator::named_parameters() {
    return impl_->named_parameters();
}
std::vector<nn::Param*> Discriminator::parameters() {
    return impl_->parameters();
}

std::size_t Discriminator::layer_count() const {
    return impl_->layers.size();
}
std::size_t Discriminator::feature_end() const {
    return impl_->feature_end;
}

void Discriminator::forward_layers(std::vector<Tensor>& acts) {
    Vae::Impl::forward(impl_->layers, impl_->layers.size(), acts, Pass{});
}

void Discriminator::backward_layers(std::vector<Tensor>& acts, std::vector<Tensor>& grads,
                                    std::size_t begin, std::size_t end, const Tensor& dy,
                                    Tensor* dx, bool param_grads) {
    LM_CHECK(begin <= end && end <= impl_->layers.size(), "discriminator: layer range");
    Vae::Impl::backward(impl_->layers, begin, end, acts, grads, dy, dx, param_grads);
}

}  // namespace lm

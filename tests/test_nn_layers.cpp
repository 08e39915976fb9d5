// core/nn layers: the oneDNN fast path against direct loops, finite-difference checks of
// input and parameter gradients and of the forward-mode tangent, for every layer kind,
// strides 1 and 2, 'same' and 'valid', even and odd kernels; optimiser steps.
#include <catch2/catch.hpp>

#include <algorithm>

#include <cmath>
#include <cstdint>
#include <functional>

#include "core/nn/layers.h"
#include "core/nn/optimizer.h"
#include "tests/nn_reference.h"

using namespace lm;
using namespace lm::nn;

namespace {

void fill_normal(Tensor& t, Rng& rng, double scale = 1.0) {
    for (float& v : t.data) v = float(scale * rng.normal());
}

double dot(const Tensor& a, const Tensor& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i) s += double(a.data[i]) * b.data[i];
    return s;
}

std::vector<float> as_vector(const Tensor& t) {
    return std::vector<float>(t.data.begin(), t.data.end());
}

double max_rel_diff(const std::vector<float>& a, const std::vector<float>& b) {
    REQUIRE(a.size() == b.size());
    double worst = 0, scale = 1e-3;
    for (float v : b) scale = std::max(scale, double(std::fabs(v)));
    for (std::size_t i = 0; i < a.size(); ++i)
        worst = std::max(worst, std::fabs(double(a[i]) - b[i]) / scale);
    return worst;
}

// Finite-difference checks of one layer at a random point: backward (input and parameter
// gradients) against central differences of L = r·y, and tangent against the directional
// difference; also the adjoint identity r·(J v) = (Jᵀ r)·v.
void check_gradients(Layer& layer, int n, std::uint64_t seed, bool train = false, double h = 1e-2,
                     double tol = 2e-2) {
    Rng rng(seed);
    for (Param* p : layer.parameters()) fill_normal(p->value, rng, 0.5);
    Tensor x(n, layer.input_shape());
    fill_normal(x, rng);
    const Rng pass_rng = rng;  // the same dropout mask for every evaluation
    auto forward = [&](const Tensor& in) {
        Rng r = pass_rng;
        Tensor y;
        layer.forward(in, y, Pass{train, &r});
        return y;
    };
    Tensor y = forward(x);
    REQUIRE(y.shape == layer.output_shape());
    Tensor r(n, layer.output_shape());
    fill_normal(r, rng);
    Tensor dx;
    layer.backward(x, y, r, &dx, true);
    auto loss = [&](const Tensor& in) { return dot(forward(in), r); };

    for (int trial = 0; trial < 8; ++trial) {
        const std::size_t i = rng.below(x.size());
        Tensor up = x, down = x;
        up.data[i] += float(h);
        down.data[i] -= float(h);
        const double fd = (loss(up) - loss(down)) / (2 * h);
        INFO(layer.describe() << " input index " << i);
        CHECK(fd == Approx(dx.data[i]).epsilon(tol).margin(tol));
    }
    for (Param* p : layer.parameters()) {
        const Tensor grad = p->grad;
        for (int trial = 0; trial < 6; ++trial) {
            const std::size_t i = rng.below(p->value.size());
            const float saved = p->value.data[i];
            p->value.data[i] = saved + float(h);
            const double lu = loss(x);
            p->value.data[i] = saved - float(h);
            const double ld = loss(x);
            p->value.data[i] = saved;
            INFO(layer.describe() << " parameter " << p->name << " index " << i);
            CHECK((lu - ld) / (2 * h) == Approx(grad.data[i]).epsilon(tol).margin(tol));
        }
    }
    // Forward mode: tangent at x along v.
    Tensor v(n, layer.input_shape()), t;
    fill_normal(v, rng);
    y = forward(x);
    layer.tangent(x, y, v, t);
    CHECK(dot(r, t) == Approx(dot(dx, v)).epsilon(1e-4).margin(1e-4));
    Tensor up = x, down = x;
    for (std::size_t i = 0; i < x.size(); ++i) {
        up.data[i] += float(h * v.data[i]);
        down.data[i] -= float(h * v.data[i]);
    }
    const Tensor yu = forward(up), yd = forward(down);
    std::vector<float> fd(t.size());
    for (std::size_t i = 0; i < fd.size(); ++i)
        fd[i] = float((double(yu.data[i]) - yd.data[i]) / (2 * h));
    CHECK(max_rel_diff(as_vector(t), fd) < tol);
}

struct ConvCase {
    int size, in_c, out_c, k, stride;
    Padding padding;
};

const ConvCase k_conv_cases[] = {
    {7, 3, 4, 2, 1, Padding::same},  {7, 3, 4, 3, 1, Padding::same},
    {8, 2, 3, 2, 2, Padding::same},  {7, 2, 3, 3, 2, Padding::same},
    {7, 2, 3, 4, 2, Padding::same},  {7, 3, 2, 3, 2, Padding::valid},
    {6, 3, 2, 2, 1, Padding::valid}, {9, 2, 5, 3, 1, Padding::valid},
};

}  // namespace

TEST_CASE("float buffers: 64-byte aligned, 2 MB aligned from 2 MB, also after growing", "[nn]") {
    for (const std::size_t floats : {std::size_t(1), std::size_t(1000), std::size_t(524287),
                                     std::size_t(524288), std::size_t(3) << 20}) {
        nn::FloatBuffer buffer(floats);
        const auto address = reinterpret_cast<std::uintptr_t>(buffer.data());
        INFO(floats << " floats");
        CHECK(address % 64 == 0);
        if (floats * sizeof(float) >= (std::size_t(2) << 20))
            CHECK(address % (std::size_t(2) << 20) == 0);
        buffer.resize(floats * 2);  // moves to a bigger buffer, perhaps across the 2 MB line
        const auto moved = reinterpret_cast<std::uintptr_t>(buffer.data());
        CHECK(moved % 64 == 0);
        if (buffer.capacity() * sizeof(float) >= (std::size_t(2) << 20))
            CHECK(moved % (std::size_t(2) << 20) == 0);
    }
}

TEST_CASE("Conv2D output shapes: TF 'same' pads right/bottom for even kernels", "[nn]") {
    Conv2D a(Shape{3, 60, 60}, 3, 2, 1, Padding::same);
    CHECK(a.output_shape() == Shape{3, 60, 60});
    CHECK(a.pad_top() == 0);  // total padding 1 goes to the bottom/right
    Conv2D b(Shape{3, 60, 60}, 32, 2, 2, Padding::same);
    CHECK(b.output_shape() == Shape{32, 30, 30});
    Conv2D c(Shape{32, 61, 61}, 3, 2, 1, Padding::valid);
    CHECK(c.output_shape() == Shape{3, 60, 60});
    Conv2D d(Shape{1, 7, 7}, 1, 3, 2, Padding::same);
    CHECK(d.output_shape() == Shape{1, 4, 4});
    ConvTranspose2D e(Shape{32, 30, 30}, 32, 3, 2, Padding::valid);
    CHECK(e.output_shape() == Shape{32, 61, 61});
    ConvTranspose2D f(Shape{32, 30, 30}, 32, 3, 1, Padding::same);
    CHECK(f.output_shape() == Shape{32, 30, 30});
    ConvTranspose2D g(Shape{4, 5, 5}, 2, 4, 2, Padding::same);
    CHECK(g.output_shape() == Shape{2, 10, 10});
    CHECK(b.describe() == "Conv2D 3→32 k2 s2 same");
    CHECK(e.parameter_count() == 32 * 32 * 9 + 32);
}

TEST_CASE("Conv2D on oneDNN matches the direct loop and its gradients match finite differences",
          "[nn]") {
    int index = 0;
    for (const auto& cc : k_conv_cases) {
        Conv2D layer(Shape{cc.in_c, cc.size, cc.size}, cc.out_c, cc.k, cc.stride, cc.padding);
        Rng rng(100 + index++);
        auto params = layer.parameters();
        fill_normal(params[0]->value, rng);
        fill_normal(params[1]->value, rng);
        Tensor x(3, layer.input_shape());
        fill_normal(x, rng);
        Tensor y;
        layer.forward(x, y, Pass{});
        const auto& o = layer.output_shape();
        const test::ConvGeometry g{3,    cc.in_c,   cc.size,         cc.size,         o.c, o.h, o.w,
                                   cc.k, cc.stride, layer.pad_top(), layer.pad_left()};
        INFO(layer.describe() << " on " << cc.size);
        CHECK(max_rel_diff(as_vector(y),
                           test::conv2d_ref(g, as_vector(x), as_vector(params[0]->value),
                                            as_vector(params[1]->value))) < 1e-5);
        check_gradients(layer, 2, 200 + index);
    }
}

TEST_CASE("ConvTranspose2D matches the direct loop and its gradients match finite differences",
          "[nn]") {
    const ConvCase cases[] = {
        {5, 3, 4, 3, 1, Padding::same},  {5, 2, 3, 3, 2, Padding::valid},
        {4, 2, 3, 2, 2, Padding::same},  {4, 3, 2, 4, 2, Padding::same},
        {5, 2, 2, 2, 1, Padding::valid}, {5, 2, 3, 2, 1, Padding::same},
    };
    int index = 0;
    for (const auto& cc : cases) {
        ConvTranspose2D layer(Shape{cc.in_c, cc.size, cc.size}, cc.out_c, cc.k, cc.stride,
                              cc.padding);
        Rng rng(300 + index++);
        auto params = layer.parameters();
        fill_normal(params[0]->value, rng);
        fill_normal(params[1]->value, rng);
        Tensor x(3, layer.input_shape());
        fill_normal(x, rng);
        Tensor y;
        layer.forward(x, y, Pass{});
        const auto& o = layer.output_shape();
        const test::ConvGeometry g{3,    cc.in_c,   cc.size,         cc.size,         o.c, o.h, o.w,
                                   cc.k, cc.stride, layer.pad_top(), layer.pad_left()};
        INFO(layer.describe() << " on " << cc.size);
        CHECK(max_rel_diff(as_vector(y),
                           test::conv_transpose_ref(g, as_vector(x), as_vector(params[0]->value),
                                                    as_vector(params[1]->value))) < 1e-5);
        check_gradients(layer, 2, 400 + index);
    }
}

TEST_CASE("ConvTranspose2D::forward_relu equals forward then ReLU, bit for bit", "[nn]") {
    for (const bool blocked : {false, true}) {
        ConvTranspose2D layer(Shape{16, 6, 6}, 16, 3, 2, Padding::valid);
        layer.set_blocked_output(blocked);
        ReLU relu(layer.output_shape());
        Rng rng(blocked ? 71 : 72);
        for (Param* p : layer.parameters()) fill_normal(p->value, rng);
        Tensor x(3, layer.input_shape()), y, activated, fused_y, fused;
        fill_normal(x, rng);
        layer.forward(x, y, Pass{});
        relu.forward(y, activated, Pass{});
        layer.forward_relu(x, fused_y, fused);
        INFO((blocked ? "channel-blocked" : "NCHW") << " output");
        CHECK(fused.channel_blocks == blocked);
        CHECK(fused_y.shape == y.shape);
        CHECK(fused.data == activated.data);
        CHECK(std::count(fused.data.begin(), fused.data.end(), 0.f) > 0);  // the ReLU cut something
    }
}

TEST_CASE(
    "Winograd 3x3 convolutions (16 channels and up) match the direct loop and finite differences",
    "[nn]") {
    // oneDNN runs Winograd only from 16 channels; smaller layers above take the direct kernels.
    Rng rng(31);
    Conv2D conv(Shape{16, 10, 10}, 16, 3, 1, Padding::same);
    ConvTranspose2D deconv(Shape{16, 10, 10}, 16, 3, 1, Padding::same);
    for (Layer* layer : {static_cast<Layer*>(&conv), static_cast<Layer*>(&deconv)}) {
        auto params = layer->parameters();
        fill_normal(params[0]->value, rng, 0.2);
        fill_normal(params[1]->value, rng);
        Tensor x(2, layer->input_shape()), y;
        fill_normal(x, rng);
        layer->forward(x, y, Pass{});
        const auto& o = layer->output_shape();
        const test::ConvGeometry g{2, 16, 10, 10, o.c, o.h, o.w, 3, 1, 1, 1};
        const auto w = as_vector(params[0]->value), b = as_vector(params[1]->value);
        const auto expected = layer == &conv ? test::conv2d_ref(g, as_vector(x), w, b)
                                             : test::conv_transpose_ref(g, as_vector(x), w, b);
        INFO(layer->describe());
        CHECK(max_rel_diff(as_vector(y), expected) < 1e-5);
        check_gradients(*layer, 2, 32);
    }
    // oneDNN 2.6 has Winograd for AVX-512 only; elsewhere the direct kernels stand in.
    if (__builtin_cpu_supports("avx512f")) {
        CHECK(conv.kernel_name(2).find("wino") != std::string::npos);
        CHECK(deconv.kernel_name(2).find("wino") != std::string::npos);
    }
}

TEST_CASE("block_conv_chains keeps convolution outputs blocked and changes no value, bit for bit",
          "[nn]") {
    using List = std::vector<std::unique_ptr<Layer>>;
    auto add = [](List& list, auto layer) {
        list.push_back(std::move(layer));
        return list.back()->output_shape();
    };
    // A: conv (NCHW in) → ReLU → strided transposed conv → ReLU → conv to 3 channels (taps) →
    // sigmoid: the first two outputs can stay blocked, the 3-channel one cannot.
    auto make_a = [&] {
        List list;
        Shape s = add(list, std::make_unique<Conv2D>(Shape{3, 9, 9}, 16, 3, 1, Padding::same));
        s = add(list, std::make_unique<ReLU>(s));
        s = add(list, std::make_unique<ConvTranspose2D>(s, 32, 3, 2, Padding::valid));
        s = add(list, std::make_unique<ReLU>(s));
        s = add(list, std::make_unique<Conv2D>(s, 3, 2, 1, Padding::valid));
        add(list, std::make_unique<Sigmoid>(s));
        return list;
    };
    // B, as the thesis decoder begins: reshape → transposed conv (NCHW in, blocked out) → ReLU →
    // 16-channel Winograd conv (blocked both sides) → dropout (ends the blocks) → transposed conv
    // → ReLU → a padded 3x3 conv to one channel (taps) → sigmoid.
    auto make_b = [&] {
        List list;
        Shape s =
            add(list, std::make_unique<Reshape>(Shape{3 * 7 * 6, 1, 1}, Shape{3, 7, 6}, false));
        s = add(list, std::make_unique<ConvTranspose2D>(s, 16, 3, 1, Padding::same));
        s = add(list, std::make_unique<ReLU>(s));
        s = add(list, std::make_unique<Conv2D>(s, 16, 3, 1, Padding::same));
        s = add(list, std::make_unique<Dropout>(s, 0.5f));
        s = add(list, std::make_unique<ConvTranspose2D>(s, 16, 3, 1, Padding::same));
        s = add(list, std::make_unique<ReLU>(s));
        s = add(list, std::make_unique<Conv2D>(s, 1, 3, 1, Padding::same));
        add(list, std::make_unique<Sigmoid>(s));
        return list;
    };
    struct Outputs {
        std::vector<float> y, dx, tangent;
        std::vector<std::vector<float>> grads;
        std::vector<bool> blocked;  // of each activation, then of dx and of the tangent
    };
    auto run = [](List& list) {
        Rng rng(42);
        for (auto& layer : list)
            for (Param* p : layer->parameters()) fill_normal(p->value, rng, 0.3);
        std::vector<Tensor> acts(list.size() + 1);
        acts[0] = Tensor(2, list[0]->input_shape());
        fill_normal(acts[0], rng);
        for (std::size_t i = 0; i < list.size(); ++i)
            list[i]->forward(acts[i], acts[i + 1], Pass{});
        Outputs out;
        for (const Tensor& t : acts) out.blocked.push_back(t.channel_blocks);
        out.y = as_vector(acts.back());
        Tensor grad(2, list.back()->output_shape()), next;
        fill_normal(grad, rng);
        for (std::size_t i = list.size(); i-- > 0;) {
            list[i]->backward(acts[i], acts[i + 1], grad, &next, true);
            std::swap(grad, next);
        }
        out.dx = as_vector(grad);
        out.blocked.push_back(grad.channel_blocks);
        for (auto& layer : list)
            for (Param* p : layer->parameters()) out.grads.push_back(as_vector(p->grad));
        Tensor t(2, list[0]->input_shape());
        fill_normal(t, rng);
        for (std::size_t i = 0; i < list.size(); ++i) {
            list[i]->tangent(acts[i], acts[i + 1], t, next);
            std::swap(t, next);
        }
        out.tangent = as_vector(t);
        out.blocked.push_back(t.channel_blocks);
        return out;
    };
    const std::vector<std::pair<std::vector<bool>, std::function<List()>>> cases = {
        {{false, true, true, true, true, false, false, false, false}, make_a},
        {{false, false, true, true, false, false, true, true, false, false, false, false}, make_b},
    };
    for (const auto& [expected_blocks, make] : cases) {
        List plain_list = make(), blocked_list = make();
        block_conv_chains(blocked_list);
        const Outputs plain = run(plain_list), blocked = run(blocked_list);
        CHECK(plain.blocked == std::vector<bool>(expected_blocks.size(), false));
        CHECK(blocked.blocked == expected_blocks);
        CHECK(blocked.y == plain.y);
        CHECK(blocked.dx == plain.dx);
        CHECK(blocked.grads == plain.grads);
        CHECK(blocked.tangent == plain.tangent);
    }
}

TEST_CASE("Dense matches the direct loop and its gradients match finite differences", "[nn]") {
    Dense layer(Shape{3, 2, 2}, 5);
    Rng rng(7);
    auto params = layer.parameters();
    fill_normal(params[0]->value, rng);
    fill_normal(params[1]->value, rng);
    Tensor x(4, layer.input_shape());
    fill_normal(x, rng);
    Tensor y;
    layer.forward(x, y, Pass{});
    CHECK(max_rel_diff(as_vector(y),
                       test::dense_ref(4, 12, 5, as_vector(x), as_vector(params[0]->value),
                                       as_vector(params[1]->value))) < 1e-5);
    check_gradients(layer, 3, 8);
    CHECK(layer.parameter_count() == 65);

    // The inference copy (transposed weights) gives the same forward and tangent.
    Tensor v(4, layer.input_shape()), t_plain, t_copy, y_copy;
    fill_normal(v, rng);
    layer.forward(x, y, Pass{});  // check_gradients ran other inputs through the layer
    layer.tangent(x, y, v, t_plain);
    layer.ensure_inference_weights();
    layer.forward(x, y_copy, Pass{});
    layer.tangent(x, y_copy, v, t_copy);
    CHECK(max_rel_diff(as_vector(y_copy), as_vector(y)) < 1e-5);
    CHECK(max_rel_diff(as_vector(t_copy), as_vector(t_plain)) < 1e-5);
    layer.drop_inference_weights();
    params[0]->value.data[0] += 1.0f;  // dropped: a changed weight is seen
    layer.forward(x, y_copy, Pass{});
    CHECK(y_copy.data[0] == Approx(y.data[0] + x.data[0]).epsilon(1e-4));
}

TEST_CASE("ReLU, Sigmoid, Dropout and Reshape: reference values and finite differences", "[nn]") {
    Rng rng(9);
    Tensor x(2, Shape{3, 4, 4});
    fill_normal(x, rng);
    Tensor y;
    ReLU relu(x.shape);
    relu.forward(x, y, Pass{});
    CHECK(as_vector(y) == test::relu_ref(as_vector(x)));
    check_gradients(relu, 2, 10, false, 1e-3);
    Sigmoid sigmoid(x.shape);
    sigmoid.forward(x, y, Pass{});
    CHECK(max_rel_diff(as_vector(y), test::sigmoid_ref(as_vector(x))) < 1e-6);

    {
        // Large tensors run in one block per thread; the values must equal one whole-array pass.
        Tensor big(3, Shape{7, 61, 61}), dy(3, Shape{7, 61, 61}), y_blocks, dx_blocks;
        fill_normal(big, rng);
        fill_normal(dy, rng);
        REQUIRE(big.size() > (1u << 16));
        ReLU big_relu(big.shape);
        big_relu.forward(big, y_blocks, Pass{});
        big_relu.backward(big, y_blocks, dy, &dx_blocks, false);
        CHECK(as_vector(y_blocks) == test::relu_ref(as_vector(big)));
        Eigen::ArrayXf dx_whole = (y_blocks.array() > 0.f).select(dy.array(), 0.f);
        CHECK(std::equal(dx_blocks.data.begin(), dx_blocks.data.end(), dx_whole.data()));
        Sigmoid big_sigmoid(big.shape);
        big_sigmoid.forward(big, y_blocks, Pass{});
        Eigen::ArrayXf y_whole = 1.f / (1.f + (-big.array()).exp());
        CHECK(std::equal(y_blocks.data.begin(), y_blocks.data.end(), y_whole.data()));
        big_sigmoid.backward(big, y_blocks, dy, &dx_blocks, false);
        dx_whole = dy.array() * y_blocks.array() * (1.f - y_blocks.array());
        CHECK(std::equal(dx_blocks.data.begin(), dx_blocks.data.end(), dx_whole.data()));
    }
    check_gradients(sigmoid, 2, 11);

    Dropout dropout(Shape{1000, 1, 1}, 0.5f);
    Tensor big(4, dropout.input_shape(), 1.f);
    dropout.forward(big, y, Pass{});
    CHECK(as_vector(y) == as_vector(big));  // evaluation: identity
    Rng drop_rng(5);
    dropout.forward(big, y, Pass{true, &drop_rng});
    int zeros = 0;
    for (float v : y.data) {
        CHECK((v == 0.f || v == 2.f));
        zeros += v == 0.f;
    }
    CHECK(zeros > 1800);
    CHECK(zeros < 2200);
    Rng again(5);
    Tensor y2;
    dropout.forward(big, y2, Pass{true, &again});
    CHECK(as_vector(y2) == as_vector(y));  // seeded: the same mask
    Dropout small(Shape{6, 1, 1}, 0.5f);
    check_gradients(small, 3, 12, true);

    Reshape flatten(Shape{3, 4, 4}, Shape{48, 1, 1}, true);
    flatten.forward(x, y, Pass{});
    CHECK(y.shape == Shape{48, 1, 1});
    CHECK(as_vector(y) == as_vector(x));
    check_gradients(flatten, 2, 13);
    CHECK(flatten.describe() == "Flatten");
}

TEST_CASE("LeakyReLU: reference values, finite differences, tangent, channel blocks", "[nn]") {
    Rng rng(21);
    Tensor x(2, Shape{16, 3, 3});
    fill_normal(x, rng);
    LeakyReLU leaky(x.shape, 0.2f);
    CHECK(leaky.describe() == "LeakyReLU 0.2");
    Tensor y;
    leaky.forward(x, y, Pass{});
    for (std::size_t i = 0; i < x.size(); ++i) {
        const float v = x.data[i];
        CHECK(y.data[i] == (v > 0 ? v : 0.2f * v));
    }
    // Finite differences of the input gradient (no parameters); h small against the inputs'
    // distance from the kink at 0.
    check_gradients(leaky, 2, 22, false, 1e-3);
    // The tangent is the same linear map as the backward pass (the Jacobian is diagonal).
    Tensor v(2, x.shape), jv, jtv;
    fill_normal(v, rng);
    leaky.tangent(x, y, v, jv);
    leaky.backward(x, y, v, &jtv, false);
    CHECK(as_vector(jv) == as_vector(jtv));
    // Element-wise: a convolution followed by it keeps its output blocked for the next one.
    std::vector<std::unique_ptr<Layer>> layers;
    layers.push_back(std::make_unique<Conv2D>(Shape{3, 8, 8}, 16, 3, 1, Padding::same));
    layers.push_back(std::make_unique<LeakyReLU>(Shape{16, 8, 8}, 0.2f));
    layers.push_back(std::make_unique<Conv2D>(Shape{16, 8, 8}, 16, 3, 1, Padding::same));
    block_conv_chains(layers);
    CHECK(static_cast<Conv2D&>(*layers[0]).blocked_output());
    CHECK_FALSE(static_cast<Conv2D&>(*layers[2]).blocked_output());
}

TEST_CASE("RMSprop and Adam steps follow the Keras update rules", "[nn]") {
    Dense layer(Shape{2, 1, 1}, 1);
    auto params = layer.parameters();
    params[0]->value.data = {1.f, -1.f};
    params[0]->grad.data = {0.5f, -2.f};
    params[1]->value.data = {0.f};
    params[1]->grad.data = {1.f};
    RmsProp rms(0.01f);
    rms.step(params);
    // a = 0.1 g²; step = lr g / (sqrt(a) + eps) = lr sign(g) / sqrt(0.1)
    CHECK(params[0]->value.data[0] == Approx(1.f - 0.01f / std::sqrt(0.1f)).epsilon(1e-5));
    CHECK(params[0]->value.data[1] == Approx(-1.f + 0.01f / std::sqrt(0.1f)).epsilon(1e-5));
    CHECK(rms.iterations == 1);
    Adam adam(0.1f);
    params[1]->value.data = {0.f};
    adam.step(params);
    // First Adam step moves each parameter by about lr against its gradient's sign.
    CHECK(params[1]->value.data[0] == Approx(-0.1f).epsilon(1e-4));
    RmsProp decayed(0.01f, 1.f);
    decayed.iterations = 1;  // lr_t = lr / (1 + decay * iterations) = 0.005
    params[1]->value.data = {0.f};
    decayed.step(params);
    CHECK(params[1]->value.data[0] == Approx(-0.005f / std::sqrt(0.1f)).epsilon(1e-4));
}

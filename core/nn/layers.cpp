// Layers: convolutions and dense layers on oneDNN 2.6 primitives (cached per batch size,
// with the primitives' preferred memory layouts and reorders at the edges), element-wise
// layers on Eigen.
#include "core/nn/layers.h"

#include <omp.h>
#include <sys/mman.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <sstream>
#include <tuple>

#include <dnnl.hpp>

#include "core/common/error.h"

namespace lm::nn {

using dnnl::memory;
using tag = dnnl::memory::format_tag;
using dt = dnnl::memory::data_type;

namespace {
constexpr std::size_t k_huge_page = std::size_t(2) << 20;
std::align_val_t buffer_alignment(std::size_t bytes) {
    return std::align_val_t(bytes >= k_huge_page ? k_huge_page : 64);
}
}  // namespace

void* allocate_buffer(std::size_t bytes) {
    void* p = ::operator new(bytes, buffer_alignment(bytes));
#ifdef MADV_HUGEPAGE
    // Advice only: without transparent huge pages the buffer keeps 4 KB pages. errno is kept,
    // so a refused advice leaves no trace for code that reads errno after its system calls.
    if (bytes >= k_huge_page) {
        const int saved = errno;
        madvise(p, bytes / k_huge_page * k_huge_page, MADV_HUGEPAGE);
        errno = saved;
    }
#endif
    return p;
}

void free_buffer(void* p, std::size_t bytes) noexcept {
    ::operator delete(p, buffer_alignment(bytes));
}

std::vector<int> Shape::dims() const {
    if (h == 1 && w == 1) return {c};
    return {c, h, w};
}

std::string Shape::str() const {
    if (h == 1 && w == 1) return std::to_string(c);
    return std::to_string(c) + "x" + std::to_string(h) + "x" + std::to_string(w);
}

std::int64_t Layer::parameter_count() {
    std::int64_t count = 0;
    for (Param* p : parameters()) count += std::int64_t(p->value.size());
    return count;
}

namespace {

dnnl::engine& cpu_engine() {
    static dnnl::engine engine(dnnl::engine::kind::cpu, 0);
    return engine;
}

dnnl::stream& cpu_stream() {
    thread_local dnnl::stream stream(cpu_engine());
    return stream;
}

// Reordered copies of arguments live in per-thread arenas, one per argument position, reused
// by every layer and batch size. Memory of their own per primitive meant a new, never freed
// set for every batch size, page-faulted in on first use, and planners call the decoder at
// dozens of sizes. Positions are distinct within a primitive; a copy is dead after execute.
float* arena(int position, std::size_t bytes) {
    thread_local std::array<FloatBuffer, 4> buffers;
    FloatBuffer& b = buffers[std::size_t(position)];
    if (b.size() * sizeof(float) < bytes)
        b = FloatBuffer((bytes + sizeof(float) - 1) / sizeof(float));
    return b.data();
}

// Weights in a kernel's layout, with the plain values they were reordered from: while the
// caller's buffer holds the same bytes, the reordered copy serves again. Inference runs the
// same weights call after call (a gd-length plan would reorder them at every call); training
// changes them every step, and then pays a comparison and a copy per call. Shared
// state of the layer's engine, like its kernels: one caller at a time (the Vae's lock).
struct CachedWeights {
    memory::desc want;
    FloatBuffer plain, reordered;
};

// One argument of a primitive: the caller's plain buffer, and the primitive's own layout
// when that differs (then a cached reorder moves data across, through arena `position`, or
// into `cached` for weights).
struct Slot {
    memory user, inner;
    bool reorder_needed = false;
    int position = 0;
    dnnl::reorder to_inner, to_user;
    CachedWeights* cached = nullptr;

    void init(const memory::desc& plain, const memory::desc& want, int arena_position,
              CachedWeights* weights = nullptr) {
        user = memory(plain, cpu_engine(), DNNL_MEMORY_NONE);
        reorder_needed = !(plain == want);
        position = arena_position;
        cached = weights;
        if (reorder_needed) {
            inner = memory(want, cpu_engine(), DNNL_MEMORY_NONE);
            to_inner = dnnl::reorder(user, inner);
            to_user = dnnl::reorder(inner, user);
        }
    }
    memory& in(const float* p) {
        user.set_data_handle(const_cast<float*>(p));
        if (!reorder_needed) return user;
        if (cached) return in_cached(p);
        inner.set_data_handle(arena(position, inner.get_desc().get_size()));
        to_inner.execute(cpu_stream(), user, inner);
        return inner;
    }
    memory& in_cached(const float* p) {
        const std::size_t count = user.get_desc().get_size() / sizeof(float);
        // The bytes decide, not the buffer: equal bytes reorder to equal weights.
        const bool same = cached->plain.size() == count &&
                          std::memcmp(cached->plain.data(), p, count * sizeof(float)) == 0;
        if (cached->reordered.empty())
            cached->reordered.resize(inner.get_desc().get_size() / sizeof(float));
        inner.set_data_handle(cached->reordered.data());
        if (same) return inner;
        to_inner.execute(cpu_stream(), user, inner);
        cached->plain.assign(p, p + count);
        return inner;
    }
    memory& out(float* p) {
        user.set_data_handle(p);
        if (!reorder_needed) return user;
        inner.set_data_handle(arena(position, inner.get_desc().get_size()));
        return inner;
    }
    void done() {
        if (reorder_needed) to_user.execute(cpu_stream(), inner, user);
    }
};

// Runs a forward primitive (convolution or inner product) from plain buffers: src x, weights w,
// bias b, dst y.
template <class Primitive>
void run_forward(Primitive& prim, Slot& src, Slot& wei, Slot& bias, Slot& dst, const float* x,
                 const float* w, const float* b, float* y) {
    auto& s = cpu_stream();
    prim.execute(s, {{DNNL_ARG_SRC, src.in(x)},
                     {DNNL_ARG_WEIGHTS, wei.in(w)},
                     {DNNL_ARG_BIAS, bias.in(b)},
                     {DNNL_ARG_DST, dst.out(y)}});
    dst.done();
    s.wait();
}

void glorot(Param& p, int fan_in, int fan_out, Rng& rng) {
    const double limit = std::sqrt(6.0 / double(fan_in + fan_out));
    for (float& v : p.value.data) v = float((2.0 * rng.uniform() - 1.0) * limit);
}

Param make_param(const std::string& name, std::vector<int> dims) {
    Param p;
    p.name = name;
    p.dims = dims;
    int size = 1;
    for (int d : dims) size *= d;
    p.shape = Shape{size, 1, 1};
    p.value = Tensor(1, p.shape);
    return p;
}

// TF 'same' padding for one spatial dimension: returns {before, after}.
std::pair<int, int> same_padding(int in, int out, int kernel, int stride) {
    const int total = std::max((out - 1) * stride + kernel - in, 0);
    return {total / 2, total - total / 2};
}

const tag k_layout = std::getenv("LM_PLAIN") ? tag::nchw : tag::any;

// Runs f(begin, end) over [0, n) in one block per OpenMP thread (one block when small). Block
// edges are multiples of 64 floats, so Eigen takes the same packet and scalar paths as on the
// whole array and the values do not depend on the thread count. Element-wise layers on one
// thread left the other idle on the decoder's largest outputs.
template <class F>
void for_blocks(std::size_t n, F f) {
    constexpr std::size_t k_align = 64, k_serial = 1 << 16;
    const int blocks = n < k_serial ? 1 : omp_get_max_threads();
    if (blocks == 1) return f(std::size_t(0), n);
    const std::size_t step = ((n + blocks - 1) / blocks + k_align - 1) / k_align * k_align;
#pragma omp parallel for schedule(static, 1) num_threads(blocks)
    for (int b = 0; b < blocks; ++b) {
        const std::size_t begin = std::min(n, b * step), end = std::min(n, begin + step);
        if (begin < end) f(begin, end);
    }
}

ArrayMap segment(Tensor& t, std::size_t begin, std::size_t end) {
    return ArrayMap(t.ptr() + begin, Eigen::Index(end - begin));
}
ConstArrayMap segment(const Tensor& t, std::size_t begin, std::size_t end) {
    return ConstArrayMap(t.ptr() + begin, Eigen::Index(end - begin));
}

const char* padding_name(Padding p) {
    return p == Padding::same ? "same" : "valid";
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Convolution engine: src {n, ic, ih, iw} --conv(w {oc, ic, k, k}, stride, pads)--> dst.

namespace {

// Bias gradient: each channel of dy summed over images, then pixels, in that order in either
// layout (so blocked and NCHW give the same bits). Blocked, the 16 channels of a block are
// summed side by side: one vector of sums, not 16 chains of dependent additions (the chains
// were half of the decoder's strided transposed layer in a training step).
void sum_channels(const Tensor& dy, float* db) {
    const int channels = dy.shape.c, plane = dy.shape.h * dy.shape.w;
    if (dy.channel_blocks) {
        for (int block = 0; block < channels / 16; ++block) {
            double sum[16] = {};
            for (int i = 0; i < dy.n; ++i) {
                const float* p = dy.ptr() + (std::size_t(i) * (channels / 16) + block) * plane * 16;
                for (int k = 0; k < plane; ++k)
                    for (int lane = 0; lane < 16; ++lane) sum[lane] += p[k * 16 + lane];
            }
            for (int lane = 0; lane < 16; ++lane) db[block * 16 + lane] = float(sum[lane]);
        }
        return;
    }
    for (int c = 0; c < channels; ++c) {
        double sum = 0;
        for (int i = 0; i < dy.n; ++i) {
            const float* p = dy.ptr() + (std::size_t(i) * channels + c) * plane;
            for (int k = 0; k < plane; ++k) sum += p[k];
        }
        db[c] = float(sum);
    }
}

}  // namespace

// Which of a convolution's two activation buffers (src, dst) the caller holds channel-blocked.
struct Blocks {
    bool src = false, dst = false;
};

struct Conv2D::Engine {
    Shape src, dst;
    int kernel, stride, pt, pb, pl, pr;
    FloatBuffer zero_bias;
    // Reordered weights, one per layout the kernels want (shared by every batch size).
    std::vector<std::unique_ptr<CachedWeights>> cached_weights;
    CachedWeights* cached_for(const memory::desc& want) {
        for (const auto& k : cached_weights)
            if (k->want == want) return k.get();
        cached_weights.push_back(std::make_unique<CachedWeights>());
        cached_weights.back()->want = want;
        return cached_weights.back().get();
    }

    struct Prims {
        dnnl::convolution_forward fwd;
        Slot f_src, f_wei, f_bias, f_dst;
        dnnl::convolution_backward_data bwd_data;
        Slot d_ddst, d_wei, d_dsrc;
        // Made by the first backward_weights: inference never needs it, and it is a third of
        // the kernels that a new batch size builds.
        dnnl::convolution_backward_weights bwd_weights;
        Slot w_src, w_ddst, w_dwei, w_dbias;
        std::function<void(Prims&)> make_bwd_weights;
        std::string forward_kernel, backward_data_kernel;  // oneDNN's implementation names
    };
    // Keyed by batch, thread count (oneDNN kernels must run with the threads they were made
    // for) and whether the caller's src and dst buffers are channel-blocked.
    std::map<std::tuple<int, int, bool, bool>, std::unique_ptr<Prims>> cache;

    Engine(Shape s, Shape d, int k, int st, int t, int b, int l, int r)
        : src(s),
          dst(d),
          kernel(k),
          stride(st),
          pt(t),
          pb(b),
          pl(l),
          pr(r),
          zero_bias(std::size_t(d.c), 0.f) {}

    Prims& get(int n, Blocks blocks) {
        auto& slot = cache[{n, omp_get_max_threads(), blocks.src, blocks.dst}];
        if (slot) return *slot;
        LM_CHECK((!blocks.src || src.c % 16 == 0) && (!blocks.dst || dst.c % 16 == 0),
                 "channel blocks need a multiple of 16 channels");
        // Winograd F(4x4, 3x3) for 3x3 stride-1 kernels: 2.25x fewer multiplies, rounding well
        // within the layer tests' 1e-5; faster in training and decoding (`latentmap bench
        // train`, `bench plan`). oneDNN has it only for
        // some CPUs and shapes (16 channels and up); elsewhere the direct kernels run.
        if (kernel == 3 && stride == 1) {
            try {
                slot = build(n, blocks, dnnl::algorithm::convolution_winograd);
                return *slot;
            } catch (const dnnl::error&) {
            }
        }
        slot = build(n, blocks, dnnl::algorithm::convolution_direct);
        return *slot;
    }

    std::unique_ptr<Prims> build(int n, Blocks blocks, dnnl::algorithm algorithm) {
        auto prims = std::make_unique<Prims>();
        const memory::dims src_dims{n, src.c, src.h, src.w}, dst_dims{n, dst.c, dst.h, dst.w};
        const memory::dims wei_dims{dst.c, src.c, kernel, kernel}, bias_dims{dst.c};
        const memory::dims strides{stride, stride}, pad_l{pt, pl}, pad_r{pb, pr};
        // The caller's layouts: what Slot reorders from and to when the kernel wants another.
        const memory::desc src_plain(src_dims, dt::f32, blocks.src ? tag::nChw16c : tag::nchw);
        const memory::desc dst_plain(dst_dims, dt::f32, blocks.dst ? tag::nChw16c : tag::nchw);
        const memory::desc wei_plain(wei_dims, dt::f32, tag::oihw),
            bias_plain(bias_dims, dt::f32, tag::x);
        const memory::desc src_any(src_dims, dt::f32, k_layout),
            dst_any(dst_dims, dt::f32, k_layout);
        const memory::desc wei_any(wei_dims, dt::f32, k_layout == tag::any ? tag::any : tag::oihw);
        auto& eng = cpu_engine();

        dnnl::convolution_forward::desc fd(dnnl::prop_kind::forward_training, algorithm, src_any,
                                           wei_any, bias_plain, dst_any, strides, pad_l, pad_r);
        dnnl::convolution_forward::primitive_desc fpd(fd, eng);
        prims->fwd = dnnl::convolution_forward(fpd);
        prims->forward_kernel = fpd.impl_info_str();
        prims->f_src.init(src_plain, fpd.src_desc(), 0);
        prims->f_wei.init(wei_plain, fpd.weights_desc(), 1, cached_for(fpd.weights_desc()));
        prims->f_bias.init(bias_plain, fpd.bias_desc(), 2);
        prims->f_dst.init(dst_plain, fpd.dst_desc(), 3);

        dnnl::convolution_backward_data::desc bd(algorithm, src_any, wei_any, dst_any, strides,
                                                 pad_l, pad_r);
        dnnl::convolution_backward_data::primitive_desc bpd(bd, eng, fpd);
        prims->bwd_data = dnnl::convolution_backward_data(bpd);
        prims->backward_data_kernel = bpd.impl_info_str();
        prims->d_ddst.init(dst_plain, bpd.diff_dst_desc(), 0);
        prims->d_wei.init(wei_plain, bpd.weights_desc(), 1, cached_for(bpd.weights_desc()));
        prims->d_dsrc.init(src_plain, bpd.diff_src_desc(), 2);

        prims->make_bwd_weights = [=](Prims& p) {
            dnnl::convolution_backward_weights::desc wd(algorithm, src_any, wei_any, bias_plain,
                                                        dst_any, strides, pad_l, pad_r);
            dnnl::convolution_backward_weights::primitive_desc wpd(wd, cpu_engine(), fpd);
            p.bwd_weights = dnnl::convolution_backward_weights(wpd);
            p.w_src.init(src_plain, wpd.src_desc(), 0);
            p.w_ddst.init(dst_plain, wpd.diff_dst_desc(), 1);
            p.w_dwei.init(wei_plain, wpd.diff_weights_desc(), 2);
            p.w_dbias.init(bias_plain, wpd.diff_bias_desc(), 3);
        };
        return prims;
    }

    void forward(int n, Blocks blocks, const float* x, const float* w, const float* b, float* y) {
        Prims& p = get(n, blocks);
        run_forward(p.fwd, p.f_src, p.f_wei, p.f_bias, p.f_dst, x, w, b ? b : zero_bias.data(), y);
    }
    void backward_data(int n, Blocks blocks, const float* dy, const float* w, float* dx) {
        Prims& p = get(n, blocks);
        auto& s = cpu_stream();
        p.bwd_data.execute(s, {{DNNL_ARG_DIFF_DST, p.d_ddst.in(dy)},
                               {DNNL_ARG_WEIGHTS, p.d_wei.in(w)},
                               {DNNL_ARG_DIFF_SRC, p.d_dsrc.out(dx)}});
        p.d_dsrc.done();
        s.wait();
    }
    // get(), with the backward-weights kernel made. Where oneDNN has Winograd forward and
    // backward-data kernels but no Winograd weight gradient, the whole set falls back to the
    // direct kernels, as get() does when any Winograd kernel is missing.
    Prims& get_with_weights(int n, Blocks blocks) {
        Prims& p = get(n, blocks);
        if (p.bwd_weights) return p;
        try {
            p.make_bwd_weights(p);
            return p;
        } catch (const dnnl::error&) {
        }
        auto& slot = cache[{n, omp_get_max_threads(), blocks.src, blocks.dst}];
        slot = build(n, blocks, dnnl::algorithm::convolution_direct);
        slot->make_bwd_weights(*slot);
        return *slot;
    }

    void backward_weights(int n, Blocks blocks, const float* x, const float* dy, float* dw,
                          float* db) {
        Prims& p = get_with_weights(n, blocks);
        auto& s = cpu_stream();
        FloatBuffer scratch;
        if (!db) {
            scratch.resize(std::size_t(dst.c));
            db = scratch.data();
        }
        p.bwd_weights.execute(s, {{DNNL_ARG_SRC, p.w_src.in(x)},
                                  {DNNL_ARG_DIFF_DST, p.w_ddst.in(dy)},
                                  {DNNL_ARG_DIFF_WEIGHTS, p.w_dwei.out(dw)},
                                  {DNNL_ARG_DIFF_BIAS, p.w_dbias.out(db)}});
        p.w_dwei.done();
        p.w_dbias.done();
        s.wait();
    }
};

// A convolution with few outputs (filters x k x k <= 16) at stride 1, as a 1x1 convolution
// from the input to one 16-channel block of tap planes, Z[p][(ky k + kx) filters + o] = Σ_c
// W[o][c][ky][kx] X[p][c], then y[o][y][x] = b[o] + Σ_taps Z[(y + ky − pt, x + kx − pl)][tap, o].
// oneDNN's direct kernels pad the outputs to 16 channels: for the decoder's 32→3 k2 layer they
// did 16 channels of work for 3, this way only the 3 (`latentmap bench train` lists the layer).
struct Conv2D::Taps {
    static constexpr int k_planes = 16;
    Shape input, output;
    int kernel, pad_top, pad_left;
    Engine engine;         // 1x1, input → k_planes channels, output channel-blocked
    FloatBuffer weights;   // {k_planes, input.c}, rows past filters x k x k are zero
    FloatBuffer gradient;  // the same layout, for the weight gradient
    Tensor planes, planes_gradient;

    Taps(Shape in, Shape out, int k, int pt, int pl)
        : input(in),
          output(out),
          kernel(k),
          pad_top(pt),
          pad_left(pl),
          engine(in, Shape{k_planes, in.h, in.w}, 1, 1, 0, 0, 0, 0),
          weights(std::size_t(k_planes) * in.c, 0.f),
          gradient(weights.size()) {}

    int plane_of(int o, int ky, int kx) const { return (ky * kernel + kx) * output.c + o; }

    void load_weights(const float* w) {
        for (int o = 0; o < output.c; ++o)
            for (int c = 0; c < input.c; ++c)
                for (int ky = 0; ky < kernel; ++ky)
                    for (int kx = 0; kx < kernel; ++kx)
                        weights[std::size_t(plane_of(o, ky, kx)) * input.c + c] =
                            w[((std::size_t(o) * input.c + c) * kernel + ky) * kernel + kx];
    }

    // y (NCHW) = bias + the shifted sum of the planes of x.
    void forward(const Tensor& x, const float* w, const float* bias, Tensor& y) {
        load_weights(w);
        planes.resize(x.n, Shape{k_planes, input.h, input.w});
        planes.channel_blocks = true;
        engine.forward(x.n, {x.channel_blocks, true}, x.ptr(), weights.data(), nullptr,
                       planes.ptr());
        const int n = x.n;
#pragma omp parallel for collapse(2) schedule(static)
        for (int i = 0; i < n; ++i)
            for (int row = 0; row < output.h; ++row)
                for (int o = 0; o < output.c; ++o) {
                    float* out =
                        y.ptr() + ((std::size_t(i) * output.c + o) * output.h + row) * output.w;
                    for (int col = 0; col < output.w; ++col) out[col] = bias ? bias[o] : 0.f;
                    for (int ky = 0; ky < kernel; ++ky) {
                        const int iy = row + ky - pad_top;
                        if (iy < 0 || iy >= input.h) continue;
                        for (int kx = 0; kx < kernel; ++kx) {
                            const float* z = planes.ptr() +
                                             (std::size_t(i) * input.h + iy) * input.w * k_planes +
                                             plane_of(o, ky, kx);
                            const int first = std::max(0, pad_left - kx);
                            const int last = std::min(output.w, input.w + pad_left - kx);
                            for (int col = first; col < last; ++col)
                                out[col] += z[(col + kx - pad_left) * k_planes];
                        }
                    }
                }
    }

    // The planes' gradient from dy (NCHW): each plane value feeds at most one output.
    void gather(const Tensor& dy) {
        planes_gradient.resize(dy.n, Shape{k_planes, input.h, input.w});
        planes_gradient.channel_blocks = true;
        const int n = dy.n;
#pragma omp parallel for collapse(2) schedule(static)
        for (int i = 0; i < n; ++i)
            for (int iy = 0; iy < input.h; ++iy) {
                float* dz =
                    planes_gradient.ptr() + (std::size_t(i) * input.h + iy) * input.w * k_planes;
                std::fill(dz, dz + std::size_t(input.w) * k_planes, 0.f);
                for (int ky = 0; ky < kernel; ++ky) {
                    const int row = iy - ky + pad_top;
                    if (row < 0 || row >= output.h) continue;
                    for (int kx = 0; kx < kernel; ++kx) {
                        const int first = std::max(0, kx - pad_left);
                        const int last = std::min(input.w, output.w + kx - pad_left);
                        for (int o = 0; o < output.c; ++o) {
                            const float* g =
                                dy.ptr() +
                                ((std::size_t(i) * output.c + o) * output.h + row) * output.w;
                            float* d = dz + plane_of(o, ky, kx);
                            for (int ix = first; ix < last; ++ix)
                                d[ix * k_planes] = g[ix - kx + pad_left];
                        }
                    }
                }
            }
    }

    // dx, dw and db may be null (not wanted); dw and db are the layer's {o, c, ky, kx} and {o}.
    void backward(const Tensor& x, const Tensor& dy, const float* w, Tensor* dx, float* dw,
                  float* db) {
        LM_CHECK(!dy.channel_blocks, "Conv2D gradient must be NCHW");
        gather(dy);
        if (dw) {
            engine.backward_weights(x.n, {x.channel_blocks, true}, x.ptr(), planes_gradient.ptr(),
                                    gradient.data(), nullptr);
            for (int o = 0; o < output.c; ++o)
                for (int c = 0; c < input.c; ++c)
                    for (int ky = 0; ky < kernel; ++ky)
                        for (int kx = 0; kx < kernel; ++kx)
                            dw[((std::size_t(o) * input.c + c) * kernel + ky) * kernel + kx] =
                                gradient[std::size_t(plane_of(o, ky, kx)) * input.c + c];
            sum_channels(dy, db);
        }
        if (dx) {
            load_weights(w);
            dx->resize(x.n, input);
            dx->channel_blocks = x.channel_blocks;
            engine.backward_data(x.n, {x.channel_blocks, true}, planes_gradient.ptr(),
                                 weights.data(), dx->ptr());
        }
    }
};

Conv2D::Conv2D(Shape input, int filters, int kernel, int stride, Padding padding)
    : Layer(input), kernel_(kernel), stride_(stride), padding_(padding) {
    LM_CHECK(kernel >= 1 && stride >= 1 && filters >= 1, "bad Conv2D geometry");
    if (padding == Padding::same) {
        output_ = Shape{filters, (input.h + stride - 1) / stride, (input.w + stride - 1) / stride};
        std::tie(pad_t_, pad_b_) = same_padding(input.h, output_.h, kernel, stride);
        std::tie(pad_l_, pad_r_) = same_padding(input.w, output_.w, kernel, stride);
    } else {
        LM_CHECK(input.h >= kernel && input.w >= kernel,
                 "Conv2D 'valid' input smaller than kernel");
        output_ = Shape{filters, (input.h - kernel) / stride + 1, (input.w - kernel) / stride + 1};
        pad_t_ = pad_b_ = pad_l_ = pad_r_ = 0;
    }
    weight_ = make_param("weight", {filters, input.c, kernel, kernel});
    bias_ = make_param("bias", {filters});
    if (stride == 1 && kernel >= 2 && filters * kernel * kernel <= Taps::k_planes)
        taps_ = std::make_unique<Taps>(input_, output_, kernel, pad_t_, pad_l_);
    else
        engine_ = std::make_unique<Engine>(input_, output_, kernel, stride, pad_t_, pad_b_, pad_l_,
                                           pad_r_);
}

Conv2D::~Conv2D() = default;

std::string Conv2D::describe() const {
    std::ostringstream out;
    out << "Conv2D " << input_.c << "→" << output_.c << " k" << kernel_;
    if (stride_ != 1) out << " s" << stride_;
    out << " " << padding_name(padding_);
    return out.str();
}

void Conv2D::initialise(Rng& rng) {
    glorot(weight_, input_.c * kernel_ * kernel_, output_.c * kernel_ * kernel_, rng);
    bias_.value.zero();
}

void Conv2D::set_blocked_output(bool on) {
    LM_CHECK(!on || (output_.c % 16 == 0 && !taps_),
             "Conv2D blocked output needs a multiple of 16 filters");
    blocked_output_ = on;
}

std::string Conv2D::kernel_name(int batch) {
    if (taps_) return "taps + " + taps_->engine.get(batch, {false, true}).forward_kernel;
    return engine_->get(batch, {false, blocked_output_}).forward_kernel;
}

void Conv2D::forward(const Tensor& x, Tensor& y, const Pass&) {
    LM_CHECK(x.shape == input_, "Conv2D input shape");
    y.resize(x.n, output_);
    y.channel_blocks = blocked_output_;
    if (taps_) return taps_->forward(x, weight_.value.ptr(), bias_.value.ptr(), y);
    engine_->forward(x.n, {x.channel_blocks, y.channel_blocks}, x.ptr(), weight_.value.ptr(),
                     bias_.value.ptr(), y.ptr());
}

void Conv2D::backward(const Tensor& x, const Tensor&, const Tensor& dy, Tensor* dx,
                      bool param_grads) {
    if (taps_)
        return taps_->backward(x, dy, weight_.value.ptr(), dx,
                               param_grads ? weight_.gradient().ptr() : nullptr,
                               param_grads ? bias_.gradient().ptr() : nullptr);
    LM_CHECK(dy.channel_blocks == blocked_output_,
             "Conv2D gradient layout differs from its output's");
    const Blocks blocks{x.channel_blocks, dy.channel_blocks};
    if (param_grads)
        engine_->backward_weights(x.n, blocks, x.ptr(), dy.ptr(), weight_.gradient().ptr(),
                                  bias_.gradient().ptr());
    if (dx) {
        dx->resize(x.n, input_);
        dx->channel_blocks = x.channel_blocks;
        engine_->backward_data(x.n, blocks, dy.ptr(), weight_.value.ptr(), dx->ptr());
    }
}

void Conv2D::tangent(const Tensor&, const Tensor&, const Tensor& dx, Tensor& dy) {
    dy.resize(dx.n, output_);
    dy.channel_blocks = blocked_output_;
    if (taps_) return taps_->forward(dx, weight_.value.ptr(), nullptr, dy);
    engine_->forward(dx.n, {dx.channel_blocks, dy.channel_blocks}, dx.ptr(), weight_.value.ptr(),
                     nullptr, dy.ptr());
}

// ---------------------------------------------------------------------------------------

ConvTranspose2D::ConvTranspose2D(Shape input, int filters, int kernel, int stride, Padding padding)
    : Layer(input), kernel_(kernel), stride_(stride), padding_(padding) {
    LM_CHECK(kernel >= 1 && stride >= 1 && filters >= 1, "bad ConvTranspose2D geometry");
    if (padding == Padding::same) {
        output_ = Shape{filters, input.h * stride, input.w * stride};
        std::tie(pad_t_, pad_b_) = same_padding(output_.h, input.h, kernel, stride);
        std::tie(pad_l_, pad_r_) = same_padding(output_.w, input.w, kernel, stride);
    } else {
        output_ = Shape{filters, (input.h - 1) * stride + kernel, (input.w - 1) * stride + kernel};
        pad_t_ = pad_b_ = pad_l_ = pad_r_ = 0;
    }
    weight_ = make_param("weight", {input.c, filters, kernel, kernel});
    bias_ = make_param("bias", {filters});
    // The matching convolution maps this layer's output shape to its input shape.
    engine_ = std::make_unique<Conv2D::Engine>(output_, input_, kernel, stride, pad_t_, pad_b_,
                                               pad_l_, pad_r_);
}

ConvTranspose2D::~ConvTranspose2D() = default;

std::string ConvTranspose2D::describe() const {
    std::ostringstream out;
    out << "ConvTranspose2D " << input_.c << "→" << output_.c << " k" << kernel_;
    if (stride_ != 1) out << " s" << stride_;
    out << " " << padding_name(padding_);
    return out.str();
}

void ConvTranspose2D::initialise(Rng& rng) {
    glorot(weight_, output_.c * kernel_ * kernel_, input_.c * kernel_ * kernel_, rng);
    bias_.value.zero();
}

void ConvTranspose2D::set_blocked_output(bool on) {
    LM_CHECK(!on || output_.c % 16 == 0,
             "ConvTranspose2D blocked output needs a multiple of 16 filters");
    blocked_output_ = on;
}

std::string ConvTranspose2D::kernel_name(int batch) {
    return engine_->get(batch, {blocked_output_, false}).backward_data_kernel;
}

// The engine's src is this layer's output and its dst this layer's input.
void ConvTranspose2D::convolve(const Tensor& x, Tensor& y) {
    LM_CHECK(x.shape == input_, "ConvTranspose2D input shape");
    y.resize(x.n, output_);
    y.channel_blocks = blocked_output_;
    engine_->backward_data(x.n, {y.channel_blocks, x.channel_blocks}, x.ptr(), weight_.value.ptr(),
                           y.ptr());
}

void ConvTranspose2D::forward(const Tensor& x, Tensor& y, const Pass&) {
    convolve(x, y);
    add_bias(y, nullptr);
}

void ConvTranspose2D::forward_relu(const Tensor& x, Tensor& y, Tensor& activated) {
    convolve(x, y);
    activated.resize(x.n, output_);
    activated.channel_blocks = y.channel_blocks;
    add_bias(y, &activated);
}

void ConvTranspose2D::add_bias(Tensor& y, Tensor* activated) const {
    // Channel c of image i is one plane (NCHW), or lane c % 16 of block c / 16.
    const int plane = output_.h * output_.w, channels = output_.c, n = y.n;
    const bool blocked = y.channel_blocks;
    const int outer = blocked ? channels / 16 : channels;
#pragma omp parallel for collapse(2) \
    schedule(static) if (std::size_t(n) * channels * plane >= (1 << 16))
    for (int i = 0; i < n; ++i)
        for (int c = 0; c < outer; ++c) {
            const std::size_t offset = (std::size_t(i) * outer + c) * plane * (blocked ? 16 : 1);
            float* p = y.ptr() + offset;
            float* out = activated ? activated->ptr() + offset : p;
            if (blocked) {
                const float* b = bias_.value.ptr() + c * 16;
                for (int k = 0; k < plane; ++k)
                    for (int lane = 0; lane < 16; ++lane) {
                        const float v = p[k * 16 + lane] + b[lane];
                        out[k * 16 + lane] = activated ? std::max(v, 0.f) : v;
                    }
            } else {
                const float b = bias_.value.data[std::size_t(c)];
                for (int k = 0; k < plane; ++k) {
                    const float v = p[k] + b;
                    out[k] = activated ? std::max(v, 0.f) : v;
                }
            }
        }
}

void ConvTranspose2D::backward(const Tensor& x, const Tensor&, const Tensor& dy, Tensor* dx,
                               bool param_grads) {
    LM_CHECK(dy.channel_blocks == blocked_output_,
             "ConvTranspose2D gradient layout differs from its output's");
    const Blocks blocks{dy.channel_blocks, x.channel_blocks};
    if (param_grads) {
        // d weight: the matching convolution's weight gradient with src = dy, diff_dst = x.
        engine_->backward_weights(x.n, blocks, dy.ptr(), x.ptr(), weight_.gradient().ptr(),
                                  nullptr);
        sum_channels(dy, bias_.gradient().ptr());
    }
    if (dx) {
        dx->resize(x.n, input_);
        dx->channel_blocks = x.channel_blocks;
        engine_->forward(x.n, blocks, dy.ptr(), weight_.value.ptr(), nullptr, dx->ptr());
    }
}

void ConvTranspose2D::tangent(const Tensor&, const Tensor&, const Tensor& dx, Tensor& dy) {
    convolve(dx, dy);
}

// ---------------------------------------------------------------------------------------

struct Dense::Engine {
    int in, out;
    FloatBuffer zero_bias;
    struct Prims {
        dnnl::inner_product_forward fwd;
        Slot f_src, f_wei, f_bias, f_dst;
        dnnl::inner_product_backward_data bwd_data;
        Slot d_ddst, d_wei, d_dsrc;
        dnnl::inner_product_backward_weights bwd_weights;
        Slot w_src, w_ddst, w_dwei, w_dbias;
    };
    std::map<int, std::unique_ptr<Prims>> cache;

    Engine(int i, int o) : in(i), out(o), zero_bias(std::size_t(o), 0.f) {}

    Prims& get(int n) {
        // Keyed by thread count too: oneDNN kernels must run with the threads they were made for.
        auto& slot = cache[n * 4096 + omp_get_max_threads()];
        if (slot) return *slot;
        auto prims = std::make_unique<Prims>();
        const memory::desc src(memory::dims{n, in}, dt::f32, tag::nc),
            dst(memory::dims{n, out}, dt::f32, tag::nc);
        const memory::desc wei(memory::dims{out, in}, dt::f32, tag::oi),
            bias(memory::dims{out}, dt::f32, tag::x);
        auto& eng = cpu_engine();
        // Plain layouts throughout: the large weight matrices are never reordered.
        dnnl::inner_product_forward::desc fd(dnnl::prop_kind::forward_training, src, wei, bias,
                                             dst);
        dnnl::inner_product_forward::primitive_desc fpd(fd, eng);
        prims->fwd = dnnl::inner_product_forward(fpd);
        prims->f_src.init(src, fpd.src_desc(), 0);
        prims->f_wei.init(wei, fpd.weights_desc(), 1);
        prims->f_bias.init(bias, fpd.bias_desc(), 2);
        prims->f_dst.init(dst, fpd.dst_desc(), 3);
        dnnl::inner_product_backward_data::desc bd(src, wei, dst);
        dnnl::inner_product_backward_data::primitive_desc bpd(bd, eng, fpd);
        prims->bwd_data = dnnl::inner_product_backward_data(bpd);
        prims->d_ddst.init(dst, bpd.diff_dst_desc(), 0);
        prims->d_wei.init(wei, bpd.weights_desc(), 1);
        prims->d_dsrc.init(src, bpd.diff_src_desc(), 2);
        dnnl::inner_product_backward_weights::desc wd(src, wei, bias, dst);
        dnnl::inner_product_backward_weights::primitive_desc wpd(wd, eng, fpd);
        prims->bwd_weights = dnnl::inner_product_backward_weights(wpd);
        prims->w_src.init(src, wpd.src_desc(), 0);
        prims->w_ddst.init(dst, wpd.diff_dst_desc(), 1);
        prims->w_dwei.init(wei, wpd.diff_weights_desc(), 2);
        prims->w_dbias.init(bias, wpd.diff_bias_desc(), 3);
        slot = std::move(prims);
        return *slot;
    }

    // Inference forward reading the transposed weights ({in, out}, tag io).
    struct Transposed {
        dnnl::inner_product_forward fwd;
        Slot src, wei, bias, dst;
    };
    std::map<int, std::unique_ptr<Transposed>> transposed_cache;

    Transposed& get_transposed(int n) {
        auto& slot = transposed_cache[n * 4096 + omp_get_max_threads()];
        if (slot) return *slot;
        auto prims = std::make_unique<Transposed>();
        const memory::desc src(memory::dims{n, in}, dt::f32, tag::nc),
            dst(memory::dims{n, out}, dt::f32, tag::nc);
        const memory::desc wei(memory::dims{out, in}, dt::f32, tag::io),
            bias(memory::dims{out}, dt::f32, tag::x);
        dnnl::inner_product_forward::desc fd(dnnl::prop_kind::forward_inference, src, wei, bias,
                                             dst);
        dnnl::inner_product_forward::primitive_desc fpd(fd, cpu_engine());
        prims->fwd = dnnl::inner_product_forward(fpd);
        prims->src.init(src, fpd.src_desc(), 0);
        prims->wei.init(wei, fpd.weights_desc(), 1);
        prims->bias.init(bias, fpd.bias_desc(), 2);
        prims->dst.init(dst, fpd.dst_desc(), 3);
        slot = std::move(prims);
        return *slot;
    }

    // y = W x + b from the stored weights w ({out, in}), or from their transposed copy w_io.
    void forward(int n, const float* x, const float* w, const float* w_io, const float* b,
                 float* y) {
        if (w_io) {
            Transposed& p = get_transposed(n);
            run_forward(p.fwd, p.src, p.wei, p.bias, p.dst, x, w_io, b, y);
        } else {
            Prims& p = get(n);
            run_forward(p.fwd, p.f_src, p.f_wei, p.f_bias, p.f_dst, x, w, b, y);
        }
    }
};

Dense::Dense(Shape input, int units) : Layer(input) {
    output_ = Shape{units, 1, 1};
    weight_ = make_param("weight", {units, input.size()});
    bias_ = make_param("bias", {units});
    engine_ = std::make_unique<Engine>(input.size(), units);
}

Dense::~Dense() = default;

std::string Dense::describe() const {
    return "Dense " + std::to_string(input_.size()) + "→" + std::to_string(output_.c);
}

void Dense::initialise(Rng& rng) {
    drop_inference_weights();
    glorot(weight_, input_.size(), output_.c, rng);
    bias_.value.zero();
}

void Dense::ensure_inference_weights() {
    if (!transposed_.empty()) return;
    const int in = input_.size(), out = output_.c;
    transposed_.resize(std::size_t(in) * out);
    MatrixMap(transposed_.data(), in, out) =
        ConstMatrixMap(weight_.value.ptr(), out, in).transpose();
}

void Dense::drop_inference_weights() {
    FloatBuffer().swap(transposed_);
}

void Dense::forward(const Tensor& x, Tensor& y, const Pass&) {
    LM_CHECK(x.shape.size() == input_.size() && !x.channel_blocks, "Dense input size (NCHW)");
    y.resize(x.n, output_);
    y.channel_blocks = false;
    engine_->forward(x.n, x.ptr(), weight_.value.ptr(),
                     transposed_.empty() ? nullptr : transposed_.data(), bias_.value.ptr(),
                     y.ptr());
}

void Dense::backward(const Tensor& x, const Tensor&, const Tensor& dy, Tensor* dx,
                     bool param_grads) {
    LM_CHECK(!dy.channel_blocks, "Dense gradient must be NCHW");
    auto& p = engine_->get(x.n);
    auto& s = cpu_stream();
    if (param_grads) {
        p.bwd_weights.execute(s, {{DNNL_ARG_SRC, p.w_src.in(x.ptr())},
                                  {DNNL_ARG_DIFF_DST, p.w_ddst.in(dy.ptr())},
                                  {DNNL_ARG_DIFF_WEIGHTS, p.w_dwei.out(weight_.gradient().ptr())},
                                  {DNNL_ARG_DIFF_BIAS, p.w_dbias.out(bias_.gradient().ptr())}});
        p.w_dwei.done();
        p.w_dbias.done();
    }
    if (dx) {
        dx->resize(x.n, input_);
        dx->channel_blocks = false;
        p.bwd_data.execute(s, {{DNNL_ARG_DIFF_DST, p.d_ddst.in(dy.ptr())},
                               {DNNL_ARG_WEIGHTS, p.d_wei.in(weight_.value.ptr())},
                               {DNNL_ARG_DIFF_SRC, p.d_dsrc.out(dx->ptr())}});
        p.d_dsrc.done();
    }
    s.wait();
}

void Dense::tangent(const Tensor&, const Tensor&, const Tensor& dx, Tensor& dy) {
    LM_CHECK(!dx.channel_blocks, "Dense tangent must be NCHW");
    dy.resize(dx.n, output_);
    dy.channel_blocks = false;
    engine_->forward(dx.n, dx.ptr(), weight_.value.ptr(),
                     transposed_.empty() ? nullptr : transposed_.data(), engine_->zero_bias.data(),
                     dy.ptr());
}

// ---------------------------------------------------------------------------------------

void ReLU::forward(const Tensor& x, Tensor& y, const Pass&) {
    y.resize(x.n, output_);
    y.channel_blocks = x.channel_blocks;
    for_blocks(y.size(),
               [&](std::size_t b, std::size_t e) { segment(y, b, e) = segment(x, b, e).max(0.f); });
}

void ReLU::backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx, bool) {
    if (!dx) return;
    LM_CHECK(dy.channel_blocks == y.channel_blocks,
             "ReLU gradient layout differs from its output's");
    dx->resize(x.n, input_);
    dx->channel_blocks = dy.channel_blocks;
    for_blocks(dx->size(), [&](std::size_t b, std::size_t e) {
        segment(*dx, b, e) = (segment(y, b, e) > 0.f).select(segment(dy, b, e), 0.f);
    });
}

void ReLU::tangent(const Tensor&, const Tensor& y, const Tensor& dx, Tensor& dy) {
    LM_CHECK(dx.channel_blocks == y.channel_blocks,
             "ReLU tangent layout differs from its output's");
    dy.resize(dx.n, output_);
    dy.channel_blocks = dx.channel_blocks;
    for_blocks(dy.size(), [&](std::size_t b, std::size_t e) {
        segment(dy, b, e) = (segment(y, b, e) > 0.f).select(segment(dx, b, e), 0.f);
    });
}

LeakyReLU::LeakyReLU(Shape input, float slope) : Layer(input), slope_(slope) {
    LM_CHECK(slope >= 0.f && slope < 1.f, "LeakyReLU: slope must be in [0, 1)");
    output_ = input;
}

std::string LeakyReLU::describe() const {
    char text[48];
    std::snprintf(text, sizeof(text), "LeakyReLU %g", double(slope_));
    return text;
}

void LeakyReLU::forward(const Tensor& x, Tensor& y, const Pass&) {
    y.resize(x.n, output_);
    y.channel_blocks = x.channel_blocks;
    const float a = slope_;
    for_blocks(y.size(), [&](std::size_t b, std::size_t e) {
        segment(y, b, e) = segment(x, b, e).max(a * segment(x, b, e));
    });
}

// The slope is chosen by the sign of the output, which is the sign of the input (slope >= 0).
void LeakyReLU::backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx, bool) {
    if (!dx) return;
    LM_CHECK(dy.channel_blocks == y.channel_blocks,
             "LeakyReLU gradient layout differs from its output's");
    dx->resize(x.n, input_);
    dx->channel_blocks = dy.channel_blocks;
    const float a = slope_;
    for_blocks(dx->size(), [&](std::size_t b, std::size_t e) {
        segment(*dx, b, e) =
            (segment(y, b, e) > 0.f).select(segment(dy, b, e), a * segment(dy, b, e));
    });
}

void LeakyReLU::tangent(const Tensor&, const Tensor& y, const Tensor& dx, Tensor& dy) {
    LM_CHECK(dx.channel_blocks == y.channel_blocks,
             "LeakyReLU tangent layout differs from its output's");
    dy.resize(dx.n, output_);
    dy.channel_blocks = dx.channel_blocks;
    const float a = slope_;
    for_blocks(dy.size(), [&](std::size_t b, std::size_t e) {
        segment(dy, b, e) =
            (segment(y, b, e) > 0.f).select(segment(dx, b, e), a * segment(dx, b, e));
    });
}

void Sigmoid::forward(const Tensor& x, Tensor& y, const Pass&) {
    y.resize(x.n, output_);
    y.channel_blocks = x.channel_blocks;
    for_blocks(y.size(), [&](std::size_t b, std::size_t e) {
        segment(y, b, e) = 1.f / (1.f + (-segment(x, b, e)).exp());
    });
}

void Sigmoid::backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx, bool) {
    if (!dx) return;
    LM_CHECK(dy.channel_blocks == y.channel_blocks,
             "Sigmoid gradient layout differs from its output's");
    dx->resize(x.n, input_);
    dx->channel_blocks = dy.channel_blocks;
    for_blocks(dx->size(), [&](std::size_t b, std::size_t e) {
        segment(*dx, b, e) = segment(dy, b, e) * segment(y, b, e) * (1.f - segment(y, b, e));
    });
}

void Sigmoid::tangent(const Tensor&, const Tensor& y, const Tensor& dx, Tensor& dy) {
    LM_CHECK(dx.channel_blocks == y.channel_blocks,
             "Sigmoid tangent layout differs from its output's");
    dy.resize(dx.n, output_);
    dy.channel_blocks = dx.channel_blocks;
    for_blocks(dy.size(), [&](std::size_t b, std::size_t e) {
        segment(dy, b, e) = segment(dx, b, e) * segment(y, b, e) * (1.f - segment(y, b, e));
    });
}

std::string Dropout::describe() const {
    std::ostringstream out;
    out << "Dropout " << rate_;
    return out.str();
}

void Dropout::forward(const Tensor& x, Tensor& y, const Pass& pass) {
    y.resize(x.n, output_);
    y.channel_blocks = x.channel_blocks;
    last_train_ = pass.train && rate_ > 0.f;
    if (!last_train_) {
        y.data = x.data;
        return;
    }
    LM_CHECK(pass.rng != nullptr, "Dropout in training needs an Rng");
    mask_.resize(x.size());
    const float survivor_scale = 1.f / (1.f - rate_);
    for (std::size_t i = 0; i < mask_.size(); ++i)
        mask_[i] = pass.rng->uniform() < rate_ ? 0.f : survivor_scale;
    y.array() = x.array() * ConstArrayMap(mask_.data(), Eigen::Index(mask_.size()));
}

void Dropout::backward(const Tensor& x, const Tensor&, const Tensor& dy, Tensor* dx, bool) {
    if (!dx) return;
    dx->resize(x.n, input_);
    dx->channel_blocks = dy.channel_blocks;
    if (!last_train_) {
        dx->data = dy.data;
        return;
    }
    dx->array() = dy.array() * ConstArrayMap(mask_.data(), Eigen::Index(mask_.size()));
}

void Dropout::tangent(const Tensor&, const Tensor&, const Tensor& dx, Tensor& dy) {
    dy.resize(dx.n, output_);
    dy.channel_blocks = dx.channel_blocks;
    if (!last_train_) {
        dy.data = dx.data;
        return;
    }
    dy.array() = dx.array() * ConstArrayMap(mask_.data(), Eigen::Index(mask_.size()));
}

Reshape::Reshape(Shape input, Shape output, bool flatten) : Layer(input), flatten_(flatten) {
    LM_CHECK(input.size() == output.size(), "Reshape changes the size");
    output_ = output;
}

std::string Reshape::describe() const {
    return flatten_ ? "Flatten" : "Reshape " + output_.str();
}

void Reshape::forward(const Tensor& x, Tensor& y, const Pass&) {
    LM_CHECK(!x.channel_blocks, "Reshape input must be NCHW");
    y.resize(x.n, output_);
    y.channel_blocks = false;
    y.data = x.data;
}

void Reshape::backward(const Tensor& x, const Tensor&, const Tensor& dy, Tensor* dx, bool) {
    if (!dx) return;
    LM_CHECK(!dy.channel_blocks, "Reshape gradient must be NCHW");
    dx->resize(x.n, input_);
    dx->channel_blocks = false;
    dx->data = dy.data;
}

void Reshape::tangent(const Tensor&, const Tensor&, const Tensor& dx, Tensor& dy) {
    LM_CHECK(!dx.channel_blocks, "Reshape tangent must be NCHW");
    dy.resize(dx.n, output_);
    dy.channel_blocks = false;
    dy.data = dx.data;
}

void block_conv_chains(const std::vector<std::unique_ptr<Layer>>& layers) {
    auto convolution = [](Layer* layer) {
        return dynamic_cast<Conv2D*>(layer) != nullptr ||
               dynamic_cast<ConvTranspose2D*>(layer) != nullptr;
    };
    auto element_wise = [](Layer* layer) {
        const std::string kind = layer->kind();
        return kind == "relu" || kind == "leaky_relu" || kind == "sigmoid";
    };
    for (std::size_t i = 0; i < layers.size(); ++i) {
        if (!convolution(layers[i].get())) continue;
        std::size_t next = i + 1;
        while (next < layers.size() && element_wise(layers[next].get())) ++next;
        const bool keep = layers[i]->output_shape().c % 16 == 0 && next < layers.size() &&
                          convolution(layers[next].get());
        if (auto* conv = dynamic_cast<Conv2D*>(layers[i].get())) conv->set_blocked_output(keep);
        if (auto* deconv = dynamic_cast<ConvTranspose2D*>(layers[i].get()))
            deconv->set_blocked_output(keep);
    }
}

void set_threads(int threads) {
    LM_CHECK(threads >= 1, "threads >= 1");
    omp_set_num_threads(threads);
    Eigen::setNbThreads(threads);
}

int threads() {
    return omp_get_max_threads();
}

}  // namespace lm::nn

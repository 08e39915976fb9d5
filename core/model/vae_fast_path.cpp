// The decoder's fast path (LatentDecoder's forward-pass reuse, vae.h): decode_cached runs the
// dense head through affine pieces, keep_decoded saves a decoded row's ReLU masks and image in
// a slot, and vjp_kept runs the backward pass from that saved state alone.
#include <algorithm>
#include <cstring>

#include "core/common/error.h"
#include "core/model/affine_pieces.h"
#include "core/model/layer_profile.h"
#include "core/model/vae.h"
#include "core/model/vae_impl.h"

namespace lm {

using nn::Pass;
using nn::Tensor;

// Forward-pass reuse. With the weights fixed, the backward pass of a VJP needs from its forward
// pass only the ReLU masks and the sigmoid's output: convolutions, dense layers, reshapes and
// dropout need the weights and the shapes alone for their input gradients. (Dropout is the
// identity here: its last forward was the decode that filled the slot, in evaluation mode; any
// training since went through mutable_impl(), which made the slot stale.)

namespace {

struct VaeForwardCache : LatentDecoder::ForwardCache {
    std::uint64_t owner = 0;            // Vae::Impl::id of the model that made it
    std::uint64_t weights_version = 0;  // of every filled slot: one model, one set of weights
    std::vector<std::size_t>
        mask_offset;  // per decoder layer: its ReLU mask's offset in a slot, or npos
    std::vector<std::size_t>
        mask_source;             // per decoder layer: the activation its mask is read from
    std::size_t mask_bytes = 0;  // per slot
    std::vector<bool> blocked;   // per activation: channel-blocked (fixed per model)
    // slots x mask_bytes: 1 where the ReLU output is > 0. Left unset until kept: zero-filling
    // every slot up front faults in pages a plan may never use.
    std::vector<std::uint8_t, nn::AlignedAllocator<std::uint8_t>> masks;
    MatrixRf images, points;               // slots x output_dim, slots x latent
    std::vector<char> full;                // per slot
    std::unique_ptr<AffinePieces> pieces;  // decode_cached's table; null without a dense head
    int slots() const { return static_cast<int>(full.size()); }
};

constexpr std::size_t k_no_mask = static_cast<std::size_t>(-1);

// The decoder's head (DecoderHead) is what AffinePieces replaces: acts[hidden_relu + 1] is
// the hidden ReLU's output. The ReLU and Reshape after the affine part run in the same pass
// over the outputs: decode_cached writes acts[fused_end] and leaves the acts between stale (the
// plain decode writes them all), so that ReLU's mask is read from acts[fused_end]; their
// backward passes go the same way (vjp_kept): passes over the head's output a row fewer.
constexpr int k_pieces = 128;  // patterns stored per cache (576 KB each in the thesis VAE)

// requires: a head, and the decoder's inference weights made (ensure_decoder_weights).
AffineHead affine_head(const Vae::Impl& impl) {
    const auto& layers = impl.decoder;
    nn::Layer& last = *layers[impl.head.affine_end - 1];
    const auto first = layers[0]->parameters(), second = last.parameters();
    const float* w2t = dynamic_cast<const nn::Dense&>(last).inference_weights();
    LM_CHECK(w2t, "affine_head: the inference weights are not made");
    return {first[0]->value.ptr(),
            first[1]->value.ptr(),
            w2t,
            second[1]->value.ptr(),
            layers[0]->input_shape().size(),
            layers[0]->output_shape().size(),
            last.output_shape().size()};
}

// Empties every slot and the table when the weights changed since the cache was last filled.
void refresh(VaeForwardCache& cache, std::uint64_t weights_version) {
    if (cache.weights_version == weights_version) return;
    std::fill(cache.full.begin(), cache.full.end(), 0);
    if (cache.pieces) cache.pieces->clear();
    cache.weights_version = weights_version;
}

}  // namespace

// decode and decode_cached, in 64-row chunks (the last one's forward state stays for
// keep_decoded); with pieces, the dense head runs through them. requires: the lock held and
// the decoder's inference weights made (ensure_decoder_weights).
MatrixRf decode_chunks(Vae::Impl& impl, const MatrixRf& z, AffinePieces* pieces) {
    std::vector<std::unique_ptr<nn::Layer>>& layers = impl.decoder;
    MatrixRf out(z.rows(), impl.input_shape().size());
    std::vector<Tensor>& acts = impl.inference_acts;
    if (acts.size() < layers.size() + 1) acts.resize(layers.size() + 1);
    impl.decoded_rows = 0;
    std::vector<std::uint8_t> active;
    for (Eigen::Index begin = 0; begin < z.rows(); begin += k_chunk) {
        const int n = int(std::min<Eigen::Index>(k_chunk, z.rows() - begin));
        load_rows(acts[0], z, begin, n, impl.latent_shape());
        const DecoderHead& head = impl.head;
        if (pieces) {
            // The layers up to the affine part's last Dense: the hidden units' pattern.
            Vae::Impl::forward(layers, 0, head.affine_end - 1, acts, Pass{});
            const double t0 = active_layer_profile() ? profile_seconds() : 0;
            const Tensor& hidden = acts[head.hidden_relu + 1];
            active.resize(hidden.size());
            for (std::size_t e = 0; e < active.size(); ++e) active[e] = hidden.ptr()[e] > 0.f;
            Tensor& y = acts[head.fused_end];
            y.resize(n, layers[head.fused_end - 1]->output_shape());
            y.channel_blocks = false;
            pieces->forward(affine_head(impl), n, acts[0].ptr(), active.data(), y.ptr(), true);
            profile_forward(layers[head.affine_end - 1].get(), t0);
        }
        Vae::Impl::forward(layers, pieces ? head.fused_end : 0, layers.size(), acts, Pass{});
        out.middleRows(begin, n) = acts.back().matrix();
        impl.decoded_begin = begin;
        impl.decoded_rows = n;
    }
    return out;
}

int Vae::max_kept_rows() const {
    return k_chunk;
}

std::unique_ptr<LatentDecoder::ForwardCache> Vae::make_forward_cache(int slots) const {
    LM_CHECK(slots >= 0, "make_forward_cache: negative slots");
    auto cache = std::make_unique<VaeForwardCache>();
    cache->owner = impl_->id;
    const DecoderHead& head = impl_->head;
    for (std::size_t i = 0; i < impl_->decoder.size(); ++i) {
        const auto& layer = impl_->decoder[i];
        const bool relu = layer->kind() == "relu";
        cache->mask_offset.push_back(relu ? cache->mask_bytes : k_no_mask);
        // The head's ReLU output is also the Reshape's (a copy), which every decode writes.
        cache->mask_source.push_back(head && i == head.affine_end ? head.fused_end : i + 1);
        if (relu) cache->mask_bytes += static_cast<std::size_t>(layer->output_shape().size());
    }
    cache->masks.resize(static_cast<std::size_t>(slots) * cache->mask_bytes);
    cache->images.resize(slots, output_dim());
    cache->points.resize(slots, latent_dim());
    cache->full.assign(slots, 0);
    if (head) cache->pieces = std::make_unique<AffinePieces>(k_pieces);
    return cache;
}

MatrixRf Vae::decode_cached(ForwardCache* base, const MatrixRf& z) const {
    auto* cache = dynamic_cast<VaeForwardCache*>(base);
    LM_CHECK(!base || (cache && cache->owner == impl_->id),
             "decode_cached: cache of another decoder");
    if (!cache || !cache->pieces) return decode(z);
    LM_CHECK(z.cols() == latent_dim(), "decode_cached: z.cols() != latent");
    std::lock_guard lock(impl_->mutex);
    impl_->ensure_decoder_weights();
    refresh(*cache, impl_->weights_version);
    return decode_chunks(*impl_, z, cache->pieces.get());
}

bool Vae::keep_decoded(ForwardCache& base, int row, int slot) const {
    auto* cache = dynamic_cast<VaeForwardCache*>(&base);
    LM_CHECK(cache && cache->owner == impl_->id, "keep_decoded: cache of another decoder");
    LM_CHECK(slot >= 0 && slot < cache->slots(), "keep_decoded: slot out of range");
    std::lock_guard lock(impl_->mutex);
    cache->full[slot] = 0;
    const Eigen::Index local = row - impl_->decoded_begin;
    if (local < 0 || local >= impl_->decoded_rows) return false;
    refresh(*cache, impl_->weights_version);  // slots kept under older weights are stale
    const std::vector<Tensor>& acts = impl_->inference_acts;
    cache->blocked.resize(impl_->decoder.size() + 1);
    for (std::size_t i = 0; i < cache->blocked.size(); ++i)
        cache->blocked[i] = acts[i].channel_blocks;
    std::uint8_t* mask = cache->masks.data() + static_cast<std::size_t>(slot) * cache->mask_bytes;
    // Two halves of every ReLU's output, one per core: a kept row's masks are written for every
    // VJP a gd-length plan makes.
    const int layers = static_cast<int>(impl_->decoder.size());
#pragma omp parallel for collapse(2) schedule(static, 1)
    for (int i = 0; i < layers; ++i)
        for (int half = 0; half < 2; ++half) {
            if (cache->mask_offset[i] == k_no_mask) continue;
            const Tensor& output = acts[cache->mask_source[i]];
            const std::size_t size = static_cast<std::size_t>(output.shape.size());
            const std::size_t from = half ? size / 2 : 0, to = half ? size : size / 2;
            const float* values = output.ptr() + static_cast<std::size_t>(local) * size;
            std::uint8_t* out = mask + cache->mask_offset[i];
            for (std::size_t e = from; e < to; ++e) out[e] = values[e] > 0.f;
        }
    cache->images.row(slot) = acts.back().matrix().row(local);
    cache->points.row(slot) = acts.front().matrix().row(local);
    cache->full[slot] = 1;
    return true;
}

// Longer than most: the checks, the kept ReLU masks (kept_relu) and the two backward routes
// (through the affine pieces, else through the head's layers) all work on one chunk's buffers
// under the model's lock; split apart, each step would take every one of them.
MatrixRf Vae::vjp_kept(const ForwardCache* base, const std::vector<int>& slots, const MatrixRf& z,
                       const MatrixRf& u) const {
    LM_CHECK(z.cols() == latent_dim() && u.rows() == z.rows() && u.cols() == output_dim() &&
                 Eigen::Index(slots.size()) == z.rows(),
             "vjp_kept: shapes");
    const auto* cache = dynamic_cast<const VaeForwardCache*>(base);
    LM_CHECK(!base || (cache && cache->owner == impl_->id), "vjp_kept: cache of another decoder");
    for (const int slot : slots)
        LM_CHECK(slot >= -1 && (!cache || slot < cache->slots()), "vjp_kept: slot out of range");
    std::unique_lock lock(impl_->mutex);
    bool kept = cache && cache->weights_version == impl_->weights_version;
    for (Eigen::Index r = 0; kept && r < z.rows(); ++r)
        kept = slots[r] >= 0 && cache->full[slots[r]] && cache->points.row(slots[r]) == z.row(r);
    if (!kept) {
        lock.unlock();
        return vjp(z, u);
    }
    impl_->ensure_decoder_weights();
    impl_->decoded_rows = 0;
    std::vector<std::unique_ptr<nn::Layer>>& layers = impl_->decoder;
    std::vector<Tensor>& acts = impl_->inference_acts;
    if (acts.size() < layers.size() + 1) acts.resize(layers.size() + 1);
    impl_->reserve_vjp_buffers(k_chunk);
    MatrixRf out(z.rows(), latent_dim());
    Tensor dz;
    for (Eigen::Index begin = 0; begin < z.rows(); begin += k_chunk) {
        const int n = int(std::min<Eigen::Index>(k_chunk, z.rows() - begin));
        const int* slot = slots.data() + begin;
        // Shapes and layouts only, except the image, which the sigmoid's backward reads.
        load_rows(acts[0], z, begin, n, impl_->latent_shape());
        for (std::size_t i = 0; i < layers.size(); ++i) {
            acts[i + 1].resize(n, layers[i]->output_shape());
            acts[i + 1].channel_blocks = cache->blocked[i + 1];
        }
        for (int r = 0; r < n; ++r) acts.back().matrix().row(r) = cache->images.row(slot[r]);
        // Each ReLU passes the gradient where its kept mask is set.
        auto kept_relu = [&](std::size_t i, const Tensor& dy, Tensor& dx) {
            if (cache->mask_offset[i] == k_no_mask) return false;
            LM_CHECK(dy.channel_blocks == acts[i + 1].channel_blocks,
                     "vjp_kept: ReLU gradient layout");
            dx.resize(n, layers[i]->input_shape());
            dx.channel_blocks = dy.channel_blocks;
            const std::size_t size = static_cast<std::size_t>(layers[i]->output_shape().size());
            // Two halves per row, so that one row (sequential planners) still uses two cores.
#pragma omp parallel for schedule(static)
            for (int part = 0; part < 2 * n; ++part) {
                const int r = part / 2;
                const std::size_t from = part % 2 ? size / 2 : 0, to = part % 2 ? size : size / 2;
                const std::uint8_t* mask = cache->masks.data() +
                                           static_cast<std::size_t>(slot[r]) * cache->mask_bytes +
                                           cache->mask_offset[i];
                const float* g = dy.ptr() + static_cast<std::size_t>(r) * size;
                float* d = dx.ptr() + static_cast<std::size_t>(r) * size;
                for (std::size_t e = from; e < to; ++e) d[e] = mask[e] ? g[e] : 0.f;
            }
            return true;
        };
        load_rows(impl_->inference_grad, u, begin, n, impl_->input_shape());
        if (cache->pieces) {
            // Down to the Reshape's output, then through the head's ReLU and affine pieces when
            // the table has every row's pattern (rows decoded by decode_cached), else through
            // its layers. The gradient stays in its reserved buffer: a copy into a buffer of
            // its own grew a batch size at a time, faulting its pages in again each time.
            const DecoderHead& head = impl_->head;
            Tensor& head_grad = impl_->inference_grads[head.fused_end];
            Impl::backward(layers, head.fused_end, layers.size(), acts, impl_->inference_grads,
                           impl_->inference_grad, &head_grad, false, kept_relu);
            std::vector<const std::uint8_t*> active(n), output(n);
            for (int r = 0; r < n; ++r) {
                const std::uint8_t* kept =
                    cache->masks.data() + static_cast<std::size_t>(slot[r]) * cache->mask_bytes;
                active[r] = kept + cache->mask_offset[head.hidden_relu];
                output[r] = kept + cache->mask_offset[head.affine_end];
            }
            dz.resize(n, impl_->latent_shape());
            if (!cache->pieces->backward(affine_head(*impl_), n, active.data(), head_grad.ptr(),
                                         dz.ptr(), output.data()))
                Impl::backward(layers, 0, head.fused_end, acts, impl_->inference_grads, head_grad,
                               &dz, false, kept_relu);
        } else {
            Impl::backward(layers, layers.size(), acts, impl_->inference_grads,
                           impl_->inference_grad, &dz, false, kept_relu);
        }
        out.middleRows(begin, n) = dz.matrix();
    }
    return out;
}

}  // namespace lm

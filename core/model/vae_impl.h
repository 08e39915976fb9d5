// Inside of lm::Vae, for the model's own code: vae.cpp, vae_fast_path.cpp, and discriminator.cpp,
// which runs its layers through the same passes (and the model's white-box tests). The network is
// three layer lists: the encoder trunk (input → dropout), the two dense heads (μ, log σ²), and the
// decoder (z → sigmoid image). Activations of a pass live in caller-owned vectors so inference
// (locked by `mutex`) and training never share buffers.
#pragma once

#include <algorithm>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/model/layer_profile.h"
#include "core/model/vae.h"
#include "core/nn/layers.h"

namespace lm {

// Where the decoder's dense head sits, recorded as the decoder is built: Dense → ReLU →
// Dropout → Dense (layers [0, affine_end), which the decode fast path evaluates as affine
// pieces, AffinePieces) then ReLU → Reshape (layers [affine_end, fused_end), which it runs
// in one pass over the head's outputs). fused_end == 0: no such head, no fast path.
struct DecoderHead {
    std::size_t hidden_relu = 0;  // the hidden ReLU: its output is the pieces' unit pattern
    std::size_t affine_end = 0;
    std::size_t fused_end = 0;
    explicit operator bool() const { return fused_end > 0; }
};

class AffinePieces;  // core/model/affine_pieces.h

struct Vae::Impl {
    VaeConfig config;
    std::vector<std::unique_ptr<nn::Layer>> encoder;
    std::vector<std::string> encoder_names;
    std::unique_ptr<nn::Dense> mu_head, logvar_head;
    std::vector<std::unique_ptr<nn::Layer>> decoder;  // last layer is the Sigmoid
    std::vector<std::string> decoder_names;
    DecoderHead head;  // checked against the layers' kinds when recorded
    mutable std::mutex mutex;
    // Inference buffers (guarded by `mutex`), reused across calls: allocating and zero-filling
    // a decode's activations every call costs more than the arithmetic (page faults, memset).
    std::vector<nn::Tensor> inference_acts, inference_grads;
    nn::Tensor inference_grad, inference_tangent, inference_next;
    // Which rows inference_acts hold after a decode (Vae::keep_decoded): rows [begin, begin+n)
    // of that call; n = 0 when the latest inference call was not a decode, or the weights
    // changed after it (Vae::mutable_impl()).
    Eigen::Index decoded_begin = 0;
    int decoded_rows = 0;
    // Raised by every mutable access (Vae::mutable_impl()): kept forward states of older weights
    // are stale.
    std::uint64_t weights_version = 0;
    // Unique per model in this process (a forward cache names its model by it, not by address).
    const std::uint64_t id;
    // The inference copies of the dense weights (Dense::ensure_inference_weights) of the encoder
    // (with its heads) or of the decoder: made by the first inference call that runs the part,
    // dropped by Vae::mutable_impl().
    void ensure_encoder_weights();
    void ensure_decoder_weights();
    void drop_inference_weights();
    // Capacity for `rows` rows in every decoder inference buffer a VJP uses, once: growing
    // them with the batch sizes of a plan faults in the same pages again at every new size.
    // Only what is written gets memory (nothing is filled).
    void reserve_vjp_buffers(int rows);
    bool vjp_buffers_reserved = false;

    explicit Impl(const VaeConfig& c);

    nn::Shape input_shape() const { return {config.channels, config.height, config.width}; }
    nn::Shape latent_shape() const { return {config.latent, 1, 1}; }

    // Every parameter in a fixed order with its checkpoint name "<layer>/<param>".
    std::vector<std::pair<std::string, nn::Param*>> named_parameters();
    std::vector<nn::Param*> parameters();

    // acts[0] must hold the input; on return acts[i+1] is the output of layers[i], i < end.
    static void forward(std::vector<std::unique_ptr<nn::Layer>>& layers, std::size_t end,
                        std::vector<nn::Tensor>& acts, const nn::Pass& pass) {
        forward(layers, 0, end, acts, pass);
    }
    // Layers [begin, end) only: acts[begin] must hold their input.
    static void forward(std::vector<std::unique_ptr<nn::Layer>>& layers, std::size_t begin,
                        std::size_t end, std::vector<nn::Tensor>& acts, const nn::Pass& pass);
    // Backward through layers[0..end) from dy (gradient w.r.t. acts[end]); writes dx when
    // non-null (gradient w.r.t. acts[0]). grads: caller-owned, one buffer per layer boundary,
    // reused across calls like acts (reallocating them cost page faults every step).
    // replace, when set, is offered each layer's input gradient first (layer index, dy, dx) and
    // returns true when it wrote dx itself (Vae::vjp_kept: ReLUs from kept masks).
    using BackwardReplacement = std::function<bool(std::size_t, const nn::Tensor&, nn::Tensor&)>;
    static void backward(std::vector<std::unique_ptr<nn::Layer>>& layers, std::size_t end,
                         std::vector<nn::Tensor>& acts, std::vector<nn::Tensor>& grads,
                         const nn::Tensor& dy, nn::Tensor* dx, bool param_grads,
                         const BackwardReplacement& replace = {}) {
        backward(layers, 0, end, acts, grads, dy, dx, param_grads, replace);
    }
    // Layers [begin, end) only: dx is then the gradient w.r.t. acts[begin]; dx may be
    // &grads[begin], which then holds it without a copy.
    static void backward(std::vector<std::unique_ptr<nn::Layer>>& layers, std::size_t begin,
                         std::size_t end, std::vector<nn::Tensor>& acts,
                         std::vector<nn::Tensor>& grads, const nn::Tensor& dy, nn::Tensor* dx,
                         bool param_grads, const BackwardReplacement& replace = {});

    // Encoder pass: acts (trunk) plus mu and logvar.
    void encode_pass(std::vector<nn::Tensor>& acts, nn::Tensor& mu, nn::Tensor& logvar,
                     const nn::Pass& pass);
};

// Shared by the model's two files, vae.cpp and vae_fast_path.cpp.
constexpr int k_chunk = 64;  // inference batch: bounds memory, reuses cached primitives

// Rows [begin, begin+n) of m into t (reusing t's buffer when the size matches).
inline void load_rows(nn::Tensor& t, const MatrixRf& m, Eigen::Index begin, int n,
                      nn::Shape shape) {
    t.resize(n, shape);
    t.channel_blocks = false;
    std::copy(m.data() + begin * m.cols(), m.data() + (begin + n) * m.cols(), t.ptr());
}

// The profile set_layer_profile installed (layer_profile.h), or null; the clock it uses; and
// one forward call of `layer` that began at t0 (profile_seconds()), counted when profiling.
// decode and decode_cached (vae_fast_path.cpp), in k_chunk-row chunks (the last one's forward
// state stays for keep_decoded); with pieces, the dense head runs through them.
// requires: the lock held and the decoder's inference weights made (ensure_decoder_weights).
MatrixRf decode_chunks(Vae::Impl& impl, const MatrixRf& z, AffinePieces* pieces);

LayerProfile* active_layer_profile();
double profile_seconds();
void profile_forward(const nn::Layer* layer, double t0);

}  // namespace lm

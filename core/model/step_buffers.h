// The buffers of one training step that the encoder's passes read and write: Vae's
// forward_encoder and backward_encoder, and the objectives' encoder_backward
// (core/model/encoder_backward.h). Caller-owned and reused across steps (core/model only).
#pragma once

#include <vector>

#include "core/nn/tensor.h"

namespace lm {

struct EncoderStepBuffers {
    std::vector<nn::Tensor> enc, enc_grads;  // encoder activations (input first) and scratch
    nn::Tensor mu, logvar, eps;              // the step's forward pass
    nn::Tensor dz;                           // dL/dz; the first n rows are the encoder's codes
    nn::Tensor dmu, dlogvar, dh, dh2;        // scratch
};

}  // namespace lm

// The encoder's half of a VAE training step, shared by the bce and vae-gan objectives (core/model
// only): from dL/dz of the n reparametrised codes to the encoder's parameter gradients, adding
// the KL term's gradient and, when on, the time-contrastive term's.
#pragma once

#include <vector>

#include "core/model/trainer.h"
#include "core/model/vae_impl.h"

namespace lm {

// The buffers of one step that the encoder's backward pass reads and writes.
struct EncoderStepBuffers {
    std::vector<nn::Tensor> enc, enc_grads;  // encoder activations (input first) and scratch
    nn::Tensor mu, logvar, eps;              // the step's forward pass
    nn::Tensor dz;                           // dL/dz; the first n rows are the encoder's codes
    nn::Tensor dmu, dlogvar, dh, dh2;        // scratch
};

// requires: the step's forward pass filled enc, mu, logvar and eps for n images, and dz holds
// the reconstruction term's gradient at z; inv_n scales the KL gradient (1/n). ensures: the
// encoder's and heads' parameter gradients are written; returns the temporal term's loss (0
// when it is off). `who` names the caller in the check on temporal.frames.
double encoder_backward(Vae::Impl& m, EncoderStepBuffers& b, int n, float inv_n,
                        const TemporalBatch& temporal, const char* who);

}  // namespace lm

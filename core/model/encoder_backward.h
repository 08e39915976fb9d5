// The encoder's half of a VAE training step, shared by the bce and vae-gan objectives (core/model
// only): from dL/dz of the n reparametrised codes to the encoder's parameter gradients, adding
// the KL term's gradient and, when on, the time-contrastive term's.
#pragma once

#include "core/model/step_buffers.h"
#include "core/model/trainer.h"

namespace lm {

// requires: the step's forward pass filled enc, mu, logvar and eps for n images, and dz holds
// the reconstruction term's gradient at z; inv_n scales the KL gradient (1/n). ensures: the
// encoder's and heads' parameter gradients are written; returns the temporal term's loss (0
// when it is off). `who` names the caller in the check on temporal.frames.
double encoder_backward(Vae& vae, EncoderStepBuffers& b, int n, float inv_n,
                        const TemporalBatch& temporal, const char* who);

}  // namespace lm

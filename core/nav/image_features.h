// A learned feature space for images, for the similarity of thesis §7.2 (a network's features
// rather than pixels): a decoded path point is matched to the real frame nearest in it. The
// Vae's is its encoder's last convolution, pooled (Vae::features).
#pragma once

#include "core/nav/latent_decoder.h"

namespace lm {

class ImageFeatures {
  public:
    virtual ~ImageFeatures() = default;
    // requires: CHW rows of the model's image size. ensures: one feature row per image.
    virtual MatrixRf features(const MatrixRf& images) const = 0;
};

}  // namespace lm

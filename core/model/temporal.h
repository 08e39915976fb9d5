// The time-contrastive term of `train --temporal W` (docs/design.md "The model"): learned from
// the tour order alone, never from poses. In a batch, the encoder means of two frames within
// `window` tour steps are pulled together, and frames more than `far` steps apart are pushed
// at least `margin` apart (a hinge), as SPTM's retrieval network is trained on tour time:
//   T = W · (mean over near pairs of ‖μa − μb‖² + mean over far pairs of max(0, m − ‖μa − μb‖)²)
// per image. W = 0 is the thesis's loss exactly, and its batches are the thesis's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/nn/rng.h"

namespace lm {

struct TemporalOptions {
    double weight = 0;    // W, nats per image per unit² of latent distance; 0: off
    int window = 3;       // near: at most this many tour steps apart
    int far = 50;         // far: more than this many tour steps apart
    double margin = 1.0;  // far pairs are pushed until their means are this far apart

    bool enabled() const { return weight > 0; }
};

// throws InputError naming the --temporal option that is out of range.
void validate(const TemporalOptions& options);
nlohmann::json to_json(const TemporalOptions& options);
// Reads the fields to_json writes; missing fields keep their defaults (older checkpoints: off).
// throws InputError "<where>: field '<f>': expected ..." for a field of the wrong type.
TemporalOptions temporal_from_json(const nlohmann::json& j, const std::string& where);

// The term for one batch: mu holds n rows of k latent means (row-major), frames their tour
// positions (0-based rows of the data set). Returns the batch's sum of per-image terms, n · T,
// and adds to dmu (n × k) the gradient of the batch mean, T itself.
// requires: options.enabled(), n >= 1, frames and dmu hold n (n × k) values.
double temporal_term(const float* mu, const int* frames, int n, int k,
                     const TemporalOptions& options, float* dmu);

// Batches of an epoch when the term is on: anchors are the first half of `order` (a shuffled
// permutation), each followed by a partner 1..window tour steps before or after it (reflected
// at the tour's ends), so every batch of an even size holds near pairs and the epoch still
// sees order.size() frames (with an odd batch, some pairs straddle two batches).
// requires: options.enabled(), count >= 2.
std::vector<int> temporal_epoch_order(const std::vector<int>& order, int count,
                                      const TemporalOptions& options, nn::Rng& rng);

}  // namespace lm

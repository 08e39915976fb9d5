// Inside of lm::Discriminator, for discriminator.cpp (core/model only): one layer list, image →
// logit, with Dis_l the output of layers[feature_end - 1] (acts[feature_end] of a forward pass).
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/model/discriminator.h"
#include "core/nn/layers.h"

namespace lm {

struct Discriminator::Impl {
    DiscriminatorConfig config;
    std::vector<std::unique_ptr<nn::Layer>> layers;
    std::vector<std::string> names;
    std::size_t feature_end = 0;
    mutable std::mutex mutex;  // guards the evaluation passes (logits, features)

    explicit Impl(const DiscriminatorConfig& c);
    nn::Shape input_shape() const { return {config.channels, config.height, config.width}; }
    // Every parameter in a fixed order with its checkpoint name "<layer>/<param>".
    std::vector<std::pair<std::string, nn::Param*>> named_parameters();
    std::vector<nn::Param*> parameters();
};

}  // namespace lm

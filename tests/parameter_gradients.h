// Finite-difference check of a loss's parameter gradients, shared by the [model] tests: for
// `trials` random entries of each named parameter in [begin, end), central differences of
// `loss` (which must redraw the same dropout masks and noise every call) against the gradient
// left in the parameter by the backward pass that preceded the call.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/nn/layers.h"
#include "core/nn/rng.h"

namespace lm::test {

struct GradientAgreement {
    int checked = 0, agreed = 0;
};

// step: relative finite-difference step (h = step · max(1, |value|)).
inline GradientAgreement check_parameter_gradients(
    const std::vector<std::pair<std::string, nn::Param*>>& named, std::size_t begin,
    std::size_t end, const std::function<double()>& loss, float step, int trials = 3) {
    std::vector<std::vector<float>> grads;
    for (const auto& [name, p] : named)
        grads.emplace_back(p->grad.data.begin(), p->grad.data.end());
    nn::Rng pick(3);
    GradientAgreement out;
    for (std::size_t t = begin; t < end; ++t) {
        nn::Param* p = named[t].second;
        for (int trial = 0; trial < trials; ++trial) {
            const std::size_t i = pick.below(p->value.size());
            const float saved = p->value.data[i];
            const float h = step * std::max(1.f, std::fabs(saved));
            p->value.data[i] = saved + h;
            const double up = loss();
            p->value.data[i] = saved - h;
            const double down = loss();
            p->value.data[i] = saved;
            const double fd = (up - down) / (2.0 * h), g = grads[t][i];
            ++out.checked;
            if (std::fabs(fd - g) <= 0.03 * std::max(std::fabs(fd), std::fabs(g)) + 2e-2)
                ++out.agreed;
            else
                WARN(named[t].first << "[" << i << "]: fd " << fd << " vs backward " << g);
        }
    }
    return out;
}

}  // namespace lm::test

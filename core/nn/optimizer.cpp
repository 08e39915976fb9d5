#include "core/nn/optimizer.h"

#include <omp.h>

#include <cmath>

#include "core/common/error.h"

namespace lm::nn {

namespace {

// A step reads the gradients the last backward wrote; before any backward there are none.
const float* gradient_of(const Param& p) {
    LM_CHECK(p.grad.size() == p.value.size(),
             "optimizer step before a backward with parameter gradients");
    return p.grad.ptr();
}

}  // namespace

void Optimizer::ensure_slots(const std::vector<Param*>& params) {
    if (slots.size() == slot_names.size() && !slots.empty() && slots[0].size() == params.size())
        return;
    slots.assign(slot_names.size(), {});
    for (auto& group : slots) {
        group.resize(params.size());
        for (std::size_t i = 0; i < params.size(); ++i)
            group[i].assign(params[i]->value.size(), 0.f);
    }
}

RmsProp::RmsProp(float lr, float d, float r, float e) : rho(r), epsilon(e) {
    learning_rate = lr;
    decay = d;
    slot_names = {"a"};
}

void RmsProp::step(const std::vector<Param*>& params) {
    ensure_slots(params);
    const float lr = learning_rate / (1.f + decay * float(iterations));
    for (std::size_t i = 0; i < params.size(); ++i) {
        float* p = params[i]->value.ptr();
        const float* g = gradient_of(*params[i]);
        float* a = slots[0][i].data();
        const std::int64_t n = std::int64_t(params[i]->value.size());
        const float r = rho, eps = epsilon;
#pragma omp parallel for schedule(static) if (n > 65536)
        for (std::int64_t k = 0; k < n; ++k) {
            a[k] = r * a[k] + (1.f - r) * g[k] * g[k];
            p[k] -= lr * g[k] / (std::sqrt(a[k]) + eps);
        }
    }
    ++iterations;
}

Adam::Adam(float lr, float d, float b1, float b2, float e) : beta1(b1), beta2(b2), epsilon(e) {
    learning_rate = lr;
    decay = d;
    slot_names = {"m", "v"};
}

void Adam::step(const std::vector<Param*>& params) {
    ensure_slots(params);
    const double t = double(iterations + 1);
    const float lr0 = learning_rate / (1.f + decay * float(iterations));
    const float lr = float(lr0 * std::sqrt(1.0 - std::pow(double(beta2), t)) /
                           (1.0 - std::pow(double(beta1), t)));
    for (std::size_t i = 0; i < params.size(); ++i) {
        float* p = params[i]->value.ptr();
        const float* g = gradient_of(*params[i]);
        float* m = slots[0][i].data();
        float* v = slots[1][i].data();
        const std::int64_t n = std::int64_t(params[i]->value.size());
        const float b1 = beta1, b2 = beta2, eps = epsilon;
#pragma omp parallel for schedule(static) if (n > 65536)
        for (std::int64_t k = 0; k < n; ++k) {
            m[k] = b1 * m[k] + (1.f - b1) * g[k];
            v[k] = b2 * v[k] + (1.f - b2) * g[k] * g[k];
            p[k] -= lr * m[k] / (std::sqrt(v[k]) + eps);
        }
    }
    ++iterations;
}

std::unique_ptr<Optimizer> make_optimizer(const std::string& name, float lr, float decay,
                                          const std::string& where) {
    if (name == "rmsprop") return std::make_unique<RmsProp>(lr, decay);
    if (name == "adam") return std::make_unique<Adam>(lr, decay);
    throw_input_error(where, "expected \"rmsprop\" or \"adam\", got \"" + name + "\"");
}

}  // namespace lm::nn

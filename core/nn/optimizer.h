// Optimisers over a fixed list of parameters (Keras semantics):
//  RMSprop: a ← ρa + (1−ρ)g²; p ← p − lr_t g / (√a + ε), ρ 0.9, ε 1e-7,
//           lr_t = lr / (1 + decay·iterations) (Keras-style decay; 0 = none).
//  Adam:    m, v with β1 0.9, β2 0.999, ε 1e-7, bias-corrected step.
// The state (iterations + per-parameter slots) is exposed for checkpoints.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/nn/layers.h"

namespace lm::nn {

class Optimizer {
  public:
    virtual ~Optimizer() = default;
    virtual std::string name() const = 0;
    // requires: the same parameter list on every call.
    virtual void step(const std::vector<Param*>& params) = 0;

    float learning_rate = 0.001f;
    float decay = 0.f;
    std::int64_t iterations = 0;
    // Named slot tensors, one group per parameter (for checkpoints).
    std::vector<std::string> slot_names;                 // e.g. {"a"} or {"m", "v"}
    std::vector<std::vector<std::vector<float>>> slots;  // [slot][param] values

  protected:
    void ensure_slots(const std::vector<Param*>& params);
};

class RmsProp : public Optimizer {
  public:
    explicit RmsProp(float lr, float decay = 0.f, float rho = 0.9f, float epsilon = 1e-7f);
    std::string name() const override { return "rmsprop"; }
    void step(const std::vector<Param*>& params) override;
    float rho, epsilon;
};

class Adam : public Optimizer {
  public:
    explicit Adam(float lr, float decay = 0.f, float beta1 = 0.9f, float beta2 = 0.999f,
                  float epsilon = 1e-7f);
    std::string name() const override { return "adam"; }
    void step(const std::vector<Param*>& params) override;
    float beta1, beta2, epsilon;
};

// "rmsprop" or "adam"; anything else → InputError naming `where`.
std::unique_ptr<Optimizer> make_optimizer(const std::string& name, float lr, float decay,
                                          const std::string& where);

}  // namespace lm::nn

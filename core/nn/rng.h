// A small deterministic random generator (xoshiro256**, seeded by splitmix64) whose whole
// state is four integers, so checkpoints can save it and resumed training draws the same
// numbers. Same seed → same sequence on every platform (no std:: distributions).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace lm::nn {

class Rng {
  public:
    explicit Rng(std::uint64_t seed = 1) { reseed(seed); }
    void reseed(std::uint64_t seed) {
        for (auto& word : state_) {
            seed += 0x9e3779b97f4a7c15ULL;
            std::uint64_t z = seed;
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
            word = z ^ (z >> 31);
        }
        has_spare_ = false;
    }
    std::uint64_t next() {
        const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
        const std::uint64_t t = state_[1] << 17;
        state_[2] ^= state_[0];
        state_[3] ^= state_[1];
        state_[1] ^= state_[2];
        state_[0] ^= state_[3];
        state_[2] ^= t;
        state_[3] = rotl(state_[3], 45);
        return result;
    }
    // Uniform in [0,1).
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
    // Uniform integer in [0, bound).
    std::uint64_t below(std::uint64_t bound) { return next() % bound; }
    // Standard normal (Box–Muller; the spare value is part of the state).
    double normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        double u = 0;
        while (u <= 0) u = uniform();
        const double v = uniform();
        const double r = std::sqrt(-2.0 * std::log(u));
        spare_ = r * std::sin(2.0 * std::numbers::pi * v);
        has_spare_ = true;
        return r * std::cos(2.0 * std::numbers::pi * v);
    }

    struct State {
        std::array<std::uint64_t, 4> words;
        bool has_spare;
        double spare;
    };
    State state() const { return {state_, has_spare_, spare_}; }
    void set_state(const State& s) {
        state_ = s.words;
        has_spare_ = s.has_spare;
        spare_ = s.spare;
    }

  private:
    static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    std::array<std::uint64_t, 4> state_{};
    bool has_spare_ = false;
    double spare_ = 0;
};

}  // namespace lm::nn

// Synthetic inputs for the figure benchmarks and tests: a closed-form decoder with exact
// derivatives (sigmoid of a fixed smooth linear map) and a small synthetic run — a square
// tour through four rooms with poses, a floor plan, plans and a benchmark.
#pragma once

#include <cstdint>
#include <memory>

#include "render/figures/run_figures.h"

namespace lm {

// g(z) = sigmoid(W z + b), W and b smooth colour patterns fixed by the seed.
class SigmoidDecoder : public LatentDecoder {
  public:
    SigmoidDecoder(int latent_dim, const TileShape& shape, std::uint64_t seed);
    int latent_dim() const override { return latent_; }
    int output_dim() const override { return shape_.size(); }
    MatrixRf decode(const MatrixRf& z) const override;
    MatrixRf vjp(const MatrixRf& z, const MatrixRf& u) const override;
    MatrixRf jvp(const MatrixRf& z, const MatrixRf& v) const override;

  private:
    int latent_;
    TileShape shape_;
    MatrixRf w_;  // output x latent
    Eigen::Matrix<float, 1, Eigen::Dynamic> b_;
};

// Owns everything a RunFigureInputs points at.
struct SyntheticRun {
    std::unique_ptr<SigmoidDecoder> decoder;
    MatrixRf frames;
    RunFigureInputs inputs;
};
// frames: tour length; points: plan length. requires: frames >= 40, latent >= 2.
std::unique_ptr<SyntheticRun> make_synthetic_run(int frames, int latent, int points,
                                                 const TileShape& shape, std::uint64_t seed);

}  // namespace lm

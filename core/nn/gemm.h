// Float32 matrix product on oneDNN's threaded SGEMM, for code outside core/nn (oneDNN stays
// behind core/nn's headers, docs/design.md "Layers").
#pragma once

#include <cstdint>

namespace lm::nn {

// c = a · bᵀ, all row-major: a is m x k, b is n x k, c is m x n. Uses the OpenMP threads;
// the same inputs at equally aligned addresses (Eigen's matrices: 64 bytes here) and the same
// thread count give the same c.
// requires: m, n, k >= 0; the buffers hold their matrices.
void multiply_transposed(const float* a, const float* b, float* c, std::int64_t m, std::int64_t n,
                         std::int64_t k);

}  // namespace lm::nn

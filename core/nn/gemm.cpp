#include "core/nn/gemm.h"

#include <dnnl.h>

#include "core/common/error.h"

namespace lm::nn {

void multiply_transposed(const float* a, const float* b, float* c, std::int64_t m, std::int64_t n,
                         std::int64_t k) {
    LM_CHECK(m >= 0 && n >= 0 && k >= 0, "multiply_transposed: negative size");
    if (m == 0 || n == 0) return;
    const dnnl_status_t status = dnnl_sgemm('N', 'T', m, n, k, 1.0f, a, k, b, k, 0.0f, c, n);
    LM_CHECK(status == dnnl_success, "multiply_transposed: oneDNN sgemm failed");
}

}  // namespace lm::nn

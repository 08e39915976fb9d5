#include "core/nav/curve.h"

#include <algorithm>
#include <limits>

#include "core/common/error.h"
#include "core/nn/gemm.h"

namespace lm {

MatrixRf straight_path(const RowVectorRf& from, const RowVectorRf& to, int points) {
    LM_CHECK(points >= 2, "a path needs at least two points");
    LM_CHECK(from.size() == to.size(), "path ends differ in dimension");
    MatrixRf path(points, from.size());
    for (int i = 0; i < points; ++i) {
        const float t = static_cast<float>(i) / static_cast<float>(points - 1);
        path.row(i) = (1.0f - t) * from + t * to;
    }
    path.row(0) = from;
    path.row(points - 1) = to;
    return path;
}

double polyline_length(const MatrixRf& rows) {
    double total = 0;
    for (Eigen::Index i = 0; i + 1 < rows.rows(); ++i)
        total += (rows.row(i + 1) - rows.row(i)).norm();
    return total;
}

double polyline_energy(const MatrixRf& rows) {
    double total = 0;
    for (Eigen::Index i = 0; i + 1 < rows.rows(); ++i)
        total += (rows.row(i + 1) - rows.row(i)).squaredNorm();
    return total;
}

double decoded_length(const LatentDecoder& decoder, const MatrixRf& path) {
    return polyline_length(decoder.decode(path));
}

MatrixRf squared_distances(const MatrixRf& a, const MatrixRf& b, const Eigen::VectorXf& b_norms) {
    LM_CHECK(a.cols() == b.cols() && b_norms.size() == b.rows(),
             "squared_distances: shape mismatch");
    MatrixRf d = -2.0f * (a * b.transpose());
    const Eigen::VectorXf a_norms = a.rowwise().squaredNorm();
    d.colwise() += a_norms;
    d.rowwise() += b_norms.transpose();
    return d.cwiseMax(0.0f);
}

std::vector<int> nearest_rows(const MatrixRf& a, const MatrixRf& b,
                              const Eigen::VectorXf& b_norms) {
    LM_CHECK(a.cols() == b.cols() && b_norms.size() == b.rows(), "nearest_rows: shape mismatch");
    const Eigen::Index n = a.rows(), m = b.rows(), d = a.cols();
    std::vector<int> out(n, 0);
    if (n == 0 || m == 0) return out;
    // scores^T = b a^T (m x n) in one oneDNN GEMM, which threads itself. This orientation
    // streams the large b once in its own row layout and packs only the small a, which beats
    // Eigen's a b^T on two threads (`latentmap bench plan`, matching).
    MatrixRf scores(m, n);
    nn::multiply_transposed(b.data(), a.data(), scores.data(), m, n, d);
    // |a - b|^2 without |a|^2, which is the same for every candidate b; strict < keeps the
    // lowest row of b on ties.
    std::vector<float> best(static_cast<size_t>(n), std::numeric_limits<float>::infinity());
    for (Eigen::Index j = 0; j < m; ++j)
        for (Eigen::Index r = 0; r < n; ++r) {
            const float value = b_norms[j] - 2.0f * scores(j, r);
            if (value < best[r]) {
                best[r] = value;
                out[r] = static_cast<int>(j);
            }
        }
    return out;
}

}  // namespace lm

#include "core/nav/curve.h"

#include <algorithm>
#include <limits>

#include <omp.h>

#include "core/common/error.h"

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
    for (Eigen::Index i = 0; i + 1 < rows.rows(); ++i) total += (rows.row(i + 1) - rows.row(i)).norm();
    return total;
}

double polyline_energy(const MatrixRf& rows) {
    double total = 0;
    for (Eigen::Index i = 0; i + 1 < rows.rows(); ++i) total += (rows.row(i + 1) - rows.row(i)).squaredNorm();
    return total;
}

double decoded_length(const LatentDecoder& decoder, const MatrixRf& path) {
    return polyline_length(decoder.decode(path));
}

MatrixRf squared_distances(const MatrixRf& a, const MatrixRf& b, const Eigen::VectorXf& b_norms) {
    LM_CHECK(a.cols() == b.cols() && b_norms.size() == b.rows(), "squared_distances: shape mismatch");
    MatrixRf d = -2.0f * (a * b.transpose());
    const Eigen::VectorXf a_norms = a.rowwise().squaredNorm();
    d.colwise() += a_norms;
    d.rowwise() += b_norms.transpose();
    return d.cwiseMax(0.0f);
}

std::vector<int> nearest_rows(const MatrixRf& a, const MatrixRf& b, const Eigen::VectorXf& b_norms) {
    LM_CHECK(a.cols() == b.cols() && b_norms.size() == b.rows(), "nearest_rows: shape mismatch");
    const Eigen::Index n = a.rows(), m = b.rows();
    std::vector<int> out(n, 0);
    if (n == 0 || m == 0) return out;
    // Each thread takes a contiguous block of b's rows (so Eigen's own GEMM stays single-threaded
    // inside it); the blocks' minima are merged in block order, keeping the lowest row on ties.
    const int blocks = static_cast<int>(std::min<Eigen::Index>(std::max(2, omp_get_max_threads()), m));
    const Eigen::Index step = (m + blocks - 1) / blocks;
    std::vector<float> best_value(static_cast<size_t>(blocks) * n, std::numeric_limits<float>::infinity());
    std::vector<int> best_row(static_cast<size_t>(blocks) * n, 0);
#pragma omp parallel for num_threads(blocks) schedule(static, 1)
    for (int k = 0; k < blocks; ++k) {
        const Eigen::Index start = k * step, rows = std::min(step, m - start);
        if (rows <= 0) continue;
        MatrixRf scores(n, rows);
        scores.noalias() = a * b.middleRows(start, rows).transpose();
        scores = (-2.0f * scores).rowwise() + b_norms.segment(start, rows).transpose();
        for (Eigen::Index r = 0; r < n; ++r) {
            Eigen::Index col = 0;
            best_value[k * n + r] = scores.row(r).minCoeff(&col);  // first minimum within the block
            best_row[k * n + r] = static_cast<int>(start + col);
        }
    }
    for (Eigen::Index r = 0; r < n; ++r) {
        float value = std::numeric_limits<float>::infinity();
        for (int k = 0; k < blocks; ++k)
            if (best_value[k * n + r] < value) {
                value = best_value[k * n + r];
                out[r] = best_row[k * n + r];
            }
    }
    return out;
}

}  // namespace lm

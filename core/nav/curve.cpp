#include "core/nav/curve.h"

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

}  // namespace lm

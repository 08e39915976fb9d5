// Discrete latent curves: N points, one per row of a MatrixRf, ends fixed.
// Lengths and energies are measured in decoded (image) space: L = Σ‖g(z_{n+1})−g(z_n)‖,
// E = Σ‖g(z_{n+1})−g(z_n)‖². Helpers here allocate nothing global and are thread-compatible.
#pragma once

#include <vector>

#include "core/nav/latent_decoder.h"

namespace lm {

using RowVectorRf = Eigen::Matrix<float, 1, Eigen::Dynamic>;

// requires: points >= 2, from/to of equal size. ensures: points x dim, rows evenly spaced on the
// line.
MatrixRf straight_path(const RowVectorRf& from, const RowVectorRf& to, int points);

// Sum of ‖row(n+1) − row(n)‖ (or squared) of an already decoded (or any) sequence of rows.
double polyline_length(const MatrixRf& rows);
double polyline_energy(const MatrixRf& rows);

// Decodes the path in batches and returns its decoded length / energy.
double decoded_length(const LatentDecoder& decoder, const MatrixRf& path);

// Squared Euclidean distances between every row of a and every row of b, as one matrix
// product (‖a‖² − 2a·b + ‖b‖², clamped at 0). b_norms may be precomputed
// (b.rowwise().squaredNorm()).
MatrixRf squared_distances(const MatrixRf& a, const MatrixRf& b, const Eigen::VectorXf& b_norms);

// For every row of a, the row of b nearest in squared Euclidean distance (lowest row on ties):
// argmin_j ‖b_j‖² − 2 a·b_j (‖a‖² does not change the argmin). One float GEMM (oneDNN's,
// on the OpenMP threads); b_norms as for squared_distances.
std::vector<int> nearest_rows(const MatrixRf& a, const MatrixRf& b, const Eigen::VectorXf& b_norms);

}  // namespace lm

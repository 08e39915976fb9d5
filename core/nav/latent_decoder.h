// The one thing planners know about a model: a differentiable map g from latent points to
// flattened images. The VAE's decoder implements it; tests implement it with closed-form
// decoders (linear, sphere) whose geodesics are known.
//
// Conventions: a batch of latent points is a row-major matrix, one point per row
// (rows = batch, cols = latent_dim). Outputs are rows of output_dim floats, in the same
// flattened order as the data set's frames (CHW for images).
#pragma once

#include <Eigen/Core>

namespace lm {

using MatrixRf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class LatentDecoder {
public:
    virtual ~LatentDecoder() = default;
    virtual int latent_dim() const = 0;
    virtual int output_dim() const = 0;

    // requires: z.cols() == latent_dim(). ensures: result is z.rows() x output_dim().
    virtual MatrixRf decode(const MatrixRf& z) const = 0;

    // Vector–Jacobian product, row by row: result.row(i) = J(z_i)^T u_i.
    // requires: u is z.rows() x output_dim(). ensures: result is z.rows() x latent_dim().
    virtual MatrixRf vjp(const MatrixRf& z, const MatrixRf& u) const = 0;

    // Jacobian–vector product, row by row: result.row(i) = J(z_i) v_i.
    // requires: v is z.rows() x latent_dim(). ensures: result is z.rows() x output_dim().
    virtual MatrixRf jvp(const MatrixRf& z, const MatrixRf& v) const = 0;
};

}  // namespace lm

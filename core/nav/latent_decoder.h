// The one thing planners know about a model: a differentiable map g from latent points to
// flattened images. The VAE's decoder implements it; tests implement it with closed-form
// decoders (linear, sphere) whose geodesics are known.
//
// Conventions: a batch of latent points is a row-major matrix, one point per row
// (rows = batch, cols = latent_dim). Outputs are rows of output_dim floats, in the same
// flattened order as the data set's frames (CHW for images).
#pragma once

#include <memory>
#include <vector>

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

    // Optional reuse of forward passes. A VJP at a point the caller has just decoded repeats
    // that decode's forward pass; a decoder may instead keep what the backward pass needs in a
    // caller-owned cache of numbered slots. The defaults keep nothing and recompute; either
    // way the results are vjp's (up to the rounding of batched kernels).
    class ForwardCache {
      public:
        virtual ~ForwardCache() = default;
    };
    // Every row of a decode() call of at most this many rows can be kept; 0 when the decoder
    // keeps nothing.
    virtual int max_kept_rows() const { return 0; }
    // ensures: null when this decoder keeps nothing; else a cache of `slots` empty slots.
    virtual std::unique_ptr<ForwardCache> make_forward_cache(int slots) const {
        (void)slots;
        return nullptr;
    }
    // Keeps the forward state of row `row` of the latest decode (or decode_cached) call in
    // `slot`, replacing what the slot held. ensures: false, and the slot emptied, when that
    // state is gone (another call came in between, or the decoder keeps only part of a large
    // batch).
    virtual bool keep_decoded(ForwardCache& cache, int row, int slot) const {
        (void)cache, (void)row, (void)slot;
        return false;
    }
    // = decode(z), up to rounding. A decoder may keep in the cache what makes decodes of nearby
    // points cheaper (the Vae: its dense head's affine pieces); the last bits may then depend on
    // the calls before, the same calls giving the same numbers. requires: cache is null or from
    // this decoder.
    virtual MatrixRf decode_cached(ForwardCache* cache, const MatrixRf& z) const {
        (void)cache;
        return decode(z);
    }
    // = vjp(z, u). requires: cache is null or from this decoder; slots.size() == z.rows(), each
    // a slot of the cache or -1. When every row's slot holds exactly z.row(i), with the weights
    // it was kept under, the forward pass is skipped.
    virtual MatrixRf vjp_kept(const ForwardCache* cache, const std::vector<int>& slots,
                              const MatrixRf& z, const MatrixRf& u) const {
        (void)cache, (void)slots;
        return vjp(z, u);
    }
};

}  // namespace lm

// Closed-form decoders with exact VJP/JVP for the [nav] tests: a linear map (geodesics are
// straight lines) and the unit sphere embedded in R^D (geodesics are great circles).
#pragma once

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include "core/nav/latent_decoder.h"

namespace lm::test {

class LinearDecoder : public LatentDecoder {
  public:
    LinearDecoder(int latent, int output, unsigned seed) : a_(output, latent), b_(1, output) {
        std::mt19937 random(seed);
        std::normal_distribution<float> normal;
        for (int i = 0; i < a_.size(); ++i) a_.data()[i] = normal(random);
        for (int i = 0; i < b_.size(); ++i) b_.data()[i] = normal(random);
    }
    int latent_dim() const override { return static_cast<int>(a_.cols()); }
    int output_dim() const override { return static_cast<int>(a_.rows()); }
    MatrixRf decode(const MatrixRf& z) const override {
        MatrixRf x = z * a_.transpose();
        x.rowwise() += b_.row(0);
        return x;
    }
    MatrixRf vjp(const MatrixRf&, const MatrixRf& u) const override { return u * a_; }
    MatrixRf jvp(const MatrixRf&, const MatrixRf& v) const override { return v * a_.transpose(); }
    const MatrixRf& matrix() const { return a_; }

  private:
    MatrixRf a_, b_;
};

// z = (theta, phi) -> Q p(theta, phi), p on the unit sphere, Q orthonormal columns (D x 3).
class SphereDecoder : public LatentDecoder {
  public:
    explicit SphereDecoder(int output = 6, unsigned seed = 3) : q_(output, 3) {
        std::mt19937 random(seed);
        std::normal_distribution<float> normal;
        Eigen::MatrixXf m(output, 3);
        for (int i = 0; i < m.size(); ++i) m.data()[i] = normal(random);
        Eigen::HouseholderQR<Eigen::MatrixXf> qr(m);
        q_ = (qr.householderQ() * Eigen::MatrixXf::Identity(output, 3));
    }
    int latent_dim() const override { return 2; }
    int output_dim() const override { return static_cast<int>(q_.rows()); }
    static Eigen::Vector3f point(float theta, float phi) {
        return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
    }
    MatrixRf decode(const MatrixRf& z) const override {
        MatrixRf x(z.rows(), output_dim());
        for (int r = 0; r < z.rows(); ++r) x.row(r) = (q_ * point(z(r, 0), z(r, 1))).transpose();
        return x;
    }
    Eigen::Matrix<float, 3, 2> jacobian_sphere(float theta, float phi) const {
        Eigen::Matrix<float, 3, 2> j;
        j << std::cos(theta) * std::cos(phi), -std::sin(theta) * std::sin(phi),
            std::cos(theta) * std::sin(phi), std::sin(theta) * std::cos(phi), -std::sin(theta),
            0.0f;
        return j;
    }
    MatrixRf vjp(const MatrixRf& z, const MatrixRf& u) const override {
        MatrixRf g(z.rows(), 2);
        for (int r = 0; r < z.rows(); ++r) {
            const Eigen::VectorXf ur = u.row(r).transpose();
            g.row(r) =
                (jacobian_sphere(z(r, 0), z(r, 1)).transpose() * (q_.transpose() * ur)).transpose();
        }
        return g;
    }
    MatrixRf jvp(const MatrixRf& z, const MatrixRf& v) const override {
        MatrixRf x(z.rows(), output_dim());
        for (int r = 0; r < z.rows(); ++r)
            x.row(r) =
                (q_ * (jacobian_sphere(z(r, 0), z(r, 1)) * v.row(r).transpose())).transpose();
        return x;
    }
    // Back from an embedded output row to the sphere point in R^3.
    Eigen::Vector3f unembed(const MatrixRf& x, int row) const {
        return q_.transpose() * x.row(row).transpose();
    }

  private:
    Eigen::MatrixXf q_;
};

}  // namespace lm::test

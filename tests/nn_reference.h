// Plain direct-loop layers, the reference the oneDNN fast path is checked against.
// Same layouts as core/nn: NCHW activations, Conv2D weights {out,in,k,k}, ConvTranspose2D
// weights {in,out,k,k}, Dense weights {units,inputs}.
#pragma once

#include <vector>

namespace lm::test {

struct ConvGeometry {
    int n, in_c, in_h, in_w, out_c, out_h, out_w, k, stride, pad_top, pad_left;
};

inline std::vector<float> conv2d_ref(const ConvGeometry& g, const std::vector<float>& x,
                                     const std::vector<float>& w, const std::vector<float>& b) {
    std::vector<float> y(std::size_t(g.n) * g.out_c * g.out_h * g.out_w);
    for (int i = 0; i < g.n; ++i)
        for (int o = 0; o < g.out_c; ++o)
            for (int r = 0; r < g.out_h; ++r)
                for (int c = 0; c < g.out_w; ++c) {
                    double sum = b[std::size_t(o)];
                    for (int ic = 0; ic < g.in_c; ++ic)
                        for (int a = 0; a < g.k; ++a)
                            for (int bb = 0; bb < g.k; ++bb) {
                                const int yy = r * g.stride - g.pad_top + a,
                                          xx = c * g.stride - g.pad_left + bb;
                                if (yy < 0 || yy >= g.in_h || xx < 0 || xx >= g.in_w) continue;
                                sum +=
                                    double(
                                        x[((std::size_t(i) * g.in_c + ic) * g.in_h + yy) * g.in_w +
                                          xx]) *
                                    w[((std::size_t(o) * g.in_c + ic) * g.k + a) * g.k + bb];
                            }
                    y[((std::size_t(i) * g.out_c + o) * g.out_h + r) * g.out_w + c] = float(sum);
                }
    return y;
}

// Transposed convolution: every input value spreads its kernel over the output.
inline std::vector<float> conv_transpose_ref(const ConvGeometry& g, const std::vector<float>& x,
                                             const std::vector<float>& w,
                                             const std::vector<float>& b) {
    std::vector<double> y(std::size_t(g.n) * g.out_c * g.out_h * g.out_w, 0.0);
    for (int i = 0; i < g.n; ++i)
        for (int o = 0; o < g.out_c; ++o)
            for (int p = 0; p < g.out_h * g.out_w; ++p)
                y[(std::size_t(i) * g.out_c + o) * g.out_h * g.out_w + p] = b[std::size_t(o)];
    for (int i = 0; i < g.n; ++i)
        for (int ic = 0; ic < g.in_c; ++ic)
            for (int r = 0; r < g.in_h; ++r)
                for (int c = 0; c < g.in_w; ++c) {
                    const double v = x[((std::size_t(i) * g.in_c + ic) * g.in_h + r) * g.in_w + c];
                    for (int o = 0; o < g.out_c; ++o)
                        for (int a = 0; a < g.k; ++a)
                            for (int bb = 0; bb < g.k; ++bb) {
                                const int yy = r * g.stride - g.pad_top + a,
                                          xx = c * g.stride - g.pad_left + bb;
                                if (yy < 0 || yy >= g.out_h || xx < 0 || xx >= g.out_w) continue;
                                y[((std::size_t(i) * g.out_c + o) * g.out_h + yy) * g.out_w + xx] +=
                                    v * w[((std::size_t(ic) * g.out_c + o) * g.k + a) * g.k + bb];
                            }
                }
    return std::vector<float>(y.begin(), y.end());
}

inline std::vector<float> dense_ref(int n, int in, int out, const std::vector<float>& x,
                                    const std::vector<float>& w, const std::vector<float>& b) {
    std::vector<float> y(std::size_t(n) * out);
    for (int i = 0; i < n; ++i)
        for (int o = 0; o < out; ++o) {
            double sum = b[std::size_t(o)];
            for (int j = 0; j < in; ++j)
                sum += double(w[std::size_t(o) * in + j]) * x[std::size_t(i) * in + j];
            y[std::size_t(i) * out + o] = float(sum);
        }
    return y;
}

inline std::vector<float> relu_ref(const std::vector<float>& x) {
    std::vector<float> y(x);
    for (float& v : y) v = v > 0 ? v : 0;
    return y;
}

inline std::vector<float> sigmoid_ref(const std::vector<float>& x) {
    std::vector<float> y(x);
    for (float& v : y) v = float(1.0 / (1.0 + std::exp(-double(v))));
    return y;
}

}  // namespace lm::test

#include "core/nav/localise.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/error.h"

namespace lm {

namespace {

// Mean squared difference of thumbnails a and b, b moved by (dx, dy), over their overlap.
float shifted_difference(const float* a, const float* b, int tw, int th, int channels, int dx,
                         int dy) {
    const int x0 = std::max(0, -dx), x1 = std::min(tw, tw - dx);
    const int y0 = std::max(0, -dy), y1 = std::min(th, th - dy);
    float sum = 0;
    for (int c = 0; c < channels; ++c)
        for (int y = y0; y < y1; ++y) {
            const float* ra = a + (c * th + y + dy) * tw + dx;
            const float* rb = b + (c * th + y) * tw;
            for (int x = x0; x < x1; ++x) sum += (ra[x] - rb[x]) * (ra[x] - rb[x]);
        }
    return sum / float(channels * (x1 - x0) * (y1 - y0));
}

// Every view's least shifted difference to every frame (views × frames), thumbnails or
// histogram grids of tw × th cells with `channels` values each. Each view on its own: the
// result does not depend on the thread count.
MatrixRf shifted_differences(const MatrixRf& frames, const MatrixRf& views, int tw, int th,
                             int channels, int shift_x, int shift_y) {
    MatrixRf out(views.rows(), frames.rows());
#pragma omp parallel for schedule(dynamic)
    for (Eigen::Index v = 0; v < views.rows(); ++v)
        for (Eigen::Index f = 0; f < frames.rows(); ++f) {
            float best = std::numeric_limits<float>::infinity();
            for (int dy = -shift_y; dy <= shift_y; ++dy)
                for (int dx = -shift_x; dx <= shift_x; ++dx)
                    best =
                        std::min(best, shifted_difference(frames.row(f).data(), views.row(v).data(),
                                                          tw, th, channels, dx, dy));
            out(v, f) = best;
        }
    return out;
}

// Each row divided by its median (the upper one for an even count), so differences of
// different scales add as equals; a floor keeps a row of identical images finite.
MatrixRf divided_by_row_median(MatrixRf d) {
    std::vector<float> row;
    for (Eigen::Index r = 0; r < d.rows(); ++r) {
        row.assign(d.row(r).data(), d.row(r).data() + d.cols());
        std::nth_element(row.begin(), row.begin() + row.size() / 2, row.end());
        d.row(r) /= std::max(row[row.size() / 2], 1e-12f);
    }
    return d;
}

// Angle of a gradient as an unsigned orientation in [0, pi).
float orientation(float gx, float gy) {
    float a = std::atan2(gy, gx);
    if (a < 0) a += float(M_PI);
    if (a >= float(M_PI)) a -= float(M_PI);
    return a;
}

}  // namespace

Localiser parse_localiser(const std::string& name) {
    for (Localiser l : all_localisers())
        if (localiser_name(l) == name) return l;
    throw_input_error("--localise",
                      "unknown localiser '" + name + "', expected latent, euclidean or appearance");
}

std::string localiser_name(Localiser localiser) {
    switch (localiser) {
        case Localiser::latent:
            return "latent";
        case Localiser::euclidean:
            return "euclidean";
        case Localiser::appearance:
            return "appearance";
    }
    return "?";
}

std::vector<Localiser> all_localisers() {
    return {Localiser::latent, Localiser::euclidean, Localiser::appearance};
}

MatrixRf block_means(const MatrixRf& images, int width, int height, int channels, int block) {
    LM_CHECK(block >= 1 && block <= width && block <= height &&
                 images.cols() == Eigen::Index(width) * height * channels,
             "block_means: bad arguments");
    const int tw = width / block, th = height / block;
    MatrixRf out = MatrixRf::Zero(images.rows(), Eigen::Index(channels) * tw * th);
    const float scale = 1.0f / float(block * block);
    for (Eigen::Index r = 0; r < images.rows(); ++r)
        for (int c = 0; c < channels; ++c)
            for (int y = 0; y < th * block; ++y)
                for (int x = 0; x < tw * block; ++x)
                    out(r, (c * th + y / block) * tw + x / block) +=
                        scale * images(r, (Eigen::Index(c) * height + y) * width + x);
    return out;
}

MatrixRf gradient_histograms(const MatrixRf& images, int width, int height, int channels, int cell,
                             int bins) {
    LM_CHECK(cell >= 1 && cell <= width && cell <= height && bins >= 1 &&
                 images.cols() == Eigen::Index(width) * height * channels,
             "gradient_histograms: bad arguments");
    const int cw = width / cell, ch = height / cell;
    MatrixRf out = MatrixRf::Zero(images.rows(), Eigen::Index(bins) * cw * ch);
    std::vector<float> grey(std::size_t(width) * height);
    for (Eigen::Index r = 0; r < images.rows(); ++r) {
        for (int i = 0; i < width * height; ++i) {
            float sum = 0;
            for (int c = 0; c < channels; ++c)
                sum += images(r, Eigen::Index(c) * width * height + i);
            grey[i] = sum / float(channels);
        }
        for (int y = 1; y + 1 < height; ++y)
            for (int x = 1; x + 1 < width; ++x) {
                if (x / cell >= cw || y / cell >= ch) continue;
                const float gx = grey[y * width + x + 1] - grey[y * width + x - 1];
                const float gy = grey[(y + 1) * width + x] - grey[(y - 1) * width + x];
                const int bin = std::min(bins - 1, int(orientation(gx, gy) / float(M_PI) * bins));
                out(r, (Eigen::Index(bin) * ch + y / cell) * cw + x / cell) +=
                    std::sqrt(gx * gx + gy * gy);
            }
        for (int cell_index = 0; cell_index < cw * ch; ++cell_index) {
            float squares = 0;
            for (int b = 0; b < bins; ++b)
                squares += out(r, Eigen::Index(b) * cw * ch + cell_index) *
                           out(r, Eigen::Index(b) * cw * ch + cell_index);
            if (squares == 0) continue;
            for (int b = 0; b < bins; ++b)
                out(r, Eigen::Index(b) * cw * ch + cell_index) /= std::sqrt(squares);
        }
    }
    return out;
}

ShiftMatchOptions shift_match_options(int width, int height) {
    LM_CHECK(width > 0 && height > 0, "shift_match_options: empty images");
    ShiftMatchOptions o;
    for (int b = 2; width / b >= 15 && height / b >= 15; ++b)
        if (width % b == 0 && height % b == 0) o.block = b;
    o.shift_x = width / o.block / 3;
    o.shift_y = height / o.block / 7;
    o.cell = std::min(std::max(2, width / 12), std::min(width, height));
    o.cell_shift_x = width / o.cell / 3;
    o.cell_shift_y = height / o.cell / 7;
    return o;
}

std::vector<int> nearest_shifted(const MatrixRf& frames, const MatrixRf& views, int width,
                                 int height, int channels, const ShiftMatchOptions& o) {
    LM_CHECK(o.block >= 1 && width % o.block == 0 && height % o.block == 0 &&
                 2 * o.shift_x < width / o.block && 2 * o.shift_y < height / o.block &&
                 o.shift_x >= 0 && o.shift_y >= 0 &&
                 frames.cols() == Eigen::Index(width) * height * channels &&
                 views.cols() == frames.cols() && frames.rows() > 0,
             "nearest_shifted: bad arguments");
    MatrixRf d =
        shifted_differences(block_means(frames, width, height, channels, o.block),
                            block_means(views, width, height, channels, o.block), width / o.block,
                            height / o.block, channels, o.shift_x, o.shift_y);
    if (o.cell > 0) {
        const int cw = width / o.cell, ch = height / o.cell;
        LM_CHECK(o.cell_shift_x >= 0 && o.cell_shift_y >= 0 && 2 * o.cell_shift_x < cw &&
                     2 * o.cell_shift_y < ch,
                 "nearest_shifted: histogram shifts too large");
        const MatrixRf e = shifted_differences(
            gradient_histograms(frames, width, height, channels, o.cell, o.bins),
            gradient_histograms(views, width, height, channels, o.cell, o.bins), cw, ch, o.bins,
            o.cell_shift_x, o.cell_shift_y);
        d = divided_by_row_median(std::move(d)) + divided_by_row_median(e);
    }
    std::vector<int> out(views.rows());
    for (Eigen::Index v = 0; v < d.rows(); ++v) {
        Eigen::Index best = 0;
        for (Eigen::Index f = 1; f < d.cols(); ++f)
            if (d(v, f) < d(v, best)) best = f;
        out[v] = int(best);
    }
    return out;
}

}  // namespace lm

#include "core/nav/localise.h"

#include <algorithm>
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

ShiftMatchOptions shift_match_options(int width, int height) {
    LM_CHECK(width > 0 && height > 0, "shift_match_options: empty images");
    ShiftMatchOptions o;
    for (int b = 2; width / b >= 15 && height / b >= 15; ++b)
        if (width % b == 0 && height % b == 0) o.block = b;
    o.shift_x = width / o.block / 3;
    o.shift_y = height / o.block / 7;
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
    const int tw = width / o.block, th = height / o.block;
    const MatrixRf a = block_means(frames, width, height, channels, o.block);
    const MatrixRf b = block_means(views, width, height, channels, o.block);
    std::vector<int> out(views.rows());
    // Each view on its own: the result does not depend on the thread count.
#pragma omp parallel for schedule(dynamic)
    for (Eigen::Index v = 0; v < b.rows(); ++v) {
        float best = std::numeric_limits<float>::infinity();
        int best_row = 0;
        for (Eigen::Index f = 0; f < a.rows(); ++f)
            for (int dy = -o.shift_y; dy <= o.shift_y; ++dy)
                for (int dx = -o.shift_x; dx <= o.shift_x; ++dx) {
                    const float d = shifted_difference(a.row(f).data(), b.row(v).data(), tw, th,
                                                       channels, dx, dy);
                    if (d < best) best = d, best_row = int(f);
                }
        out[v] = best_row;
    }
    return out;
}

}  // namespace lm

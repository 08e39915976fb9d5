#include "core/nav/shortcuts.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>

#include "core/common/error.h"
#include "core/nav/curve.h"
#include "core/nav/localise.h"

namespace lm {

namespace {

// Spread below this (in [0,1] intensity) is not scaled up: a plain block's rendering noise
// must not look like texture.
constexpr double k_spread_floor = 0.02;
constexpr int k_chunk = 512;  // rows per distance block: bounds memory at 10 000 frames

// Normalises one block of a grey image in place.
void normalise_block(float* grey, int width, int x0, int y0, int x1, int y1) {
    double sum = 0, squares = 0;
    const int count = (x1 - x0) * (y1 - y0);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) sum += grey[y * width + x];
    const double mean = sum / count;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            squares += (grey[y * width + x] - mean) * (grey[y * width + x] - mean);
    const double spread = std::sqrt(squares / count) + k_spread_floor;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            grey[y * width + x] = float((grey[y * width + x] - mean) / spread);
}

// The pixels of every image inside the rectangle [x0, x1) × [y0, y1), one row per image.
MatrixRf crop(const FeatureImages& f, Eigen::Index first, Eigen::Index count, int x0, int x1,
              int y0, int y1) {
    MatrixRf out(count, Eigen::Index(x1 - x0) * (y1 - y0));
    for (Eigen::Index r = 0; r < count; ++r)
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
                out(r, (y - y0) * (x1 - x0) + x - x0) = f.rows(first + r, y * f.width + x);
    return out;
}

// Rows start..start+rows of the features against every row: the least mean squared
// difference over shifts (dx, dy) within the limits, the first image moved by the shift, each
// mean over the two images' overlap. One product per shift keeps it a matrix multiply.
MatrixRf shifted_distances(const FeatureImages& f, Eigen::Index start, Eigen::Index rows,
                           int shift_x, int shift_y) {
    MatrixRf best = MatrixRf::Constant(rows, f.rows.rows(), std::numeric_limits<float>::infinity());
    for (int dy = -shift_y; dy <= shift_y; ++dy)
        for (int dx = -shift_x; dx <= shift_x; ++dx) {
            const int x0 = std::max(0, -dx), x1 = std::min(f.width, f.width - dx);
            const int y0 = std::max(0, -dy), y1 = std::min(f.height, f.height - dy);
            const MatrixRf a = crop(f, start, rows, x0 + dx, x1 + dx, y0 + dy, y1 + dy);
            const MatrixRf b = crop(f, 0, f.rows.rows(), x0, x1, y0, y1);
            const MatrixRf d = squared_distances(a, b, b.rowwise().squaredNorm());
            best = best.cwiseMin(d / float(a.cols()));
        }
    return best;
}

// For every frame, its `count` nearest frames more than `gap` tour steps away (nearest first),
// among those nearer than the tour's own frames just past the gap: on a stretch that merely
// changes slowly (a long plain corridor), the nearest far frame is the one at the gap's edge,
// at every offset alike, and must not pass for a revisit.
std::vector<std::vector<int>> nearest_far_frames(const FeatureImages& features, int count, int gap,
                                                 int shift_x, int shift_y) {
    const int n = int(features.rows.rows());
    std::vector<std::vector<int>> out(n);
    std::vector<int> order;
    for (int start = 0; start < n; start += k_chunk) {
        const int rows = std::min(k_chunk, n - start);
        const MatrixRf d = shifted_distances(features, start, rows, shift_x, shift_y);
        for (int r = 0; r < rows; ++r) {
            const int self = start + r;
            float edge = std::numeric_limits<float>::infinity();
            for (const int j : {self - gap - 1, self + gap + 1})
                if (j >= 0 && j < n) edge = std::min(edge, d(r, j));
            order.clear();
            for (int j = 0; j < n; ++j)
                if (std::abs(j - self) > gap && d(r, j) < edge) order.push_back(j);
            const int nearest = std::min<int>(count, int(order.size()));
            std::partial_sort(
                order.begin(), order.begin() + nearest, order.end(),
                [&](int a, int b) { return d(r, a) < d(r, b) || (d(r, a) == d(r, b) && a < b); });
            out[self].assign(order.begin(), order.begin() + nearest);
        }
    }
    return out;
}

// Does frame `to` (± slack) appear among the matches of frame `from`?
bool matches(const std::vector<std::vector<int>>& nearest, int from, int to, int slack) {
    for (int f : nearest[from])
        if (std::abs(f - to) <= slack) return true;
    return false;
}

// The window test: offsets q where both i+q and j+q exist, and the share that match both ways.
bool holds_over_window(const std::vector<std::vector<int>>& nearest, int i, int j,
                       const ShortcutOptions& o) {
    const int n = int(nearest.size());
    int valid = 0, agreeing = 0;
    for (int q = -o.window; q <= o.window; ++q) {
        const int a = i + q, b = j + q;
        if (a < 0 || b < 0 || a >= n || b >= n) continue;
        ++valid;
        agreeing += matches(nearest, a, b, o.slack) && matches(nearest, b, a, o.slack);
    }
    // At a tour's end the window is cut; at least w + 1 of its 2w + 1 offsets must remain.
    return valid >= o.window + 1 && agreeing >= o.agreement * valid;
}

}  // namespace

int feature_pool(const ShortcutOptions& options, int width) {
    if (options.pool > 0) return options.pool;
    return std::max(1, width / 20);
}

FeatureImages appearance_features(const MatrixRf& frames, int width, int height, int channels,
                                  int patch, int pool) {
    LM_CHECK(patch >= 2 && width > 0 && height > 0 && channels > 0 && pool >= 1 && pool <= width &&
                 pool <= height && frames.cols() == Eigen::Index(width) * height * channels,
             "appearance_features: bad arguments");
    const int pixels = width * height;
    MatrixRf out(frames.rows(), pixels);
    for (Eigen::Index r = 0; r < frames.rows(); ++r) {
        float* grey = out.row(r).data();
        const float* image = frames.row(r).data();
        for (int p = 0; p < pixels; ++p) {
            float sum = 0;
            for (int c = 0; c < channels; ++c) sum += image[c * pixels + p];
            grey[p] = sum / float(channels);
        }
        for (int y0 = 0; y0 < height; y0 += patch)
            for (int x0 = 0; x0 < width; x0 += patch)
                normalise_block(grey, width, x0, y0, std::min(width, x0 + patch),
                                std::min(height, y0 + patch));
    }
    return {block_means(out, width, height, 1, pool), width / pool, height / pool};
}

std::vector<std::pair<int, int>> verified_shortcuts(const FeatureImages& features,
                                                    const MatrixRf& latents,
                                                    const ShortcutOptions& o) {
    LM_CHECK(o.window >= 0 && o.neighbours >= 1 && o.slack >= 0 && o.agreement >= 0 &&
                 o.agreement <= 1 && o.min_gap >= 1 && o.shift_x >= 0 && o.shift_x < 0.5 &&
                 o.shift_y >= 0 && o.shift_y < 0.5,
             "verified_shortcuts: bad options");
    LM_CHECK(features.width > 0 && features.height > 0 &&
                 features.rows.cols() == Eigen::Index(features.width) * features.height,
             "verified_shortcuts: features are not images");
    LM_CHECK(o.near_latent <= 0 || latents.rows() == features.rows.rows(),
             "verified_shortcuts: one latent per frame");
    const std::vector<std::vector<int>> nearest =
        nearest_far_frames(features, o.neighbours, o.min_gap, int(o.shift_x * features.width),
                           int(o.shift_y * features.height));
    std::vector<std::pair<int, int>> out;
    for (int i = 0; i < int(nearest.size()); ++i)
        for (int j : nearest[i]) {
            if (!holds_over_window(nearest, i, j, o)) continue;
            if (o.near_latent > 0 && (latents.row(i) - latents.row(j)).norm() > o.near_latent)
                continue;
            out.push_back({std::min(i, j), std::max(i, j)});
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

}  // namespace lm

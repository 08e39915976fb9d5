#include "render/figures/kmeans.h"

#include <algorithm>
#include <limits>
#include <random>

#include "core/common/error.h"

namespace lm {

namespace {
double squared_distance(const std::vector<float>& a, const std::vector<float>& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double d = double(a[i]) - b[i];
        s += d * d;
    }
    return s;
}
}  // namespace

KMeansResult kmeans(const std::vector<std::vector<float>>& points, int k, std::uint64_t seed,
                    int iterations) {
    LM_CHECK(!points.empty() && k >= 1, "kmeans needs points and k >= 1");
    const std::size_t n = points.size(), dim = points[0].size();
    for (const auto& p : points) LM_CHECK(p.size() == dim, "kmeans points of one length");
    k = std::min<int>(k, int(n));
    std::mt19937_64 rng(seed);
    KMeansResult r;
    // k-means++: each next centre drawn with probability proportional to squared distance.
    r.centroids.push_back(points[rng() % n]);
    std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
    while (int(r.centroids.size()) < k) {
        double total = 0;
        for (std::size_t i = 0; i < n; ++i) {
            nearest[i] = std::min(nearest[i], squared_distance(points[i], r.centroids.back()));
            total += nearest[i];
        }
        if (total <= 0) break;  // fewer distinct points than k
        const double target = std::uniform_real_distribution<double>(0, total)(rng);
        double running = 0;
        std::size_t pick = n - 1;
        for (std::size_t i = 0; i < n; ++i) {
            running += nearest[i];
            if (running >= target) {
                pick = i;
                break;
            }
        }
        r.centroids.push_back(points[pick]);
    }
    const int clusters = int(r.centroids.size());
    r.labels.assign(n, 0);
    for (int iteration = 0; iteration < iterations; ++iteration) {
        bool changed = iteration == 0;
        r.inertia = 0;
        for (std::size_t i = 0; i < n; ++i) {
            int best = 0;
            double best_d = std::numeric_limits<double>::infinity();
            for (int c = 0; c < clusters; ++c) {
                const double d = squared_distance(points[i], r.centroids[c]);
                if (d < best_d) {
                    best_d = d;
                    best = c;
                }
            }
            if (r.labels[i] != best) changed = true;
            r.labels[i] = best;
            r.inertia += best_d;
        }
        if (!changed) break;
        std::vector<std::vector<double>> sums(clusters, std::vector<double>(dim, 0.0));
        std::vector<int> counts(clusters, 0);
        for (std::size_t i = 0; i < n; ++i) {
            ++counts[r.labels[i]];
            for (std::size_t d = 0; d < dim; ++d) sums[r.labels[i]][d] += points[i][d];
        }
        for (int c = 0; c < clusters; ++c) {
            if (counts[c] == 0) continue;  // an emptied cluster keeps its old centre
            for (std::size_t d = 0; d < dim; ++d) r.centroids[c][d] = float(sums[c][d] / counts[c]);
        }
    }
    return r;
}

std::vector<int> cluster_medoids(const std::vector<std::vector<float>>& points,
                                 const std::vector<int>& labels, int k) {
    std::vector<int> out;
    for (int c = 0; c < k; ++c) {
        std::vector<int> members;
        for (std::size_t i = 0; i < labels.size(); ++i)
            if (labels[i] == c) members.push_back(int(i));
        if (members.empty()) continue;
        int best = members[0];
        double best_sum = std::numeric_limits<double>::infinity();
        for (int i : members) {
            double sum = 0;
            for (int j : members) sum += squared_distance(points[i], points[j]);
            if (sum < best_sum) {
                best_sum = sum;
                best = i;
            }
        }
        out.push_back(best);
    }
    return out;
}

}  // namespace lm

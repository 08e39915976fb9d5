// A small seeded k-means (k-means++ seeding, Lloyd iterations) on plain float vectors, and the
// medoid of each cluster. Used to pick the representative images of a decoded grid
// (thesis Fig 4.2 circled them by hand). Same points + seed → same clusters.
#pragma once

#include <cstdint>
#include <vector>

namespace lm {

struct KMeansResult {
    std::vector<int> labels;  // cluster of each point
    std::vector<std::vector<float>>
        centroids;       // k centroids (fewer when there are fewer distinct points)
    double inertia = 0;  // sum of squared distances to the centroids
};

// requires: points non-empty, all of one length, k >= 1.
KMeansResult kmeans(const std::vector<std::vector<float>>& points, int k, std::uint64_t seed,
                    int iterations = 25);

// Index of the medoid (the member with the least summed squared distance to the others) of
// each non-empty cluster, in cluster order.
std::vector<int> cluster_medoids(const std::vector<std::vector<float>>& points,
                                 const std::vector<int>& labels, int k);

}  // namespace lm

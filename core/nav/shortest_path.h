// Dijkstra over nodes 0..n-1 with the edges supplied by the caller, shared by the planning
// graph (stored adjacency) and the pose-graph ideal route (edges found on the fly).
//   for_each_edge(u, visit): calls visit(v, weight) for every edge u→v, weight >= 0.
// ensures: the returned nodes run from `from` to `to` along a least-weight path, or are
// empty when `to` cannot be reached. Ties go to the first path found.
#pragma once

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace lm {

struct ShortestPath {
    std::vector<int> nodes;  // empty: unreachable
    double length = 0;
};

template <typename ForEachEdge>
ShortestPath dijkstra(int n, int from, int to, ForEachEdge&& for_each_edge) {
    constexpr double k_inf = std::numeric_limits<double>::infinity();
    std::vector<double> dist(n, k_inf);
    std::vector<int> previous(n, -1);
    std::vector<char> done(n, 0);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    dist[from] = 0;
    queue.push({0.0, from});
    while (!queue.empty()) {
        const auto [d, u] = queue.top();
        queue.pop();
        if (done[u]) continue;
        done[u] = 1;
        if (u == to) break;
        for_each_edge(u, [&, d = d, u = u](int v, double w) {
            if (done[v]) return;
            const double candidate = d + w;
            if (candidate < dist[v]) {
                dist[v] = candidate;
                previous[v] = u;
                queue.push({candidate, v});
            }
        });
    }
    ShortestPath path;
    if (dist[to] == k_inf) return path;
    path.length = dist[to];
    for (int v = to; v != -1; v = previous[v]) path.nodes.push_back(v);
    std::reverse(path.nodes.begin(), path.nodes.end());
    return path;
}

}  // namespace lm

// A weighted undirected graph over latent points (the encoded training frames), for the
// graph planners (graph, graph-tour, graph-verified, tour). Edge weight = decoded length of the
// straight latent segment, sampled at `samples` interior points (samples = 0: the chord
// ‖g(a)−g(b)‖), or the JVP approximation ‖J(z_mid)(z_b−z_a)‖. Build cost: n decodes + (#edges ·
// samples) decodes. shortest_path throws InputError when start and goal lie in different
// components.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/nav/latent_decoder.h"
#include "core/nav/shortcuts.h"
#include "core/nav/shortest_path.h"

namespace lm {

struct GraphOptions {
    int k = 10;  // nearest neighbours per node in latent space (edges are symmetrised; 0: none)
    int samples = 1;          // interior sample points per edge for the decoded length
    bool jvp = false;         // weight by ‖J(z_mid) Δz‖ instead of sampled decoded length
    bool tour_edges = false;  // also join consecutive rows (the tour's own order)
    bool verified = false;    // non-tour edges are verified shortcuts (shortcuts.h), not k-NN edges
    ShortcutOptions shortcuts;
};

struct LatentGraph {
    MatrixRf nodes;  // one latent point per row
    std::vector<std::vector<std::pair<int, float>>>
        adjacency;  // (neighbour, weight), both directions
    int node_count() const { return static_cast<int>(nodes.rows()); }
    int edge_count() const;  // undirected
};

struct Edge {
    int a = 0, b = 0;
    float weight = 0;
};

// Builds a graph from explicit edges (tests, and the tour edges). requires: indices in range.
LatentGraph graph_from_edges(MatrixRf nodes, const std::vector<Edge>& edges);

// k-NN graph over latents (rows), weighted through the decoder; with options.verified, the
// verified shortcuts between `features` rows (appearance_features of the frames) instead of
// the k-NN edges. requires: rows >= 2, and k >= 1, or k = 0 with tour_edges (the tour
// alone); features with one row per latent when verified.
LatentGraph build_latent_graph(const LatentDecoder& decoder, const MatrixRf& latents,
                               const GraphOptions& options,
                               const FeatureImages* features = nullptr);

using GraphPath = ShortestPath;  // from ... to (never empty: unreachable goals throw)

// Dijkstra. throws InputError naming both frames (1-based) when `to` is unreachable from `from`.
GraphPath shortest_path(const LatentGraph& graph, int from, int to);

// Connected component id of every node.
std::vector<int> connected_components(const LatentGraph& graph);

// Binary cache: magic, key (e.g. model hash + options), nodes, adjacency, CRC-32. save is atomic.
void save_graph(const std::filesystem::path& file, const LatentGraph& graph,
                const std::string& key);
// Returns nothing when the file is missing, damaged or was built for another key.
std::optional<LatentGraph> load_graph(const std::filesystem::path& file, const std::string& key);

// Encoder means of the training frames, cached as RUN/latents.bin so a plan process need not
// re-encode the data set: magic, key (model + data hash), matrix, CRC-32. save is atomic;
// load returns nothing when the file is missing, damaged or was made for another key.
void save_latents(const std::filesystem::path& file, const MatrixRf& latents,
                  const std::string& key);
std::optional<MatrixRf> load_latents(const std::filesystem::path& file, const std::string& key);

// Cache file name for options, e.g. "graph-k10.bin", "graph-k10-s1-tour.bin",
// "graph-verified-w6-tour.bin".
std::string graph_cache_name(const GraphOptions& options);
std::string graph_cache_key(const GraphOptions& options, const std::string& model_and_data_hash);

}  // namespace lm

#include "core/nav/graph.h"

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <set>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/nav/curve.h"
#include "core/nav/shortest_path.h"

namespace lm {

namespace {

constexpr char k_graph_magic[8] = {'L', 'M', 'G', 'R', 'A', 'P', 'H', '1'};
constexpr char k_latents_magic[8] = {'L', 'M', 'L', 'A', 'T', 'N', 'T', '1'};
constexpr int k_chunk = 256;  // rows per decoder call: bounds memory, keeps GEMMs large

MatrixRf decode_chunked(const LatentDecoder& decoder, const MatrixRf& z) {
    MatrixRf out(z.rows(), decoder.output_dim());
    for (Eigen::Index start = 0; start < z.rows(); start += k_chunk) {
        const Eigen::Index rows = std::min<Eigen::Index>(k_chunk, z.rows() - start);
        out.middleRows(start, rows) = decoder.decode(z.middleRows(start, rows));
    }
    return out;
}

template <typename T>
void put(std::string& out, const T& value) {
    out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
bool take(const std::string& in, size_t& at, T& value) {
    if (at + sizeof(T) > in.size()) return false;
    std::memcpy(&value, in.data() + at, sizeof(T));
    at += sizeof(T);
    return true;
}

// Cache files: magic, u32 key length, key, payload, CRC-32 of everything before it.
std::string begin_cache(const char (&magic)[8], const std::string& key) {
    std::string out(magic, sizeof(magic));
    put(out, static_cast<std::uint32_t>(key.size()));
    return out + key;
}

void finish_cache(const std::filesystem::path& file, std::string& out) {
    put(out, static_cast<std::uint32_t>(crc32_of(out)));
    write_file_atomic(file, out);
}

// The payload's offset in `in`, or nothing when the file is missing, damaged, or made for
// another key (the caller then rebuilds).
std::optional<size_t> open_cache(const std::filesystem::path& file, const char (&magic)[8],
                                 const std::string& key, std::string& in) {
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) return std::nullopt;
    in = read_file(file);
    if (in.size() < sizeof(magic) + 4 || std::memcmp(in.data(), magic, sizeof(magic)) != 0)
        return std::nullopt;
    std::uint32_t stored_crc = 0;
    std::memcpy(&stored_crc, in.data() + in.size() - 4, 4);
    if (crc32_of(std::string_view(in.data(), in.size() - 4)) != stored_crc) return std::nullopt;
    in.resize(in.size() - 4);
    size_t at = sizeof(magic);
    std::uint32_t key_size = 0;
    if (!take(in, at, key_size) || key_size != key.size() || at + key_size > in.size() ||
        in.compare(at, key_size, key) != 0)
        return std::nullopt;
    return at + key_size;
}

void put_matrix(std::string& out, const MatrixRf& m) {
    put(out, static_cast<std::int32_t>(m.rows()));
    put(out, static_cast<std::int32_t>(m.cols()));
    out.append(reinterpret_cast<const char*>(m.data()), m.size() * sizeof(float));
}

bool take_matrix(const std::string& in, size_t& at, MatrixRf& m) {
    std::int32_t rows = 0, cols = 0;
    if (!take(in, at, rows) || !take(in, at, cols) || rows < 0 || cols < 0 ||
        (cols == 0 && rows > 0))
        return false;
    const size_t left = (in.size() - at) / sizeof(float);  // bounds rows x cols without overflow
    if (cols > 0 && static_cast<size_t>(rows) > left / static_cast<size_t>(cols)) return false;
    const size_t bytes = static_cast<size_t>(rows) * static_cast<size_t>(cols) * sizeof(float);
    m.resize(rows, cols);
    std::memcpy(m.data(), in.data() + at, bytes);
    at += bytes;
    return true;
}

}  // namespace

int LatentGraph::edge_count() const {
    size_t half = 0;
    for (const auto& list : adjacency) half += list.size();
    return static_cast<int>(half / 2);
}

LatentGraph graph_from_edges(MatrixRf nodes, const std::vector<Edge>& edges) {
    LatentGraph graph;
    graph.adjacency.resize(nodes.rows());
    graph.nodes = std::move(nodes);
    for (const Edge& e : edges) {
        LM_CHECK(e.a >= 0 && e.b >= 0 && e.a < graph.node_count() && e.b < graph.node_count(),
                 "edge out of range");
        if (e.a == e.b) continue;
        graph.adjacency[e.a].push_back({e.b, e.weight});
        graph.adjacency[e.b].push_back({e.a, e.weight});
    }
    return graph;
}

namespace {

// k nearest neighbours in latent space, symmetrised into a set of unique pairs (a < b).
std::set<std::pair<int, int>> nearest_neighbour_pairs(const MatrixRf& latents, int k) {
    const int n = static_cast<int>(latents.rows());
    std::set<std::pair<int, int>> pairs;
    const Eigen::VectorXf norms = latents.rowwise().squaredNorm();
    std::vector<int> order(n);
    for (int start = 0; k > 0 && start < n; start += 1024) {
        const int rows = std::min(1024, n - start);
        const MatrixRf d = squared_distances(latents.middleRows(start, rows), latents, norms);
        for (int r = 0; r < rows; ++r) {
            const int self = start + r;
            std::iota(order.begin(), order.end(), 0);
            auto closer = [&](int a, int b) {
                if (a == self || b == self) return b == self && a != self;
                return d(r, a) < d(r, b) || (d(r, a) == d(r, b) && a < b);
            };
            std::partial_sort(order.begin(), order.begin() + k, order.end(), closer);
            for (int j = 0; j < k; ++j)
                pairs.insert({std::min(self, order[j]), std::max(self, order[j])});
        }
    }
    return pairs;
}

}  // namespace

LatentGraph build_latent_graph(const LatentDecoder& decoder, const MatrixRf& latents,
                               const GraphOptions& options, const FeatureImages* features) {
    const int n = static_cast<int>(latents.rows());
    LM_CHECK(n >= 2 && (options.k >= 1 || (options.k == 0 && options.tour_edges)) &&
                 options.samples >= 0,
             "build_latent_graph: bad arguments");
    LM_CHECK(!options.verified || (features && features->rows.rows() == n),
             "build_latent_graph: features per frame");
    std::set<std::pair<int, int>> pairs;
    if (options.verified) {
        for (const auto& pair : verified_shortcuts(*features, latents, options.shortcuts))
            pairs.insert(pair);
    } else {
        pairs = nearest_neighbour_pairs(latents, std::min(options.k, n - 1));
    }
    if (options.tour_edges)
        for (int i = 0; i + 1 < n; ++i) pairs.insert({i, i + 1});
    const std::vector<std::pair<int, int>> list(pairs.begin(), pairs.end());
    std::vector<Edge> edges(list.size());

    if (options.jvp) {
        for (size_t start = 0; start < list.size(); start += k_chunk) {
            const size_t rows = std::min<size_t>(k_chunk, list.size() - start);
            MatrixRf mid(rows, latents.cols()), delta(rows, latents.cols());
            for (size_t r = 0; r < rows; ++r) {
                const auto [a, b] = list[start + r];
                mid.row(r) = 0.5f * (latents.row(a) + latents.row(b));
                delta.row(r) = latents.row(b) - latents.row(a);
            }
            const MatrixRf tangent = decoder.jvp(mid, delta);
            for (size_t r = 0; r < rows; ++r)
                edges[start + r] = {list[start + r].first, list[start + r].second,
                                    tangent.row(r).norm()};
        }
    } else {
        const MatrixRf images = decode_chunked(decoder, latents);
        const int s = options.samples;
        const size_t per_chunk = std::max<size_t>(1, k_chunk / std::max(1, s));
        for (size_t start = 0; start < list.size(); start += per_chunk) {
            const size_t count = std::min(per_chunk, list.size() - start);
            MatrixRf inner;
            if (s > 0) {
                MatrixRf z(count * s, latents.cols());
                for (size_t r = 0; r < count; ++r) {
                    const auto [a, b] = list[start + r];
                    for (int j = 0; j < s; ++j) {
                        const float t = static_cast<float>(j + 1) / static_cast<float>(s + 1);
                        z.row(r * s + j) = (1.0f - t) * latents.row(a) + t * latents.row(b);
                    }
                }
                inner = decoder.decode(z);
            }
            for (size_t r = 0; r < count; ++r) {
                const auto [a, b] = list[start + r];
                double length = 0;
                if (s == 0) {
                    length = (images.row(b) - images.row(a)).norm();
                } else {
                    length += (inner.row(r * s) - images.row(a)).norm();
                    for (int j = 0; j + 1 < s; ++j)
                        length += (inner.row(r * s + j + 1) - inner.row(r * s + j)).norm();
                    length += (images.row(b) - inner.row(r * s + s - 1)).norm();
                }
                edges[start + r] = {a, b, static_cast<float>(length)};
            }
        }
    }
    return graph_from_edges(latents, edges);
}

GraphPath shortest_path(const LatentGraph& graph, int from, int to) {
    const int n = graph.node_count();
    LM_CHECK(from >= 0 && to >= 0 && from < n && to < n, "shortest_path: node out of range");
    ShortestPath found = dijkstra(n, from, to, [&](int u, auto&& visit) {
        for (const auto& [v, w] : graph.adjacency[u]) visit(v, w);
    });
    if (found.nodes.empty())
        throw_input_error("frames " + std::to_string(from + 1) + " and " + std::to_string(to + 1),
                          "start and goal are in different components of the planning graph "
                          "(try a larger k or the graph-tour method)");
    return found;
}

std::vector<int> connected_components(const LatentGraph& graph) {
    std::vector<int> component(graph.node_count(), -1);
    int next = 0;
    for (int s = 0; s < graph.node_count(); ++s) {
        if (component[s] != -1) continue;
        std::vector<int> stack = {s};
        component[s] = next;
        while (!stack.empty()) {
            const int u = stack.back();
            stack.pop_back();
            for (const auto& [v, w] : graph.adjacency[u])
                if (component[v] == -1) {
                    component[v] = next;
                    stack.push_back(v);
                }
        }
        ++next;
    }
    return component;
}

void save_graph(const std::filesystem::path& file, const LatentGraph& graph,
                const std::string& key) {
    std::string out = begin_cache(k_graph_magic, key);
    put_matrix(out, graph.nodes);
    for (const auto& list : graph.adjacency) {
        put(out, static_cast<std::int32_t>(list.size()));
        for (const auto& [v, w] : list) {
            put(out, static_cast<std::int32_t>(v));
            put(out, w);
        }
    }
    finish_cache(file, out);
}

std::optional<LatentGraph> load_graph(const std::filesystem::path& file, const std::string& key) {
    std::string in;
    const auto start = open_cache(file, k_graph_magic, key, in);
    if (!start) return std::nullopt;
    size_t at = *start;
    LatentGraph graph;
    if (!take_matrix(in, at, graph.nodes)) return std::nullopt;
    const auto rows = graph.nodes.rows();
    graph.adjacency.resize(rows);
    for (auto& list : graph.adjacency) {
        std::int32_t degree = 0;
        constexpr size_t edge_bytes = sizeof(std::int32_t) + sizeof(float);
        if (!take(in, at, degree) || degree < 0 ||
            static_cast<size_t>(degree) > (in.size() - at) / edge_bytes)
            return std::nullopt;
        list.resize(degree);
        for (auto& [v, w] : list) {
            std::int32_t index = 0;
            if (!take(in, at, index) || !take(in, at, w) || index < 0 || index >= rows)
                return std::nullopt;
            v = index;
        }
    }
    if (at != in.size()) return std::nullopt;
    return graph;
}

void save_latents(const std::filesystem::path& file, const MatrixRf& latents,
                  const std::string& key) {
    std::string out = begin_cache(k_latents_magic, key);
    put_matrix(out, latents);
    finish_cache(file, out);
}

std::optional<MatrixRf> load_latents(const std::filesystem::path& file, const std::string& key) {
    std::string in;
    const auto start = open_cache(file, k_latents_magic, key, in);
    if (!start) return std::nullopt;
    size_t at = *start;
    MatrixRf latents;
    if (!take_matrix(in, at, latents) || at != in.size()) return std::nullopt;
    return latents;
}

std::string graph_cache_name(const GraphOptions& options) {
    std::string name = options.verified
                           ? "graph-verified-w" + std::to_string(options.shortcuts.window)
                           : "graph-k" + std::to_string(options.k);
    if (options.jvp)
        name += "-jvp";
    else if (options.samples != 1)
        name += "-s" + std::to_string(options.samples);
    if (options.tour_edges) name += "-tour";
    return name + ".bin";
}

std::string graph_cache_key(const GraphOptions& options, const std::string& model_and_data_hash) {
    // A verified graph has no k-NN edges: k is left out, so --k does not rebuild it.
    std::string key =
        model_and_data_hash + "|k=" + std::to_string(options.verified ? -1 : options.k) +
        "|samples=" + std::to_string(options.samples) + "|jvp=" + std::to_string(options.jvp) +
        "|tour=" + std::to_string(options.tour_edges);
    if (options.verified) {
        const ShortcutOptions& s = options.shortcuts;
        key += "|verified w=" + std::to_string(s.window) + " m=" + std::to_string(s.neighbours) +
               " slack=" + std::to_string(s.slack) + " agree=" + std::to_string(s.agreement) +
               " gap=" + std::to_string(s.min_gap) + " patch=" + std::to_string(s.patch) +
               " pool=" + std::to_string(s.pool) + " shift=" + std::to_string(s.shift_x) + "," +
               std::to_string(s.shift_y) + " near=" + std::to_string(s.near_latent);
    }
    return key;
}

}  // namespace lm

#include "core/nav/planner.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/common/error.h"

namespace lm {

namespace {

class StraightPlanner : public Planner {
public:
    explicit StraightPlanner(PlannerOptions options) : options_(options) {}
    std::string name() const override { return "straight"; }
    PlanResult plan(const LatentDecoder&, const PlanQuery& query) const override {
        PlanResult result;
        result.path = straight_path(query.from, query.to, options_.points);
        return result;
    }

private:
    PlannerOptions options_;
};

// Thesis Eq 5.2–5.3: Gauss–Seidel sweeps over the middle points, in order; each point steps
// down the gradient of its two adjacent decoded segment lengths. The step is normalised to the
// local latent spacing and backtracked, and kept only when those two lengths shrink, so the
// total decoded length never increases.
class LengthPlanner : public Planner {
public:
    explicit LengthPlanner(PlannerOptions options) : options_(options) {}
    std::string name() const override { return "gd-length"; }
    PlanResult plan(const LatentDecoder& decoder, const PlanQuery& query) const override {
        const int n = options_.points;
        PlanResult result;
        MatrixRf z = straight_path(query.from, query.to, n);
        MatrixRf x = decoder.decode(z);
        double length = polyline_length(x);
        result.length_history.push_back(length);
        std::vector<double> trial_step(n, options_.step);
        for (int sweep = 0; sweep < options_.sweeps && n > 2; ++sweep) {
            const double before = length;
            for (int i = 1; i + 1 < n; ++i) {
                const float na = (x.row(i) - x.row(i - 1)).norm();
                const float nb = (x.row(i + 1) - x.row(i)).norm();
                MatrixRf u = MatrixRf::Zero(1, x.cols());
                if (na > 0) u += (x.row(i) - x.row(i - 1)) / na;
                if (nb > 0) u += (x.row(i) - x.row(i + 1)) / nb;
                const MatrixRf zi = z.row(i);
                const MatrixRf grad = decoder.vjp(zi, u);
                const float gnorm = grad.norm();
                const float spacing = 0.5f * (z.row(i + 1) - z.row(i - 1)).norm();
                if (!(gnorm > 0) || !(spacing > 0)) continue;
                const double f0 = static_cast<double>(na) + static_cast<double>(nb);
                double t = trial_step[i];
                bool accepted = false;
                for (int attempt = 0; attempt < 6 && !accepted; ++attempt) {
                    const MatrixRf candidate = zi - static_cast<float>(t * spacing / gnorm) * grad;
                    const MatrixRf image = decoder.decode(candidate);
                    const float ca = (image.row(0) - x.row(i - 1)).norm();
                    const float cb = (x.row(i + 1) - image.row(0)).norm();
                    if (static_cast<double>(ca) + static_cast<double>(cb) < f0) {
                        z.row(i) = candidate.row(0);
                        x.row(i) = image.row(0);
                        accepted = true;
                    } else {
                        t *= 0.5;
                    }
                }
                trial_step[i] = accepted ? std::min(2.0 * t, 1.0) : t;
            }
            length = polyline_length(x);
            result.length_history.push_back(length);
            result.sweeps = sweep + 1;
            if (before - length <= options_.tolerance * before) break;
        }
        result.path = std::move(z);
        return result;
    }

private:
    PlannerOptions options_;
};

// Solves T y = r for the (n x n) tridiagonal [-1 2 -1] matrix, column by column (Thomas).
// T is the Hessian of the latent curve energy, so T^-1 g is a smoothed (Sobolev) gradient:
// still a descent direction, but it moves the whole curve at once instead of one point per
// sweep, which makes plain descent on the energy converge in tens of sweeps, not thousands.
MatrixRf solve_second_difference(const MatrixRf& r) {
    const Eigen::Index n = r.rows();
    MatrixRf y = r;
    std::vector<double> c(n);
    for (Eigen::Index col = 0; col < r.cols(); ++col) {
        std::vector<double> d(n);
        double beta = 2.0;
        c[0] = -1.0 / beta;
        d[0] = r(0, col) / beta;
        for (Eigen::Index i = 1; i < n; ++i) {
            beta = 2.0 + c[i - 1];
            c[i] = -1.0 / beta;
            d[i] = (r(i, col) + d[i - 1]) / beta;
        }
        y(n - 1, col) = static_cast<float>(d[n - 1]);
        for (Eigen::Index i = n - 2; i >= 0; --i) {
            d[i] -= c[i] * d[i + 1];
            y(i, col) = static_cast<float>(d[i]);
        }
    }
    return y;
}

// Curve energy Σ‖g(z_{n+1})−g(z_n)‖² over all middle points at once: one batched VJP per
// sweep, a preconditioned step, backtracked until the energy drops.
class EnergyPlanner : public Planner {
public:
    explicit EnergyPlanner(PlannerOptions options) : options_(options) {}
    std::string name() const override { return "gd-energy"; }
    PlanResult plan(const LatentDecoder& decoder, const PlanQuery& query) const override {
        const int n = options_.points;
        PlanResult result;
        MatrixRf z = straight_path(query.from, query.to, n);
        MatrixRf x = decoder.decode(z);
        double energy = polyline_energy(x);
        result.energy_history.push_back(energy);
        result.length_history.push_back(polyline_length(x));
        const float spacing = (query.to - query.from).norm() / static_cast<float>(n - 1);
        double t = options_.step;
        for (int sweep = 0; sweep < options_.sweeps && n > 2 && spacing > 0; ++sweep) {
            const int m = n - 2;
            MatrixRf u(m, x.cols());
            for (int i = 1; i + 1 < n; ++i) u.row(i - 1) = 2.0f * (2.0f * x.row(i) - x.row(i - 1) - x.row(i + 1));
            const MatrixRf middle = z.middleRows(1, m);
            const MatrixRf direction = solve_second_difference(decoder.vjp(middle, u));
            const float largest = direction.rowwise().norm().maxCoeff();
            if (!(largest > 0)) break;
            bool accepted = false;
            const double before = energy;
            for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
                const MatrixRf candidate = middle - static_cast<float>(t * spacing / largest) * direction;
                MatrixRf images(n, x.cols());
                images.row(0) = x.row(0);
                images.row(n - 1) = x.row(n - 1);
                images.middleRows(1, m) = decoder.decode(candidate);
                const double e = polyline_energy(images);
                if (e < energy) {
                    z.middleRows(1, m) = candidate;
                    x = std::move(images);
                    energy = e;
                    accepted = true;
                } else {
                    t *= 0.5;
                }
            }
            if (!accepted) break;
            t = std::min(t * 1.5, 4.0);
            result.energy_history.push_back(energy);
            result.length_history.push_back(polyline_length(x));
            result.sweeps = sweep + 1;
            if (before - energy <= options_.tolerance * before) break;
        }
        result.path = std::move(z);
        return result;
    }

private:
    PlannerOptions options_;
};

float edge_weight(const LatentGraph& graph, int a, int b) {
    float best = -1;
    for (const auto& [v, w] : graph.adjacency[a])
        if (v == b && (best < 0 || w < best)) best = w;
    LM_CHECK(best >= 0, "graph path uses a missing edge");
    return best;
}

int nearest_node(const LatentGraph& graph, const RowVectorRf& z) {
    Eigen::Index best = 0;
    (graph.nodes.rowwise() - z).rowwise().squaredNorm().minCoeff(&best);
    return static_cast<int>(best);
}

class GraphPlanner : public Planner {
public:
    GraphPlanner(std::string name, PlannerOptions options, std::shared_ptr<const LatentGraph> graph)
        : name_(std::move(name)), options_(options), graph_(std::move(graph)) {
        LM_CHECK(graph_ != nullptr, "graph planners need a graph");
    }
    std::string name() const override { return name_; }
    PlanResult plan(const LatentDecoder&, const PlanQuery& query) const override {
        const int from = query.from_node >= 0 ? query.from_node : nearest_node(*graph_, query.from);
        const int to = query.to_node >= 0 ? query.to_node : nearest_node(*graph_, query.to);
        const GraphPath found = shortest_path(*graph_, from, to);
        std::vector<double> lengths;
        for (size_t j = 0; j + 1 < found.nodes.size(); ++j)
            lengths.push_back(edge_weight(*graph_, found.nodes[j], found.nodes[j + 1]));
        PlanResult result;
        result.graph_nodes = found.nodes;
        result.path = resample_node_path(graph_->nodes, found.nodes, lengths, options_.points, result.graph_route);
        result.path.row(0) = query.from;
        result.path.row(options_.points - 1) = query.to;
        return result;
    }

private:
    std::string name_;
    PlannerOptions options_;
    std::shared_ptr<const LatentGraph> graph_;
};

}  // namespace

const std::vector<std::string>& planner_names() {
    static const std::vector<std::string> names = {"straight", "gd-length", "gd-energy", "graph", "graph-tour"};
    return names;
}

bool is_graph_planner(const std::string& name) { return name == "graph" || name == "graph-tour"; }
bool uses_tour_edges(const std::string& name) { return name == "graph-tour"; }

std::unique_ptr<Planner> make_planner(const std::string& name, const PlannerOptions& options,
                                      std::shared_ptr<const LatentGraph> graph) {
    if (options.points < 2) throw_input_error("--points", "expected at least 2, got " + std::to_string(options.points));
    if (name == "straight") return std::make_unique<StraightPlanner>(options);
    if (name == "gd-length") return std::make_unique<LengthPlanner>(options);
    if (name == "gd-energy") return std::make_unique<EnergyPlanner>(options);
    if (is_graph_planner(name)) return std::make_unique<GraphPlanner>(name, options, std::move(graph));
    std::string known;
    for (const auto& n : planner_names()) known += (known.empty() ? "" : ", ") + n;
    throw_input_error("--method", "unknown planner '" + name + "', expected one of: " + known);
}

MatrixRf resample_node_path(const MatrixRf& nodes_latent, const std::vector<int>& nodes,
                            const std::vector<double>& segment_lengths, int points, std::vector<int>& frame_rows) {
    LM_CHECK(!nodes.empty() && points >= 2 && segment_lengths.size() + 1 == nodes.size(), "resample: bad path");
    const int count = static_cast<int>(nodes.size());
    MatrixRf path(points, nodes_latent.cols());
    frame_rows.assign(points, nodes.front());
    if (count == 1) {
        for (int i = 0; i < points; ++i) path.row(i) = nodes_latent.row(nodes[0]);
        return path;
    }
    const double total = std::accumulate(segment_lengths.begin(), segment_lengths.end(), 0.0);
    auto lengths = segment_lengths;
    if (!(total > 0)) std::fill(lengths.begin(), lengths.end(), 1.0);
    const double sum = std::accumulate(lengths.begin(), lengths.end(), 0.0);
    auto put = [&](int row, int j, double t) {  // point at fraction t of segment j
        path.row(row) = (1.0f - static_cast<float>(t)) * nodes_latent.row(nodes[j]) +
                        static_cast<float>(t) * nodes_latent.row(nodes[j + 1]);
        frame_rows[row] = t <= 0.5 ? nodes[j] : nodes[j + 1];
    };
    if (count <= points) {
        // Every node once, the extra points shared out by largest remainder of arc length.
        const int extra = points - count;
        std::vector<int> share(count - 1, 0);
        std::vector<std::pair<double, int>> remainder;
        int given = 0;
        for (int j = 0; j + 1 < count; ++j) {
            const double exact = extra * lengths[j] / sum;
            share[j] = static_cast<int>(std::floor(exact));
            given += share[j];
            remainder.push_back({-(exact - share[j]), j});
        }
        std::sort(remainder.begin(), remainder.end());
        for (int r = 0; given < extra; ++r, ++given) ++share[remainder[r % remainder.size()].second];
        int row = 0;
        for (int j = 0; j + 1 < count; ++j) {
            put(row++, j, 0.0);
            for (int q = 1; q <= share[j]; ++q) put(row++, j, static_cast<double>(q) / (share[j] + 1));
        }
        path.row(row) = nodes_latent.row(nodes.back());
        frame_rows[row] = nodes.back();
        return path;
    }
    std::vector<double> cumulative(count, 0.0);
    for (int j = 1; j < count; ++j) cumulative[j] = cumulative[j - 1] + lengths[j - 1];
    for (int i = 0; i < points; ++i) {
        const double s = sum * i / (points - 1);
        int j = static_cast<int>(std::upper_bound(cumulative.begin(), cumulative.end(), s) - cumulative.begin()) - 1;
        j = std::clamp(j, 0, count - 2);
        const double t = lengths[j] > 0 ? std::clamp((s - cumulative[j]) / lengths[j], 0.0, 1.0) : 0.0;
        put(i, j, t);
    }
    path.row(points - 1) = nodes_latent.row(nodes.back());
    frame_rows[points - 1] = nodes.back();
    return path;
}

}  // namespace lm

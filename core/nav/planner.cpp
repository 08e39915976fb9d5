#include "core/nav/planner.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/common/error.h"

namespace lm {

namespace {

// A cache of one slot per point when the decoder can keep every row of a decode of `points`
// rows (the most the descent planners decode at once); else null, and every VJP recomputes.
std::unique_ptr<LatentDecoder::ForwardCache> forward_cache_for(const LatentDecoder& decoder,
                                                               int points) {
    return points <= decoder.max_kept_rows() ? decoder.make_forward_cache(points) : nullptr;
}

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
// local latent spacing and backtracked, and accepted only when those two lengths shrink, so the
// total decoded length never increases. Per point: one VJP, and up to six trial steps (t, t/2,
// …, t/32) until one is accepted, t chosen from what the point's last accepted step showed of
// the curvature (StepMemory); the neighbours' images are held from earlier updates, and so is
// each point's forward pass, which its next VJP reuses when the decoder offers that
// (LatentDecoder::ForwardCache).
// Decodes go through that cache too (decode_cached): neighbouring trials share most of a
// decoder's state (the Vae's dense head meets few of its affine pieces in a plan).
//
// The sweeps run as a wavefront (Lamport's hyperplane method): the update of point j in sweep s
// reads point j−1 of sweep s and point j+1 of sweep s−1, so every update with the same j + 2s
// can run in one batched call, and each still sees exactly the values the in-order sweep gives
// it: N points × S sweeps take about N + 2S batched steps instead of N·S single-point ones.
// Starting each update as soon as the two it reads have ended (not front by front) needs fewer
// decode calls but three times the VJP calls, and was no faster in `latentmap bench plan`.
// options.sequential runs the same updates one point per call (the reference for tests).
class LengthPlanner : public Planner {
  public:
    explicit LengthPlanner(PlannerOptions options) : options_(options) {}
    std::string name() const override { return "gd-length"; }
    PlanResult plan(const LatentDecoder& decoder, const PlanQuery& query) const override {
        const int n = options_.points;
        PlanResult result;
        MatrixRf z = straight_path(query.from, query.to, n);
        // Slot i keeps the forward pass of point i's latest decode, for its next VJP. No decode
        // call here has more than n rows (this first one; the wavefront is at most n/2 wide).
        const std::unique_ptr<LatentDecoder::ForwardCache> cache = forward_cache_for(decoder, n);
        MatrixRf x = decoder.decode_cached(cache.get(), z);
        result.length_history.push_back(polyline_length(x));
        if (cache)
            for (int i = 1; i + 1 < n; ++i) decoder.keep_decoded(*cache, i, i);
        if (n > 2 && options_.sweeps > 0) {
            if (options_.sequential)
                sequential_sweeps(decoder, cache.get(), z, x, result);
            else
                wavefront_sweeps(decoder, cache.get(), z, x, result);
        }
        result.path = std::move(z);
        return result;
    }

  private:
    bool should_stop(double before, double after) const {
        return before - after <= options_.tolerance * before;
    }

    void sequential_sweeps(const LatentDecoder& decoder, LatentDecoder::ForwardCache* cache,
                           MatrixRf& z, MatrixRf& x, PlanResult& result) const {
        const int n = static_cast<int>(z.rows());
        std::vector<StepMemory> memory(n, StepMemory{options_.step});
        for (int sweep = 0; sweep < options_.sweeps; ++sweep) {
            for (int i = 1; i + 1 < n; ++i) update_points(decoder, cache, {i}, z, x, memory);
            const double before = result.length_history.back();
            result.length_history.push_back(polyline_length(x));
            result.sweeps = sweep + 1;
            if (should_stop(before, result.length_history.back())) break;
        }
    }

    void wavefront_sweeps(const LatentDecoder& decoder, LatentDecoder::ForwardCache* cache,
                          MatrixRf& z, MatrixRf& x, PlanResult& result) const {
        const int n = static_cast<int>(z.rows());
        std::vector<StepMemory> memory(n, StepMemory{options_.step});
        // Per sweep in flight: every point's value after it, and the decoded segment lengths,
        // filled as the wavefront passes (segment j joins points j and j+1). At most n/2 + 1
        // sweeps are in flight, so a ring of n/2 + 2 holds each until its sweep has ended.
        const int window = std::min(options_.sweeps, n / 2 + 2);
        std::vector<MatrixRf> z_after(window, z);
        std::vector<std::vector<double>> segment(window, std::vector<double>(n - 1, 0.0));
        int last_sweep = options_.sweeps - 1;  // lowered when a sweep meets the tolerance
        std::vector<int> index, sweep_of;
        for (int front = 0; result.sweeps <= last_sweep; ++front) {
            index.clear();
            sweep_of.clear();
            for (int s = std::min(last_sweep, front / 2); s >= 0; --s) {
                const int j = 1 + front - 2 * s;
                if (j > n - 2) break;
                index.push_back(j);
                sweep_of.push_back(s);
            }
            update_points(decoder, cache, index, z, x, memory);
            for (size_t r = 0; r < index.size(); ++r) {
                const int j = index[r], s = sweep_of[r], slot = s % window;
                z_after[slot].row(j) = z.row(j);
                segment[slot][j - 1] = (x.row(j) - x.row(j - 1)).norm();
                if (j != n - 2) continue;
                segment[slot][j] = (x.row(j + 1) - x.row(j)).norm();
                double length =
                    0;  // summed in polyline_length's order, so both give the same number
                for (const double piece : segment[slot]) length += piece;
                const double before = result.length_history.back();
                result.length_history.push_back(length);
                result.sweeps = s + 1;
                if (should_stop(before, length)) last_sweep = s;
            }
        }
        // Later sweeps may have begun on the first points before the last accepted sweep ended.
        z.middleRows(1, n - 2) = z_after[(result.sweeps - 1) % window].middleRows(1, n - 2);
    }

    // Descends the given middle points at once (their neighbours must not be among them): one
    // batched VJP, then up to k_trials backtracking rounds, each decoding every still-pending
    // point's trial in one call. x holds g(z) for every row and is updated with each accepted
    // point, so the neighbours' images are never decoded again.
    static constexpr int k_trials = 6;  // trial steps per update: t, t/2, …, t/32

    // What a point's updates carry to its next one.
    //  - trial: the first trial step without a curvature, as a fraction of the local latent
    //    spacing: 1.5 × the step accepted (doubling missed three times in four), or the last
    //    halving after six misses.
    //  - curvature: c of the quadratic f0 − |g| d + c d² / 2 through the last accepted step (its
    //    latent length d and two-segment length f); 0 when none, or when it was not convex.
    // With a curvature the first trial goes to k_overshoot × its minimum, |g| / c, but at most
    // k_model_cap × trial and at most the spacing. The two segments' length is a sum of two
    // norms, which curve less the farther they reach, so the minimum lies past the quadratic's;
    // twice the quadratic's is where it stops shortening. It decodes fewer trial rows than the
    // fallback alone and ends no longer over the same sweeps (`latentmap bench plan`).
    struct StepMemory {
        double trial = 0.5;
        double curvature = 0;
    };
    static constexpr double k_growth = 1.5;
    static constexpr double k_overshoot = 1.5;
    static constexpr double k_model_cap = 4.0;

    // One update of the points in `index` (row r is point index[r]): where each starts, its
    // descent direction, and its trial steps.
    struct Descent {
        MatrixRf zi, grad;                          // the points and their gradients
        std::vector<double> f0, t, gnorm, spacing;  // two-segment length, trial, |grad|, spacing
        std::vector<int> pending;                   // rows without an accepted trial yet
    };

    // Every point's gradient (one batched VJP), its two-segment length and its first trial t,
    // from its StepMemory.
    static Descent descent_directions(const LatentDecoder& decoder,
                                      LatentDecoder::ForwardCache* cache,
                                      const std::vector<int>& index, const MatrixRf& z,
                                      const MatrixRf& x, const std::vector<StepMemory>& memory) {
        const int m = static_cast<int>(index.size());
        Descent d;
        d.zi.resize(m, z.cols());
        MatrixRf u = MatrixRf::Zero(m, x.cols());
        d.f0.resize(m);
        // Rows are independent (no point in `index` is another's neighbour), so both cores share
        // these passes over the images; each row's arithmetic is the same on any thread.
#pragma omp parallel for schedule(static) if (m > 1)
        for (int r = 0; r < m; ++r) {
            const int i = index[r];
            d.zi.row(r) = z.row(i);
            const float na = (x.row(i) - x.row(i - 1)).norm();
            const float nb = (x.row(i + 1) - x.row(i)).norm();
            if (na > 0) u.row(r) += (x.row(i) - x.row(i - 1)) / na;
            if (nb > 0) u.row(r) += (x.row(i) - x.row(i + 1)) / nb;
            d.f0[r] = static_cast<double>(na) + static_cast<double>(nb);
        }
        d.grad = decoder.vjp_kept(cache, index, d.zi, u);
        d.t.resize(m);
        d.gnorm.resize(m);
        d.spacing.resize(m);
        for (int r = 0; r < m; ++r) {
            const int i = index[r];
            d.gnorm[r] = d.grad.row(r).norm();
            d.spacing[r] = 0.5f * (z.row(i + 1) - z.row(i - 1)).norm();
            if (d.gnorm[r] > 0 && d.spacing[r] > 0) d.pending.push_back(r);
            const StepMemory& last = memory[i];
            d.t[r] = last.trial;
            if (last.curvature > 0 && d.spacing[r] > 0)
                d.t[r] = std::min({k_overshoot * d.gnorm[r] / (last.curvature * d.spacing[r]),
                                   k_model_cap * last.trial, 1.0});
        }
        return d;
    }

    // One backtracking round: every pending point's trial at its t, all decoded in one call.
    // Decoding t and t/2 together (the first that shrinks is accepted) makes the same choices
    // with more rows, and a round of few rows costs about as much a row as a full one. A trial
    // that rounds back to the point itself cannot shorten anything, nor can the smaller ones
    // after it: such a point misses its remaining rounds without a decode. A trial that shortens
    // the two segments is accepted (z, x, the cache's slot and the point's StepMemory updated);
    // the others halve t and stay pending.
    static void backtrack_round(const LatentDecoder& decoder, LatentDecoder::ForwardCache* cache,
                                const std::vector<int>& index, int round, Descent& d, MatrixRf& z,
                                MatrixRf& x, std::vector<StepMemory>& memory) {
        std::vector<int>& pending = d.pending;
        MatrixRf candidate(pending.size(), z.cols());
        size_t moving = 0;
        for (const int r : pending) {
            // The latent step per unit t is spacing / |grad|, in float as the point is.
            const float scale = static_cast<float>(d.spacing[r]) / static_cast<float>(d.gnorm[r]);
            candidate.row(Eigen::Index(moving)) =
                d.zi.row(r) - static_cast<float>(d.t[r] * scale) * d.grad.row(r);
            if (candidate.row(Eigen::Index(moving)) == d.zi.row(r))
                memory[index[r]].trial = std::ldexp(d.t[r], round - k_trials);
            else
                pending[moving++] = r;
        }
        pending.resize(moving);
        if (pending.empty()) return;
        candidate.conservativeResize(Eigen::Index(moving), Eigen::NoChange);
        const MatrixRf image = decoder.decode_cached(cache, candidate);
        const int trials = static_cast<int>(pending.size());
        std::vector<double> f(pending.size());  // the trials' two-segment lengths
#pragma omp parallel for schedule(static) if (trials > 1)
        for (int p = 0; p < trials; ++p) {
            const int i = index[pending[p]];
            const float ca = (image.row(p) - x.row(i - 1)).norm();
            const float cb = (x.row(i + 1) - image.row(p)).norm();
            f[p] = static_cast<double>(ca) + static_cast<double>(cb);
        }
        std::vector<int> still;
        for (size_t p = 0; p < pending.size(); ++p) {
            const int r = pending[p], i = index[r];
            const Eigen::Index c = static_cast<Eigen::Index>(p);
            if (f[p] < d.f0[r]) {
                z.row(i) = candidate.row(c);
                x.row(i) = image.row(c);
                if (cache) decoder.keep_decoded(*cache, static_cast<int>(c), i);
                const double step = d.t[r] * d.spacing[r];
                memory[i].trial = std::min(k_growth * d.t[r], 1.0);
                memory[i].curvature =
                    std::max(0.0, 2 * (f[p] - d.f0[r] + d.gnorm[r] * step) / (step * step));
            } else {
                d.t[r] *= 0.5;
                still.push_back(r);
            }
        }
        pending = std::move(still);
    }

    // Up to k_trials rounds, halving t after each miss. Points whose every trial missed carry
    // t/64 on (and hold their curvature, so the next first trial is at most 4 × t/64), and reach
    // this within a few sweeps.
    static void update_points(const LatentDecoder& decoder, LatentDecoder::ForwardCache* cache,
                              const std::vector<int>& index, MatrixRf& z, MatrixRf& x,
                              std::vector<StepMemory>& memory) {
        if (index.empty()) return;
        Descent d = descent_directions(decoder, cache, index, z, x, memory);
        for (int round = 0; round < k_trials && !d.pending.empty(); ++round)
            backtrack_round(decoder, cache, index, round, d, z, x, memory);
        for (const int r : d.pending) memory[index[r]].trial = d.t[r];
    }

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
        // Slot i keeps the forward pass of point i's latest decode, for the next sweep's VJP.
        // Decodes here do not go through decode_cached: every sweep moves every point, so most
        // would meet new affine pieces, and building each one costs more than the decode.
        const std::unique_ptr<LatentDecoder::ForwardCache> cache = forward_cache_for(decoder, n);
        std::vector<int> slots;
        for (int i = 1; i + 1 < n; ++i) {
            slots.push_back(i);
            if (cache) decoder.keep_decoded(*cache, i, i);
        }
        result.length_history.push_back(polyline_length(x));
        const float spacing = (query.to - query.from).norm() / static_cast<float>(n - 1);
        double t = options_.step;
        for (int sweep = 0; sweep < options_.sweeps && n > 2 && spacing > 0; ++sweep) {
            const int m = n - 2;
            MatrixRf u(m, x.cols());
            for (int i = 1; i + 1 < n; ++i)
                u.row(i - 1) = 2.0f * (2.0f * x.row(i) - x.row(i - 1) - x.row(i + 1));
            const MatrixRf middle = z.middleRows(1, m);
            const MatrixRf direction =
                solve_second_difference(decoder.vjp_kept(cache.get(), slots, middle, u));
            const float largest = direction.rowwise().norm().maxCoeff();
            if (!(largest > 0)) break;
            bool accepted = false;
            const double before = energy;
            for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
                const MatrixRf candidate =
                    middle - static_cast<float>(t * spacing / largest) * direction;
                MatrixRf images(n, x.cols());
                images.row(0) = x.row(0);
                images.row(n - 1) = x.row(n - 1);
                images.middleRows(1, m) = decoder.decode(candidate);
                const double e = polyline_energy(images);
                if (e < energy) {
                    if (cache)
                        for (int i = 1; i + 1 < n; ++i) decoder.keep_decoded(*cache, i - 1, i);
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
        result.path = resample_node_path(graph_->nodes, found.nodes, lengths, options_.points,
                                         result.graph_route);
        if (static_cast<int>(found.nodes.size()) > options_.points)
            result.graph_route = found.nodes;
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
    static const std::vector<std::string> names = {
        "straight", "gd-length", "gd-energy", "graph", "graph-tour", "graph-verified", "tour"};
    return names;
}

int planner_order(const std::string& name) {
    const auto& names = planner_names();
    return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}

int figure_preference(const std::string& name) {
    static const std::vector<std::string> order = {
        "gd-length", "gd-energy", "tour", "graph-verified", "graph-tour", "graph", "straight"};
    return static_cast<int>(std::find(order.begin(), order.end(), name) - order.begin());
}

bool is_graph_planner(const std::string& name) {
    return name == "graph" || name == "graph-tour" || name == "graph-verified" || name == "tour";
}
bool uses_tour_edges(const std::string& name) {
    return name == "graph-tour" || name == "graph-verified" || name == "tour";
}

GraphOptions graph_options_for(const std::string& name, GraphOptions base) {
    base.tour_edges = uses_tour_edges(name);
    base.verified = name == "graph-verified";
    if (name == "tour") base.k = 0;
    return base;
}

std::unique_ptr<Planner> make_planner(const std::string& name, const PlannerOptions& options,
                                      std::shared_ptr<const LatentGraph> graph) {
    check_planner_name(name);
    if (options.points < 2)
        throw_input_error("--points", "expected at least 2, got " + std::to_string(options.points));
    if (name == "straight") return std::make_unique<StraightPlanner>(options);
    if (name == "gd-length") return std::make_unique<LengthPlanner>(options);
    if (name == "gd-energy") return std::make_unique<EnergyPlanner>(options);
    return std::make_unique<GraphPlanner>(name, options, std::move(graph));
}

void check_planner_name(const std::string& name) {
    const auto& names = planner_names();
    if (std::find(names.begin(), names.end(), name) != names.end()) return;
    std::string known;
    for (const auto& n : planner_names()) known += (known.empty() ? "" : ", ") + n;
    throw_input_error("--method", "unknown planner '" + name + "', expected one of: " + known);
}

MatrixRf resample_node_path(const MatrixRf& nodes_latent, const std::vector<int>& nodes,
                            const std::vector<double>& segment_lengths, int points,
                            std::vector<int>& frame_rows) {
    LM_CHECK(!nodes.empty() && points >= 2 && segment_lengths.size() + 1 == nodes.size(),
             "resample: bad path");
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
        for (int r = 0; given < extra; ++r, ++given)
            ++share[remainder[r % remainder.size()].second];
        int row = 0;
        for (int j = 0; j + 1 < count; ++j) {
            put(row++, j, 0.0);
            for (int q = 1; q <= share[j]; ++q)
                put(row++, j, static_cast<double>(q) / (share[j] + 1));
        }
        path.row(row) = nodes_latent.row(nodes.back());
        frame_rows[row] = nodes.back();
        return path;
    }
    std::vector<double> cumulative(count, 0.0);
    for (int j = 1; j < count; ++j) cumulative[j] = cumulative[j - 1] + lengths[j - 1];
    for (int i = 0; i < points; ++i) {
        const double s = sum * i / (points - 1);
        int j = static_cast<int>(std::upper_bound(cumulative.begin(), cumulative.end(), s) -
                                 cumulative.begin()) -
                1;
        j = std::clamp(j, 0, count - 2);
        const double t =
            lengths[j] > 0 ? std::clamp((s - cumulative[j]) / lengths[j], 0.0, 1.0) : 0.0;
        put(i, j, t);
    }
    path.row(points - 1) = nodes_latent.row(nodes.back());
    frame_rows[points - 1] = nodes.back();
    return path;
}

}  // namespace lm

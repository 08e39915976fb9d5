// Planners of a latent path between two encoded frames, one interface, chosen by name:
//   straight, gd-length (thesis Eq 5.2–5.3), gd-energy, graph, graph-tour, graph-verified, tour
//   (docs/design.md "Planners").
// Every planner returns `points` latent rows whose first/last rows are exactly the query's ends.
// Descent planners never increase their objective (a step is accepted only when it lowers it).
// Graph planners also return the graph's own frames (rows) as the route: every frame of the
// graph path when it has more than `points` (dropping frames would open gaps a robot cannot
// follow), else resampled up to `points` by arc length.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/nav/curve.h"
#include "core/nav/graph.h"

namespace lm {

struct PlannerOptions {
    int points = 50;
    int sweeps = 50;          // descent sweeps (each sweep visits every middle point once)
    double step = 0.5;        // first trial step, as a fraction of the local latent spacing
    double tolerance = 1e-5;  // stop when a sweep lowers the objective by less than this fraction
    // gd-length: one point per decoder call instead of the batched wavefront. Same updates in the
    // same order (equal results up to the rounding of batched kernels); the reference for tests.
    bool sequential = false;
    GraphOptions graph;  // k-NN graph (graph planners; tour_edges is set by graph-tour)
};

struct PlanQuery {
    RowVectorRf from, to;  // latent ends (encoder means)
    int from_node = -1,
        to_node = -1;  // graph nodes (training-frame rows) of the ends; graph planners need them
};

struct PlanResult {
    MatrixRf path;                 // points x latent
    std::vector<int> graph_route;  // graph planners: training-frame rows of the route; else empty
    std::vector<int> graph_nodes;  // graph planners: the unresampled node path
    std::vector<double>
        length_history;  // decoded length after each sweep (first entry: initial curve)
    std::vector<double> energy_history;  // decoded energy after each sweep (gd-energy only)
    int sweeps = 0;                      // sweeps actually run
};

class Planner {
  public:
    virtual ~Planner() = default;
    virtual std::string name() const = 0;
    virtual PlanResult plan(const LatentDecoder& decoder, const PlanQuery& query) const = 0;
};

// Names accepted by make_planner, in the order the benchmark reports them.
const std::vector<std::string>& planner_names();
// Position in planner_names() (tables list planners in this order); unknown names sort last.
int planner_order(const std::string& name);
// Which plan a one-per-case figure shows: the thesis's planner first, then gd-energy, tour,
// graph-tour, graph, straight; unknown names last.
int figure_preference(const std::string& name);
bool is_graph_planner(const std::string& name);
bool uses_tour_edges(const std::string& name);  // graph-tour, graph-verified, tour
// The graph a planner needs: `base` with tour edges for graph-tour, graph-verified and tour;
// verified shortcuts instead of k-NN edges for graph-verified; no k-NN edges (k = 0) for
// tour, whose graph is the recorded tour alone.
GraphOptions graph_options_for(const std::string& name, GraphOptions base);
// throws InputError("--method: ...") naming the known planners when `name` is not one of them.
void check_planner_name(const std::string& name);

// throws InputError("--method: ...") for an unknown name. Graph planners require `graph`
// (built with the options' graph settings, tour_edges for graph-tour).
std::unique_ptr<Planner> make_planner(const std::string& name, const PlannerOptions& options,
                                      std::shared_ptr<const LatentGraph> graph = nullptr);

// Resamples a node path to `points` rows by arc length (cumulative edge weights): when the
// path has at most `points` nodes every node appears, in order, the extra points interpolated
// on the longest segments; otherwise points sit at even arc positions. Writes the frame row
// nearest (in arc length) to each point.
MatrixRf resample_node_path(const MatrixRf& nodes_latent, const std::vector<int>& nodes,
                            const std::vector<double>& segment_lengths, int points,
                            std::vector<int>& frame_rows);

}  // namespace lm

// The figure catalogue (docs/design.md "Figure catalogue"): every figure a run can have, with
// its file pattern, thesis figure, caption and the inputs it is drawn from, and the one
// decision of which files a run's inputs give. `figures` writes what plan_figures() says;
// `report` requires only files it says are written, never one `figures` skips.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace lm {

// The inputs a figure is drawn from (bits). A figure is written when it has every input it
// needs; otherwise it is skipped with the reason of the first one missing, in this order.
enum FigureInput : unsigned {
    k_input_history = 1u << 0,             // training history (history.csv)
    k_input_model = 1u << 1,               // a decoder whose output matches the frame size
    k_input_frames = 1u << 2,              // the data set's frames at the model's size
    k_input_frame_latents = 1u << 3,       // latent.csv means of every frame, model-sized
    k_input_layers = 1u << 4,              // the model's description
    k_input_map = 1u << 5,                 // floorplan.json, or poses (the tour from above)
    k_input_route_frames = 1u << 6,        // the plan's route: frames of the data set
    k_input_ideal_frames = 1u << 7,        // the case's ideal route: frames of the data set
    k_input_ideal_path = 1u << 8,          // the ideal route's encoder means, model-sized
    k_input_distdiff = 1u << 9,            // the plan's distance differences
    k_input_neighbours_image = 1u << 10,   // the plan's neighbour distances in image space
    k_input_neighbours_latent = 1u << 11,  // the same in latent space
    k_input_poses = 1u << 12,              // poses.csv
    k_input_descent_history = 1u << 13,    // per-sweep history of a descent planner of the case
    k_input_latent = 1u << 14,             // latent.csv means
    k_input_benchmark = 1u << 15,          // benchmark.json planners
    k_input_ablation = 1u << 16,           // ablation.json houses
};

// How many files a catalogue figure gives.
enum class FigureScope {
    run,        // one per run
    grid,       // one per pair of latent dimensions
    plan,       // one per plan file
    plan_case,  // one per case (start/goal pair), drawn from the case's lead plan
};

struct CatalogueFigure {
    const char* id;       // "route-ideal"
    const char* pattern;  // "route-<case>-ideal.png"
    FigureScope scope;
    unsigned needs;        // FigureInput bits
    const char* thesis;    // the thesis figure(s), "" for none
    const char* caption;   // what it shows: the report's caption (HTML), {name} filled in by it
    int case_figure = -1;  // per-case thesis figures: 6.(2 + 6 (case − 1) + this) for case1..3
};

// The catalogue in `figures` order.
const std::vector<CatalogueFigure>& figure_catalogue();
// throws std::out_of_range for an id not in the catalogue.
const CatalogueFigure& catalogue_figure(std::string_view id);

// The inputs of one case (plans sharing a start/goal pair), its plans in figure order.
struct CaseInputs {
    std::string name;                   // case name, or "<from>-<to>"
    std::vector<std::string> methods;   // plan labels (plan_label), figure_preference order;
                                        // the first is the lead plan
    std::vector<unsigned> plan_inputs;  // per plan: k_input_route_frames or 0
    unsigned inputs = 0;                // the lead plan's ideal/distdiff/neighbour bits, and
                                        // k_input_descent_history when any plan has one
};

// What a run has to draw from, as FigureInput bits: `figures` fills it from the loaded data,
// `report` from the run folder's files.
struct FigureAvailability {
    unsigned inputs = 0;            // run-wide bits
    std::string model_reason;       // why k_input_model is absent
    int latent_dim = 0;             // grids over every pair of these dimensions
    std::vector<CaseInputs> cases;  // first-seen order
};

// One file of the catalogue for a run: written, or skipped with the reason.
struct PlannedFigure {
    const CatalogueFigure* figure = nullptr;
    std::string file;          // "grid-d12.png"; "route-*.png" stands for every route without plans
    std::string reason;        // empty: its inputs exist, so it is written
    int dim_a = 0, dim_b = 0;  // grid: the latent dimensions, 0-based
    int case_index = -1;       // plan, plan_case: index into FigureAvailability::cases
    int plan_index = -1;       // plan: index into the case's methods
};

// The file of a per-case figure: its pattern with <case> and <method> filled in.
std::string case_figure_file(const CatalogueFigure& figure, const std::string& case_name,
                             const std::string& method = "");

// Every file the catalogue gives for these inputs, in `figures` order.
std::vector<PlannedFigure> plan_figures(const FigureAvailability& availability);

// The FigureInput bits of `needs` that `have` lacks, as the reason of the first ("" if none).
std::string missing_input_reason(unsigned needs, unsigned have, const std::string& model_reason);

// Whether the plan says `file` is written (false for a file it does not list).
bool planned_written(const std::vector<PlannedFigure>& plan, const std::string& file);

}  // namespace lm

#include "render/figures/catalogue.h"

#include <stdexcept>

namespace lm {

namespace {

// Why a figure is skipped, per input it lacks (k_input_model's reason is the run's own).
const char* input_reason(unsigned input) {
    switch (input) {
        case k_input_history:
            return "no training history (history.csv)";
        case k_input_frames:
            return "no data set frames";
        case k_input_frame_latents:
            return "no encoded frames (latent.csv)";
        case k_input_layers:
            return "no model description";
        case k_input_map:
            return "no floor plan (floorplan.json) and no poses";
        case k_input_route_frames:
            return "no data set frames for the route";
        case k_input_ideal_frames:
            return "no ideal route frames";
        case k_input_ideal_path:
            return "no ideal path";
        case k_input_distdiff:
            return "no distance differences in the plan";
        case k_input_neighbours_image:
        case k_input_neighbours_latent:
            return "no neighbour distances in the plan";
        case k_input_poses:
            return "no poses";
        case k_input_descent_history:
            return "no descent planner history";
        case k_input_latent:
            return "no encoded frames (latent.csv)";
        case k_input_benchmark:
            return "no benchmark (benchmark.json)";
        case k_input_ablation:
            return "no ablation (ablation.json)";
        default:
            return "missing input";
    }
}

std::string replaced(std::string text, const std::string& marker, const std::string& value) {
    const auto at = text.find(marker);
    if (at != std::string::npos) text.replace(at, marker.size(), value);
    return text;
}

bool per_case(const CatalogueFigure& figure) {
    return figure.scope == FigureScope::plan || figure.scope == FigureScope::plan_case;
}

// The per-case block of the catalogue, for every case: each plan's route, then the case's own.
void plan_cases(const std::vector<const CatalogueFigure*>& block, const FigureAvailability& a,
                std::vector<PlannedFigure>& out) {
    if (a.cases.empty()) {
        out.push_back({block.front(), "route-*.png", "no plans (plans/*.json)"});
        return;
    }
    for (std::size_t c = 0; c < a.cases.size(); ++c) {
        const CaseInputs& inputs = a.cases[c];
        const unsigned have = a.inputs | inputs.inputs;
        for (const CatalogueFigure* figure : block) {
            if (figure->scope == FigureScope::plan_case) {
                out.push_back({figure, case_figure_file(*figure, inputs.name),
                               missing_input_reason(figure->needs, have, a.model_reason), 0, 0,
                               int(c)});
                continue;
            }
            for (std::size_t p = 0; p < inputs.methods.size(); ++p)
                out.push_back({figure, case_figure_file(*figure, inputs.name, inputs.methods[p]),
                               missing_input_reason(figure->needs, have | inputs.plan_inputs[p],
                                                    a.model_reason),
                               0, 0, int(c), int(p)});
        }
    }
}

// Grids over every pair of latent dimensions; without a model, one skipped grid stands for all.
void plan_grids(const CatalogueFigure& figure, const FigureAvailability& a,
                std::vector<PlannedFigure>& out) {
    if (!(a.inputs & k_input_model)) {
        out.push_back({&figure, "grid-d12.png", a.model_reason});
        return;
    }
    for (int i = 0; i < a.latent_dim; ++i)
        for (int j = i + 1; j < a.latent_dim; ++j) {
            const std::string file =
                replaced(replaced(figure.pattern, "<a>", std::to_string(i + 1)), "<b>",
                         std::to_string(j + 1));
            out.push_back({&figure, file, "", i, j});
        }
}

}  // namespace

const std::vector<CatalogueFigure>& figure_catalogue() {
    // clang-format off
    static const std::vector<CatalogueFigure> catalogue = {
        {"loss", "loss.png", FigureScope::run, k_input_history, "Fig 4.1",
         "Training loss per epoch with its reconstruction and KL parts."},
        {"grid", "grid-d<a><b>.png", FigureScope::grid, k_input_model, "Fig C.1",
         "Decoded images on a grid over latent dimensions {dims}, the others fixed; circles mark "
         "representative images found automatically (k-means medoids), which the thesis circled "
         "by hand."},
        {"samples", "samples.png", FigureScope::run, k_input_model,
         "Fig 4.3 (the thesis shows MNIST samples of related work for comparison)",
         "Images decoded from samples of the prior N(0, I)."},
        {"reconstructions", "reconstructions.png", FigureScope::run,
         k_input_model | k_input_frames | k_input_frame_latents,
         "Fig 4.4 (the thesis shows related work's reconstructions)",
         "Training frames beside their reconstructions through encoder and decoder."},
        {"architecture", "architecture.png", FigureScope::run, k_input_layers, "Fig A.1, A.2",
         "The network drawn from the model object: one box per layer with its output shape and "
         "parameter count."},
        {"floorplan", "floorplan.png", FigureScope::run, k_input_map, "Fig 6.1",
         "The floor plan with room names (from floorplan.json)."},
        {"route", "route-<case>-<method>.png", FigureScope::plan, k_input_route_frames,
         "Fig 6.2, 6.8, 6.14",
         "Route planned by <code>{method}</code>: generated images over their nearest real frames "
         "({similarity} similarity); repeated frames are marked.", 0},
        {"route-ideal", "route-<case>-ideal.png", FigureScope::plan_case, k_input_ideal_frames,
         "Fig 6.3, 6.9, 6.15",
         "The ideal route{points}: given with --ideal, or the shortest path through the pose "
         "graph.", 1},
        {"route-reconstructed", "route-<case>-reconstructed.png", FigureScope::plan_case,
         k_input_model | k_input_ideal_path, "Fig 6.4, 6.10, 6.16",
         "The ideal route's frames fed through encoder and decoder.", 2},
        {"distdiff", "distdiff-<case>.png", FigureScope::plan_case, k_input_distdiff,
         "Fig 6.5, 6.11, 6.17",
         "Distance differences along the ideal route: neighbour distance minus the distance to a "
         "random training frame, in image space (left) and latent space (right); zero marked. "
         "Negative means neighbours are closer than random pairs.", 3},
        {"neighbours-image", "neighbours-image-<case>.png", FigureScope::plan_case,
         k_input_neighbours_image, "Fig 6.6, 6.12, 6.18",
         "Distances between neighbouring images: planned route (blue) against the ideal route "
         "(red), shared bins.", 4},
        {"neighbours-latent", "neighbours-latent-<case>.png", FigureScope::plan_case,
         k_input_neighbours_latent, "Fig 6.7, 6.13, 6.19",
         "Distances between neighbouring latent points: planned path (left) and ideal path "
         "(right).", 5},
        {"overlay", "overlay-<case>.png", FigureScope::plan_case, k_input_poses, "",
         "{map} with each planner's route as numbered frames in order; steps over {step} in red, "
         "the ideal route dashed, start and goal marked."},
        {"convergence", "convergence-<case>.png", FigureScope::plan_case, k_input_descent_history,
         "", "Path length and curve energy per sweep of the descent planners."},
        {"latent-map", "latent-map.png", FigureScope::run, k_input_latent, "",
         "Encoded training frames (two latent dimensions or PCA) coloured by room, the tour order "
         "as a thin line, planned paths on top."},
        {"benchmark", "benchmark.png", FigureScope::run, k_input_benchmark, "",
         "Success, SPL and SPL over the shortcut pairs per planner; planning time."},
        {"ablation", "ablation.png", FigureScope::run, k_input_ablation, "",
         "Success, SPL and SPL over the shortcut pairs for each map, per house."},
    };
    // clang-format on
    return catalogue;
}

const CatalogueFigure& catalogue_figure(std::string_view id) {
    for (const auto& figure : figure_catalogue())
        if (figure.id == id) return figure;
    throw std::out_of_range("no catalogue figure '" + std::string(id) + "'");
}

std::string missing_input_reason(unsigned needs, unsigned have, const std::string& model_reason) {
    for (unsigned input = 1; input != 0 && input <= needs; input <<= 1)
        if ((needs & input) && !(have & input))
            return input == k_input_model ? model_reason : input_reason(input);
    return "";
}

std::string case_figure_file(const CatalogueFigure& figure, const std::string& case_name,
                             const std::string& method) {
    return replaced(replaced(figure.pattern, "<case>", case_name), "<method>", method);
}

std::vector<PlannedFigure> plan_figures(const FigureAvailability& a) {
    std::vector<PlannedFigure> out;
    const auto& catalogue = figure_catalogue();
    for (std::size_t i = 0; i < catalogue.size(); ++i) {
        const CatalogueFigure& figure = catalogue[i];
        if (per_case(figure)) {
            std::vector<const CatalogueFigure*> block;
            for (; i < catalogue.size() && per_case(catalogue[i]); ++i)
                block.push_back(&catalogue[i]);
            --i;
            plan_cases(block, a, out);
        } else if (figure.scope == FigureScope::grid) {
            plan_grids(figure, a, out);
        } else {
            out.push_back({&figure, figure.pattern,
                           missing_input_reason(figure.needs, a.inputs, a.model_reason)});
        }
    }
    return out;
}

bool planned_written(const std::vector<PlannedFigure>& plan, const std::string& file) {
    for (const auto& figure : plan)
        if (figure.file == file) return figure.reason.empty();
    return false;
}

}  // namespace lm

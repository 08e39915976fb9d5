// Reads a run folder into the plain figure inputs of render/figures (RunFigureInputs):
// history, model (load_vae), latent.csv, the data set's frames/poses/floor plan, plans and
// benchmark. Absent files leave their part empty (figures are then skipped); a file that is
// present but damaged throws InputError naming the file (and the field or line).
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/model/vae.h"
#include "render/figures/catalogue.h"
#include "render/figures/run_figures.h"
#include "report/run_folder.h"  // read_latent_means

namespace lm {

struct FiguresRun {
    std::optional<Vae> vae;
    MatrixRf frames;
    RunFigureInputs inputs;          // points into vae and frames
    std::vector<std::string> notes;  // why some inputs are missing (frames of another size, …)
};

std::unique_ptr<FiguresRun> load_figures_run(const std::filesystem::path& run);

// One plan file (read_plan) → figure data. throws InputError "<file>: field '<f>': expected …".
PlanFigureData plan_figure_data(const PlanFile& plan);

// Whether `figures` can read the data set's frames: PNG files at the model's size.
bool frames_usable(const RunFolder& run);

// What `figures` finds to draw in the run, judged from its files alone (the model and frames
// are not loaded): `report` requires a figure only when plan_figures() says it is written.
FigureAvailability figure_availability(const RunFolder& run);

}  // namespace lm

// Every catalogue figure of one run, from plain data: the CLI (`latentmap figures`) fills
// RunFigureInputs from a run folder, the render benchmark and the tests fill it synthetically.
// A figure whose inputs are absent is skipped with the reason (no poses → no overlay).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/data/floorplan.h"
#include "core/data/poses.h"
#include "core/model/vae.h"
#include "render/figures/figures.h"

namespace lm {

// One plan file's figure data (RUN/plans/<from>-<to>-<label>.json).
struct PlanFigureData {
    std::string name;  // case name, or "<from>-<to>"
    std::string method;
    std::string label;  // plan_label (core/data/run_folder.h): names its figures and legends
    MatrixRf path;      // N x latent
    std::vector<int> route, ideal_route;  // 1-based frame numbers
    MatrixRf ideal_path;                  // encoder means of the ideal route
    std::vector<double> distdiff_image, distdiff_latent;
    std::vector<double> route_image, ideal_image, route_latent, ideal_latent;
    std::vector<double> history_length, history_energy;
};

struct RunFigureInputs {
    std::string run_name;
    std::vector<EpochRow> history;
    const LatentDecoder* decoder = nullptr;  // absent → no decoded figures
    TileShape shape;
    std::vector<LayerSummary> layers;
    std::vector<int> input_shape;      // C, H, W
    const MatrixRf* frames = nullptr;  // data set frames, CHW rows (absent → no real-frame strips)
    MatrixRf latent_mu;                // latent.csv means, one row per frame (may be empty)
    std::vector<Pose> poses;           // one per frame, or empty
    std::optional<FloorPlan> floorplan;
    std::vector<PlanFigureData> plans;
    std::vector<BenchmarkRow> benchmark;
    std::vector<AblationPanel> ablation;  // RUN/ablation.json, or empty
    int grid_n = 15;
    std::uint64_t seed = 1;
};

struct FigureOutcome {
    std::string name;  // file name, e.g. "grid-d12.png"
    bool written = false;
    std::string reason;  // why skipped
    double seconds = 0;  // building its data + drawing and writing it (drawing may overlap others)
};

// One catalogue figure's data, built and not yet drawn.
struct BuiltFigure {
    std::string name;  // "loss.png"; its SVG is the same stem with ".svg"
    FigureSpec spec;
    PngText text;             // "figure", "run", "parameters" and the caller's keys
    std::size_t outcome = 0;  // index into RunFigureSet::outcomes
    double build_seconds = 0;
};
struct RunFigureSet {
    std::vector<FigureOutcome> outcomes;  // one per catalogue entry tried, written = false
    std::vector<BuiltFigure> figures;     // those whose inputs exist, catalogue order
};
// Builds the data of every figure the inputs allow (decoding included), drawing nothing.
RunFigureSet build_run_figures(const RunFigureInputs& inputs, const PngText& text);

// Which files a figure is written as: PNG (tEXt chunks) and/or SVG (the same drawing as a
// vector document, metadata in its <desc>).
struct FigureFormats {
    bool png = true, svg = false;
};

// Renders every figure the inputs allow into `folder` (created when missing), in each format
// asked, both from the one spec built per figure; a figure's file in a format not asked for
// is removed (it would be stale). `text` is added to each file's metadata besides "figure".
// Figure data is built on the calling thread; drawing and writing run on up to two threads,
// with the same bytes as on one. requires: formats.png or formats.svg.
// ensures: one outcome per catalogue entry tried. throws: the first write failure.
std::vector<FigureOutcome> render_run_figures(const RunFigureInputs& inputs,
                                              const std::filesystem::path& folder,
                                              const PngText& text,
                                              const FigureFormats& formats = {});

// The decoder's tile shape check: output_dim == C*H*W.
bool decoder_matches(const LatentDecoder& decoder, const TileShape& shape);

}  // namespace lm

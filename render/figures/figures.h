// One builder per catalogue figure (docs/design.md "Figure catalogue"): plain data in, a
// FigureSpec out (tests inspect it without GL), then save_figure renders it to a PNG with
// tEXt chunks. Builders that need a model take a LatentDecoder (never the Vae type), so a
// fake decoder tests them. Images are CHW rows as the data set and decoders produce them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/common/image.h"
#include "core/data/floorplan.h"
#include "core/model/vae.h"
#include "core/nav/evaluate.h"
#include "core/nav/latent_decoder.h"
#include "render/figures/chart.h"
#include "render/gl/png.h"

namespace lm {

// Size of the images a decoder produces (CHW rows).
struct TileShape {
    int width = 60, height = 60, channels = 3;
    int size() const { return width * height * channels; }
};

// A CHW row in [0,1] → an 8-bit HWC image (1 or 3 channels).
Image8 tile_from_row(const float* chw, const TileShape& shape);

// Renders and writes atomically; `text` gets "figure" = spec id when absent.
void save_figure(const std::filesystem::path& path, const FigureSpec& spec, const PngText& text);
// The same figure as an SVG document (render_figure_svg), written atomically; `text` becomes
// its <desc> lines and "figure" its <title>.
void save_figure_svg(const std::filesystem::path& path, const FigureSpec& spec,
                     const PngText& text);

// loss.png — thesis Fig 4.1 / B.1. Left: loss and reconstruction; right: KL.
struct EpochRow {
    int epoch = 0;
    double loss = 0, reconstruction = 0, kl = 0, seconds = 0;
    std::optional<double> temporal;       // time-contrastive part, drawn beside the KL when present
    std::optional<double> discriminator;  // vae-gan: the discriminator's loss, its own panel
};
// A linear axis drawn over the rows from the second on when the first epoch's values lie so
// far above them that the rest would fill less than a third of the axis (the first epoch's
// loss is often many times the rest); the figure then says which values it left out.
FigureSpec loss_figure(const std::vector<EpochRow>& history, bool log_y);
struct LossRange {
    bool first_left_out = false;  // when true, lo..hi is the range of the rows after the first
    double lo = 0, hi = 0;
};
// `series`: one panel's curves, values in epoch order. requires: equal lengths.
LossRange loss_y_range(const std::vector<std::vector<double>>& series);

// grid-d<a><b>.png — thesis Fig 4.2, C.1, C.2, B.2.
enum class GridMapping { inverse_cdf, raw };
struct GridOptions {
    int dim_a = 0, dim_b = 1;  // 0-based latent dimensions on x and y
    int n = 15;
    double lo = 0.05, hi = 0.95;  // linspace range before mapping
    GridMapping mapping = GridMapping::inverse_cdf;
    int representatives = 6;  // k of k-means; 0 = no circles
    std::uint64_t seed = 1;
    int scale = 2;  // tile magnification
};
// Standard normal quantile (inverse CDF), by bisection on erfc; requires 0 < p < 1.
double normal_quantile(double p);
// The n axis values: linspace(lo, hi, n), mapped through normal_quantile when asked.
std::vector<double> grid_values(const GridOptions& options);
// All n*n latent points, row-major: row r (dim_b value r, top = largest), column c (dim_a value c).
MatrixRf grid_latents(int latent_dim, const GridOptions& options);
struct GridFigure {
    FigureSpec spec;
    std::vector<int> representatives;  // tile indices (row * n + column) that are circled
};
GridFigure grid_figure(const LatentDecoder& decoder, const TileShape& shape,
                       const GridOptions& options);
// Same, from already-decoded rows (n*n rows in grid_latents order).
GridFigure grid_figure_from_images(const MatrixRf& decoded, const TileShape& shape,
                                   const GridOptions& options);

// samples.png — decoded draws from the prior N(0, I).
MatrixRf prior_samples(int latent_dim, int count, std::uint64_t seed);
FigureSpec samples_figure(const MatrixRf& decoded, const TileShape& shape, int columns,
                          int scale = 2);

// reconstructions-compare.png (latentmap compare of a bce and a vae-gan run; thesis Fig 4.4's
// kind): frames in the top row, below them each model's reconstructions, one titled row each.
struct ReconstructionRow {
    std::string title;
    MatrixRf images;  // one per frame
};
FigureSpec reconstructions_compare_figure(const MatrixRf& frames,
                                          const std::vector<ReconstructionRow>& rows,
                                          const std::vector<int>& frame_numbers,
                                          const TileShape& shape, int scale = 2);

// reconstructions.png — frames (top) above their reconstructions (bottom), frame numbers.
FigureSpec reconstructions_figure(const MatrixRf& frames, const MatrixRf& reconstructions,
                                  const std::vector<int>& frame_numbers, const TileShape& shape,
                                  int scale = 2);

// architecture.png — thesis Fig A.1/A.2, drawn from Vae::describe().
FigureSpec architecture_figure(const std::vector<LayerSummary>& layers,
                               const std::vector<int>& input_shape);

// floorplan.png — thesis Fig 6.1.
FigureSpec floorplan_figure(const FloorPlan& plan);
// floorplan.png of a data set with poses but no floor plan: the tour's ground positions seen
// from above, coloured by frame number, with a scale bar. requires: tour not empty.
FigureSpec trajectory_figure(const std::vector<Vec2>& tour);

// route-….png — thesis Fig 6.2–6.4: blocks of tiles (10 per row), each tile captioned.
struct TileBlock {
    std::string title;
    std::vector<Image8> tiles;
    std::vector<std::string> captions;
    std::vector<bool> marked;  // drawn with an orange frame (a repeated frame)
};
FigureSpec route_strip_figure(const std::string& title, const std::vector<TileBlock>& blocks,
                              int columns = 10, int scale = 2);
// Real frames of a route with "#frame" captions; a frame equal to its predecessor is marked.
TileBlock route_frames_block(const std::string& title, const MatrixRf& frames,
                             const std::vector<int>& route, const TileShape& shape);
// Decoded images of a path with step numbers as captions.
TileBlock decoded_block(const std::string& title, const MatrixRf& decoded, const TileShape& shape);

// distdiff-<case>.png — thesis Fig 6.5: two histograms with the zero marked.
FigureSpec distdiff_figure(const std::vector<double>& image, const std::vector<double>& latent,
                           const std::string& title);
// neighbours-image-<case>.png — Fig 6.6: route (blue) vs ideal (red), shared bins, legend.
FigureSpec neighbours_image_figure(const std::vector<double>& route,
                                   const std::vector<double>& ideal, const std::string& title,
                                   Normalization normalization = Normalization::count);
// neighbours-latent-<case>.png — Fig 6.7: route (left) and ideal (right) panels, shared bins and y
// range.
FigureSpec neighbours_latent_figure(const std::vector<double>& route,
                                    const std::vector<double>& ideal, const std::string& title,
                                    Normalization normalization = Normalization::count);

// overlay-<case>.png — floor plan with each planner's route (one panel per planner).
struct PlannedRoute {
    std::string method;
    std::vector<Vec2> positions;  // ground positions of the route's frames, metres, in order
};
FigureSpec overlay_figure(const FloorPlan& plan, const std::vector<PlannedRoute>& routes,
                          const std::vector<Vec2>& ideal, const std::string& title,
                          double jump_m = PoseGraphOptions{}.max_step_m);
// The map under the routes: the floor plan, or without one the tour seen from above (its
// ground positions in frame order, as trajectory_figure draws them, paler).
struct MapBase {
    std::optional<FloorPlan> plan;
    std::vector<Vec2> tour;  // used when plan is empty; requires: not empty then
};
FigureSpec overlay_figure(const MapBase& base, const std::vector<PlannedRoute>& routes,
                          const std::vector<Vec2>& ideal, const std::string& title,
                          double jump_m = PoseGraphOptions{}.max_step_m);

// latent-map.png — encoded frames in two dims (or the first two principal components).
// A planned latent path on the map: one colour per planner, one dash per start/goal pair.
struct LatentMapPath {
    std::string method, pair;  // e.g. "gd-length", "case1"
    MatrixRf path;             // N x latent
};
struct LatentMapInput {
    MatrixRf mu;                       // frames x latent
    std::vector<std::string> rooms;    // one per frame, or empty (then coloured by tour position)
    std::vector<LatentMapPath> paths;  // every plan's path
    int dim_a = 0, dim_b = 1;
    bool pca = false;  // project on the first two principal components instead
};
FigureSpec latent_map_figure(const LatentMapInput& input);

// convergence-<case>.png — path length and energy per sweep of the descent planners.
struct ConvergenceSeries {
    std::string method;
    std::vector<double> length, energy;
};
FigureSpec convergence_figure(const std::vector<ConvergenceSeries>& series,
                              const std::string& title);

// benchmark.png — per planner: success (followable rate), SPL and SPL over the shortcut
// pairs, as fractions; ms per plan.
struct BenchmarkRow {
    std::string method;
    double followable_rate = 0, median_distinct_ratio = 0, ms_per_plan = 0;
    bool has_followable = true;  // false when the run had no poses
    std::optional<double> spl, spl_shortcut;
};
FigureSpec benchmark_figure(const std::vector<BenchmarkRow>& rows);

// ablation.png — one panel per house; its rows (thesis VAE, + verified shortcuts, ...) as
// BenchmarkRows whose method is the row's label.
struct AblationPanel {
    std::string house;
    std::vector<BenchmarkRow> rows;
};
FigureSpec ablation_figure(const std::vector<AblationPanel>& panels);

}  // namespace lm

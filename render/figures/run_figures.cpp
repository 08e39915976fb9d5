#include "render/figures/run_figures.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <map>
#include <string_view>
#include <thread>

#include "core/common/error.h"
#include "core/nav/planner.h"
#include "render/figures/catalogue.h"
#include "render/figures/figures_common.h"
#include "render/gl/context.h"

namespace lm {

bool decoder_matches(const LatentDecoder& decoder, const TileShape& shape) {
    return decoder.output_dim() == shape.size();
}

namespace {

// A strip shows at most 50 tiles (5 rows of 10); longer routes (graph routes keep every
// frame) are shown as 50 evenly spaced frames, first and last included.
constexpr std::size_t k_strip_tiles = 50;
std::vector<int> strip_frames(const std::vector<int>& route) {
    if (route.size() <= k_strip_tiles) return route;
    std::vector<int> out;
    for (std::size_t i = 0; i < k_strip_tiles; ++i)
        out.push_back(route[i * (route.size() - 1) / (k_strip_tiles - 1)]);
    return out;
}
std::string strip_title(const std::string& title, const std::vector<int>& route) {
    if (route.size() <= k_strip_tiles) return title;
    return title + " (" + std::to_string(k_strip_tiles) + " of " + std::to_string(route.size()) +
           ", evenly spaced)";
}

bool route_in_range(const std::vector<int>& route, Eigen::Index frames) {
    for (int f : route)
        if (f < 1 || f > frames) return false;
    return !route.empty();
}

}  // namespace

namespace {

// A built figure waiting to be drawn and written in the asked formats.
struct DrawJob {
    const BuiltFigure* figure = nullptr;
    std::filesystem::path folder;
    FigureFormats formats;
    double draw_seconds = 0;
    std::exception_ptr error;
};

// Writes one figure in each asked format from the same spec; the file of a format not asked
// for is removed, so RUN/figures never pairs a figure with a stale drawing of an older run.
void draw_and_write(const DrawJob& job) {
    const std::filesystem::path png = job.folder / job.figure->name;
    std::filesystem::path svg = png;
    svg.replace_extension(".svg");
    std::error_code ec;
    if (job.formats.png)
        save_figure(png, job.figure->spec, job.figure->text);
    else
        std::filesystem::remove(png, ec);
    if (job.formats.svg)
        save_figure_svg(svg, job.figure->spec, job.figure->text);
    else
        std::filesystem::remove(svg, ec);
}

// Draws and writes the jobs on up to two threads (each with its own GL context and glyph
// cache); every figure's bytes are the same on any thread. The first failure in catalogue
// order is rethrown after all threads finish.
void draw_jobs(std::vector<DrawJob>& jobs) {
    const unsigned threads = std::clamp<unsigned>(std::thread::hardware_concurrency(), 1, 2);
    rasterise_in_calling_thread();  // before the threads: each makes its own context
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t j = next++; j < jobs.size(); j = next++) {
            const auto start = std::chrono::steady_clock::now();
            try {
                draw_and_write(jobs[j]);
            } catch (...) {
                jobs[j].error = std::current_exception();
            }
            jobs[j].draw_seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < std::min<std::size_t>(threads, jobs.size()); ++t)
        pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    for (const auto& job : jobs)
        if (job.error) std::rethrow_exception(job.error);
}

}  // namespace

namespace {

// A case's plans (those sharing a start/goal pair), in figure_preference order.
struct PlanCase {
    std::string name;
    std::vector<const PlanFigureData*> plans;  // the first is the lead plan
};

// Plans grouped by case, in first-seen order.
std::vector<PlanCase> plan_cases(const std::vector<PlanFigureData>& plans) {
    std::vector<PlanCase> cases;
    for (const auto& p : plans) {
        auto it = std::find_if(cases.begin(), cases.end(),
                               [&](const PlanCase& c) { return c.name == p.name; });
        if (it == cases.end()) it = cases.insert(cases.end(), PlanCase{p.name, {}});
        it->plans.push_back(&p);
    }
    for (auto& c : cases)
        std::stable_sort(c.plans.begin(), c.plans.end(), [](auto* a, auto* b) {
            return figure_preference(a->method) < figure_preference(b->method);
        });
    return cases;
}

// The catalogue inputs these figure inputs hold (render/figures/catalogue.h).
FigureAvailability figure_availability(const RunFigureInputs& in,
                                       const std::vector<PlanCase>& cases) {
    FigureAvailability a;
    const bool decoder = in.decoder && decoder_matches(*in.decoder, in.shape);
    const bool frames = in.frames && in.frames->rows() > 0 && in.frames->cols() == in.shape.size();
    const Eigen::Index frame_count = frames ? in.frames->rows() : 0;
    const int k = decoder ? in.decoder->latent_dim() : 0;
    a.model_reason =
        in.decoder ? "the model's output does not match the frame size" : "no model (model.lmv)";
    a.latent_dim = k;
    const auto bit = [](bool present, unsigned input) { return present ? input : 0u; };
    const Eigen::Index latent_rows = in.latent_mu.rows();
    a.inputs =
        bit(!in.history.empty(), k_input_history) | bit(decoder, k_input_model) |
        bit(frames, k_input_frames) |
        bit(latent_rows > 0 && (!frames || latent_rows == frame_count) && in.latent_mu.cols() == k,
            k_input_frame_latents) |
        bit(!in.layers.empty(), k_input_layers) |
        bit(in.floorplan || !in.poses.empty(), k_input_map) |
        bit(!in.poses.empty(), k_input_poses) | bit(latent_rows > 0, k_input_latent) |
        bit(!in.benchmark.empty(), k_input_benchmark) | bit(!in.ablation.empty(), k_input_ablation);
    for (const PlanCase& c : cases) {
        CaseInputs inputs;
        inputs.name = c.name;
        for (const PlanFigureData* p : c.plans) {
            inputs.methods.push_back(p->label);
            inputs.plan_inputs.push_back(
                bit(frames && route_in_range(p->route, frame_count), k_input_route_frames));
            inputs.inputs |= bit(!p->history_length.empty() || !p->history_energy.empty(),
                                 k_input_descent_history);
        }
        const PlanFigureData& lead = *c.plans.front();
        inputs.inputs |=
            bit(frames && route_in_range(lead.ideal_route, frame_count), k_input_ideal_frames) |
            bit(lead.ideal_path.rows() > 0 && lead.ideal_path.cols() == k, k_input_ideal_path) |
            bit(!lead.distdiff_image.empty() || !lead.distdiff_latent.empty(), k_input_distdiff) |
            bit(!lead.route_image.empty(), k_input_neighbours_image) |
            bit(!lead.route_latent.empty(), k_input_neighbours_latent);
        a.cases.push_back(inputs);
    }
    return a;
}

// Builds the data of each catalogue figure from the run's inputs (decoding runs here).
class FigureBuilder {
  public:
    FigureBuilder(const RunFigureInputs& in, const std::vector<PlanCase>& cases, int latent_dim)
        : in_(in), cases_(cases), k_(latent_dim) {
        // Without a floor plan, the tour's ground positions are the map (floorplan.png, overlays).
        map_.plan = in.floorplan;
        for (const auto& pose : in.poses) map_.tour.push_back({pose.x, pose.y});
    }

    FigureSpec build(const PlannedFigure& f) const {
        using Step = FigureSpec (FigureBuilder::*)(const PlannedFigure&) const;
        static const std::map<std::string_view, Step> steps = {
            {"loss", &FigureBuilder::loss},
            {"grid", &FigureBuilder::grid},
            {"samples", &FigureBuilder::samples},
            {"reconstructions", &FigureBuilder::reconstructions},
            {"architecture", &FigureBuilder::architecture},
            {"floorplan", &FigureBuilder::floorplan},
            {"route", &FigureBuilder::route},
            {"route-ideal", &FigureBuilder::route_ideal},
            {"route-reconstructed", &FigureBuilder::route_reconstructed},
            {"distdiff", &FigureBuilder::distdiff},
            {"neighbours-image", &FigureBuilder::neighbours_image},
            {"neighbours-latent", &FigureBuilder::neighbours_latent},
            {"overlay", &FigureBuilder::overlay},
            {"convergence", &FigureBuilder::convergence},
            {"latent-map", &FigureBuilder::latent_map},
            {"benchmark", &FigureBuilder::benchmark},
            {"ablation", &FigureBuilder::ablation},
        };
        return (this->*steps.at(f.figure->id))(f);
    }

    // The "parameters" text of the figure's file ("" for none).
    std::string parameters(const PlannedFigure& f) const {
        const std::string_view id = f.figure->id;
        if (id == "grid") {
            const GridOptions o = grid_options(f);
            return "n=" + std::to_string(o.n) +
                   " mapping=inverse_cdf range=0.05..0.95 others=0 k=" +
                   std::to_string(o.representatives);
        }
        if (id == "samples") return "count=40 seed=" + std::to_string(in_.seed);
        return "";
    }

  private:
    const PlanCase& plan_case(const PlannedFigure& f) const { return cases_[f.case_index]; }
    const PlanFigureData& lead(const PlannedFigure& f) const { return *plan_case(f).plans.front(); }

    GridOptions grid_options(const PlannedFigure& f) const {
        GridOptions o;
        o.dim_a = f.dim_a;
        o.dim_b = f.dim_b;
        o.n = in_.grid_n;
        o.seed = in_.seed;
        return o;
    }

    FigureSpec loss(const PlannedFigure&) const { return loss_figure(in_.history, false); }

    // Grids over every pair of latent dimensions (thesis Fig 4.2 used dims 3,4; C.1/C.2 1,2).
    FigureSpec grid(const PlannedFigure& f) const {
        return grid_figure(*in_.decoder, in_.shape, grid_options(f)).spec;
    }

    FigureSpec samples(const PlannedFigure&) const {
        return samples_figure(in_.decoder->decode(prior_samples(k_, 40, in_.seed)), in_.shape, 10);
    }

    // Ten frames evenly spaced over the tour beside their decoded means.
    FigureSpec reconstructions(const PlannedFigure&) const {
        const int count = std::min<int>(10, int(in_.frames->rows()));
        std::vector<int> numbers;
        MatrixRf real(count, in_.frames->cols()), mu(count, k_);
        for (int i = 0; i < count; ++i) {
            const int row =
                int(std::lround(double(in_.frames->rows() - 1) * i / std::max(1, count - 1)));
            numbers.push_back(row + 1);
            real.row(i) = in_.frames->row(row);
            mu.row(i) = in_.latent_mu.row(row);
        }
        return reconstructions_figure(real, in_.decoder->decode(mu), numbers, in_.shape);
    }

    FigureSpec architecture(const PlannedFigure&) const {
        return architecture_figure(in_.layers, in_.input_shape);
    }

    FigureSpec floorplan(const PlannedFigure&) const {
        return map_.plan ? floorplan_figure(*map_.plan) : trajectory_figure(map_.tour);
    }

    FigureSpec route(const PlannedFigure& f) const {
        const std::string& name = plan_case(f).name;
        const PlanFigureData& p = *plan_case(f).plans[f.plan_index];
        std::vector<TileBlock> blocks;
        if (in_.decoder && decoder_matches(*in_.decoder, in_.shape) && p.path.rows() > 0 &&
            p.path.cols() == k_)
            blocks.push_back(decoded_block("generated images along the path",
                                           in_.decoder->decode(p.path), in_.shape));
        const std::string title =
            is_graph_planner(p.method) ? "route: the graph's own frames" : "nearest real frames";
        blocks.push_back(route_frames_block(strip_title(title, p.route), *in_.frames,
                                            strip_frames(p.route), in_.shape));
        return route_strip_figure("Route " + name + ", " + p.label, blocks);
    }

    FigureSpec route_ideal(const PlannedFigure& f) const {
        return route_strip_figure("Ideal route " + plan_case(f).name,
                                  {route_frames_block("ideal route (real frames)", *in_.frames,
                                                      lead(f).ideal_route, in_.shape)});
    }

    FigureSpec route_reconstructed(const PlannedFigure& f) const {
        const PlanFigureData& first = lead(f);
        std::vector<TileBlock> blocks{decoded_block("ideal route through encoder and decoder",
                                                    in_.decoder->decode(first.ideal_path),
                                                    in_.shape)};
        const bool frames =
            in_.frames && in_.frames->rows() > 0 && in_.frames->cols() == in_.shape.size();
        if (frames && route_in_range(first.ideal_route, in_.frames->rows()))
            blocks.push_back(route_frames_block("ideal route (real frames)", *in_.frames,
                                                first.ideal_route, in_.shape));
        return route_strip_figure("Reconstructed ideal route " + plan_case(f).name, blocks);
    }

    FigureSpec distdiff(const PlannedFigure& f) const {
        return distdiff_figure(
            lead(f).distdiff_image, lead(f).distdiff_latent,
            "Ideal route " + plan_case(f).name + ": neighbour vs random distances");
    }

    FigureSpec neighbours_image(const PlannedFigure& f) const {
        const PlanFigureData& first = lead(f);
        return neighbours_image_figure(
            first.route_image, first.ideal_image,
            "Neighbour distances in image space, " + plan_case(f).name + " (" + first.label + ")");
    }

    FigureSpec neighbours_latent(const PlannedFigure& f) const {
        const PlanFigureData& first = lead(f);
        return neighbours_latent_figure(
            first.route_latent, first.ideal_latent,
            "Neighbour distances in latent space, " + plan_case(f).name + " (" + first.label + ")");
    }

    // Every planner's route of the case on the map, as ground positions of its frames.
    FigureSpec overlay(const PlannedFigure& f) const {
        std::map<int, Vec2> where;
        for (const auto& pose : in_.poses) where[pose.frame] = {pose.x, pose.y};
        auto positions = [&](const std::vector<int>& route) {
            std::vector<Vec2> v;
            for (int frame : route)
                if (where.count(frame)) v.push_back(where[frame]);
            return v;
        };
        std::vector<PlannedRoute> routes;
        for (const PlanFigureData* p : plan_case(f).plans)
            routes.push_back({p->label, positions(p->route)});
        const std::string on =
            map_.plan ? " on the floor plan" : " on the camera tour seen from above";
        return overlay_figure(map_, routes, positions(lead(f).ideal_route),
                              "Routes for " + plan_case(f).name + on);
    }

    FigureSpec convergence(const PlannedFigure& f) const {
        std::vector<ConvergenceSeries> series;
        for (const PlanFigureData* p : plan_case(f).plans)
            if (!p->history_length.empty() || !p->history_energy.empty())
                series.push_back({p->label, p->history_length, p->history_energy});
        return convergence_figure(series,
                                  "Convergence of the descent planners, " + plan_case(f).name);
    }

    FigureSpec latent_map(const PlannedFigure&) const {
        LatentMapInput m;
        m.mu = in_.latent_mu;
        m.pca = in_.latent_mu.cols() > 2;
        const bool any_room = std::any_of(in_.poses.begin(), in_.poses.end(),
                                          [](const Pose& p) { return !p.room.empty(); });
        if (any_room && in_.poses.size() == std::size_t(in_.latent_mu.rows()))
            for (const auto& pose : in_.poses) m.rooms.push_back(pose.room);
        for (const PlanCase& c : cases_)
            for (const PlanFigureData* p : c.plans)
                if (p->path.cols() == in_.latent_mu.cols())
                    m.paths.push_back({p->label, c.name, p->path});
        return latent_map_figure(m);
    }

    FigureSpec benchmark(const PlannedFigure&) const { return benchmark_figure(in_.benchmark); }
    FigureSpec ablation(const PlannedFigure&) const { return ablation_figure(in_.ablation); }

    const RunFigureInputs& in_;
    const std::vector<PlanCase>& cases_;
    const int k_;
    MapBase map_;
};

}  // namespace

RunFigureSet build_run_figures(const RunFigureInputs& in, const PngText& text) {
    const std::vector<PlanCase> cases = plan_cases(in.plans);
    const FigureAvailability available = figure_availability(in, cases);
    const FigureBuilder builder(in, cases, available.latent_dim);
    RunFigureSet set;
    for (const PlannedFigure& planned : plan_figures(available)) {
        FigureOutcome outcome;
        outcome.name = planned.file;
        outcome.reason = planned.reason;
        if (planned.reason.empty()) {
            // The figure's data now (decoding included, one call at a time); drawing waits.
            const auto start = std::chrono::steady_clock::now();
            BuiltFigure figure;
            figure.outcome = set.outcomes.size();
            figure.name = planned.file;
            figure.text = text;
            figure.text["figure"] = planned.file.substr(0, planned.file.size() - 4);
            if (!in.run_name.empty()) figure.text["run"] = in.run_name;
            const std::string parameters = builder.parameters(planned);
            if (!parameters.empty()) figure.text["parameters"] = parameters;
            figure.spec = builder.build(planned);
            figure.build_seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            set.figures.push_back(std::move(figure));
        }
        set.outcomes.push_back(outcome);
    }
    return set;
}

std::vector<FigureOutcome> render_run_figures(const RunFigureInputs& in,
                                              const std::filesystem::path& folder,
                                              const PngText& text, const FigureFormats& formats) {
    LM_CHECK(formats.png || formats.svg, "at least one figure format");
    std::filesystem::create_directories(folder);
    RunFigureSet set = build_run_figures(in, text);
    std::vector<DrawJob> jobs;
    for (const auto& figure : set.figures) {
        DrawJob job;
        job.figure = &figure;
        job.folder = folder;
        job.formats = formats;
        jobs.push_back(std::move(job));
    }
    draw_jobs(jobs);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
        FigureOutcome& o = set.outcomes[set.figures[j].outcome];
        o.written = true;
        o.seconds = set.figures[j].build_seconds + jobs[j].draw_seconds;
    }
    return set.outcomes;
}

}  // namespace lm

#include "render/figures/run_figures.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <map>
#include <set>
#include <thread>

#include "core/common/error.h"
#include "core/nav/planner.h"
#include "render/figures/figures_common.h"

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

RunFigureSet build_run_figures(const RunFigureInputs& in, const PngText& text) {
    RunFigureSet set;
    std::vector<FigureOutcome>& out = set.outcomes;
    // Builds the figure's data now (decoding runs here, one call at a time); drawing waits.
    auto emit = [&](const std::string& name, const std::string& missing,
                    const std::function<FigureSpec()>& build, const std::string& parameters = "") {
        FigureOutcome o;
        o.name = name;
        if (!missing.empty()) {
            o.reason = missing;
            out.push_back(o);
            return;
        }
        const auto start = std::chrono::steady_clock::now();
        BuiltFigure figure;
        figure.outcome = out.size();
        figure.name = name;
        figure.text = text;
        figure.text["figure"] = name.substr(0, name.size() - 4);
        if (!in.run_name.empty()) figure.text["run"] = in.run_name;
        if (!parameters.empty()) figure.text["parameters"] = parameters;
        figure.spec = build();
        figure.build_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        set.figures.push_back(std::move(figure));
        out.push_back(o);
    };
    const bool decoder = in.decoder && decoder_matches(*in.decoder, in.shape);
    const std::string no_model =
        in.decoder ? "the model's output does not match the frame size" : "no model (model.lmv)";
    const bool frames = in.frames && in.frames->rows() > 0 && in.frames->cols() == in.shape.size();

    emit("loss.png", in.history.empty() ? "no training history (history.csv)" : "",
         [&] { return loss_figure(in.history, false); });

    // Grids over every pair of latent dimensions (thesis Fig 4.2 used dims 3,4; C.1/C.2 dims 1,2).
    const int k = decoder ? in.decoder->latent_dim() : 0;
    if (!decoder) emit("grid-d12.png", no_model, nullptr);
    for (int a = 0; a < k; ++a)
        for (int b = a + 1; b < k; ++b) {
            GridOptions o;
            o.dim_a = a;
            o.dim_b = b;
            o.n = in.grid_n;
            o.seed = in.seed;
            const std::string name =
                "grid-d" + std::to_string(a + 1) + std::to_string(b + 1) + ".png";
            emit(
                name, "", [&] { return grid_figure(*in.decoder, in.shape, o).spec; },
                "n=" + std::to_string(o.n) + " mapping=inverse_cdf range=0.05..0.95 others=0 k=" +
                    std::to_string(o.representatives));
        }
    emit(
        "samples.png", decoder ? "" : no_model,
        [&] {
            return samples_figure(in.decoder->decode(prior_samples(k, 40, in.seed)), in.shape, 10);
        },
        "count=40 seed=" + std::to_string(in.seed));
    const bool latent =
        in.latent_mu.rows() > 0 && (!frames || in.latent_mu.rows() == in.frames->rows());
    emit("reconstructions.png",
         !decoder                              ? no_model
         : !frames                             ? "no data set frames"
         : !latent || in.latent_mu.cols() != k ? "no encoded frames (latent.csv)"
                                               : "",
         [&] {
             const int count = std::min<int>(10, int(in.frames->rows()));
             std::vector<int> numbers;
             MatrixRf real(count, in.frames->cols()), mu(count, k);
             for (int i = 0; i < count; ++i) {
                 const int row =
                     int(std::lround(double(in.frames->rows() - 1) * i / std::max(1, count - 1)));
                 numbers.push_back(row + 1);
                 real.row(i) = in.frames->row(row);
                 mu.row(i) = in.latent_mu.row(row);
             }
             return reconstructions_figure(real, in.decoder->decode(mu), numbers, in.shape);
         });
    emit("architecture.png", in.layers.empty() ? "no model description" : "",
         [&] { return architecture_figure(in.layers, in.input_shape); });
    // Without a floor plan, the tour's ground positions are the map (floorplan.png and overlays).
    MapBase map;
    map.plan = in.floorplan;
    for (const auto& pose : in.poses) map.tour.push_back({pose.x, pose.y});
    const bool has_map = map.plan || !map.tour.empty();
    emit("floorplan.png", has_map ? "" : "no floor plan (floorplan.json) and no poses",
         [&] { return map.plan ? floorplan_figure(*map.plan) : trajectory_figure(map.tour); });

    // Plans, grouped by case.
    std::vector<std::string> cases;
    std::map<std::string, std::vector<const PlanFigureData*>> by_case;
    for (const auto& p : in.plans) {
        if (!by_case.count(p.name)) cases.push_back(p.name);
        by_case[p.name].push_back(&p);
    }
    for (auto& [name, plans] : by_case)
        std::stable_sort(plans.begin(), plans.end(), [](auto* a, auto* b) {
            return figure_preference(a->method) < figure_preference(b->method);
        });
    for (const auto& name : cases) {
        const auto& plans = by_case[name];
        for (const PlanFigureData* p : plans) {
            const bool ok = frames && route_in_range(p->route, in.frames->rows());
            emit("route-" + name + "-" + p->method + ".png",
                 ok ? "" : "no data set frames for the route", [&] {
                     std::vector<TileBlock> blocks;
                     if (decoder && p->path.rows() > 0 && p->path.cols() == k)
                         blocks.push_back(decoded_block("generated images along the path",
                                                        in.decoder->decode(p->path), in.shape));
                     const std::string title = is_graph_planner(p->method)
                                                   ? "route: the graph's own frames"
                                                   : "nearest real frames";
                     blocks.push_back(route_frames_block(strip_title(title, p->route), *in.frames,
                                                         strip_frames(p->route), in.shape));
                     return route_strip_figure("Route " + name + ", " + p->method, blocks);
                 });
        }
        const PlanFigureData& first = *plans.front();
        const bool ideal_ok = frames && route_in_range(first.ideal_route, in.frames->rows());
        emit("route-" + name + "-ideal.png", ideal_ok ? "" : "no ideal route frames", [&] {
            return route_strip_figure("Ideal route " + name,
                                      {route_frames_block("ideal route (real frames)", *in.frames,
                                                          first.ideal_route, in.shape)});
        });
        emit("route-" + name + "-reconstructed.png",
             !decoder                                                       ? no_model
             : first.ideal_path.rows() == 0 || first.ideal_path.cols() != k ? "no ideal path"
                                                                            : "",
             [&] {
                 std::vector<TileBlock> blocks{
                     decoded_block("ideal route through encoder and decoder",
                                   in.decoder->decode(first.ideal_path), in.shape)};
                 if (ideal_ok)
                     blocks.push_back(route_frames_block("ideal route (real frames)", *in.frames,
                                                         first.ideal_route, in.shape));
                 return route_strip_figure("Reconstructed ideal route " + name, blocks);
             });
        emit("distdiff-" + name + ".png",
             first.distdiff_image.empty() && first.distdiff_latent.empty()
                 ? "no distance differences in the plan"
                 : "",
             [&] {
                 return distdiff_figure(first.distdiff_image, first.distdiff_latent,
                                        "Ideal route " + name + ": neighbour vs random distances");
             });
        emit("neighbours-image-" + name + ".png",
             first.route_image.empty() ? "no neighbour distances in the plan" : "", [&] {
                 return neighbours_image_figure(
                     first.route_image, first.ideal_image,
                     "Neighbour distances in image space, " + name + " (" + first.method + ")");
             });
        emit("neighbours-latent-" + name + ".png",
             first.route_latent.empty() ? "no neighbour distances in the plan" : "", [&] {
                 return neighbours_latent_figure(
                     first.route_latent, first.ideal_latent,
                     "Neighbour distances in latent space, " + name + " (" + first.method + ")");
             });
        emit("overlay-" + name + ".png", in.poses.empty() ? "no poses" : "", [&] {
            std::map<int, Vec2> where;
            for (const auto& pose : in.poses) where[pose.frame] = {pose.x, pose.y};
            auto positions = [&](const std::vector<int>& route) {
                std::vector<Vec2> v;
                for (int f : route)
                    if (where.count(f)) v.push_back(where[f]);
                return v;
            };
            std::vector<PlannedRoute> routes;
            for (const PlanFigureData* p : plans)
                routes.push_back({p->method, positions(p->route)});
            const std::string on =
                map.plan ? " on the floor plan" : " on the camera tour seen from above";
            return overlay_figure(map, routes, positions(first.ideal_route),
                                  "Routes for " + name + on);
        });
        std::vector<ConvergenceSeries> series;
        for (const PlanFigureData* p : plans)
            if (!p->history_length.empty() || !p->history_energy.empty())
                series.push_back({p->method, p->history_length, p->history_energy});
        emit("convergence-" + name + ".png", series.empty() ? "no descent planner history" : "",
             [&] {
                 return convergence_figure(series, "Convergence of the descent planners, " + name);
             });
    }
    if (cases.empty()) out.push_back({"route-*.png", false, "no plans (plans/*.json)"});

    emit("latent-map.png", in.latent_mu.rows() == 0 ? "no encoded frames (latent.csv)" : "", [&] {
        LatentMapInput m;
        m.mu = in.latent_mu;
        m.pca = in.latent_mu.cols() > 2;
        const bool any_room = std::any_of(in.poses.begin(), in.poses.end(),
                                          [](const Pose& p) { return !p.room.empty(); });
        if (any_room && in.poses.size() == std::size_t(in.latent_mu.rows()))
            for (const auto& pose : in.poses) m.rooms.push_back(pose.room);
        for (const std::string& name : cases)
            for (const PlanFigureData* p : by_case[name])
                if (p->path.cols() == in.latent_mu.cols())
                    m.paths.push_back({p->method, name, p->path});
        return latent_map_figure(m);
    });
    emit("benchmark.png", in.benchmark.empty() ? "no benchmark (benchmark.json)" : "",
         [&] { return benchmark_figure(in.benchmark); });
    emit("ablation.png", in.ablation.empty() ? "no ablation (ablation.json)" : "",
         [&] { return ablation_figure(in.ablation); });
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

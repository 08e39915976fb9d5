// `latentmap bench plan`: planner, graph and matching timings on the thesis network (a
// randomly initialised Vae of the default config: timing does not depend on the weights).
// Targets (issue 4): gd-length 50 points x 50 sweeps < 2 s; one graph query < 10 ms after the
// build; graph build over 1000 frames < 10 s; matching 50 points against 1000 frames < 10 ms.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>

#include "core/model/vae.h"
#include "core/nav/graph.h"
#include "core/nav/planner.h"
#include "core/nav/route.h"
#include "report/cli/commands.h"

namespace lm::cli {

namespace {

using Clock = std::chrono::steady_clock;

template <typename F>
double time_seconds(F&& f, int repeats = 1) {
    const auto start = Clock::now();
    for (int i = 0; i < repeats; ++i) f();
    return std::chrono::duration<double>(Clock::now() - start).count() / repeats;
}

MatrixRf random_matrix(int rows, int cols, std::mt19937& random, float scale) {
    std::normal_distribution<float> normal(0.0f, scale);
    MatrixRf m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(random);
    return m;
}

// Passes every call through to the decoder, counting rows and wall time of its decodes and VJPs:
// what a plan's time is made of (decoded rows × cost per row, VJP rows × cost per row).
class CountingDecoder : public LatentDecoder {
  public:
    explicit CountingDecoder(const LatentDecoder& decoder) : decoder_(decoder) {}
    int latent_dim() const override { return decoder_.latent_dim(); }
    int output_dim() const override { return decoder_.output_dim(); }
    MatrixRf decode(const MatrixRf& z) const override {
        return counted(
            z, decode_rows, decode_s, [&] { return decoder_.decode(z); }, &decode_calls);
    }
    MatrixRf decode_cached(ForwardCache* cache, const MatrixRf& z) const override {
        return counted(
            z, decode_rows, decode_s, [&] { return decoder_.decode_cached(cache, z); },
            &decode_calls);
    }
    MatrixRf vjp(const MatrixRf& z, const MatrixRf& u) const override {
        return counted(z, vjp_rows, vjp_s, [&] { return decoder_.vjp(z, u); });
    }
    MatrixRf jvp(const MatrixRf& z, const MatrixRf& v) const override { return decoder_.jvp(z, v); }
    int max_kept_rows() const override { return decoder_.max_kept_rows(); }
    std::unique_ptr<ForwardCache> make_forward_cache(int slots) const override {
        return decoder_.make_forward_cache(slots);
    }
    bool keep_decoded(ForwardCache& cache, int row, int slot) const override {
        return decoder_.keep_decoded(cache, row, slot);
    }
    MatrixRf vjp_kept(const ForwardCache* cache, const std::vector<int>& slots, const MatrixRf& z,
                      const MatrixRf& u) const override {
        return counted(z, vjp_rows, vjp_s, [&] { return decoder_.vjp_kept(cache, slots, z, u); });
    }

    mutable long decode_rows = 0, decode_calls = 0, vjp_rows = 0;
    mutable double decode_s = 0, vjp_s = 0;

  private:
    template <typename F>
    static MatrixRf counted(const MatrixRf& z, long& rows, double& seconds, F call,
                            long* calls = nullptr) {
        rows += z.rows();
        if (calls) ++*calls;
        MatrixRf out;
        seconds += time_seconds([&] { out = call(); });
        return out;
    }

    const LatentDecoder& decoder_;
};

// One line per measurement as soon as it is taken (stderr), so a slow machine shows progress.
void note(bool json, const char* what, double value, const char* unit) {
    if (!json) std::fprintf(stderr, "  ... %-28s %10.3f %s\n", what, value, unit);
}

// Decode and VJP costs of the bare network, after a warm-up decode.
struct InferenceTimes {
    double decode_batch = 0, decode_single = 0, vjp_single = 0;  // s per call
};

InferenceTimes time_inference(const Vae& vae, const MatrixRf& latents, bool json) {
    InferenceTimes t;
    vae.decode(MatrixRf(latents.topRows(50)));  // warm-up: oneDNN builds its kernels on first use
    t.decode_batch = time_seconds([&] { vae.decode(MatrixRf(latents.topRows(50))); }, 3);
    t.decode_single = time_seconds([&] { vae.decode(MatrixRf(latents.topRows(1))); }, 20);
    note(json, "decode ms/image (batch 50)", 1000 * t.decode_batch / 50, "ms");
    note(json, "decode one image", 1000 * t.decode_single, "ms");
    t.vjp_single = time_seconds(
        [&] { vae.vjp(MatrixRf(latents.topRows(1)), MatrixRf::Ones(1, vae.output_dim())); }, 20);
    note(json, "vjp one image", 1000 * t.vjp_single, "ms");
    return t;
}

// The descent planners on one query: gd-length (counted, then again, then one point per
// call) and gd-energy.
struct DescentTimes {
    double gd_length = 0, gd_length_again = 0, gd_length_sequential = 0, gd_energy = 0;  // s
    int length_sweeps = 0, energy_sweeps = 0, sequential_sweeps = 0;
    long decode_rows = 0, decode_calls = 0, vjp_rows = 0;  // of the counted gd-length plan
    double decode_s = 0, vjp_s = 0;
};

DescentTimes time_descent(const Vae& vae, const PlannerOptions& options, const PlanQuery& query,
                          bool json) {
    DescentTimes t;
    const CountingDecoder counted(vae);
    t.gd_length = time_seconds(
        [&] { t.length_sweeps = make_planner("gd-length", options)->plan(counted, query).sweeps; });
    note(json, "gd-length 50x50", t.gd_length, "s");
    t.decode_rows = counted.decode_rows;
    t.decode_calls = counted.decode_calls;
    t.decode_s = counted.decode_s;
    t.vjp_rows = counted.vjp_rows;
    t.vjp_s = counted.vjp_s;
    // The same plan again, on the same model: what `latentmap benchmark` pays per plan once
    // oneDNN has built its kernels for every batch size and the buffers have grown.
    t.gd_length_again = time_seconds([&] { make_planner("gd-length", options)->plan(vae, query); });
    note(json, "gd-length 50x50, second plan", t.gd_length_again, "s");
    PlannerOptions sequential = options;
    sequential.sequential = true;
    t.gd_length_sequential = time_seconds([&] {
        t.sequential_sweeps = make_planner("gd-length", sequential)->plan(vae, query).sweeps;
    });
    note(json, "gd-length one point per call", t.gd_length_sequential, "s");
    t.gd_energy = time_seconds(
        [&] { t.energy_sweeps = make_planner("gd-energy", options)->plan(vae, query).sweeps; });
    return t;
}

// The latent graph over the frames: its build (decoded and JVP weights) and random queries.
struct GraphTimes {
    double build = 0, build_jvp = 0, query = 0;  // s
    int edges = 0;
};

GraphTimes time_graph(const Vae& vae, const MatrixRf& latents, const PlannerOptions& options,
                      std::mt19937& random, bool json) {
    GraphTimes t;
    GraphOptions graph_options;
    LatentGraph graph;
    t.build = time_seconds([&] { graph = build_latent_graph(vae, latents, graph_options); });
    note(json, "graph build 1000 frames", t.build, "s");
    graph_options.jvp = true;
    t.build_jvp = time_seconds([&] { build_latent_graph(vae, latents, graph_options); });
    t.edges = graph.edge_count();
    auto graph_ptr = std::make_shared<const LatentGraph>(graph);
    const auto graph_planner = make_planner("graph", options, graph_ptr);
    std::uniform_int_distribution<int> pick(0, int(latents.rows()) - 1);
    const int queries = 50;
    t.query = time_seconds(
        [&] {
            PlanQuery q;
            q.from_node = pick(random);
            q.to_node = pick(random);
            q.from = latents.row(q.from_node);
            q.to = latents.row(q.to_node);
            graph_planner->plan(vae, q);
        },
        queries);
    return t;
}

// Matching 50 points against random frames, Euclidean and SSIM (the SSIM time scaled up from 5).
struct MatchTimes {
    double euclidean = 0, ssim = 0;  // s
};

MatchTimes time_matching(const Vae& vae, const VaeConfig& config, const MatrixRf& latents,
                         std::mt19937& random) {
    std::uniform_real_distribution<float> uniform(0, 1);
    MatrixRf images(latents.rows(), vae.output_dim());
    for (Eigen::Index i = 0; i < images.size(); ++i) images.data()[i] = uniform(random);
    const FrameMatcher matcher(images, config.width, config.height, config.channels, latents);
    const MatrixRf points = images.topRows(50) * 0.9f;
    MatchTimes t;
    t.euclidean = time_seconds([&] { matcher.nearest_euclidean(points); }, 20);
    t.ssim = time_seconds([&] { matcher.nearest_ssim(points.topRows(5)); }) / 5.0 * 50.0;
    return t;
}

nlohmann::json result_json(const VaeConfig& config, int frames, const InferenceTimes& inference,
                           const DescentTimes& descent, const GraphTimes& graph,
                           const MatchTimes& matching) {
    return {{"network", to_json(config)},
            {"frames", frames},
            {"decode_ms_per_image_batch50", 1000 * inference.decode_batch / 50},
            {"decode_ms_single", 1000 * inference.decode_single},
            {"vjp_ms_single", 1000 * inference.vjp_single},
            {"gd_length_50x50_s", descent.gd_length},
            {"gd_length_sweeps", descent.length_sweeps},
            {"gd_length_50x50_second_s", descent.gd_length_again},
            {"gd_length_decoded_rows", descent.decode_rows},
            {"gd_length_decode_calls", descent.decode_calls},
            {"gd_length_decode_s", descent.decode_s},
            {"gd_length_vjp_rows", descent.vjp_rows},
            {"gd_length_vjp_s", descent.vjp_s},
            {"gd_length_sequential_50x50_s", descent.gd_length_sequential},
            {"gd_length_sequential_sweeps", descent.sequential_sweeps},
            {"gd_energy_50x50_s", descent.gd_energy},
            {"gd_energy_sweeps", descent.energy_sweeps},
            {"graph_build_1000_s", graph.build},
            {"graph_build_1000_jvp_s", graph.build_jvp},
            {"graph_edges", graph.edges},
            {"graph_query_ms", 1000 * graph.query},
            {"match_50x1000_ms", 1000 * matching.euclidean},
            {"match_ssim_50x1000_ms", 1000 * matching.ssim},
            {"targets",
             {{"gd_length_50x50_s", 2.0},
              {"graph_query_ms", 10.0},
              {"graph_build_1000_s", 10.0},
              {"match_50x1000_ms", 10.0}}},
            {"note", "wall-clock on a CPU shared with other processes; noisy"}};
}

void print_result(const InferenceTimes& inference, const DescentTimes& descent,
                  const GraphTimes& graph, const MatchTimes& matching) {
    std::printf("bench plan (thesis network, random weights; CPU shared, numbers are noisy)\n");
    std::printf("  decode, batch of 50        %8.2f ms/image\n",
                1000 * inference.decode_batch / 50);
    std::printf("  decode, one image          %8.2f ms\n", 1000 * inference.decode_single);
    std::printf("  vjp, one image             %8.2f ms\n", 1000 * inference.vjp_single);
    std::printf("  gd-length 50 pts x %2d sw   %8.2f s    (target < 2 s)\n", descent.length_sweeps,
                descent.gd_length);
    std::printf("    of which decodes          %8.2f s    (%ld rows in %ld calls)\n",
                descent.decode_s, descent.decode_rows, descent.decode_calls);
    std::printf("    of which VJPs             %8.2f s    (%ld rows)\n", descent.vjp_s,
                descent.vjp_rows);
    std::printf("  gd-length, the same again  %8.2f s    (second plan in this process)\n",
                descent.gd_length_again);
    std::printf("  gd-length, 1 point/call x %2d %5.2f s    (same updates, no wavefront)\n",
                descent.sequential_sweeps, descent.gd_length_sequential);
    std::printf("  gd-energy 50 pts x %2d sw   %8.2f s\n", descent.energy_sweeps,
                descent.gd_energy);
    std::printf(
        "  graph build, 1000 frames   %8.2f s    (target < 10 s; %d edges, 1 midpoint each)\n",
        graph.build, graph.edges);
    std::printf("  graph build, JVP weights   %8.2f s\n", graph.build_jvp);
    std::printf("  graph query                %8.3f ms   (target < 10 ms)\n", 1000 * graph.query);
    std::printf("  match 50 x 1000 euclidean  %8.3f ms   (target < 10 ms)\n",
                1000 * matching.euclidean);
    std::printf("  match 50 x 1000 ssim       %8.1f ms\n", 1000 * matching.ssim);
}

}  // namespace

nlohmann::json bench_plan(bool json) {
    const VaeConfig config;
    const Vae vae(config, 1);
    std::mt19937 random(7);
    const int frames = 1000;
    const MatrixRf latents = random_matrix(frames, config.latent, random, 1.0f);

    PlannerOptions options;
    options.points = 50;
    options.sweeps = 50;
    options.tolerance = 0;  // force every sweep
    PlanQuery query;
    query.from = latents.row(0);
    query.to = latents.row(1);
    const InferenceTimes inference = time_inference(vae, latents, json);
    const DescentTimes descent = time_descent(vae, options, query, json);
    const GraphTimes graph = time_graph(vae, latents, options, random, json);
    const MatchTimes matching = time_matching(vae, config, latents, random);
    if (!json) print_result(inference, descent, graph, matching);
    return result_json(config, frames, inference, descent, graph, matching);
}

}  // namespace lm::cli

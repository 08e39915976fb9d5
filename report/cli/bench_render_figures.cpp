// Figure timings for `latentmap bench render`: a 15×15 grid slice of the thesis network
// (random weights; 225 decodes plus k-means, drawing and PNG encoding) and every figure of a
// synthetic run (300 frames, 4-d latent, 50-point plans) written to a temporary folder.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include "core/common/version.h"

#include "core/model/vae.h"
#include "render/figures/figures.h"
#include "render/figures/run_figures.h"
#include "render/figures/synthetic.h"
#include "report/cli/commands.h"

namespace lm::cli {

namespace {
double since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

nlohmann::json bench_render_figures(bool json) {
    const VaeConfig config;  // the thesis network: 60×60×3, 32 filters, 256 hidden, latent 4
    const Vae vae(config, 1);
    const TileShape shape{config.width, config.height, config.channels};
    nlohmann::json out;
    out["decoder"] = "lm::Vae, thesis configuration, random (Glorot) weights";

    // Warm-up: the GL context, shaders and glyphs are made once per thread.
    {
        GridOptions o;
        o.n = 2;
        o.representatives = 0;
        encode_png(render_figure(grid_figure(vae, shape, o).spec));
    }
    GridOptions o;
    o.n = 15;
    // The first decode of a batch size builds oneDNN kernels and faults in the activation
    // buffers; a figures run pays that once, for its first grid. Measure it apart.
    auto start = std::chrono::steady_clock::now();
    vae.decode(grid_latents(vae.latent_dim(), o));
    const double cold_decode_s = since(start);
    start = std::chrono::steady_clock::now();
    const MatrixRf decoded = vae.decode(grid_latents(vae.latent_dim(), o));
    const double decode_s = since(start);
    const GridFigure grid = grid_figure_from_images(decoded, shape, o);
    const double layout_s = since(start) - decode_s;
    const Image8 pixels = render_figure(grid.spec);
    const double draw_s = since(start) - decode_s - layout_s;
    const std::string png = encode_png(pixels);
    const double grid_s = since(start);
    out["grid_15x15"] = {{"seconds", grid_s},
                         {"decode_seconds", decode_s},
                         {"first_decode_seconds", cold_decode_s},
                         {"kmeans_and_layout_seconds", layout_s},
                         {"draw_seconds", draw_s},
                         {"png_seconds", grid_s - decode_s - layout_s - draw_s},
                         {"width", pixels.width},
                         {"height", pixels.height},
                         {"limit_seconds", 1.0},
                         {"ok", grid_s < 1.0}};

    auto run = make_synthetic_run(300, config.latent, 50, shape, 3);
    run->inputs.decoder = &vae;
    run->inputs.layers = vae.describe();
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() /
        ("latentmap-bench-figures-" + std::to_string(std::random_device{}() % 1000000));
    start = std::chrono::steady_clock::now();
    const auto outcomes =
        render_run_figures(run->inputs, folder, {{"revision", lm::source_revision()}});
    const double all_s = since(start);
    std::error_code ec;
    std::filesystem::remove_all(folder, ec);
    nlohmann::json per = nlohmann::json::object();
    int written = 0;
    for (const auto& f : outcomes)
        if (f.written) {
            per[f.name] = f.seconds;
            ++written;
        }
    out["all_figures"] = {{"seconds", all_s},
                          {"figures", written},
                          {"limit_seconds", 10.0},
                          {"ok", all_s < 10.0},
                          {"per_figure_seconds", per}};
    if (!json) {
        std::printf(
            "figures: 15x15 grid slice %.3f s (decode %.3f, k-means+layout %.3f, draw %.3f, png "
            "%.3f) [limit 1 s]\n",
            grid_s, decode_s, layout_s, draw_s, grid_s - decode_s - layout_s - draw_s);
        std::printf("         (the process's first 225-image decode: %.3f s)\n", cold_decode_s);
        std::printf("figures: %d figures of a synthetic run in %.2f s [limit 10 s]\n", written,
                    all_s);
        for (const auto& f : outcomes)
            if (f.written) std::printf("  %-34s %.3f s\n", f.name.c_str(), f.seconds);
    }
    return out;
}

}  // namespace lm::cli

// `latentmap bench train`: the thesis network (60x60x3, latent 4, batch 20) trained on
// 1000 synthetic frames with 2 threads for a fixed number of steps (one epoch), then a
// profiled pass for per-layer forward/backward times. Prints images/s, s/epoch, GFLOP/s
// and peak memory, and the time-contrastive term's cost per epoch (with --loss vae-gan also
// vae-gan's); --json prints one object.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "core/data/synthetic.h"
#include "core/model/layer_profile.h"
#include "core/model/trainer.h"
#include "core/nn/layers.h"
#include "report/cli/commands.h"

namespace lm::cli {

namespace {

// Multiply-adds x2 of one forward pass of a layer, per image.
double forward_flops(const nn::Layer& layer) {
    const auto& in = layer.input_shape();
    const auto& out = layer.output_shape();
    if (auto* c = dynamic_cast<const nn::Conv2D*>(&layer))
        return 2.0 * out.size() * in.c * c->kernel() * c->kernel();
    if (auto* t = dynamic_cast<const nn::ConvTranspose2D*>(&layer))
        return 2.0 * in.size() * out.c * t->kernel() * t->kernel();
    if (dynamic_cast<const nn::Dense*>(&layer)) return 2.0 * in.size() * out.size();
    return 0;
}

// One epoch of shuffled batches, as train_run draws them; with the time-contrastive term on,
// the anchor/partner batches it trains on. Returns the seconds.
double timed_epoch(Vae& vae, nn::Optimizer& optimizer, const MatrixRf& frames, nn::Rng& rng,
                   const TemporalOptions& temporal, int batch) {
    const int count = int(frames.rows()), d = int(frames.cols());
    const std::vector<int> order = epoch_order(count, temporal, rng);
    std::vector<float> x(std::size_t(batch) * d);
    const auto t0 = std::chrono::steady_clock::now();
    for (int begin = 0; begin < count; begin += batch) {
        const int n = std::min(batch, count - begin);
        for (int i = 0; i < n; ++i)
            std::copy(frames.row(order[begin + i]).data(), frames.row(order[begin + i]).data() + d,
                      x.data() + std::size_t(i) * d);
        train_step(vae, optimizer, x.data(), n, rng,
                   TemporalBatch{&temporal, order.data() + begin});
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Thesis epochs and epochs with the time-contrastive term (the demo's weight), alternating, so
// both see the same machine; the ratio of the fastest of each is the term's cost.
nlohmann::json bench_temporal_epochs(Vae& vae, nn::Optimizer& optimizer, const MatrixRf& frames,
                                     nn::Rng& rng) {
    constexpr int k_rounds = 2, k_batch = 20;
    TemporalOptions temporal;
    temporal.weight = k_demo_temporal_weight;
    double thesis = 1e30, with_term = 1e30;
    for (int r = 0; r < k_rounds; ++r) {
        thesis =
            std::min(thesis, timed_epoch(vae, optimizer, frames, rng, TemporalOptions{}, k_batch));
        with_term =
            std::min(with_term, timed_epoch(vae, optimizer, frames, rng, temporal, k_batch));
    }
    return {{"weight", temporal.weight},
            {"thesis_epoch_s", thesis},
            {"temporal_epoch_s", with_term},
            {"ratio", with_term / thesis},
            {"rounds", k_rounds}};
}

// One vae-gan epoch of shuffled batches (the same order as timed_epoch's). Returns the seconds.
double timed_vaegan_epoch(Vae& vae, Discriminator& discriminator, nn::Optimizer& optimizer,
                          nn::Optimizer& discriminator_optimizer, const MatrixRf& frames,
                          nn::Rng& rng, int batch) {
    const int count = int(frames.rows()), d = int(frames.cols());
    const std::vector<int> order = epoch_order(count, TemporalOptions{}, rng);
    std::vector<float> x(std::size_t(batch) * d);
    const VaeGanOptions options;
    const auto t0 = std::chrono::steady_clock::now();
    for (int begin = 0; begin < count; begin += batch) {
        const int n = std::min(batch, count - begin);
        for (int i = 0; i < n; ++i)
            std::copy(frames.row(order[begin + i]).data(), frames.row(order[begin + i]).data() + d,
                      x.data() + std::size_t(i) * d);
        vaegan_train_step(vae, discriminator, optimizer, discriminator_optimizer, x.data(), n, rng,
                          options);
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Thesis epochs and vae-gan epochs (a second model of the same seed with its discriminator),
// alternating, so both see the same machine; the ratio of the fastest of each is vae-gan's cost.
nlohmann::json bench_vaegan_epochs(Vae& vae, nn::Optimizer& optimizer, const MatrixRf& frames,
                                   nn::Rng& rng) {
    constexpr int k_rounds = 2, k_batch = 20;
    Vae gan_vae(VaeConfig{}, 1);
    Discriminator discriminator(DiscriminatorConfig{}, 1);
    auto gan_optimizer = nn::make_optimizer("rmsprop", 0.001f, 0.f, "bench");
    auto discriminator_optimizer = nn::make_optimizer("rmsprop", 0.001f, 0.f, "bench");
    double thesis = 1e30, gan = 1e30;
    for (int r = 0; r < k_rounds; ++r) {
        thesis =
            std::min(thesis, timed_epoch(vae, optimizer, frames, rng, TemporalOptions{}, k_batch));
        gan = std::min(gan, timed_vaegan_epoch(gan_vae, discriminator, *gan_optimizer,
                                               *discriminator_optimizer, frames, rng, k_batch));
    }
    return {{"thesis_epoch_s", thesis},
            {"vaegan_epoch_s", gan},
            {"ratio", gan / thesis},
            {"rounds", k_rounds},
            {"discriminator_parameters", discriminator.parameter_count()}};
}

// Multiply-adds x2 of one training step's passes per image: forward, backward to the data and
// backward to the weights of every layer, each counted as one forward.
double train_flops_per_image(const std::vector<NamedLayer>& layers) {
    double flops = 0;
    for (const NamedLayer& l : layers) flops += 3 * forward_flops(*l.layer);
    return flops;
}

// One row per profiled layer (forward and backward ms per step, GFLOP/s), in the model's order;
// layers the profile did not time (the heads) have none. Adds the rows' ms to `accounted`.
void add_layer_rows(nlohmann::json& rows, double& accounted, const LayerProfile& profile,
                    const std::vector<NamedLayer>& layers, int steps, int batch) {
    for (const NamedLayer& l : layers) {
        const auto it = profile.layers.find(l.layer);
        if (it == profile.layers.end()) continue;
        const double f = it->second.forward / steps * 1e3, b = it->second.backward / steps * 1e3;
        accounted += f + b;
        rows.push_back(
            {{"part", l.part},
             {"name", l.name},
             {"layer", l.layer->describe()},
             {"forward_ms", f},
             {"backward_ms", b},
             {"gflop_per_s",
              f + b > 0 ? 3 * forward_flops(*l.layer) * batch / ((f + b) * 1e-3) * 1e-9 : 0.0}});
    }
}

void print_train_result(const nlohmann::json& result, const nlohmann::json& layers,
                        std::int64_t parameters, int frames, int profile_steps) {
    const nlohmann::json& temporal = result["temporal"];
    std::printf(
        "train bench: thesis VAE (%lld parameters), batch %d, %d threads, %d steps on %d "
        "synthetic 60x60x3 frames\n",
        (long long)parameters, result["batch"].get<int>(), result["threads"].get<int>(),
        result["steps"].get<int>(), frames);
    std::printf(
        "  %.1f images/s   %.2f s/epoch (1000 frames)   %.1f GFLOP/s (%.3f GFLOP/image)   peak "
        "memory %.0f MB\n",
        result["images_per_s"].get<double>(), result["seconds_per_epoch_1000"].get<double>(),
        result["gflop_per_s"].get<double>(), result["gflop_per_image"].get<double>(),
        result["peak_memory_mb"].get<double>());
    std::printf("  per step (profiled, %d steps): %.1f ms\n", profile_steps,
                result["step_ms_profiled"].get<double>());
    std::printf(
        "  with --temporal %g: %.2f s/epoch against %.2f s (thesis), ratio %.2f (fastest of %d "
        "each, alternating)\n",
        temporal["weight"].get<double>(), temporal["temporal_epoch_s"].get<double>(),
        temporal["thesis_epoch_s"].get<double>(), temporal["ratio"].get<double>(),
        temporal["rounds"].get<int>());
    if (result.contains("vaegan")) {
        const nlohmann::json& vaegan = result["vaegan"];
        std::printf(
            "  with --loss vae-gan: %.2f s/epoch against %.2f s (thesis), ratio %.2f (fastest "
            "of %d each, alternating; discriminator %lld parameters)\n",
            vaegan["vaegan_epoch_s"].get<double>(), vaegan["thesis_epoch_s"].get<double>(),
            vaegan["ratio"].get<double>(), vaegan["rounds"].get<int>(),
            (long long)vaegan["discriminator_parameters"].get<std::int64_t>());
    }
    std::printf("  %-8s %-22s %-38s %10s %10s %8s\n", "part", "name", "layer", "fwd ms", "bwd ms",
                "GFLOP/s");
    for (const auto& l : layers)
        std::printf("  %-8s %-22s %-38s %10.2f %10.2f %8.1f\n",
                    l["part"].get<std::string>().c_str(), l["name"].get<std::string>().c_str(),
                    l["layer"].get<std::string>().c_str(), l["forward_ms"].get<double>(),
                    l["backward_ms"].get<double>(), l["gflop_per_s"].get<double>());
    std::printf("  other (loss, heads, optimiser): %.2f ms\n", result["other_ms"].get<double>());
}

}  // namespace

nlohmann::json bench_train(bool json, const std::string& loss_name) {
    constexpr int k_frames = 1000, k_batch = 20, k_threads = 2, k_warmup = 5, k_profile_steps = 10;
    constexpr int k_steps = k_frames / k_batch;  // one epoch
    nn::set_threads(k_threads);
    const MatrixRf frames = synthetic_frames(k_frames, 60, 1);
    Vae vae(VaeConfig{}, 1);
    auto optimizer = nn::make_optimizer("rmsprop", 0.001f, 0.f, "bench");
    nn::Rng rng(2);
    auto step = [&](int s) {
        const int begin = (s * k_batch) % k_frames;
        return train_step(vae, *optimizer, frames.row(begin).data(), k_batch, rng);
    };
    for (int s = 0; s < k_warmup; ++s) step(s);
    const auto t0 = std::chrono::steady_clock::now();
    double loss = 0;
    for (int s = 0; s < k_steps; ++s) loss = step(s).loss / k_batch;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const nlohmann::json temporal = bench_temporal_epochs(vae, *optimizer, frames, rng);
    const nlohmann::json vaegan = loss_name == "vae-gan"
                                      ? bench_vaegan_epochs(vae, *optimizer, frames, rng)
                                      : nlohmann::json();

    const std::vector<NamedLayer> model_layers = vae.layers();
    const double flops_per_image = train_flops_per_image(model_layers);

    LayerProfile profile;
    set_layer_profile(&profile);
    const auto p0 = std::chrono::steady_clock::now();
    for (int s = 0; s < k_profile_steps; ++s) step(s);
    const double profiled =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count();
    set_layer_profile(nullptr);

    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double images_per_s = k_steps * k_batch / seconds;
    nlohmann::json result{{"images_per_s", images_per_s},
                          {"seconds_per_epoch_1000", seconds},
                          {"steps", k_steps},
                          {"batch", k_batch},
                          {"threads", k_threads},
                          {"gflop_per_image", flops_per_image * 1e-9},
                          {"gflop_per_s", flops_per_image * images_per_s * 1e-9},
                          {"peak_memory_mb", double(usage.ru_maxrss) / 1024.0},
                          {"final_loss", loss},
                          {"parameters", vae.parameter_count()},
                          {"temporal", temporal}};
    if (!vaegan.is_null()) result["vaegan"] = vaegan;
    nlohmann::json layers = nlohmann::json::array();
    double accounted = 0;
    add_layer_rows(layers, accounted, profile, model_layers, k_profile_steps, k_batch);
    result["layers"] = layers;
    result["step_ms_profiled"] = profiled / k_profile_steps * 1e3;
    result["other_ms"] = profiled / k_profile_steps * 1e3 - accounted;
    if (!json) print_train_result(result, layers, vae.parameter_count(), k_frames, k_profile_steps);
    return result;
}

}  // namespace lm::cli

// Training the VAE (docs/design.md "The model", "Run folder").
// train_run: shuffled mini-batches from a seed; RUN/config.json at the start, history.csv
// after every epoch, model.lmv every `checkpoint_every` epochs and at the end (atomic),
// latent.csv and sharpness.json (core/model/sharpness.h) at the end. resume continues from
// model.lmv (weights, optimiser state, RNG state, epoch, history; for vae-gan the discriminator
// and its optimiser too) and reproduces the uninterrupted run exactly (same threads).
// A NaN/Inf loss stops with an InputError naming the run; the last good checkpoint stays.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/data/dataset.h"
#include "core/model/discriminator.h"
#include "core/model/temporal.h"
#include "core/model/vae.h"
#include "core/model/vaegan.h"
#include "core/nn/optimizer.h"
#include "core/nn/rng.h"

namespace lm {

// Sums over a batch of the per-image terms (nats).
struct BatchLoss {
    double loss = 0, reconstruction = 0, kl = 0, temporal = 0;  // loss = the sum of the parts
    double discriminator = 0;  // vae-gan: L_GAN, the discriminator's loss (not part of loss)
    // vae-gan: the batch means of −log D(x) and −log(1 − D(x_p)) (the equilibrium rule's costs)
    double dis_real = 0, dis_sampled = 0;
    // vae-gan --balance: batches that did not step the discriminator, the decoder
    int paused_discriminator = 0, paused_decoder = 0;
};

// The tour positions of a batch's images, for the time-contrastive term (off when null).
struct TemporalBatch {
    const TemporalOptions* options = nullptr;
    const int* frames = nullptr;  // 0-based data set rows of the n images
};

// Negative ELBO of n images (rows of x, CHW flattened) with dropout masks and ε drawn from
// rng, plus the time-contrastive term when `temporal` is on, and its gradients (of the batch
// mean) left in every parameter's grad.
BatchLoss elbo_gradients(Vae& vae, const float* x, int n, nn::Rng& rng,
                         const TemporalBatch& temporal = {});

// elbo_gradients followed by one optimiser step.
BatchLoss train_step(Vae& vae, nn::Optimizer& optimizer, const float* x, int n, nn::Rng& rng,
                     const TemporalBatch& temporal = {});

// vae-gan (core/model/vaegan.h): loss = L_llike + KL (+ temporal), discriminator = L_GAN; the
// gradients of the batch means of each network's objective left in its parameters' grads.
BatchLoss vaegan_gradients(Vae& vae, Discriminator& discriminator, const float* x, int n,
                           nn::Rng& rng, const VaeGanOptions& options,
                           const TemporalBatch& temporal = {});

// vaegan_gradients followed by one step of each optimiser (with options.balance, of those the
// equilibrium rule lets step).
BatchLoss vaegan_train_step(Vae& vae, Discriminator& discriminator, nn::Optimizer& optimizer,
                            nn::Optimizer& discriminator_optimizer, const float* x, int n,
                            nn::Rng& rng, const VaeGanOptions& options,
                            const TemporalBatch& temporal = {});

// The data set rows of one epoch in batch order, as train_run draws them from rng: a shuffled
// permutation, or with the time-contrastive term on, its anchors and partners
// (temporal_epoch_order). requires: count >= 1 (>= 2 with the term on).
std::vector<int> epoch_order(int count, const TemporalOptions& temporal, nn::Rng& rng);

// Where a run is, after each training step: for a progress display, which is the caller's
// (core draws nothing).
struct TrainProgress {
    int epoch = 0, epochs = 0;
    int step = 0, steps = 0;  // within the epoch
    double mean_loss = 0;     // over the epoch's images so far
    double eta_seconds = 0;   // left for the run, at its pace so far
    bool finished = false;    // the last call: the run ended, stopped or failed
};

struct TrainOptions {
    VaeConfig model;
    int epochs = 100;
    int batch = 20;
    std::string optimizer = "rmsprop";
    float lr = 0.001f;
    float decay = 0.f;         // Keras-style learning-rate decay per step
    TemporalOptions temporal;  // train --temporal W (off: the thesis)
    std::string loss = "bce";  // train --loss: "bce" (the thesis) or "vae-gan"
    VaeGanOptions vaegan;      // with --loss vae-gan
    std::uint64_t seed = 1;
    int threads = 2;
    int checkpoint_every = 10;
    bool resume = false;
    // Options the user gave explicitly ("--latent", "--lr", ...). On resume, each of these that
    // the run fixes (model, optimiser, batch, seed, temporal term) must equal the run's value.
    std::vector<std::string> given;
    int stop_after = 0;  // for tests: return after this epoch as if killed (0 = never)
    // Called after every step and once with `finished`; when set, the per-epoch lines are not
    // written to the log (the display shows the run instead). Empty: a line per epoch.
    std::function<void(const TrainProgress&)> progress;
};
// requires sane values; throws InputError naming the option otherwise.
void validate(const TrainOptions& options);
nlohmann::json to_json(const TrainOptions& options);

struct EpochRecord {
    int epoch = 0;
    double loss = 0, reconstruction = 0, kl = 0, seconds = 0;
    double temporal = 0;       // the time-contrastive part of loss (0 when off)
    double discriminator = 0;  // vae-gan: the discriminator's loss L_GAN (0 for bce)
    // vae-gan --balance: the epoch's batches that paused each network (shown, not saved)
    int paused_discriminator = 0, paused_decoder = 0;
};

struct TrainResult {
    std::vector<EpochRecord> history;  // every epoch so far, resumed ones included
    bool completed = false;            // false when stopped by stop_after or request_training_stop
    bool interrupted = false;          // stopped by request_training_stop
};

// Asks a running train_run to stop at the end of the current epoch, after writing a
// checkpoint of that epoch (so --resume continues exactly). Async-signal-safe: SIGINT calls it.
void request_training_stop();

TrainResult train_run(const Dataset& data, const std::filesystem::path& run,
                      const TrainOptions& options, std::ostream& log);

// RUN/latent.csv: frame,mu_1..mu_k,logvar_1..logvar_k (frames numbered from 1).
void write_latent_csv(const std::filesystem::path& file, const Vae& vae, const MatrixRf& frames);

}  // namespace lm

#include "core/model/trainer.h"

#include <csignal>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <optional>
#include <ostream>
#include <sstream>
#include <tuple>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/json_fields.h"
#include "core/data/run_folder.h"
#include "core/model/checkpoint.h"
#include "core/model/encoder_backward.h"
#include "core/model/sharpness.h"

namespace lm {

namespace {
volatile std::sig_atomic_t g_stop_requested = 0;
}  // namespace

void request_training_stop() {
    g_stop_requested = 1;
}

namespace fs = std::filesystem;
using nn::Tensor;

namespace {

// Scratch buffers reused between steps of one model (training is single-caller).
struct StepBuffers : EncoderStepBuffers {
    std::vector<Tensor> dec, dec_grads;
    Tensor da;
};

StepBuffers& buffers_for(Vae& vae) {
    thread_local const Vae* owner = nullptr;
    thread_local StepBuffers buffers;
    if (owner != &vae) {
        buffers = StepBuffers{};
        owner = &vae;
    }
    return buffers;
}

}  // namespace

double encoder_backward(Vae& vae, EncoderStepBuffers& b, int n, float inv_n,
                        const TemporalBatch& temporal, const char* who) {
    const int k = vae.latent_dim();
    const auto mu = b.mu.array(), lv = b.logvar.array();
    const auto dz = Eigen::Map<const Eigen::ArrayXf>(b.dz.ptr(), Eigen::Index(n) * k);
    b.dmu.resize(n, b.mu.shape);
    b.dlogvar.resize(n, b.mu.shape);
    const auto sigma = (0.5f * lv).exp();
    b.dmu.array() = dz + mu * inv_n;
    b.dlogvar.array() = dz * b.eps.array() * 0.5f * sigma + 0.5f * (lv.exp() - 1.f) * inv_n;
    double temporal_loss = 0;
    if (temporal.options && temporal.options->enabled()) {
        LM_CHECK(temporal.frames != nullptr,
                 std::string(who) + ": the temporal term needs the batch's frames");
        temporal_loss =
            temporal_term(b.mu.ptr(), temporal.frames, n, k, *temporal.options, b.dmu.ptr());
    }
    vae.backward_encoder(b);
    return temporal_loss;
}

BatchLoss elbo_gradients(Vae& vae, const float* x, int n, nn::Rng& rng,
                         const TemporalBatch& temporal) {
    auto& b = buffers_for(vae);
    const int k = vae.latent_dim();
    vae.forward_encoder(b, x, n, rng);

    // z = μ + σ ⊙ ε, σ = exp(½ log σ²)
    b.eps.resize(n, b.mu.shape);
    for (float& e : b.eps.data) e = float(rng.normal());
    if (b.dec.empty()) b.dec.resize(1);
    b.dec[0].resize(n, b.mu.shape);
    const auto mu = b.mu.array(), lv = b.logvar.array();
    b.dec[0].array() = mu + (0.5f * lv).exp() * b.eps.array();

    // Decoder up to the logits; the sigmoid is folded into a stable cross-entropy.
    const std::size_t logits_end = vae.decoder_layers() - 1;
    vae.forward_decoder(b.dec, logits_end, rng);
    const Tensor& a = b.dec[logits_end];
    BatchLoss out;
    b.da.resize(n, a.shape);
    const int d = a.shape.size();
    const float inv_n = 1.f / float(n);
    for (int i = 0; i < n; ++i) {
        double rec = 0;
        const float* ai = a.ptr() + std::size_t(i) * d;
        const float* xi = x + std::size_t(i) * d;
        float* gi = b.da.ptr() + std::size_t(i) * d;
        for (int j = 0; j < d; ++j) {
            const float v = ai[j];
            // BCE(x, σ(v)) = max(v,0) − x v + log(1 + e^{−|v|})
            rec += double(std::max(v, 0.f) - xi[j] * v + std::log1p(std::exp(-std::fabs(v))));
            const float s = v >= 0 ? 1.f / (1.f + std::exp(-v)) : std::exp(v) / (1.f + std::exp(v));
            gi[j] = (s - xi[j]) * inv_n;
        }
        double kl = 0;
        for (int j = 0; j < k; ++j) {
            const double mv = b.mu.data[std::size_t(i) * k + j],
                         lvv = b.logvar.data[std::size_t(i) * k + j];
            kl += -0.5 * (1 + lvv - mv * mv - std::exp(lvv));
        }
        out.reconstruction += rec;
        out.kl += kl;
    }
    out.loss = out.reconstruction + out.kl;

    vae.backward_decoder(b.dec, b.dec_grads, 0, logits_end, b.da, &b.dz, true);
    out.temporal = encoder_backward(vae, b, n, inv_n, temporal, "elbo_gradients");
    out.loss += out.temporal;
    return out;
}

BatchLoss train_step(Vae& vae, nn::Optimizer& optimizer, const float* x, int n, nn::Rng& rng,
                     const TemporalBatch& temporal) {
    const BatchLoss loss = elbo_gradients(vae, x, n, rng, temporal);
    if (std::isfinite(loss.loss)) optimizer.step(vae.parameters());
    return loss;
}

std::vector<int> epoch_order(int count, const TemporalOptions& temporal, nn::Rng& rng) {
    std::vector<int> order(static_cast<std::size_t>(count));
    std::iota(order.begin(), order.end(), 0);
    for (int i = count - 1; i > 0; --i)
        std::swap(order[std::size_t(i)], order[rng.below(std::uint64_t(i) + 1)]);
    return temporal.enabled() ? temporal_epoch_order(order, count, temporal, rng) : order;
}

namespace {

// --ssim's windows must fit in the frames: a fresh run's --size, or a resumed run's model.
void check_ssim_window(const TrainOptions& o, bool resumed) {
    if (o.loss != "vae-gan" || o.vaegan.ssim <= 0 ||
        std::min(o.model.width, o.model.height) >= k_ssim_window)
        return;
    const std::string size = resumed ? "the run's model is " + std::to_string(o.model.width) +
                                           " x " + std::to_string(o.model.height)
                                     : "got --size " + std::to_string(o.model.width);
    throw_input_error("--ssim", "needs frames of at least " + std::to_string(k_ssim_window) +
                                    " x " + std::to_string(k_ssim_window) + " (its window), " +
                                    size);
}

}  // namespace

void validate(const TrainOptions& o) {
    validate_vae_config(o.model, "--model");
    if (o.epochs < 1 || o.epochs > 1000000)
        throw_input_error("--epochs",
                          "expected an integer in 1..1000000, got " + std::to_string(o.epochs));
    if (o.batch < 1 || o.batch > 1024)
        throw_input_error("--batch",
                          "expected an integer in 1..1024, got " + std::to_string(o.batch));
    if (!(std::isfinite(o.lr) && o.lr > 0 && o.lr < 10))
        throw_input_error("--lr", "expected a finite number in (0, 10)");
    if (!(std::isfinite(o.decay) && o.decay >= 0))
        throw_input_error("--decay", "expected a finite number >= 0");
    if (o.optimizer != "rmsprop" && o.optimizer != "adam")
        throw_input_error("--optimizer", "expected rmsprop or adam, got \"" + o.optimizer + "\"");
    if (o.threads < 1 || o.threads > 256)
        throw_input_error("--threads", "expected an integer in 1..256");
    if (o.checkpoint_every < 1) throw_input_error("--checkpoint-every", "expected an integer >= 1");
    validate(o.temporal);
    validate_loss_name(o.loss);
    if (o.loss == "vae-gan") validate(o.vaegan);
    check_ssim_window(o, false);
    // A fresh bce run would ignore them silently (a resumed run takes its loss from the run).
    if (o.loss == "bce" && !o.resume)
        for (const char* name : k_vaegan_options)
            if (std::find(o.given.begin(), o.given.end(), name) != o.given.end())
                throw_input_error(name, "applies to --loss vae-gan only");
}

nlohmann::json to_json(const TrainOptions& o) {
    nlohmann::json j = {{"model", to_json(o.model)},
                        {"epochs", o.epochs},
                        {"batch", o.batch},
                        {"optimizer", o.optimizer},
                        {"lr", o.lr},
                        {"decay", o.decay},
                        {"seed", o.seed},
                        {"threads", o.threads},
                        {"checkpoint_every", o.checkpoint_every}};
    if (o.temporal.enabled()) j["temporal"] = to_json(o.temporal);  // absent: the thesis's loss
    if (o.loss != "bce") {  // absent: the thesis's binary cross-entropy
        j["loss"] = o.loss;
        j["vaegan"] = to_json(o.vaegan);
    }
    return j;
}

void write_latent_csv(const fs::path& file, const Vae& vae, const MatrixRf& frames) {
    MatrixRf mu, logvar;
    vae.encode(frames, mu, logvar);
    write_latent_csv(file, mu, logvar);
}

namespace {

// Positional rows: epoch, loss, reconstruction, kl, seconds[, temporal[, discriminator]].
nlohmann::json history_json(const std::vector<EpochRecord>& h, bool temporal, bool vaegan) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : h) {
        out.push_back({r.epoch, r.loss, r.reconstruction, r.kl, r.seconds});
        if (temporal || vaegan) out.back().push_back(r.temporal);
        if (vaegan) out.back().push_back(r.discriminator);
    }
    return out;
}

std::vector<EpochRecord> history_from_json(const nlohmann::json& j) {
    std::vector<EpochRecord> out;
    for (const auto& r : j)
        out.push_back({r.at(0).get<int>(), r.at(1).get<double>(), r.at(2).get<double>(),
                       r.at(3).get<double>(), r.at(4).get<double>(),
                       r.size() > 5 ? r.at(5).get<double>() : 0.0,
                       r.size() > 6 ? r.at(6).get<double>() : 0.0});
    return out;
}

nlohmann::json rng_json(const nn::Rng& rng) {
    const auto s = rng.state();
    return {{"words", s.words}, {"has_spare", s.has_spare}, {"spare", s.spare}};
}

// history.csv's rows: the optional columns are written when the run has them.
void write_history(const RunFolder& run, const std::vector<EpochRecord>& h, bool temporal,
                   bool vaegan) {
    std::vector<HistoryRow> rows;
    for (const auto& r : h)
        rows.push_back(
            {r.epoch, r.loss, r.reconstruction, r.kl, r.seconds, r.temporal, r.discriminator});
    write_history(run.history_file(), rows, temporal, vaegan);
}

// train --resume: an option given on the command line that differs from the run's value is
// refused (it would otherwise be ignored), naming both values.
void check_resume_conflicts(const TrainOptions& requested, const TrainOptions& run,
                            const fs::path& checkpoint) {
    auto text = [](double v) {
        std::ostringstream out;
        out << v;
        return out.str();
    };
    const std::vector<std::tuple<const char*, std::string, std::string>> fixed = {
        {"--latent", text(requested.model.latent), text(run.model.latent)},
        {"--filters", text(requested.model.filters), text(run.model.filters)},
        {"--hidden", text(requested.model.hidden), text(run.model.hidden)},
        {"--dropout", text(requested.model.dropout), text(run.model.dropout)},
        {"--batch", text(requested.batch), text(run.batch)},
        {"--optimizer", requested.optimizer, run.optimizer},
        {"--lr", text(requested.lr), text(run.lr)},
        {"--decay", text(requested.decay), text(run.decay)},
        {"--seed", std::to_string(requested.seed), std::to_string(run.seed)},
        {"--temporal", text(requested.temporal.weight), text(run.temporal.weight)},
        {"--temporal-window", text(requested.temporal.window), text(run.temporal.window)},
        {"--temporal-far", text(requested.temporal.far), text(run.temporal.far)},
        {"--temporal-margin", text(requested.temporal.margin), text(run.temporal.margin)},
        {"--loss", requested.loss, run.loss},
        {"--gamma", text(requested.vaegan.gamma), text(run.vaegan.gamma)},
        {"--dis-filters", text(requested.vaegan.filters), text(run.vaegan.filters)},
        {"--pixel", text(requested.vaegan.pixel), text(run.vaegan.pixel)},
        {"--edges", text(requested.vaegan.edges), text(run.vaegan.edges)},
        {"--ssim", text(requested.vaegan.ssim), text(run.vaegan.ssim)},
        {"--balance", text(int(requested.vaegan.balance)), text(int(run.vaegan.balance))},
        {"--dis-lr-scale", text(requested.vaegan.dis_lr_scale), text(run.vaegan.dis_lr_scale)}};
    for (const auto& [name, wanted, saved] : fixed) {
        const bool given = std::find(requested.given.begin(), requested.given.end(), name) !=
                           requested.given.end();
        if (given && wanted != saved)
            throw_input_error(name, "the run in " + checkpoint.parent_path().string() +
                                        " was trained with " + name + " " + saved +
                                        ", cannot resume with " + wanted +
                                        " (drop the option, or train a new run)");
    }
}

}  // namespace

namespace {

// The model, optimiser and rng a run starts from: fresh, or a checkpoint's (--resume).
struct RunStart {
    std::optional<Vae> vae;
    std::unique_ptr<nn::Optimizer> optimizer;
    std::optional<Discriminator> discriminator;  // vae-gan only
    std::unique_ptr<nn::Optimizer> discriminator_optimizer;
    int epoch = 0;  // the last finished epoch
};

// --resume: the checkpoint's model, optimiser, rng and history; `options` takes the run's
// fixed options (a conflicting request is refused). throws InputError naming the file.
RunStart resume_run(const Dataset& data, const fs::path& run, const TrainOptions& requested,
                    TrainOptions& options, nn::Rng& rng, TrainResult& result) {
    const RunFolder folder{run};
    const fs::path checkpoint = folder.model_file(), config_file = folder.config_file();
    if (!fs::exists(checkpoint))
        throw_input_error(checkpoint.string(), "no checkpoint to resume from");
    if (fs::exists(config_file)) check_run_format(read_json(config_file), config_file);
    Checkpoint saved = read_checkpoint(checkpoint);
    if (!saved.optimizer || !saved.training.is_object())
        throw_input_error(checkpoint.string(),
                          "checkpoint holds no training state (cannot resume)");
    RunStart start;
    try {
        const std::string where = checkpoint.string() + ": training";
        const JsonFields fields(saved.training, where);
        const JsonFields o = fields.object("options");
        const auto& t = saved.training;
        options.model = saved.vae.config();
        options.batch = o.integer("batch");
        options.optimizer = o.string("optimizer");
        options.lr = float(o.number("lr"));
        options.decay = float(o.number("decay"));
        options.temporal = temporal_from_json(o.json().value("temporal", nlohmann::json()),
                                              where + ": options.temporal");
        try {
            validate(options.temporal);
        } catch (const InputError& e) {
            throw_input_error(checkpoint.string(),
                              std::string("bad temporal options: ") + e.what());
        }
        options.loss = o.string_or("loss", "bce");
        options.vaegan = vaegan_from_json(o.json().value("vaegan", nlohmann::json()),
                                          where + ": options.vaegan");
        try {
            validate_loss_name(options.loss);
            if (options.loss == "vae-gan") validate(options.vaegan);
            check_ssim_window(options, true);
        } catch (const InputError& e) {
            throw_input_error(checkpoint.string(), std::string("bad loss options: ") + e.what());
        }
        options.seed = o.json().at("seed").get<std::uint64_t>();
        start.epoch = fields.integer("epoch");
        nn::Rng::State s;
        s.words = t.at("rng").at("words").get<std::array<std::uint64_t, 4>>();
        s.has_spare = t.at("rng").at("has_spare").get<bool>();
        s.spare = t.at("rng").at("spare").get<double>();
        rng.set_state(s);
        result.history = history_from_json(t.at("history"));
        if (fields.string("data_hash") != data.hash)
            throw_input_error(data.folder.string(),
                              "data set differs from the one this run was trained on (hash)");
    } catch (const nlohmann::json::exception& e) {
        throw_input_error(checkpoint.string(), std::string("bad training state: ") + e.what());
    }
    if (data.width != options.model.width || data.height != options.model.height)
        throw_input_error(data.folder.string(),
                          "frames are loaded at " + std::to_string(data.width) + "x" +
                              std::to_string(data.height) + " but " + checkpoint.string() +
                              " holds a " + std::to_string(options.model.width) + "x" +
                              std::to_string(options.model.height) +
                              " model (resume with its --size)");
    check_resume_conflicts(requested, options, checkpoint);
    if (options.loss == "vae-gan" && (!saved.discriminator || !saved.discriminator_optimizer))
        throw_input_error(checkpoint.string(),
                          "a vae-gan run's checkpoint holds no discriminator (cannot resume)");
    start.vae.emplace(std::move(saved.vae));
    start.optimizer = std::move(saved.optimizer);
    if (options.loss == "vae-gan") {
        start.discriminator.emplace(std::move(*saved.discriminator));
        start.discriminator_optimizer = std::move(saved.discriminator_optimizer);
    }
    return start;
}

// What a checkpoint stores beside the weights so that --resume continues exactly.
nlohmann::json training_state(int epoch, const TrainOptions& options, const nn::Rng& rng,
                              const std::vector<EpochRecord>& history, const Dataset& data) {
    return {
        {"epoch", epoch},
        {"options", to_json(options)},
        {"rng", rng_json(rng)},
        {"history", history_json(history, options.temporal.enabled(), options.loss == "vae-gan")},
        {"data", data.folder.string()},
        {"data_hash", data.hash}};
}

RunStart fresh_run(const TrainOptions& options) {
    RunStart start;
    start.vae.emplace(options.model, options.seed);
    start.optimizer =
        nn::make_optimizer(options.optimizer, options.lr, options.decay, "--optimizer");
    if (options.loss == "vae-gan") {
        DiscriminatorConfig c;
        c.width = options.model.width;
        c.height = options.model.height;
        c.channels = options.model.channels;
        c.filters = options.vaegan.filters;
        start.discriminator.emplace(c, options.seed);
        start.discriminator_optimizer =
            nn::make_optimizer(options.optimizer, float(options.lr * options.vaegan.dis_lr_scale),
                               options.decay, "--optimizer");
    }
    return start;
}

void write_run_config(const RunFolder& run, const TrainOptions& options, const Dataset& data) {
    nlohmann::json config = to_json(options);
    config["data"] = data.folder.string();
    config["data_hash"] = data.hash;
    config["frames"] = data.count();
    write_run_config(run, config);
}

// "epoch 3/40 loss … (reconstruction …, kl …[, temporal …]) 1.99 s"
std::string epoch_line(const EpochRecord& r, int epochs, bool temporal, bool vaegan) {
    char temporal_part[160] = "";
    if (temporal)
        std::snprintf(temporal_part, sizeof(temporal_part), ", temporal %.3f", r.temporal);
    if (vaegan) {
        const std::size_t used = std::strlen(temporal_part);
        std::snprintf(temporal_part + used, sizeof(temporal_part) - used, ", discriminator %.3f",
                      r.discriminator);
    }
    if (r.paused_discriminator + r.paused_decoder > 0) {
        const std::size_t used = std::strlen(temporal_part);
        std::snprintf(temporal_part + used, sizeof(temporal_part) - used,
                      ", paused: discriminator %d, decoder %d", r.paused_discriminator,
                      r.paused_decoder);
    }
    char line[280];
    std::snprintf(line, sizeof(line),
                  "epoch %d/%d loss %.3f (reconstruction %.3f, kl %.3f%s) %.2f s", r.epoch, epochs,
                  r.loss, r.reconstruction, r.kl, temporal_part, r.seconds);
    return line;
}

// One epoch's steps in `order`; the loss summed over its images. Reports every step to
// options.progress; throws InputError when the loss stops being finite.
BatchLoss train_epoch(Vae& vae, nn::Optimizer& optimizer, Discriminator* discriminator,
                      nn::Optimizer* discriminator_optimizer, const Dataset& data,
                      const TrainOptions& options, const std::vector<int>& order, nn::Rng& rng,
                      const std::function<void(int step, int steps, double mean_loss)>& on_step,
                      const std::function<std::string()>& checkpoint_text, int epoch,
                      const fs::path& run) {
    const int count = data.count(), d = int(data.frames.cols());
    std::vector<float> batch(static_cast<std::size_t>(options.batch) * d);
    BatchLoss sum;
    const int steps = (count + options.batch - 1) / options.batch;
    for (int s = 0; s < steps; ++s) {
        const int begin = s * options.batch, n = std::min(options.batch, count - begin);
        for (int i = 0; i < n; ++i) {
            const float* row = data.frames.row(order[std::size_t(begin + i)]).data();
            std::copy(row, row + d, batch.data() + std::size_t(i) * d);
        }
        const TemporalBatch temporal{&options.temporal, order.data() + begin};
        const BatchLoss l =
            discriminator
                ? vaegan_train_step(vae, *discriminator, optimizer, *discriminator_optimizer,
                                    batch.data(), n, rng, options.vaegan, temporal)
                : train_step(vae, optimizer, batch.data(), n, rng, temporal);
        if (!std::isfinite(l.loss + l.discriminator))
            throw_input_error(
                run.string(),
                "training stopped: the loss became " +
                    std::string(std::isnan(l.loss + l.discriminator) ? "NaN" : "infinite") +
                    " at epoch " + std::to_string(epoch) + " step " + std::to_string(s + 1) +
                    " (try a lower --lr); last good checkpoint kept: " + checkpoint_text());
        sum.loss += l.loss;
        sum.reconstruction += l.reconstruction;
        sum.kl += l.kl;
        sum.temporal += l.temporal;
        sum.discriminator += l.discriminator;
        sum.paused_discriminator += l.paused_discriminator;
        sum.paused_decoder += l.paused_decoder;
        on_step(s + 1, steps, sum.loss / (begin + n));
    }
    return sum;
}

void check_frame_size(const Dataset& data, const VaeConfig& model) {
    if (data.width != model.width || data.height != model.height || data.channels != model.channels)
        throw_input_error(data.folder.string(),
                          "frames are " + std::to_string(data.width) + "x" +
                              std::to_string(data.height) + " but the model expects " +
                              std::to_string(model.width) + "x" + std::to_string(model.height));
}

// Feeds options.progress (when set): every step, with the run's time left at its pace so far,
// and once more when the run ends, however it ends.
class ProgressReporter {
  public:
    ProgressReporter(const TrainOptions& options, int first_epoch)
        : options_(options), first_epoch_(first_epoch), start_(std::chrono::steady_clock::now()) {
        last_.epoch = first_epoch;
        last_.epochs = options.epochs;
    }
    void step(int epoch, int step, int steps, double mean_loss) {
        if (!options_.progress) return;
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        const double done = double(epoch - 1 - first_epoch_) + double(step) / steps;
        const double left = elapsed / done * (double(options_.epochs - first_epoch_) - done);
        last_ = {epoch, options_.epochs, step, steps, mean_loss, left};
        options_.progress(last_);
    }
    void finish() {
        if (!options_.progress) return;
        last_.finished = true;
        options_.progress(last_);
    }

  private:
    const TrainOptions& options_;
    int first_epoch_;
    std::chrono::steady_clock::time_point start_;
    TrainProgress last_;
};

// The model, optimisers and rng state a run starts from: a checkpoint's (--resume; `options`
// then takes the run's own) or fresh. Writes RUN/config.json; refuses the temporal term on fewer
// than two frames.
RunStart start_run(const Dataset& data, const fs::path& run, const TrainOptions& requested,
                   TrainOptions& options, nn::Rng& rng, TrainResult& result, std::ostream& log) {
    RunStart start = options.resume ? resume_run(data, run, requested, options, rng, result)
                                    : fresh_run(options);
    if (options.resume) log << "resuming " << run.string() << " from epoch " << start.epoch << "\n";
    write_run_config(RunFolder{run}, options, data);
    if (options.temporal.enabled() && data.count() < 2)
        throw_input_error("--temporal", "needs at least two frames, the data set has " +
                                            std::to_string(data.count()));
    return start;
}

// The epochs of one run: trains each, records it in the history and history.csv, logs it, and
// checkpoints every options.checkpoint_every epochs, at the last and on a stop request. A stop
// request or options.stop_after ends the run early.
class EpochLoop {
  public:
    EpochLoop(const Dataset& data, const fs::path& run, const TrainOptions& options,
              RunStart& start, nn::Rng& rng, TrainResult& result, std::ostream& log)
        : data_(data),
          run_(run),
          folder_{run},
          checkpoint_(folder_.model_file()),
          options_(options),
          start_(start),
          rng_(rng),
          result_(result),
          log_(log),
          last_checkpoint_(start.epoch),
          progress_(options, start.epoch) {}

    // Runs epochs start.epoch + 1 .. options.epochs; false when the run stopped early.
    // throws InputError when the loss stops being finite.
    bool run() {
        for (int epoch = start_.epoch + 1; epoch <= options_.epochs; ++epoch) {
            const auto t0 = std::chrono::steady_clock::now();
            const BatchLoss sum = train_one(epoch);
            record(epoch, sum,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            if (stops_after(epoch)) return false;
        }
        progress_.finish();
        return true;
    }

    void save(int epoch) {
        save_checkpoint(checkpoint_, *start_.vae, start_.optimizer.get(),
                        training_state(epoch, options_, rng_, result_.history, data_),
                        discriminator(), start_.discriminator_optimizer.get());
    }

  private:
    Discriminator* discriminator() {
        return start_.discriminator ? &*start_.discriminator : nullptr;
    }
    bool vaegan() const { return start_.discriminator.has_value(); }

    // The epoch's steps in a fresh order, the loss summed over its images.
    BatchLoss train_one(int epoch) {
        auto on_step = [&](int step, int steps, double mean_loss) {
            progress_.step(epoch, step, steps, mean_loss);
        };
        auto checkpoint_text = [&] {
            return fs::exists(checkpoint_)
                       ? checkpoint_.string() + " (epoch " + std::to_string(last_checkpoint_) + ")"
                       : std::string("none yet");
        };
        try {
            return train_epoch(*start_.vae, *start_.optimizer, discriminator(),
                               start_.discriminator_optimizer.get(), data_, options_,
                               epoch_order(data_.count(), options_.temporal, rng_), rng_, on_step,
                               checkpoint_text, epoch, run_);
        } catch (const InputError&) {
            progress_.finish();
            throw;
        }
    }

    // The epoch's means per image in the history and history.csv.
    void record(int epoch, const BatchLoss& sum, double seconds) {
        const int count = data_.count();
        result_.history.push_back({epoch, sum.loss / count, sum.reconstruction / count,
                                   sum.kl / count, seconds, sum.temporal / count,
                                   sum.discriminator / count, sum.paused_discriminator,
                                   sum.paused_decoder});
        write_history(folder_, result_.history, options_.temporal.enabled(), vaegan());
    }

    // After `epoch` is recorded: its checkpoint when due, its log line; true when the run ends
    // here (a stop request, or options.stop_after).
    bool stops_after(int epoch) {
        const bool stop_now = g_stop_requested != 0;
        if (stop_now || epoch % options_.checkpoint_every == 0 || epoch == options_.epochs) {
            save(epoch);
            last_checkpoint_ = epoch;
        }
        if (!options_.progress)
            log_ << epoch_line(result_.history.back(), options_.epochs, options_.temporal.enabled(),
                               vaegan())
                 << std::endl;
        if (stop_now) {
            progress_.finish();
            log_ << "interrupted: checkpoint of epoch " << epoch << " written to "
                 << checkpoint_.string() << "; continue with --resume" << std::endl;
            result_.interrupted = true;
            return true;
        }
        if (options_.stop_after && epoch == options_.stop_after) {
            progress_.finish();
            return true;
        }
        return false;
    }

    const Dataset& data_;
    const fs::path& run_;
    const RunFolder folder_;
    const fs::path checkpoint_;
    const TrainOptions& options_;
    RunStart& start_;
    nn::Rng& rng_;
    TrainResult& result_;
    std::ostream& log_;
    int last_checkpoint_;
    ProgressReporter progress_;
};

}  // namespace

TrainResult train_run(const Dataset& data, const fs::path& run, const TrainOptions& requested,
                      std::ostream& log) {
    validate(requested);
    TrainOptions options = requested;
    if (!options.resume) check_frame_size(data, options.model);
    nn::set_threads(options.threads);
    nn::Rng rng(options.seed ^ 0x7472616e);
    TrainResult result;
    RunStart start = start_run(data, run, requested, options, rng, result, log);
    EpochLoop epochs(data, run, options, start, rng, result, log);
    if (!epochs.run()) return result;
    const RunFolder folder{run};
    if (start.epoch >= options.epochs && !fs::exists(folder.model_file())) epochs.save(start.epoch);
    write_latent_csv(folder.latent_file(), *start.vae, data.frames);
    write_sharpness(folder.sharpness_file(), measure_sharpness(*start.vae, data.frames));
    result.completed = true;
    return result;
}

}  // namespace lm

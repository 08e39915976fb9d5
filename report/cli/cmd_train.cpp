// `latentmap train`: trains the VAE on a data set folder into a run folder.
#include <iostream>

#include "core/common/run_lock.h"
#include "report/cli/app.h"

#include <csignal>
#include "core/common/error.h"
#include "core/data/dataset.h"
#include "core/model/trainer.h"
#include "report/cli/commands.h"
#include "report/cli/progress_line.h"

namespace lm::cli {

namespace {

struct TrainFlags {
    std::string data, out;
    TrainOptions options;
    int size = 60;
};

// The options a resumed run must not contradict (check_resume_conflicts), when given; and
// k_vaegan_options besides.
constexpr const char* k_model_options[] = {
    "--latent",          "--filters",      "--hidden",          "--dropout", "--batch",
    "--optimizer",       "--lr",           "--decay",           "--seed",    "--temporal",
    "--temporal-window", "--temporal-far", "--temporal-margin", "--loss"};

// The network, the optimiser and the schedule.
void add_model_options(CLI::App* command, TrainFlags& flags) {
    TrainOptions& o = flags.options;
    command->add_option("--latent", o.model.latent, "Latent dimension")->capture_default_str();
    command->add_option("--epochs", o.epochs, "Number of epochs (total, also when resuming)")
        ->capture_default_str();
    command->add_option("--batch", o.batch, "Mini-batch size")->capture_default_str();
    command->add_option("--optimizer", o.optimizer, "rmsprop or adam")->capture_default_str();
    command->add_option("--lr", o.lr, "Learning rate")->capture_default_str();
    command->add_option("--decay", o.decay, "Keras-style learning-rate decay per step")
        ->capture_default_str();
    command->add_option("--seed", o.seed, "Seed of weights, shuffling, dropout and sampling")
        ->capture_default_str();
    command->add_option("--threads", o.threads, "Threads (same seed + threads = same numbers)")
        ->capture_default_str();
    command->add_option("--checkpoint-every", o.checkpoint_every, "Write model.lmv every K epochs")
        ->capture_default_str();
    command->add_flag("--resume", o.resume, "Continue from RUN/model.lmv");
    command->add_option("--size", flags.size, "Frame size the model sees (size x size x 3)")
        ->capture_default_str();
    command->add_option("--filters", o.model.filters, "Convolution channels")
        ->capture_default_str();
    command->add_option("--hidden", o.model.hidden, "Dense width")->capture_default_str();
    command->add_option("--dropout", o.model.dropout, "Dropout rate")->capture_default_str();
}

// The time-contrastive term (--temporal W; 0 is the thesis's loss).
void add_temporal_options(CLI::App* command, TrainOptions& o) {
    command
        ->add_option("--temporal", o.temporal.weight,
                     "Weight of the time-contrastive term learned from the tour order (0: the "
                     "thesis's loss)")
        ->capture_default_str();
    command
        ->add_option("--temporal-window", o.temporal.window,
                     "Frames this many tour steps apart or fewer are near")
        ->capture_default_str();
    command
        ->add_option("--temporal-far", o.temporal.far,
                     "Frames more than this many tour steps apart are far")
        ->capture_default_str();
    command
        ->add_option("--temporal-margin", o.temporal.margin,
                     "Far frames are pushed this far apart in latent space")
        ->capture_default_str();
}

// The loss: bce (the thesis) or vae-gan and its discriminator.
void add_loss_options(CLI::App* command, TrainOptions& o) {
    command
        ->add_option("--loss", o.loss,
                     "bce (the thesis: binary cross-entropy in pixels) or vae-gan (reconstruction "
                     "in a discriminator's features, plus the adversarial term)")
        ->capture_default_str();
    command
        ->add_option("--gamma", o.vaegan.gamma,
                     "vae-gan: weight of the decoder's reconstruction against fooling the "
                     "discriminator")
        ->capture_default_str();
    command
        ->add_option("--dis-filters", o.vaegan.filters,
                     "vae-gan: the discriminator's convolution channels")
        ->capture_default_str();
    command
        ->add_option("--pixel", o.vaegan.pixel,
                     "vae-gan: weight of the pixel cross-entropy added to the reconstruction "
                     "term (0: the paper's objective)")
        ->capture_default_str();
    command
        ->add_option("--edges", o.vaegan.edges,
                     "vae-gan: weight of the image-gradient difference (the reconstruction's "
                     "edges against the frame's) added to the reconstruction term")
        ->capture_default_str();
    command
        ->add_option("--ssim", o.vaegan.ssim,
                     "vae-gan: weight of the structural dissimilarity, 1 - SSIM over every 11 x 11 "
                     "window, added to the reconstruction term")
        ->capture_default_str();
    command->add_flag("--balance", o.vaegan.balance,
                      "vae-gan: pause the discriminator when it is too good and the decoder when "
                      "it is too weak (the authors' equilibrium rule, 0.68 +- 0.35)");
    command
        ->add_option("--dis-lr-scale", o.vaegan.dis_lr_scale,
                     "vae-gan: the discriminator's learning rate over --lr")
        ->capture_default_str();
}

// A bar rewritten in place on a terminal, instead of a line per epoch.
void show_progress_bar(TrainOptions& options) {
    options.progress = [](const TrainProgress& p) {
        if (p.step > 0)
            std::fprintf(stderr, "\repoch %d/%d %s loss %.2f  ETA %s   ", p.epoch, p.epochs,
                         bar_text(p.step, p.steps).c_str(), p.mean_loss,
                         clock_text(p.eta_seconds).c_str());
        if (p.finished && p.step > 0) std::fprintf(stderr, "\n");
        std::fflush(stderr);
    };
}

// The command's run: the options checked, the data set loaded, the run trained.
void run_train(const TrainFlags& flags, const CLI::App& command) {
    auto options = flags.options;
    auto note_given = [&](const auto& names) {
        for (const char* name : names)
            if (command.count(name) > 0) options.given.push_back(name);
    };
    note_given(k_model_options);
    note_given(k_vaegan_options);
    if (flags.size < 4 || flags.size > 4096 || flags.size % 2)
        throw_input_error("--size",
                          "expected an even number in 4..4096, got " + std::to_string(flags.size));
    options.model.width = options.model.height = flags.size;
    options.model.channels = 3;
    validate(options);  // before the (slow) data set load
    const Dataset data = load_dataset(flags.data, flags.size);
    std::cout << "training on " << data.count() << " frames of " << data.width << "x" << data.height
              << " from " << data.folder.string() << std::endl;
    const RunLock lock(flags.out);  // one writer per run folder
    // SIGINT finishes the current epoch, writes its checkpoint and stops; a second SIGINT
    // kills at once (every file is written atomically, so nothing is left half-written).
    std::signal(SIGINT, [](int) {
        request_training_stop();
        std::signal(SIGINT, SIG_DFL);
    });
    if (::isatty(2)) show_progress_bar(options);
    const TrainResult result = train_run(data, flags.out, options, std::cout);
    std::signal(SIGINT, SIG_DFL);
    if (result.interrupted) throw ExitCode{130};
    if (!result.history.empty())
        std::cout << "final loss " << result.history.back().loss << " nats per image" << std::endl;
    std::cout << "run folder: " << flags.out << std::endl;
}

}  // namespace

void add_train_command(CLI::App& app) {
    auto* command = app.add_subcommand(
        "train",
        "Train the VAE on DATA/frames into a run folder (history, checkpoint, latent codes)");
    auto flags = std::make_shared<TrainFlags>();
    command->add_option("--data", flags->data, "Data set folder (DATA/frames/*.png|jpg)")
        ->required();
    command->add_option("--out", flags->out, "Run folder to write (created if missing)")
        ->required();
    add_model_options(command, *flags);
    add_temporal_options(command, flags->options);
    add_loss_options(command, flags->options);
    command
        ->add_option("--stop-after", flags->options.stop_after,
                     "Stop after this epoch as if interrupted (for tests)")
        ->group("");
    command->callback([flags, command] { run_train(*flags, *command); });
}

}  // namespace lm::cli

// `latentmap demo`: the whole study on the built-in house and the second house, as a chain of the
// CLI's own commands run in-process. Each stage has a key (a SHA-256 over the source revision, the
// stage's command line and the keys of the stages it reads); a stage whose key matches the
// one recorded after its last success, and whose output exists, is reused, so a second
// demo finishes in seconds and a changed parameter reruns exactly what depends on it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>
#include "core/common/version.h"

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/run_folder.h"
#include "core/nav/planner.h"
#include "report/cli/app.h"
#include "report/cli/commands.h"
#include "report/cli/nav_run.h"

namespace lm::cli {

namespace {

struct DemoOptions {
    std::string out = "out/demo";
    bool quick = false;
    int seed = 1;
    int frames = 0;  // 0: 1000, or 240 with --quick
    int epochs = 0;  // 0: the default for the mode
    int pairs = 0;
    bool vae_gan = false;  // also the sharper-decoder study (run_decoder_study)
};

const std::vector<std::string> k_methods = {"straight",   "gd-length",      "gd-energy", "graph",
                                            "graph-tour", "graph-verified", "tour"};
// The descent planners take seconds per plan at the thesis network's size, so the benchmark's
// hundreds of pairs use the planners that answer in milliseconds; the three cases are planned
// with all of them. The ablation's other runs need only its planners and the tour.
const std::string k_benchmark_methods = "straight,graph,graph-tour,graph-verified,tour";
const std::string k_ablation_methods = "graph-tour,graph-verified,tour";
// Benchmarks with a decoded planner match its routes in pixels and in features, on the same
// plans (issue 21's success and SPL under each similarity); graph planners need no similarity.
const std::string k_benchmark_similarities = "euclidean,feature";
const std::vector<std::string> k_cases = {"case1", "case2", "case3"};
// The decoded planners are planned again with the feature similarity (thesis §7.2: nearest
// frames in the encoder's features instead of pixels), so the report shows both.
const std::vector<std::string> k_feature_methods = {"gd-length"};
// demo --vae-gan: the VAE-GAN setting nearest both reconstruction targets, on the network
// without the thesis's dropout, beside a bce run of that network (docs/performance.md).
const std::vector<std::string> k_study_network = {"--dropout", "0"};
const std::vector<std::string> k_study_vaegan = {"--loss",  "vae-gan", "--pixel",   "3",
                                                 "--gamma", "0.01",    "--balance", "--ssim",
                                                 "30",      "--edges", "3000"};

std::string join(const std::vector<std::string>& words) {
    std::string out;
    for (const auto& w : words) out += (out.empty() ? "" : " ") + w;
    return out;
}

class StageRunner {
  public:
    explicit StageRunner(fs::path out) : stamps_(std::move(out) / ".stages") {}

    // Runs `arguments` unless the recorded key for `name` matches and `output` exists.
    // Returns the stage's key, for the stages that depend on it.
    // optional: a stage whose failure (exit 2, e.g. a graph that does not connect the two
    // frames) is reported and recorded, and the study goes on without it.
    std::string run(const std::string& name, const std::vector<std::string>& arguments,
                    const fs::path& output, const std::string& upstream_key,
                    bool optional = false) {
        const std::string key = sha256_hex(std::string(lm::source_revision()) + "\n" +
                                           join(arguments) + "\n" + upstream_key);
        const fs::path stamp = stamps_ / (name + ".key");
        std::error_code ec;
        ++index_;
        if (fs::exists(output, ec) && fs::exists(stamp, ec)) {
            const std::string recorded = read_file(stamp);
            if (recorded == key || recorded == key + "\nfailed\n") {
                std::printf("demo: [%d] %s: up to date, reused%s\n", index_, name.c_str(),
                            recorded == key ? "" : " (it failed before; left out)");
                std::fflush(stdout);
                return key;
            }
        }
        std::printf("demo: [%d] %s: latentmap %s\n", index_, name.c_str(), join(arguments).c_str());
        std::fflush(stdout);
        const auto start = std::chrono::steady_clock::now();
        const int code = run_command_line(arguments);
        if (code == 2 && optional) {
            std::printf("demo: [%d] %s: failed (see the line above); left out of the study\n",
                        index_, name.c_str());
            std::fflush(stdout);
            write_file_atomic(stamp, key + "\nfailed\n");
            return key;
        }
        if (code != 0) {
            std::fprintf(stderr, "latentmap: demo: stage %s failed (exit %d)\n", name.c_str(),
                         code);
            throw ExitCode{code};
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("demo: [%d] %s: done in %.1f s\n", index_, name.c_str(), seconds);
        std::fflush(stdout);
        write_file_atomic(stamp, key);
        return key;
    }

  private:
    fs::path stamps_;
    int index_ = 0;
};

// One house of the study: its data set (with novel views), a run trained as the thesis did and
// one with the time-contrastive term, both benchmarked; the folders and the stages' keys.
struct HouseStages {
    fs::path data, thesis_run, temporal_run;
    std::string house_key, thesis_train_key, benchmarks_key;
};

struct DemoSizes {
    int frames, epochs, pairs, novel;
    std::string seed;
};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::vector<std::string> train_arguments(const fs::path& data, const fs::path& run,
                                         const DemoSizes& sizes) {
    return {"train",
            "--data",
            data.string(),
            "--out",
            run.string(),
            "--epochs",
            std::to_string(sizes.epochs),
            "--seed",
            sizes.seed};
}

std::vector<std::string> benchmark_arguments(const fs::path& run, const std::string& methods,
                                             const DemoSizes& sizes) {
    std::vector<std::string> arguments = {"benchmark",
                                          "--run",
                                          run.string(),
                                          "--pairs",
                                          std::to_string(sizes.pairs),
                                          "--seed",
                                          sizes.seed,
                                          "--methods",
                                          methods,
                                          "--novel",
                                          std::to_string(sizes.novel),
                                          "--localise",
                                          "appearance"};
    const std::vector<std::string> names = parse_name_list(methods);
    if (!std::all_of(names.begin(), names.end(), is_graph_planner))
        arguments.insert(arguments.end(), {"--similarity", k_benchmark_similarities});
    return arguments;
}

// A thesis case planned on `run`. The descent planners cost a batch-1 decode and VJP per point
// per sweep; --quick keeps them to a few sweeps so the whole study stays under a minute.
std::vector<std::string> plan_arguments(const fs::path& run, const std::string& name,
                                        const std::string& method, const std::string& similarity,
                                        bool quick) {
    std::vector<std::string> arguments = {"plan", "--run",    run.string(), "--case",
                                          name,   "--method", method};
    if (similarity != "euclidean") arguments.insert(arguments.end(), {"--similarity", similarity});
    if (quick && method.rfind("gd-", 0) == 0) arguments.insert(arguments.end(), {"--sweeps", "5"});
    return arguments;
}

HouseStages run_house(StageRunner& stages, const std::string& label, const fs::path& folder,
                      const fs::path& plan, const DemoSizes& sizes,
                      const std::string& thesis_methods) {
    HouseStages h{folder / "house", folder / "run", folder / "run-temporal", "", "", ""};
    const std::vector<std::string> house = {"house",
                                            "--out",
                                            h.data.string(),
                                            "--frames",
                                            std::to_string(sizes.frames),
                                            "--seed",
                                            sizes.seed,
                                            "--novel",
                                            std::to_string(sizes.novel),
                                            "--plan",
                                            plan.string()};
    h.house_key = stages.run(label + "house", house, h.data / "dataset.json",
                             fs::exists(plan) ? sha256_file(plan) : "");
    char weight[32];
    std::snprintf(weight, sizeof weight, "%g", k_demo_temporal_weight);
    h.thesis_train_key = stages.run(label + "train", train_arguments(h.data, h.thesis_run, sizes),
                                    RunFolder{h.thesis_run}.model_file(), h.house_key);
    const std::string temporal_key =
        stages.run(label + "train-temporal",
                   with(train_arguments(h.data, h.temporal_run, sizes), {"--temporal", weight}),
                   RunFolder{h.temporal_run}.model_file(), h.house_key);
    h.benchmarks_key =
        stages.run(label + "benchmark", benchmark_arguments(h.thesis_run, thesis_methods, sizes),
                   RunFolder{h.thesis_run}.benchmark_file(), h.thesis_train_key);
    h.benchmarks_key += stages.run(label + "benchmark-temporal",
                                   benchmark_arguments(h.temporal_run, k_ablation_methods, sizes),
                                   RunFolder{h.temporal_run}.benchmark_file(), temporal_key);
    return h;
}

// demo --vae-gan, on the built-in house: a bce run and a VAE-GAN run of the same network, each
// benchmarked, its thesis cases planned with both similarities and its figures drawn, then
// `compare` of the thesis run, the bce run and the VAE-GAN run. Returns the comparison's page.
fs::path run_decoder_study(StageRunner& stages, const HouseStages& main,
                           const std::string& main_figures_key, const fs::path& out,
                           const DemoSizes& sizes, bool quick) {
    const fs::path bce = out / "run-dropout0", vaegan = out / "run-vae-gan";
    std::string keys = main_figures_key;  // compare reads the thesis run's figures and plans
    for (const auto& [name, run, loss] :
         {std::tuple{std::string("dropout0"), bce, std::vector<std::string>{}},
          std::tuple{std::string("vae-gan"), vaegan, k_study_vaegan}}) {
        const std::string train_key =
            stages.run("train-" + name,
                       with(with(train_arguments(main.data, run, sizes), k_study_network), loss),
                       RunFolder{run}.model_file(), main.house_key);
        std::string run_key =
            stages.run("benchmark-" + name, benchmark_arguments(run, k_benchmark_methods, sizes),
                       RunFolder{run}.benchmark_file(), train_key);
        for (const auto& c : k_cases)
            for (const std::string similarity : {"euclidean", "feature"})
                run_key +=
                    stages.run("plan-" + name + "-" + c + "-" + plan_label("gd-length", similarity),
                               plan_arguments(run, c, "gd-length", similarity, quick),
                               RunFolder{run}.plans_dir(), train_key, true);
        keys += stages.run("figures-" + name, {"figures", "--run", run.string()},
                           RunFolder{run}.figures_dir(), run_key);
    }
    const fs::path page = out / "compare-vae-gan";
    stages.run("compare-vae-gan",
               {"compare", main.thesis_run.string(), bce.string(), vaegan.string(), "--out",
                page.string()},
               page / "index.html", keys);
    return page / "index.html";
}

void run_demo(const DemoOptions& options) {
    const fs::path out = fs::absolute(options.out);
    const DemoSizes sizes{options.frames > 0 ? options.frames : (options.quick ? 240 : 1000),
                          options.epochs > 0 ? options.epochs : (options.quick ? 4 : 40),
                          options.pairs > 0 ? options.pairs : (options.quick ? 12 : 200),
                          options.quick ? 20 : 1000, std::to_string(options.seed)};
    fs::create_directories(out);

    StageRunner stages(out);
    const fs::path houses = fs::path(LATENTMAP_ASSET_DIR) / "houses";
    // The built-in house is the study; the second house, which no parameter is tuned on,
    // checks that what the ablation shows carries over.
    const HouseStages main =
        run_house(stages, "", out, houses / "default.json", sizes, k_benchmark_methods);
    const HouseStages second = run_house(stages, "second-", out / "second", houses / "second.json",
                                         sizes, k_ablation_methods);
    const fs::path run = main.thesis_run;
    std::string plans_key = main.thesis_train_key;
    auto plan = [&](const std::string& name, const std::string& method,
                    const std::string& similarity) {
        plans_key += stages.run("plan-" + name + "-" + plan_label(method, similarity),
                                plan_arguments(run, name, method, similarity, options.quick),
                                RunFolder{run}.plans_dir(), main.thesis_train_key, true);
    };
    for (const auto& name : k_cases) {
        for (const auto& method : k_methods) plan(name, method, "euclidean");
        for (const auto& method : k_feature_methods) plan(name, method, "feature");
    }
    const std::string ablation_key =
        stages.run("ablation",
                   {"ablation", "--out", RunFolder{run}.ablation_file().string(),
                    "default=" + main.thesis_run.string() + "," + main.temporal_run.string(),
                    "second=" + second.thesis_run.string() + "," + second.temporal_run.string()},
                   RunFolder{run}.ablation_file(), main.benchmarks_key + second.benchmarks_key);
    const std::string figures_key =
        stages.run("figures", {"figures", "--run", run.string(), "--format", "both"},
                   RunFolder{run}.figures_dir(), plans_key + main.benchmarks_key + ablation_key);
    stages.run("report", {"report", "--run", run.string()}, run / "report/index.html", figures_key);
    if (options.vae_gan)
        std::printf(
            "demo: the sharper-decoder comparison: %s\n",
            run_decoder_study(stages, main, figures_key, out, sizes, options.quick).c_str());
    std::printf("%s\n", (run / "report/index.html").c_str());
}

}  // namespace

void add_demo_command(CLI::App& app) {
    auto options = std::make_shared<DemoOptions>();
    auto* command = app.add_subcommand(
        "demo", "Run the whole study on the built-in house and print the report's path");
    command->add_option("--out", options->out, "Output folder (reused between runs)")
        ->capture_default_str();
    command->add_flag("--quick", options->quick,
                      "Small and fast: 240 frames, 4 epochs, 12 benchmark pairs, 20 novel views");
    command->add_option("--seed", options->seed, "Seed for the house, training and benchmark")
        ->capture_default_str();
    command
        ->add_option("--frames", options->frames, "Tour frames (default 1000, or 240 with --quick)")
        ->check(CLI::Range(60, 20000));
    command
        ->add_option("--epochs", options->epochs, "Training epochs (default 40, or 4 with --quick)")
        ->check(CLI::Range(1, 100000));
    command
        ->add_option("--pairs", options->pairs, "Benchmark pairs (default 200, or 12 with --quick)")
        ->check(CLI::Range(1, 100000));
    command->add_flag("--vae-gan", options->vae_gan,
                      "Also the sharper-decoder study on the built-in house: a VAE-GAN run and a "
                      "bce run of the same network (no dropout), benchmarked, their thesis cases "
                      "planned with both similarities, and compare of the three runs in "
                      "OUT/compare-vae-gan/");
    command->callback([options] { run_demo(*options); });
}

}  // namespace lm::cli

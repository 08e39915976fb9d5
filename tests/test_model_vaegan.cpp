// VAE-GAN (train --loss vae-gan): the discriminator's shapes, every network's gradient of its
// own objective against finite differences, same seed → same numbers, interrupted + resumed ==
// uninterrupted for both networks, its history and config, an old-format (version 1)
// checkpoint that still loads and resumes, the CLI's bad input for the new options, and
// --similarity feature in the discriminator's features for a vae-gan run.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <tuple>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/dataset.h"
#include "core/data/synthetic.h"
#include "core/model/checkpoint.h"
#include "core/model/trainer.h"
#include "core/nav/graph.h"
#include "core/nav/session.h"
#include "core/nn/layers.h"
#include "render/figures/figures.h"
#include "report/cli/nav_run.h"
#include "report/compare.h"
#include "report/gate.h"
#include "report/run_folder.h"
#include "tests/parameter_gradients.h"
#include "tests/support.h"

using namespace lm;

namespace {

VaeConfig small_config(int size) {
    VaeConfig c;
    c.width = c.height = size;
    c.filters = 4;
    c.hidden = 24;
    c.latent = 2;
    c.dropout = 0.2f;
    return c;
}

DiscriminatorConfig small_discriminator(int size) {
    DiscriminatorConfig c;
    c.width = c.height = size;
    c.filters = 8;
    return c;
}

Dataset small_dataset(int count) {
    return test::small_dataset(count, "vaegan");
}

TrainOptions gan_options(int epochs) {
    TrainOptions o;
    o.model = small_config(12);
    o.epochs = epochs;
    o.batch = 8;
    o.optimizer = "rmsprop";
    o.lr = 0.002f;
    o.checkpoint_every = 2;
    o.loss = "vae-gan";
    o.vaegan.filters = 8;
    return o;
}

std::string history_text(const std::vector<EpochRecord>& h) {
    std::ostringstream out;
    out.precision(17);
    for (const auto& r : h)
        out << r.loss << "," << r.reconstruction << "," << r.kl << "," << r.discriminator << ";";
    return out.str();
}

// Small nonzero biases: zero ones put whole regions exactly on ReLU kinks (see the ELBO test).
template <class Named>
void jitter_biases(Named named, std::uint64_t seed) {
    nn::Rng jitter(seed);
    for (auto& [name, p] : named)
        if (p->name == "bias")
            for (float& v : p->value.data) v = float(0.1 * (jitter.uniform() - 0.5));
}

}  // namespace

TEST_CASE("discriminator: 60x60 → Dis_l 32x8x8 → one logit, the same whatever the batch",
          "[model]") {
    Discriminator dis(DiscriminatorConfig{}, 3);
    CHECK(dis.feature_dim() == 32 * 8 * 8);
    const auto layers = dis.describe();
    REQUIRE(layers.size() == 8);
    CHECK(layers[0].output_shape == std::vector<int>{16, 30, 30});
    CHECK(layers[2].output_shape == std::vector<int>{32, 15, 15});
    CHECK(layers[4].output_shape == std::vector<int>{32, 8, 8});
    CHECK(layers.back().output_shape == std::vector<int>{1});
    CHECK(dis.parameter_count() ==
          (16 * 3 * 16 + 16) + (32 * 16 * 16 + 32) + (32 * 32 * 9 + 32) + (2048 + 1));
    const MatrixRf x = synthetic_frames(5, 60, 2);
    const MatrixRf all = dis.logits(x), one = dis.logits(x.topRows(1));
    REQUIRE(all.rows() == 5);
    REQUIRE(all.cols() == 1);
    CHECK(one(0, 0) == Approx(all(0, 0)).epsilon(1e-5));
    CHECK(dis.features(x).cols() == 2048);
}

TEST_CASE(
    "vae-gan gradients: encoder, decoder and discriminator each match finite differences "
    "of their own objective",
    "[model]") {
    const int size = 12, n = 3;
    Vae vae(small_config(size), 5);
    Discriminator dis(small_discriminator(size), 6);
    jitter_biases(vae.named_parameters(), 11);
    jitter_biases(dis.named_parameters(), 12);
    VaeGanOptions o;
    o.gamma = 0.5;  // both parts of the decoder's objective matter at this γ
    o.filters = 8;
    // The paper's objective, with the pixel BCE added, and with the edge difference or the
    // structural dissimilarity as well.
    const auto [pixel, edges, ssim] = GENERATE(
        table<double, double, double>({{0, 0, 0}, {0.25, 0, 0}, {0.25, 4, 0}, {0.25, 0, 2}}));
    o.pixel = pixel;
    o.edges = edges;
    o.ssim = ssim;
    INFO("pixel " << o.pixel << ", edges " << o.edges << ", ssim " << o.ssim);
    const MatrixRf x = synthetic_frames(n, size, 2);
    const nn::Rng start(17);
    auto run = [&] {
        nn::Rng r = start;  // the same dropout masks, ε and prior draws every time
        return vaegan_gradients(vae, dis, x.data(), n, r, o);
    };
    const BatchLoss l = run();
    CHECK(l.loss == Approx(l.reconstruction + l.kl));
    CHECK(l.reconstruction > 0);
    CHECK(l.discriminator > 0);
    const auto named = vae.named_parameters();
    // The decoder's parameters follow the encoder's heads (z_mean, z_log_var).
    std::size_t decoder_begin = 0;
    for (std::size_t i = 0; i < named.size(); ++i)
        if (named[i].first.rfind("z_log_var", 0) == 0) decoder_begin = i + 1;
    REQUIRE(decoder_begin > 0);
    REQUIRE(decoder_begin < named.size());

    SECTION("encoder: KL + L_llike (+ pixel · BCE + edges · GDL + ssim · (1 − SSIM))") {
        // With the edge difference, a smaller step: an encoder weight moves every output pixel,
        // so a larger step carries some adjacent pair across the term's kink at equality.
        const auto [checked, agreed] = test::check_parameter_gradients(
            named, 0, decoder_begin, [&] { return (run().loss) / n; }, o.edges > 0 ? 5e-4f : 2e-3f);
        REQUIRE(checked >= 20);
        CHECK(agreed >= checked - 2);
    }
    SECTION("decoder: γ · (L_llike + pixel · BCE + edges · GDL + ssim · (1 − SSIM)) − L_GAN") {
        const auto [checked, agreed] = test::check_parameter_gradients(
            named, decoder_begin, named.size(),
            [&] {
                const BatchLoss b = run();
                return (o.gamma * b.reconstruction - b.discriminator) / n;
            },
            2e-3f);
        REQUIRE(checked >= 20);
        CHECK(agreed >= checked - 2);
    }
    SECTION("discriminator: L_GAN") {
        const auto dnamed = dis.named_parameters();
        const auto [checked, agreed] = test::check_parameter_gradients(
            dnamed, 0, dnamed.size(), [&] { return run().discriminator / n; }, 2e-3f);
        REQUIRE(checked >= 12);
        CHECK(agreed >= checked - 1);
    }
}

TEST_CASE("vae-gan training: same seed same numbers, resumed equals uninterrupted, its files",
          "[train]") {
    test::TempDir whole("gan-whole"), again("gan-again"), parts("gan-parts");
    const Dataset data = small_dataset(24);
    const TrainOptions o = gan_options(5);
    std::ostringstream log;
    const auto first = train_run(data, whole.path(), o, log);
    REQUIRE(first.completed);
    INFO(history_text(first.history));
    for (const auto& r : first.history) CHECK(r.discriminator > 0);
    CHECK_THAT(log.str(), Catch::Contains(", discriminator "));
    const auto second = train_run(data, again.path(), o, log);
    CHECK(history_text(first.history) == history_text(second.history));
    CHECK(read_file(whole / "latent.csv") == read_file(again / "latent.csv"));

    TrainOptions killed = o;
    killed.stop_after = 3;  // checkpoint at 2; epoch 3 is lost as in a kill
    train_run(data, parts.path(), killed, log);
    TrainOptions resumed = o;
    resumed.resume = true;
    resumed.loss = "bce";  // not given: the checkpoint's loss wins
    const auto rest = train_run(data, parts.path(), resumed, log);
    REQUIRE(rest.completed);
    CHECK(history_text(rest.history) == history_text(first.history));
    CHECK(read_file(whole / "latent.csv") == read_file(parts / "latent.csv"));
    // Both networks and both optimisers resumed: the discriminators end bit-identical.
    Checkpoint a = read_checkpoint(whole / "model.lmv"), b = read_checkpoint(parts / "model.lmv");
    REQUIRE(a.discriminator);
    REQUIRE(b.discriminator);
    REQUIRE(a.discriminator_optimizer);
    CHECK(a.discriminator_optimizer->iterations == 5 * 3);
    const MatrixRf x = data.frames.topRows(4);
    const MatrixRf la = a.discriminator->logits(x), lb = b.discriminator->logits(x);
    CHECK(std::memcmp(la.data(), lb.data(), sizeof(float) * la.size()) == 0);

    const std::string history = read_file(whole / "history.csv");
    CHECK(history.rfind("epoch,loss,reconstruction,kl,seconds,discriminator\n", 0) == 0);
    // The report's reader and the loss figure see the discriminator's part.
    const RunFolder folder = read_run_folder(whole.path());
    REQUIRE(folder.history.size() == 5);
    REQUIRE(folder.history.back().discriminator);
    CHECK(*folder.history.back().discriminator == Approx(first.history.back().discriminator));
    std::vector<EpochRow> rows;
    for (const auto& h : folder.history)
        rows.push_back(
            {h.epoch, h.loss, h.reconstruction, h.kl, h.seconds, h.temporal, h.discriminator});
    const FigureSpec figure = loss_figure(rows, false);
    REQUIRE(figure.panels.size() == 3);
    CHECK(figure.panels[2].title == "discriminator loss");
    for (auto& r : rows) r.discriminator.reset();
    CHECK(loss_figure(rows, false).panels.size() == 2);  // a bce run's figure is unchanged
    const auto config = read_json(whole / "config.json");
    CHECK(config["loss"] == "vae-gan");
    CHECK(config["vaegan"]["gamma"].get<double>() == Approx(1e-5));

    // A resume asking for another loss is refused, naming the option.
    TrainOptions other = o;
    other.resume = true;
    other.epochs = 6;
    other.loss = "bce";
    other.given = {"--loss"};
    CHECK_THROWS_WITH(train_run(data, parts.path(), other, log), Catch::Contains("--loss"));
}

TEST_CASE("resume refuses a checkpoint whose --ssim windows do not fit its frames", "[train]") {
    test::TempDir dir("gan-ssim-small");
    Dataset data = small_dataset(12);
    data.width = data.height = 8;
    data.frames = synthetic_frames(12, 8, 4);
    TrainOptions o = gan_options(1);
    o.model = small_config(8);
    std::ostringstream log;
    REQUIRE(train_run(data, dir.path(), o, log).completed);
    // A hand-edited checkpoint: --ssim is refused for 8 x 8 frames on the command line, so only
    // its saved options can ask for it.
    const auto file = dir / "model.lmv";
    Checkpoint c = read_checkpoint(file);
    c.training["options"]["vaegan"]["ssim"] = 5.0;
    save_checkpoint(file, c.vae, c.optimizer.get(), c.training, &*c.discriminator,
                    c.discriminator_optimizer.get());
    const std::string before = read_file(file);
    TrainOptions resumed = o;
    resumed.resume = true;
    resumed.epochs = 2;
    CHECK_THROWS_WITH(train_run(data, dir.path(), resumed, log),
                      Catch::Contains("model.lmv: bad loss options: --ssim: needs frames of at "
                                      "least 11 x 11 (its window), the run's model is 8 x 8"));
    CHECK(read_file(file) == before);
}

TEST_CASE("a version-1 checkpoint (written before the discriminator) loads and resumes",
          "[model]") {
    const std::filesystem::path fixture =
        std::filesystem::path(LATENTMAP_SOURCE_DIR) / "tests/fixtures/checkpoint-v1.lmv";
    const std::string bytes = read_file(fixture);
    std::uint32_t version = 0;
    std::memcpy(&version, bytes.data() + 8, 4);
    REQUIRE(version == 1);
    Checkpoint old = read_checkpoint(fixture);
    CHECK_FALSE(old.discriminator);
    REQUIRE(old.optimizer);
    CHECK(old.optimizer->iterations == 8);
    CHECK(old.optimizer->slots.size() == 1);
    CHECK(old.vae.config().width == 12);
    CHECK(old.vae.config().hidden == 8);
    const MatrixRf image = old.vae.decode(MatrixRf::Constant(1, 2, 0.5f));
    CHECK(image.allFinite());
    CHECK(old.training["epoch"] == 2);

    // Resume it for one more epoch on frames with the run's data hash: a bce run continues.
    test::TempDir run("v1-resume");
    std::filesystem::copy_file(fixture, run / "model.lmv");
    Dataset data;
    data.folder = "synthetic";
    data.width = data.height = 12;
    data.channels = 3;
    data.frames = synthetic_frames(16, 12, 1);
    data.hash = old.training["data_hash"].get<std::string>();
    TrainOptions o;
    o.resume = true;
    o.epochs = 3;
    std::ostringstream log;
    const auto result = train_run(data, run.path(), o, log);
    CHECK(result.completed);
    REQUIRE(result.history.size() == 3);
    const std::string saved = read_file(run / "model.lmv");
    std::memcpy(&version, saved.data() + 8, 4);
    CHECK(version == k_checkpoint_version);
    CHECK_FALSE(read_checkpoint(run / "model.lmv").discriminator);
}

TEST_CASE(
    "CLI: train --loss, --gamma, --edges and --ssim name what they expect, as bench train does",
    "[cli]") {
    test::TempDir dir("gan-cli");
    const auto bad = test::run_cli("train --data " + (dir / "none").string() + " --out " +
                                   (dir / "run").string() + " --loss wgan");
    INFO(bad.output);
    CHECK(bad.exit_code == 2);
    CHECK_THAT(bad.output, Catch::Contains("--loss"));
    CHECK_THAT(bad.output, Catch::Contains("bce or vae-gan"));
    CHECK(test::error_lines(bad.output) == 1);
    const auto gamma = test::run_cli("train --data " + (dir / "none").string() + " --out " +
                                     (dir / "run").string() + " --loss vae-gan --gamma -1");
    CHECK(gamma.exit_code == 2);
    CHECK_THAT(gamma.output, Catch::Contains("--gamma"));
    // A vae-gan option on a bce run is refused rather than ignored, before the data is read; the
    // structural dissimilarity's window does not fit in frames smaller than 11 x 11.
    for (const auto& [options, expected] :
         {std::pair{"--edges 30", "--edges: applies to --loss vae-gan only"},
          {"--ssim 1", "--ssim: applies to --loss vae-gan only"},
          {"--loss vae-gan --ssim 1 --size 8", "--ssim: needs frames of at least 11 x 11"}}) {
        const auto out = test::run_cli("train --data " + (dir / "none").string() + " --out " +
                                       (dir / "run").string() + " " + options);
        INFO(out.output);
        CHECK(out.exit_code == 2);
        CHECK_THAT(out.output, Catch::Contains(expected));
        CHECK(test::error_lines(out.output) == 1);
        CHECK_FALSE(std::filesystem::exists(dir / "run"));
    }
    const auto bench = test::run_cli("bench train --loss pixels");
    CHECK(bench.exit_code == 2);
    CHECK_THAT(bench.output, Catch::Contains("--loss"));
}

TEST_CASE("compare of a bce and a vae-gan run: reconstructions side by side, sharpness deltas",
          "[report]") {
    test::TempDir dir("gan-compare");
    write_synthetic_dataset(dir / "data", 24, 12, 3);
    const Dataset data = load_dataset(dir / "data", 12);
    TrainOptions o = gan_options(2);
    std::ostringstream log;
    train_run(data, dir / "gan", o, log);
    o.loss = "bce";
    train_run(data, dir / "bce", o, log);
    train_run(data, dir / "bce2", o, log);

    const auto result = write_comparison({dir / "bce", dir / "gan"}, dir / "cmp");
    CHECK(std::filesystem::exists(dir / "cmp/reconstructions-compare.png"));
    const std::string index = read_file(result.index), summary = read_file(result.summary);
    CHECK_THAT(index, Catch::Contains("reconstructions-compare.png"));
    CHECK_THAT(index, Catch::Contains("final discriminator loss"));
    CHECK_THAT(summary, Catch::Contains("reconstructions-compare.png"));
    CHECK_THAT(summary, Catch::Contains("`gradient_ratio`"));
    CHECK_THAT(summary, Catch::Contains("`ssim`"));
    // Two bce runs: no such figure (and an old one is removed).
    const auto same = write_comparison({dir / "bce", dir / "bce2"}, dir / "cmp");
    CHECK_FALSE(std::filesystem::exists(dir / "cmp/reconstructions-compare.png"));
    CHECK_THAT(read_file(same.index), !Catch::Contains("objective"));
    // A vae-gan run of other weights: the same loss name, another objective.
    std::filesystem::copy(dir / "gan", dir / "gan2", std::filesystem::copy_options::recursive);
    nlohmann::json config = read_json(dir / "gan2/config.json");
    config["vaegan"]["pixel"] = 2.0;
    write_json_atomic(dir / "gan2/config.json", config);
    const auto weights = write_comparison({dir / "gan", dir / "gan2"}, dir / "cmp");
    CHECK_THAT(read_file(weights.index),
               Catch::Contains("other settings of one objective (gan: vae-gan, gan2: vae-gan)"));
    CHECK_THAT(read_file(weights.summary), Catch::Contains("(another objective, no delta)"));
}

TEST_CASE("feature similarity of a vae-gan run is the discriminator's Dis_l, cached per space",
          "[nav]") {
    test::TempDir dir("gan-feature");
    write_synthetic_dataset(dir / "data", 24, 12, 3);
    const Dataset data = load_dataset(dir / "data", 12);
    TrainOptions o = gan_options(2);
    o.vaegan.pixel = 0.5;  // the report names every added term
    o.vaegan.edges = 2;
    o.vaegan.ssim = 1;
    std::ostringstream log;
    train_run(data, dir / "gan", o, log);
    o.loss = "bce";
    o.vaegan = {};
    train_run(data, dir / "bce", o, log);

    const Checkpoint gan = read_checkpoint(dir / "gan/model.lmv", false);
    REQUIRE(gan.discriminator);
    const auto run = cli::load_nav_run(dir / "gan");
    NavSession& session = cli::session_of(*run);
    REQUIRE(session.data().features);
    CHECK(session.data().feature_space == "discriminator");
    const MatrixRf& frames = session.data().frames;
    const MatrixRf dis = gan.discriminator->features(frames);
    const MatrixRf enc = gan.vae.features(frames);
    const MatrixRf space = session.data().features->features(frames);
    REQUIRE(space.cols() == gan.discriminator->feature_dim());
    CHECK(space.cols() != enc.cols());
    CHECK(space == dis);

    // A plan's decoded route is the nearest frame in Dis_l of each decoded point.
    PlanSettings settings;
    settings.planner.points = 8;
    settings.similarity = Similarity::feature;
    const nlohmann::json plan = session.plan(2, 20, "straight", settings);
    CHECK(plan["feature_space"] == "discriminator");
    MatrixRf path(8, gan.vae.latent_dim());
    for (int r = 0; r < 8; ++r)
        for (int c = 0; c < path.cols(); ++c) path(r, c) = plan["path"][r][c].get<float>();
    const MatrixRf points = gan.discriminator->features(gan.vae.decode(path));
    for (int r = 1; r + 1 < 8; ++r) {
        Eigen::Index best = 0;
        (dis.rowwise() - points.row(r)).rowwise().squaredNorm().minCoeff(&best);
        CHECK(plan["decoded_route"][r].get<int>() == int(best) + 1);
    }

    // The frames' features are cached in the run folder under the space's key, and read back.
    const auto file = dir / "gan/features.bin";
    REQUIRE(std::filesystem::exists(file));
    const auto cached = load_latents(file, session.data().key + "|features|discriminator");
    REQUIRE(cached);
    CHECK(*cached == dis);
    CHECK_FALSE(load_latents(file, session.data().key + "|features|encoder"));
    const auto again = cli::load_nav_run(dir / "gan");
    CHECK(cli::session_of(*again).data().frame_features(frames) == dis);

    // A bce run keeps the encoder's features.
    const auto bce = cli::load_nav_run(dir / "bce");
    const NavData& bce_data = cli::session_of(*bce).data();
    CHECK(bce_data.feature_space == "encoder");
    const Vae bce_vae = load_vae(dir / "bce/model.lmv");
    CHECK(bce_data.features->features(frames) == bce_vae.features(frames));

    // compare labels the plans that matched in a feature space.
    const auto planned = test::run_cli("plan --run " + (dir / "gan").string() +
                                       " --from 3 --to 20 --method straight --points 8 "
                                       "--similarity feature");
    INFO(planned.output);
    REQUIRE(planned.exit_code == 0);
    // One benchmark scores the decoded planner under both similarities, on the same plans.
    const auto benchmarked = test::run_cli("benchmark --run " + (dir / "gan").string() +
                                           " --pairs 3 --points 8 --methods straight,graph-tour "
                                           "--similarity euclidean,feature");
    INFO(benchmarked.output);
    REQUIRE(benchmarked.exit_code == 0);
    CHECK_THAT(benchmarked.output, Catch::Contains("straight@feature"));
    const nlohmann::json bench = read_json(RunFolder{dir / "gan"}.benchmark_file());
    CHECK(bench["feature_space"] == "discriminator");
    REQUIRE(bench["planners"].size() == 3);
    CHECK(bench["planners"][1]["similarity"] == "feature");
    const auto metrics = gate_metrics(read_run_folder(dir / "gan"));
    CHECK(std::any_of(metrics.begin(), metrics.end(), [](const GateMetric& m) {
        return m.name == "ms_per_plan/straight@feature" && m.value;
    }));
    const auto repeated = test::run_cli("benchmark --run " + (dir / "gan").string() +
                                        " --pairs 3 --similarity feature,feature");
    CHECK(repeated.exit_code == 2);
    CHECK_THAT(repeated.output, Catch::Contains("--similarity: 'feature' is named twice"));
    const auto compared = write_comparison({dir / "bce", dir / "gan"}, dir / "cmp");
    const std::string comparison = read_file(compared.index);
    CHECK_THAT(comparison, Catch::Contains("feature (discriminator)"));
    CHECK_THAT(comparison, Catch::Contains("euclidean, feature (discriminator)"));
    CHECK_THAT(comparison, Catch::Contains("straight@feature: followable_rate"));
    // Their losses measure different sums: said once, and no delta between them.
    CHECK_THAT(comparison, Catch::Contains("The runs were trained with different objectives (bce: "
                                           "bce, gan: vae-gan): their loss and reconstruction "
                                           "measure different sums"));
    CHECK_THAT(comparison, Catch::Contains("another objective, no delta"));  // training table
    const std::string summary = read_file(compared.summary);
    for (const char* metric : {"| `loss` |", "| `reconstruction` |"}) {
        const auto line = summary.substr(summary.find(metric));
        CHECK_THAT(line.substr(0, line.find('\n')),
                   Catch::Contains("(another objective, no delta)"));
    }
    const auto kl = summary.substr(summary.find("| `kl` |"));
    CHECK_THAT(kl.substr(0, kl.find('\n')), Catch::Contains("Δ"));

    // The same method under euclidean similarity keeps its own plan beside the feature one,
    // and each gets its route figure.
    const auto euclidean = test::run_cli("plan --run " + (dir / "gan").string() +
                                         " --from 3 --to 20 --method straight --points 8");
    INFO(euclidean.output);
    REQUIRE(euclidean.exit_code == 0);
    const RunFolder gan_run{dir / "gan"};
    CHECK(read_json(gan_run.plan_file(3, 20, "straight-feature"))["similarity"] == "feature");
    CHECK(read_json(gan_run.plan_file(3, 20, "straight"))["similarity"] == "euclidean");
    const auto drawn = test::run_cli("figures --run " + (dir / "gan").string());
    INFO(drawn.output);
    REQUIRE(drawn.exit_code == 0);
    CHECK(std::filesystem::exists(gan_run.figure_path("route-3-20-straight.png")));
    CHECK(std::filesystem::exists(gan_run.figure_path("route-3-20-straight-feature.png")));
    // The report sets the two similarities' routes side by side.
    const auto reported = test::run_cli("report --run " + (dir / "gan").string());
    INFO(reported.output);
    REQUIRE(reported.exit_code == 0);
    const std::string page = read_file(dir / "gan" / "report" / "index.html");
    CHECK_THAT(page, Catch::Contains("straight under each similarity — euclidean: 3-20 "));
    CHECK_THAT(page, Catch::Contains("; feature: 3-20 "));
    CHECK_THAT(page, Catch::Contains("<td>straight@feature</td>"));  // the benchmark's table
    CHECK_THAT(page, Catch::Contains("<code>PLANNER</code> in pixels; "
                                     "<code>PLANNER@feature</code> in discriminator features"));
    // The tiny run has no poses: no claim on whether a route can be followed.
    CHECK_THAT(page, !Catch::Contains("followable on"));
    CHECK_THAT(page, Catch::Contains("final reconstruction (discriminator features + 0.5 × pixel "
                                     "BCE + 2 × edge difference + 1 × structural "
                                     "dissimilarity)"));
}

TEST_CASE("edge difference: known answers, pairs within a plane only, and its gradient",
          "[model]") {
    // 2 × 2, one channel: a flat reconstruction of a vertical edge misses both right pairs.
    const float flat[] = {0.5f, 0.5f, 0.5f, 0.5f}, edge[] = {0.f, 1.f, 0.f, 1.f};
    CHECK(edge_difference(flat, edge, 1, 1, 2, 2) == Approx(2.0));
    // A reconstruction with the frame's edges, anywhere in value, costs nothing.
    const float shifted[] = {0.2f, 1.f, 0.2f, 1.f}, frame[] = {0.f, 0.8f, 0.f, 0.8f};
    CHECK(edge_difference(shifted, frame, 1, 1, 2, 2) == Approx(0.0).margin(1e-12));
    // One weak right pair and one weak lower pair, 0.1 short each.
    const float y[] = {0.2f, 0.6f, 0.2f, 0.2f}, x[] = {0.f, 0.5f, 0.f, 0.f};
    CHECK(edge_difference(y, x, 1, 1, 2, 2) == Approx(0.02));
    // Two images of two 1 × 2 channels: no pair joins two planes (each plane costs 1).
    const float ramps[] = {0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f}, zeros[8] = {};
    CHECK(edge_difference(ramps, zeros, 2, 2, 1, 2) == Approx(4.0));
    // The gradient: both pairs through pixel 1 are 0.1 too weak (e = −0.1), so ∂/∂y1 = 2 · 2e and
    // descent raises pixel 1 while lowering its two partners (+0.2 each).
    float dy[4] = {};
    edge_difference(y, x, 1, 1, 2, 2, dy);
    CHECK(dy[0] == Approx(0.2));
    CHECK(dy[1] == Approx(-0.4));
    CHECK(dy[3] == Approx(0.2));
    CHECK(dy[2] == Approx(0.0).margin(1e-7));
}

TEST_CASE("structural dissimilarity: known answers, windows within a plane, and its gradient",
          "[model]") {
    // Flat 11 × 11 planes: no contrast, so SSIM is the luminance term (2ab + C1) / (a² + b² + C1).
    const double c1 = 0.01 * 0.01;
    std::vector<float> a(121, 0.2f), b(121, 0.6f);
    const double luminance = (2 * 0.2 * 0.6 + c1) / (0.2 * 0.2 + 0.6 * 0.6 + c1);
    CHECK(structural_dissimilarity(a.data(), b.data(), 1, 1, 11, 11) ==
          Approx(1 - luminance).epsilon(1e-5));
    CHECK(structural_dissimilarity(b.data(), b.data(), 1, 1, 11, 11) == Approx(0).margin(1e-6));
    // 12 × 11: two windows that fit, each the same flat pair.
    a.assign(132, 0.2f);
    b.assign(132, 0.6f);
    CHECK(structural_dissimilarity(a.data(), b.data(), 1, 1, 12, 11) ==
          Approx(2 * (1 - luminance)).epsilon(1e-5));
    // Two images of two channels, one plane of each differing: no window joins two planes.
    std::vector<float> y(4 * 121, 0.6f), x(4 * 121, 0.6f);
    std::fill(y.begin() + 2 * 121, y.begin() + 3 * 121, 0.2f);
    CHECK(structural_dissimilarity(y.data(), x.data(), 2, 2, 11, 11) ==
          Approx(1 - luminance).epsilon(1e-5));
    // Equal means and y = μ + k(x − μ): SSIM is the contrast term (2kσ² + C2) / ((1 + k²)σ² + C2),
    // σ² the variance of x under the window's Gaussian weights (here a checkerboard's).
    std::vector<double> g(11);
    double total = 0;
    for (int i = 0; i < 11; ++i) total += g[std::size_t(i)] = std::exp(-(i - 5) * (i - 5) / 4.5);
    double mean = 0, square = 0;
    std::vector<float> board(121), faint(121);
    for (int r = 0; r < 11; ++r)
        for (int c = 0; c < 11; ++c) {
            const float v = (r + c) % 2 ? 0.7f : 0.3f;
            board[std::size_t(r * 11 + c)] = v;
            const double w = g[std::size_t(r)] * g[std::size_t(c)] / (total * total);
            mean += w * v;
            square += w * double(v) * v;
        }
    const double variance = square - mean * mean, k = 0.5, c2 = 0.03 * 0.03;
    for (std::size_t i = 0; i < board.size(); ++i) faint[i] = float(mean + k * (board[i] - mean));
    const double contrast = (2 * k * variance + c2) / ((1 + k * k) * variance + c2);
    CHECK(structural_dissimilarity(faint.data(), board.data(), 1, 1, 11, 11) ==
          Approx(1 - contrast).epsilon(1e-4));
    // The gradient against central differences, on a textured 13 × 12 pair.
    const int h = 13, w = 12;
    std::vector<float> ty(std::size_t(2 * h * w)), tx(ty.size()), dy(ty.size(), 0.f);
    for (std::size_t i = 0; i < ty.size(); ++i) {
        tx[i] = 0.5f + 0.4f * float(std::sin(0.7 * double(i)));
        ty[i] = 0.5f * tx[i] + 0.25f + 0.2f * float(std::cos(1.3 * double(i)));
    }
    structural_dissimilarity(ty.data(), tx.data(), 2, 1, h, w, dy.data());
    int agreed = 0, checked = 0;
    for (std::size_t i = 0; i < ty.size(); i += 5) {
        std::vector<float> up = ty, down = ty;
        up[i] += 1e-2f;
        down[i] -= 1e-2f;
        const double numeric = (structural_dissimilarity(up.data(), tx.data(), 2, 1, h, w) -
                                structural_dissimilarity(down.data(), tx.data(), 2, 1, h, w)) /
                               2e-2;
        ++checked;
        agreed += std::fabs(numeric - dy[i]) <= 1e-3 + 1e-2 * std::fabs(numeric);
    }
    CHECK(agreed == checked);
}

TEST_CASE("vae-gan equilibrium rule: pause the discriminator when too good, the decoder when weak",
          "[model]") {
    const double low = k_equilibrium - k_equilibrium_margin,
                 high = k_equilibrium + k_equilibrium_margin;
    auto steps = [](double real, double sampled) {
        const EquilibriumSteps s = equilibrium_steps(real, sampled);
        return std::make_pair(s.discriminator, s.decoder);
    };
    CHECK(steps(0.68, 0.68) == std::make_pair(true, true));
    CHECK(steps(low - 0.01, 0.68) == std::make_pair(false, true));   // too good on real images
    CHECK(steps(0.68, low - 0.01) == std::make_pair(false, true));   // too good on samples
    CHECK(steps(high + 0.01, 0.68) == std::make_pair(true, false));  // too weak
    CHECK(steps(0.68, high + 0.01) == std::make_pair(true, false));
    CHECK(steps(low - 0.01, high + 0.01) == std::make_pair(true, true));  // both: both step
    CHECK(steps(low, high) == std::make_pair(true, true));                // the band is closed
}

TEST_CASE(
    "vae-gan --balance, --pixel, --edges, --ssim, --dis-lr-scale: recorded, same seed same "
    "numbers",
    "[train]") {
    test::TempDir a("gan-balance-a"), b("gan-balance-b");
    const Dataset data = small_dataset(24);
    TrainOptions o = gan_options(3);
    o.vaegan.balance = true;
    o.vaegan.pixel = 0.5;
    o.vaegan.dis_lr_scale = 0.5;
    std::ostringstream log;
    const auto first = train_run(data, a.path(), o, log);
    const auto second = train_run(data, b.path(), o, log);
    REQUIRE(first.completed);
    CHECK(history_text(first.history) == history_text(second.history));
    for (const auto& r : first.history) {
        CHECK(r.paused_discriminator + r.paused_decoder <= 3);  // 24 frames, batch 8
    }
    const auto config = read_json(a / "config.json");
    CHECK(config["vaegan"]["balance"] == true);
    CHECK(config["vaegan"]["pixel"].get<double>() == Approx(0.5));
    CHECK(config["vaegan"]["dis_lr_scale"].get<double>() == Approx(0.5));
    Checkpoint saved = read_checkpoint(a / "model.lmv");
    REQUIRE(saved.discriminator_optimizer);
    CHECK(saved.discriminator_optimizer->learning_rate == Approx(0.5 * o.lr));

    // The pixel term is part of the reconstruction the history reports: more than without it.
    TrainOptions plain = gan_options(3);
    test::TempDir c("gan-balance-c");
    const auto without = train_run(data, c.path(), plain, log);
    CHECK(first.history.front().reconstruction > without.history.front().reconstruction);
    // So are the edge difference and the structural dissimilarity, which the config records.
    for (const auto& [key, member, weight] :
         {std::tuple{"edges", &VaeGanOptions::edges, 50.0}, {"ssim", &VaeGanOptions::ssim, 20.0}}) {
        TrainOptions added = gan_options(3);
        added.vaegan.*member = weight;
        test::TempDir e(std::string("gan-balance-") + key);
        const auto with_term = train_run(data, e.path(), added, log);
        INFO(key);
        CHECK(with_term.history.front().reconstruction > without.history.front().reconstruction);
        CHECK(read_json(e / "config.json")["vaegan"][key].get<double>() == Approx(weight));
    }

    // Bad values name their option.
    for (const std::string bad : {"--pixel -1", "--edges -1", "--ssim -1", "--dis-lr-scale 0"}) {
        const auto out = test::run_cli("train --data " + (a / "none").string() + " --out " +
                                       (a / "run").string() + " --loss vae-gan " + bad);
        INFO(out.output);
        CHECK(out.exit_code == 2);
        CHECK_THAT(out.output, Catch::Contains(bad.substr(0, bad.find(' '))));
        CHECK(test::error_lines(out.output) == 1);
    }
}

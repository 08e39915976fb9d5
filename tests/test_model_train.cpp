// Training: ELBO gradients vs finite differences, loss goes down, same seed → same history,
// interrupted + resume == uninterrupted, NaN stops keeping the last checkpoint; data set
// loading errors; the CLI's train/encode/decode paths and bad input (exit 2, named input).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/dataset.h"
#include "core/data/synthetic.h"
#include "core/model/checkpoint.h"
#include "core/model/trainer.h"
#include "core/nn/layers.h"
#include "tests/parameter_gradients.h"
#include "tests/support.h"

using namespace lm;

namespace {

VaeConfig tiny_config(int size = 12) {
    VaeConfig c;
    c.width = c.height = size;
    c.channels = 3;
    c.filters = 4;
    c.hidden = 24;
    c.latent = 2;
    c.dropout = 0.1f;
    return c;
}

Dataset synthetic_dataset(int count, int size, std::uint64_t seed) {
    Dataset d;
    d.folder = "synthetic";
    d.width = d.height = size;
    d.channels = 3;
    d.frames = synthetic_frames(count, size, seed);
    d.hash = "synthetic-" + std::to_string(count) + "-" + std::to_string(size) + "-" +
             std::to_string(seed);
    return d;
}

TrainOptions tiny_options(int epochs) {
    TrainOptions o;
    o.model = tiny_config();
    o.epochs = epochs;
    o.batch = 8;
    o.optimizer = "adam";
    o.lr = 0.003f;
    o.threads = 2;
    o.checkpoint_every = 2;
    return o;
}

std::string losses(const std::vector<EpochRecord>& h) {
    std::ostringstream out;
    out.precision(17);
    for (const auto& r : h)
        out << r.epoch << ":" << r.loss << "," << r.reconstruction << "," << r.kl << ";";
    return out.str();
}

}  // namespace

TEST_CASE("ELBO gradients match finite differences of the loss", "[model]") {
    VaeConfig c = tiny_config(8);
    c.dropout = 0.3f;
    Vae vae(c, 5);
    // Zero-initialised biases put every pixel whose receptive field is all zeros (after a
    // ReLU) exactly on the next ReLU's kink, where central differences see half a slope; so
    // check at a generic point with small nonzero biases.
    nn::Rng jitter(11);
    for (auto& [name, p] : vae.named_parameters())
        if (p->name == "bias")
            for (float& v : p->value.data) v = float(0.1 * (jitter.uniform() - 0.5));
    const MatrixRf x = synthetic_frames(3, 8, 2);
    const nn::Rng start(17);
    auto loss_at = [&]() {
        nn::Rng r = start;  // same dropout masks and ε every time
        return elbo_gradients(vae, x.data(), 3, r).loss / 3.0;
    };
    nn::Rng r = start;
    const BatchLoss l = elbo_gradients(vae, x.data(), 3, r);
    CHECK(l.loss == Approx(l.reconstruction + l.kl));
    CHECK(l.kl > 0);
    const auto named = vae.named_parameters();
    const auto [checked, agreed] =
        test::check_parameter_gradients(named, 0, named.size(), loss_at, 2e-3f);
    // Float32 differences across ReLU kinks may miss one or two of ~60; the rest must agree.
    CHECK(agreed >= checked - 2);
}

TEST_CASE(
    "training a tiny model lowers the loss by a third, and the same seed gives the same history",
    "[train]") {
    test::TempDir a("train-a"), b("train-b");
    const Dataset data = synthetic_dataset(40, 12, 4);
    TrainOptions o = tiny_options(12);
    o.lr =
        0.01f;  // the tiny model tolerates a larger step and reaches its plateau within 12 epochs
    std::ostringstream log;
    const auto first = train_run(data, a.path(), o, log);
    REQUIRE(first.completed);
    REQUIRE(first.history.size() == 12);
    INFO(losses(first.history));
    // Before vs after: the untrained model (the same seed's initial weights) and the trained
    // one, scored on all 40 frames with the same dropout masks and noise. Epoch 1's average
    // is no baseline: the model learns most within it.
    auto score = [&](Vae& vae) {
        nn::Rng r(99);
        return elbo_gradients(vae, data.frames.data(), int(data.frames.rows()), r).loss /
               double(data.frames.rows());
    };
    Vae untrained(o.model, o.seed);
    Checkpoint trained = read_checkpoint(a / "model.lmv");
    const double before = score(untrained), after = score(trained.vae);
    INFO("loss per image before " << before << ", after " << after);
    CHECK(after <= before * (2.0 / 3.0));
    CHECK(first.history.back().loss < first.history.front().loss);
    CHECK(std::filesystem::exists(a / "model.lmv"));
    CHECK(std::filesystem::exists(a / "latent.csv"));
    const auto config = read_json(a / "config.json");
    for (const char* key : {"data", "data_hash", "model", "epochs", "batch", "optimizer", "lr",
                            "seed", "threads", "checkpoint_every"})
        CHECK(config.contains(key));
    const std::string history = read_file(a / "history.csv");
    CHECK(history.rfind("epoch,loss,reconstruction,kl,seconds\n", 0) == 0);
    const std::string latent = read_file(a / "latent.csv");
    CHECK(latent.rfind("frame,mu_1,mu_2,logvar_1,logvar_2\n1,", 0) == 0);

    o.epochs = 3;
    const auto r1 = train_run(data, b.path(), o, log);
    test::TempDir c("train-c");
    const auto r2 = train_run(data, c.path(), o, log);
    CHECK(losses(r1.history) == losses(r2.history));
    CHECK(losses(r1.history) ==
          losses(std::vector<EpochRecord>(first.history.begin(), first.history.begin() + 3)));
}

TEST_CASE("interrupted training resumed from its checkpoint equals the uninterrupted run",
          "[train]") {
    test::TempDir whole("whole"), parts("parts");
    const Dataset data = synthetic_dataset(24, 12, 9);
    TrainOptions o = tiny_options(5);
    o.optimizer = "rmsprop";
    o.lr = 0.002f;
    std::ostringstream log;
    const auto uninterrupted = train_run(data, whole.path(), o, log);
    TrainOptions killed = o;
    killed.stop_after = 3;  // checkpoints at 2; epoch 3 is lost as in a kill
    const auto partial = train_run(data, parts.path(), killed, log);
    CHECK_FALSE(partial.completed);
    CHECK(read_checkpoint(parts / "model.lmv").training["epoch"] == 2);
    TrainOptions resumed = o;
    resumed.resume = true;
    resumed.seed = 999;  // ignored: the checkpoint's seed and RNG state win
    const auto rest = train_run(data, parts.path(), resumed, log);
    CHECK(rest.completed);
    CHECK(losses(rest.history) == losses(uninterrupted.history));
    CHECK(read_file(whole / "latent.csv") == read_file(parts / "latent.csv"));
    const Vae va = load_vae(whole / "model.lmv"), vb = load_vae(parts / "model.lmv");
    const MatrixRf z = MatrixRf::Constant(2, 2, 0.3f);
    const MatrixRf da = va.decode(z), db = vb.decode(z);
    CHECK(std::memcmp(da.data(), db.data(), sizeof(float) * da.size()) == 0);
}

TEST_CASE("a NaN loss stops training and keeps the last good checkpoint", "[train]") {
    test::TempDir run("nan");
    Dataset data = synthetic_dataset(16, 12, 3);
    TrainOptions o = tiny_options(2);
    std::ostringstream log;
    train_run(data, run.path(), o, log);
    data.frames(5, 7) = std::nanf("");
    o.epochs = 4;
    o.resume = true;
    try {
        train_run(data, run.path(), o, log);
        FAIL("NaN loss did not stop training");
    } catch (const InputError& e) {
        const std::string message = e.what();
        CHECK_THAT(message, Catch::Contains("NaN"));
        CHECK_THAT(message, Catch::Contains("model.lmv"));
    }
    CHECK(read_checkpoint(run / "model.lmv").training["epoch"] == 2);
}

TEST_CASE("data set loading: natural order, area resize, and errors naming the file", "[train]") {
    test::TempDir dir("data");
    write_synthetic_dataset(dir.path(), 12, 16, 5);
    // Natural order: 2 < 10 also without zero padding.
    std::filesystem::rename(dir / "frames/000002.png", dir / "frames/2.png");
    std::filesystem::rename(dir / "frames/000010.png", dir / "frames/10.png");
    const Dataset d = load_dataset(dir.path(), 8);
    CHECK(d.count() == 12);
    CHECK(d.frames.cols() == 3 * 64);
    CHECK(d.frame_files[0] == "000001.png");
    CHECK(d.frame_files[1] == "2.png");
    CHECK(d.frame_files[9] == "10.png");
    CHECK(d.hash.size() == 64);
    CHECK(d.provenance["source"] == "synthetic");
    CHECK(d.frames.minCoeff() >= 0.f);
    CHECK(d.frames.maxCoeff() <= 1.f);
    // Area interpolation of the 16x16 frame to 8x8 averages 2x2 blocks.
    const Image full = load_image(dir / "frames/000001.png", 0, 0);
    const double block =
        (full.at(0, 0, 0) + full.at(1, 0, 0) + full.at(0, 1, 0) + full.at(1, 1, 0)) / 4.0;
    CHECK(d.frames(0, 0) == Approx(block).margin(1.0 / 255));

    auto expect = [](const std::function<void()>& f, const std::string& name) {
        try {
            f();
            FAIL("no error for " << name);
        } catch (const InputError& e) {
            CHECK_THAT(std::string(e.what()), Catch::Contains(name));
        }
    };
    expect([&] { load_dataset(dir / "nowhere", 8); }, "nowhere");
    std::filesystem::create_directories(dir / "empty/frames");
    expect([&] { load_dataset(dir / "empty", 8); }, "frames");
    write_file_atomic(dir / "frames/000005.png", "not a png at all");
    expect([&] { load_dataset(dir.path(), 8); }, "000005.png");
    test::TempDir mixed("mixed");
    write_synthetic_dataset(mixed.path(), 3, 16, 5);
    write_synthetic_dataset(mixed / "other", 1, 20, 5);
    std::filesystem::rename(mixed / "other/frames/000001.png", mixed / "frames/000004.png");
    expect([&] { load_dataset(mixed.path(), 8); }, "000004.png");
}

TEST_CASE("CLI train, encode and decode on a small data set", "[train]") {
    test::TempDir dir("cli");
    write_synthetic_dataset(dir / "data", 16, 12, 2);
    const std::string common = " --data " + (dir / "data").string() +
                               " --size 12 --filters 4 --hidden 16 --latent 2 --batch 8";
    auto r = test::run_cli("train" + common + " --out " + (dir / "run").string() +
                           " --epochs 2 --threads 1");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.output, Catch::Contains("epoch 2/2"));
    CHECK_THAT(r.output, Catch::Contains("run folder"));
    CHECK(std::filesystem::exists(dir / "run/history.csv"));
    r = test::run_cli("encode --run " + (dir / "run").string() + " --data " +
                      (dir / "data").string() + " --out " + (dir / "codes.csv").string());
    REQUIRE(r.exit_code == 0);
    CHECK(read_file(dir / "codes.csv") == read_file(dir / "run/latent.csv"));
    r = test::run_cli("encode --run " + (dir / "run").string() + " --images " +
                      (dir / "data/frames").string() + " --out " + (dir / "codes2.csv").string());
    REQUIRE(r.exit_code == 0);
    r = test::run_cli("decode --run " + (dir / "run").string() + " --z 0,0 --z \"0.5,-1\" --out " +
                      (dir / "png").string());
    REQUIRE(r.exit_code == 0);
    CHECK(std::filesystem::exists(dir / "png/decoded_002.png"));

    // Bad input: exit 2 and one line naming the input.
    const std::string out = " --out " + (dir / "bad").string();
    struct Case {
        std::string args, names;
    };
    const Case cases[] = {
        {"train" + common + out + " --epochs -1", "--epochs"},
        {"train" + common + out + " --lr nan", "--lr"},
        {"train" + common + out + " --batch 0", "--batch"},
        {"train" + common + out + " --optimizer sgd", "--optimizer"},
        {"train --data " + (dir / "missing").string() + out, "missing"},
        {"train" + common + " --out " + (dir / "fresh").string() + " --resume", "model.lmv"},
        {"decode --run " + (dir / "run").string() + " --z 1,2,3 --out " + (dir / "png").string(),
         "1,2,3"},
        {"decode --run " + (dir / "run").string() + " --z 1,x --out " + (dir / "png").string(),
         "1,x"},
        {"encode --run " + (dir / "nowhere").string() + " --data " + (dir / "data").string() +
             " --out x.csv",
         "nowhere"},
    };
    for (const auto& c : cases) {
        const auto bad = test::run_cli(c.args);
        INFO(c.args << "\n" << bad.output);
        CHECK(bad.exit_code == 2);
        CHECK_THAT(bad.output, Catch::Contains(c.names));
        CHECK(std::count(bad.output.begin(), bad.output.end(), '\n') <= 2);
    }
    write_file_atomic(dir / "broken/model.lmv", read_file(dir / "run/model.lmv").substr(0, 100));
    const auto broken = test::run_cli("decode --run " + (dir / "broken").string() +
                                      " --z 0,0 --out " + (dir / "png").string());
    CHECK(broken.exit_code == 2);
    CHECK_THAT(broken.output, Catch::Contains("truncated"));
}

TEST_CASE("a progress callback hears every step and the end, and the log then has no epoch lines",
          "[train]") {
    test::TempDir run("progress");
    const Dataset data = synthetic_dataset(16, 12, 3);  // 2 steps of 8 per epoch
    TrainOptions o = tiny_options(3);
    std::vector<TrainProgress> heard;
    o.progress = [&](const TrainProgress& p) { heard.push_back(p); };
    std::ostringstream log;
    const TrainResult r = train_run(data, run.path(), o, log);
    REQUIRE(r.completed);
    REQUIRE(heard.size() == 3 * 2 + 1);
    CHECK(heard[0].epoch == 1);
    CHECK(heard[0].step == 1);
    CHECK(heard[0].steps == 2);
    CHECK(heard[5].epoch == 3);
    CHECK(heard[5].step == 2);
    CHECK(heard[5].mean_loss == Approx(r.history.back().loss).epsilon(1e-9));
    CHECK(heard[5].eta_seconds == Approx(0).margin(1e-9));
    for (size_t i = 0; i + 1 < heard.size(); ++i) CHECK_FALSE(heard[i].finished);
    CHECK(heard.back().finished);
    CHECK(log.str().find("epoch 1/3") == std::string::npos);
}

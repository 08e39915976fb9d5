// The time-contrastive term (train --temporal): its value and gradient against finite
// differences, alone and inside the ELBO; the epoch's anchor/partner batches; W = 0 is the
// thesis's run exactly; a temporal run resumes exactly and records its part in history.csv.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <sstream>

#include "core/common/files.h"
#include "core/data/synthetic.h"
#include "core/model/checkpoint.h"
#include "core/model/temporal.h"
#include "core/model/trainer.h"
#include "core/nn/layers.h"
#include "tests/parameter_gradients.h"
#include "tests/support.h"

using namespace lm;

namespace {

TemporalOptions options_on(double weight) {
    TemporalOptions o;
    o.weight = weight;
    o.window = 2;
    o.far = 5;
    o.margin = 1.5;
    return o;
}

Dataset small_dataset(int count) {
    return test::small_dataset(count, "temporal");
}

TrainOptions small_options(int epochs) {
    TrainOptions o;
    o.model.width = o.model.height = 12;
    o.model.filters = 4;
    o.model.hidden = 24;
    o.model.latent = 2;
    o.model.dropout = 0.1f;
    o.epochs = epochs;
    o.batch = 8;
    o.optimizer = "rmsprop";
    o.lr = 0.002f;
    o.checkpoint_every = 2;
    return o;
}

std::string history_text(const std::vector<EpochRecord>& h) {
    std::ostringstream out;
    out.precision(17);
    for (const auto& r : h) out << r.loss << "," << r.temporal << ";";
    return out.str();
}

}  // namespace

TEST_CASE("temporal term: known value, and its gradient matches finite differences", "[model]") {
    const TemporalOptions o = options_on(3.0);
    SECTION("one near pair and one far pair, by hand") {
        // Frames 0 and 1 are near; 0 and 9, 1 and 9 are far (gap > 5).
        const std::vector<float> mu = {0,    0, 0.6f, 0.8f,
                                       0.5f, 0};  // |0-1| = 1, |0-9| = 0.5, |1-9| = sqrt(0.65)
        const std::vector<int> frames = {0, 1, 9};
        std::vector<float> grad(6, 0.f);
        const double sum = temporal_term(mu.data(), frames.data(), 3, 2, o, grad.data());
        const double far_1 = std::pow(1.5 - 0.5, 2), far_2 = std::pow(1.5 - std::sqrt(0.65), 2);
        CHECK(sum == Approx(3 * 3.0 * (1.0 + 0.5 * (far_1 + far_2))));
    }
    SECTION("random means: every component against central differences") {
        nn::Rng rng(7);
        const int n = 10, k = 3;
        std::vector<float> mu(n * k);
        for (float& v : mu) v = float(rng.normal() * 0.6);
        const std::vector<int> frames = {0, 1, 2, 3, 10, 11, 30, 31, 33, 60};
        std::vector<float> grad(n * k, 0.f);
        temporal_term(mu.data(), frames.data(), n, k, o, grad.data());
        int checked = 0;
        for (int i = 0; i < n * k; ++i) {
            std::vector<float> scratch(n * k, 0.f), up = mu, down = mu;
            const float h = 1e-3f;
            up[i] += h;
            down[i] -= h;
            const double fd = (temporal_term(up.data(), frames.data(), n, k, o, scratch.data()) -
                               temporal_term(down.data(), frames.data(), n, k, o, scratch.data())) /
                              (2.0 * h) / n;  // the gradient is of the batch mean
            CHECK(grad[i] == Approx(fd).margin(2e-3).epsilon(0.01));
            ++checked;
        }
        CHECK(checked == n * k);
    }
    SECTION("pairs already far enough apart, or between the limits, add nothing") {
        const std::vector<float> mu = {0, 0, 5, 0, 0, 9};
        const std::vector<int> frames = {0, 20, 4};  // far, between (gap 4), far
        std::vector<float> grad(6, 0.f);
        CHECK(temporal_term(mu.data(), frames.data(), 3, 2, o, grad.data()) == 0.0);
        for (float g : grad) CHECK(g == 0.f);
    }
}

TEST_CASE("ELBO with the temporal term: parameter gradients match finite differences", "[model]") {
    VaeConfig c = small_options(1).model;
    Vae vae(c, 5);
    nn::Rng jitter(11);
    for (auto& [name, p] : vae.named_parameters())
        if (p->name == "bias")
            for (float& v : p->value.data) v = float(0.1 * (jitter.uniform() - 0.5));
    const MatrixRf x = synthetic_frames(4, 12, 2);
    const std::vector<int> frames = {3, 4, 40, 41};
    TemporalOptions o = options_on(50.0);  // as large as the reconstruction's pull on the encoder
    o.far = 10;
    o.margin = 3;  // every far pair inside the hinge
    const TemporalBatch batch{&o, frames.data()};
    const nn::Rng start(17);
    auto loss_at = [&]() {
        nn::Rng r = start;
        return elbo_gradients(vae, x.data(), 4, r, batch).loss / 4.0;
    };
    nn::Rng r = start;
    const BatchLoss l = elbo_gradients(vae, x.data(), 4, r, batch);
    CHECK(l.temporal > 0);
    CHECK(l.loss == Approx(l.reconstruction + l.kl + l.temporal));
    const auto named = vae.named_parameters();
    // The term reaches the encoder and the mean head only: check those parameters. The hinge
    // makes the loss curve strongly in the encoder's weights: a small step.
    std::size_t encoder_end = 0;
    while (encoder_end < named.size() && named[encoder_end].first.rfind("z_log_var", 0) != 0)
        ++encoder_end;
    const auto [checked, agreed] =
        test::check_parameter_gradients(named, 0, encoder_end, loss_at, 1e-4f);
    REQUIRE(checked >= 12);
    CHECK(agreed >= checked - 2);
}

TEST_CASE("temporal epoch order: anchors from the permutation, each with a partner in the window",
          "[model]") {
    const TemporalOptions o = options_on(1.0);
    std::vector<int> order(25);
    for (int i = 0; i < 25; ++i) order[i] = (i * 7) % 25;
    nn::Rng rng(3);
    const std::vector<int> batches = temporal_epoch_order(order, 25, o, rng);
    REQUIRE(batches.size() == order.size());
    for (std::size_t i = 0; i + 1 < batches.size(); i += 2) {
        CHECK(batches[i] == order[i / 2]);
        const int gap = std::abs(batches[i + 1] - batches[i]);
        CHECK(gap >= 1);
        CHECK(gap <= o.window);
        CHECK(batches[i + 1] >= 0);
        CHECK(batches[i + 1] < 25);
    }
}

TEST_CASE(
    "train --temporal: W = 0 is the thesis run, and a temporal run records its part and resumes "
    "exactly",
    "[train]") {
    const Dataset data = small_dataset(24);
    std::ostringstream log;
    SECTION("weight 0 trains exactly as without the option") {
        test::TempDir a("thesis"), b("weight-zero");
        TrainOptions o = small_options(2);
        const auto plain = train_run(data, a.path(), o, log);
        o.temporal.weight = 0;
        o.temporal.window = 7;  // ignored when the weight is 0
        const auto zero = train_run(data, b.path(), o, log);
        CHECK(history_text(plain.history) == history_text(zero.history));
        CHECK(read_file(a / "history.csv").rfind("epoch,loss,reconstruction,kl,seconds\n", 0) == 0);
        CHECK(read_file(a / "latent.csv") == read_file(b / "latent.csv"));
    }
    SECTION("weight > 0: its own column, and an interrupted run resumed equals the whole run") {
        test::TempDir whole("temporal-whole"), parts("temporal-parts");
        TrainOptions o = small_options(4);
        o.temporal = options_on(5.0);
        const auto uninterrupted = train_run(data, whole.path(), o, log);
        REQUIRE(uninterrupted.completed);
        for (const auto& r : uninterrupted.history) CHECK(r.temporal > 0);
        CHECK(read_file(whole / "history.csv")
                  .rfind("epoch,loss,reconstruction,kl,seconds,temporal\n", 0) == 0);
        TrainOptions killed = o;
        killed.stop_after = 3;
        train_run(data, parts.path(), killed, log);
        TrainOptions resumed = small_options(4);  // the checkpoint's temporal options win
        resumed.resume = true;
        const auto rest = train_run(data, parts.path(), resumed, log);
        CHECK(history_text(rest.history) == history_text(uninterrupted.history));
        CHECK(read_file(whole / "latent.csv") == read_file(parts / "latent.csv"));
    }
}

TEST_CASE("temporal options out of range name the option", "[train]") {
    TemporalOptions o;
    o.weight = -1;
    CHECK_THROWS_WITH(validate(o), Catch::Contains("--temporal"));
    o = options_on(1);
    o.far = o.window;
    CHECK_THROWS_WITH(validate(o), Catch::Contains("--temporal-far"));
    o = options_on(1);
    o.margin = 0;
    CHECK_THROWS_WITH(validate(o), Catch::Contains("--temporal-margin"));
}

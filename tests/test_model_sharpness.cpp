// Sharpness of reconstructions (core/model/sharpness.h): the gradient magnitude by hand, the
// frames every run measures, and the file train writes at the end of every run.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "core/common/files.h"
#include "core/data/synthetic.h"
#include "core/model/sharpness.h"
#include "core/model/trainer.h"
#include "report/gate.h"
#include "report/run_folder.h"
#include "tests/support.h"

using namespace lm;

TEST_CASE("sharpness: gradient magnitude by hand, the same frames for every run", "[model]") {
    // One 3x2 one-channel image: rows 0 1 3 / 0 0 0; the pixels with a right and a lower
    // neighbour: (0,0): dx 1, dy 0 → 1; (1,0): dx 2, dy −1 → √5.
    MatrixRf image(1, 6);
    image << 0, 1, 3, 0, 0, 0;
    CHECK(mean_gradient_magnitude(image, 3, 2, 1) == Approx((1 + std::sqrt(5.0)) / 2));
    CHECK(sharpness_frames(40).size() == 40);
    const auto picked = sharpness_frames(1000);
    REQUIRE(picked.size() == 100);
    CHECK(picked[0] == 0);
    CHECK(picked[1] == 10);
    CHECK(picked[99] == 990);
}

TEST_CASE("every run ends with sharpness.json, and the report and the gate read it", "[train]") {
    test::TempDir run("sharpness");
    Dataset data;
    data.folder = "synthetic";
    data.width = data.height = 12;
    data.channels = 3;
    data.frames = synthetic_frames(30, 12, 4);
    data.hash = "synthetic-sharpness";
    TrainOptions o;
    o.model.width = o.model.height = 12;
    o.model.filters = 4;
    o.model.hidden = 16;
    o.model.latent = 2;
    o.epochs = 2;
    o.batch = 10;
    std::ostringstream log;
    REQUIRE(train_run(data, run.path(), o, log).completed);
    const auto sharp = read_json(run / "sharpness.json");
    CHECK(sharp["count"] == 30);
    CHECK(sharp["frames"][0] == 1);
    const Vae vae = load_vae(run / "model.lmv");
    const Sharpness again = measure_sharpness(vae, data.frames);
    CHECK(sharp["gradient_ratio"].get<double>() == Approx(again.gradient_ratio));
    CHECK(sharp["ssim"].get<double>() == Approx(again.ssim));
    CHECK(again.gradient_ratio > 0);
    CHECK(again.ssim <= 1.0);
    // A model decoding the frames themselves would score 1 and 1: the ratio of the frames to
    // themselves, by the same function.
    CHECK(mean_gradient_magnitude(data.frames, 12, 12, 3) == Approx(again.gradient_frames));

    const RunFolder folder = read_run_folder(run.path(), false);
    REQUIRE(folder.sharpness);
    bool ratio = false, ssim = false;
    for (const auto& m : gate_metrics(folder)) {
        ratio = ratio || (m.name == "gradient_ratio" && m.value);
        ssim = ssim || (m.name == "ssim" && m.value);
    }
    CHECK(ratio);
    CHECK(ssim);
}

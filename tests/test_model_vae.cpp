// The thesis VAE: layer shapes and parameter count, inference API, VJP/JVP exactness,
// checkpoint round trip and every kind of damaged checkpoint.
#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/model/affine_pieces.h"
#include "core/model/checkpoint.h"
#include "core/model/layer_profile.h"
#include "core/model/vae.h"
#include "core/model/vae_impl.h"
#include "core/nav/planner.h"
#include "core/nn/rng.h"
#include "tests/support.h"

using namespace lm;

namespace {

MatrixRf random_matrix(int rows, int cols, std::uint64_t seed, double scale = 1.0) {
    nn::Rng rng(seed);
    MatrixRf m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = float(scale * rng.normal());
    return m;
}

// 4 filters: NCHW throughout; 16: channel-blocked activations between the convolutions.
VaeConfig small_config(int filters = 4) {
    VaeConfig c;
    c.width = c.height = 8;
    c.channels = 2;
    c.filters = filters;
    c.hidden = 16;
    c.latent = 3;
    return c;
}

}  // namespace

TEST_CASE("thesis VAE: every layer shape 60→30→…→61→60 and the parameter count", "[model]") {
    Vae vae(VaeConfig{}, 1);
    const auto rows = vae.describe();
    std::vector<std::vector<int>> shapes;
    std::vector<std::string> names;
    for (const auto& r : rows) {
        shapes.push_back(r.output_shape);
        names.push_back(r.name);
    }
    const std::vector<std::vector<int>> expected = {
        {3, 60, 60},  {3, 60, 60},  {32, 30, 30}, {32, 30, 30}, {32, 30, 30}, {28800}, {256},
        {256},        {4},          {4},          {4},          {256},        {256},   {28800},
        {32, 30, 30}, {32, 30, 30}, {32, 30, 30}, {32, 61, 61}, {3, 60, 60}};
    CHECK(shapes == expected);
    CHECK(names.front() == "input");
    CHECK(rows[2].description == "Conv2D 3→32 k2 s2 same, ReLU");
    CHECK(rows[17].description == "ConvTranspose2D 32→32 k3 s2 valid, ReLU");
    CHECK(rows.back().description == "Conv2D 32→3 k2 valid, sigmoid");
    // Encoder: 39 + 416 + 9248*2 + 7373056 + 1028*2; decoder: 1280 + 7401600 + 9248*3 + 387.
    CHECK(vae.parameter_count() == 14825074);
    std::int64_t sum = 0;
    for (const auto& r : rows) sum += r.parameters;
    CHECK(sum == vae.parameter_count());
    CHECK(vae.latent_dim() == 4);
    CHECK(vae.output_dim() == 10800);
}

TEST_CASE("28x28x1 latent-2 VAE builds and runs", "[model]") {
    VaeConfig c;
    c.width = c.height = 28;
    c.channels = 1;
    c.latent = 2;
    Vae vae(c, 3);
    const MatrixRf z = random_matrix(3, 2, 5);
    const MatrixRf x = vae.decode(z);
    REQUIRE(x.rows() == 3);
    REQUIRE(x.cols() == 784);
    CHECK(x.minCoeff() > 0.f);
    CHECK(x.maxCoeff() < 1.f);
    MatrixRf mu, lv;
    vae.encode(x, mu, lv);
    CHECK(mu.rows() == 3);
    CHECK(mu.cols() == 2);
    CHECK(vae.describe()[vae.describe().size() - 2].output_shape == std::vector<int>{32, 29, 29});
}

TEST_CASE("encoder features: pooled last convolution, unit rows, the same whatever the batch",
          "[model]") {
    VaeConfig c;
    c.width = c.height = 28;
    c.channels = 1;
    c.latent = 2;
    c.filters = 16;
    Vae vae(c, 3);
    const MatrixRf x = vae.decode(random_matrix(70, 2, 5));  // more rows than one 64-row chunk
    const MatrixRf f = vae.features(x);
    REQUIRE(f.rows() == 70);
    REQUIRE(f.cols() == 16 * 25);
    for (int r = 0; r < 70; ++r) CHECK(f.row(r).norm() == Approx(1.0).epsilon(1e-5));
    // Row 66 alone (a chunk of its own) gives the numbers it gave in the batch.
    const MatrixRf one = vae.features(x.middleRows(66, 1));
    CHECK((one.row(0) - f.row(66)).cwiseAbs().maxCoeff() < 1e-5f);
    CHECK(f.minCoeff() >= 0.f);                   // means of ReLU outputs
    CHECK((f.row(0) - f.row(1)).norm() > 1e-4f);  // different images, different features
}

TEST_CASE("decoder VJP and JVP: u^T(Jv) = (J^T u)^T v and both match finite differences",
          "[model]") {
    const int filters = GENERATE(4, 16);
    Vae vae(small_config(filters), 7);
    const MatrixRf z = random_matrix(5, 3, 11);
    const MatrixRf v = random_matrix(5, 3, 12);
    const MatrixRf u = random_matrix(5, vae.output_dim(), 13);
    const MatrixRf jv = vae.jvp(z, v);
    const MatrixRf jtu = vae.vjp(z, u);
    // Inference reuses its buffers: the same calls again, after a decode, give the same values.
    vae.decode(z);
    CHECK(vae.jvp(z, v) == jv);
    CHECK(vae.vjp(z, u) == jtu);
    for (int i = 0; i < 5; ++i) {
        const double a = double(u.row(i).dot(jv.row(i)));
        const double b = double(jtu.row(i).dot(v.row(i)));
        CHECK(a == Approx(b).epsilon(1e-4).margin(1e-6));
    }
    // Central differences of decode along v, in double-ish precision via a modest step.
    // Finite differences in float only resolve the 4-filter net: at 16 filters this random
    // decoder's JVP is 270x smaller than its output (norms), below float rounding over 2h.
    if (filters != 4) return;
    const float h = 1e-3f;
    const MatrixRf fd = (vae.decode(z + h * v) - vae.decode(z - h * v)) / (2 * h);
    const double err = (fd - jv).norm() / std::max(1e-12, double(jv.norm()));
    CHECK(err < 2e-2);
    // VJP vs finite differences of the scalar u·g(z) along each latent axis.
    for (int d = 0; d < 3; ++d) {
        MatrixRf e = MatrixRf::Zero(5, 3);
        e.col(d).setConstant(h);
        const MatrixRf up = vae.decode(z + e), down = vae.decode(z - e);
        for (int i = 0; i < 5; ++i) {
            const double fdi = double(u.row(i).dot(up.row(i) - down.row(i))) / (2 * h);
            CHECK(fdi == Approx(double(jtu(i, d))).epsilon(3e-2).margin(1e-3));
        }
    }
}

namespace {

long forward_calls(const LayerProfile& profile) {
    long calls = 0;
    for (const auto& [layer, entry] : profile.layers) calls += entry.calls;
    return calls;
}

}  // namespace

TEST_CASE("vjp_kept equals vjp, and skips the forward pass only where every row is kept",
          "[model]") {
    const int filters = GENERATE(4, 16);
    Vae vae(small_config(filters), 7);
    const MatrixRf z = random_matrix(10, 3, 31);
    const auto cache = vae.make_forward_cache(8);
    REQUIRE(cache);
    // Rows from two decode calls, kept in slots out of order.
    vae.decode(z.topRows(6));
    for (int r = 0; r < 6; ++r) CHECK(vae.keep_decoded(*cache, r, r));
    vae.decode(z.bottomRows(4));
    CHECK(vae.keep_decoded(*cache, 1, 6));  // z row 7
    CHECK(vae.keep_decoded(*cache, 3, 7));  // z row 9
    const std::vector<int> slots = {7, 0, 6, 3, 5};
    MatrixRf points(5, 3);
    for (const auto& [r, from] : {std::pair{0, 9}, {1, 0}, {2, 7}, {3, 3}, {4, 5}})
        points.row(r) = z.row(from);
    const MatrixRf u = random_matrix(5, vae.output_dim(), 32);
    const MatrixRf expected = vae.vjp(points, u);

    LayerProfile profile;
    set_layer_profile(&profile);
    const MatrixRf kept = vae.vjp_kept(cache.get(), slots, points, u);
    const long after_kept = forward_calls(profile);
    // A slot holding another point, an empty slot, and no cache: each recomputes.
    std::vector<int> wrong = slots;
    wrong[2] = 4;
    const MatrixRf wrong_slot = vae.vjp_kept(cache.get(), wrong, points, u);
    const long after_wrong = forward_calls(profile);
    wrong[2] = -1;
    const MatrixRf no_slot = vae.vjp_kept(cache.get(), wrong, points, u);
    const MatrixRf no_cache = vae.vjp_kept(nullptr, slots, points, u);
    set_layer_profile(nullptr);
    CHECK(after_kept == 0);
    CHECK(after_wrong > 0);
    // The recomputing calls run the same forward and backward kernels: equal, bit for bit. The
    // kept masks and image came from decodes at other batch sizes; oneDNN does not promise
    // batch-invariant rounding (here they agree bit for bit too).
    CHECK(wrong_slot == expected);
    CHECK(no_slot == expected);
    CHECK(no_cache == expected);
    CHECK((kept - expected).norm() <= 1e-5f * expected.norm());

    // The forward state is gone after any other call, after new weights, beyond the last 64-row
    // chunk, and after an empty decode.
    vae.vjp(points, u);
    CHECK_FALSE(vae.keep_decoded(*cache, 0, 0));
    CHECK(vae.vjp_kept(cache.get(), {0}, z.topRows(1), u.topRows(1)) ==
          vae.vjp(z.topRows(1), u.topRows(1)));
    vae.decode(z.topRows(2));
    vae.jvp(z.topRows(2), z.topRows(2));
    CHECK_FALSE(vae.keep_decoded(*cache, 0, 0));
    vae.decode(z.topRows(2));
    vae.vjp_kept(cache.get(), {7}, z.row(9), u.topRows(1));
    CHECK_FALSE(vae.keep_decoded(*cache, 0, 0));
    vae.decode(z.topRows(2));
    vae.named_parameters();
    CHECK_FALSE(vae.keep_decoded(*cache, 0, 0));
    vae.decode(z.topRows(2));
    vae.decode(MatrixRf(0, 3));
    CHECK_FALSE(vae.keep_decoded(*cache, 0, 0));
    CHECK(vae.max_kept_rows() == 64);
    vae.decode(random_matrix(70, 3, 33));
    CHECK_FALSE(vae.keep_decoded(*cache, 5, 1));
    CHECK(vae.keep_decoded(*cache, 65, 1));

    // New weights make every kept slot stale.
    vae.decode(z.topRows(6));
    for (int r = 0; r < 6; ++r) REQUIRE(vae.keep_decoded(*cache, r, r));
    for (auto& [name, p] : vae.named_parameters())
        if (name.find("weight") != std::string::npos) p->value.array() *= 1.25f;
    const std::vector<int> first = {0, 1, 2};
    CHECK(vae.vjp_kept(cache.get(), first, z.topRows(3), u.topRows(3)) ==
          vae.vjp(z.topRows(3), u.topRows(3)));
}

namespace {

// The VAE without forward-pass reuse: LatentDecoder's defaults recompute every VJP.
class Recomputing : public LatentDecoder {
  public:
    explicit Recomputing(const LatentDecoder& d) : d_(d) {}
    int latent_dim() const override { return d_.latent_dim(); }
    int output_dim() const override { return d_.output_dim(); }
    MatrixRf decode(const MatrixRf& z) const override { return d_.decode(z); }
    MatrixRf vjp(const MatrixRf& z, const MatrixRf& u) const override {
        ++vjp_calls;
        return d_.vjp(z, u);
    }
    MatrixRf jvp(const MatrixRf& z, const MatrixRf& v) const override { return d_.jvp(z, v); }
    mutable long vjp_calls = 0;

  private:
    const LatentDecoder& d_;
};

// The Vae itself, forward caches and all, counting decode calls (each within one chunk of
// max_kept_rows, so one forward call per decoder layer).
class CountingDecodes : public LatentDecoder {
  public:
    explicit CountingDecodes(const Vae& d) : d_(d) {}
    int latent_dim() const override { return d_.latent_dim(); }
    int output_dim() const override { return d_.output_dim(); }
    MatrixRf decode(const MatrixRf& z) const override {
        count(z);
        return d_.decode(z);
    }
    MatrixRf decode_cached(ForwardCache* cache, const MatrixRf& z) const override {
        count(z);
        cached_calls += cache != nullptr;
        return d_.decode_cached(cache, z);
    }
    MatrixRf vjp(const MatrixRf& z, const MatrixRf& u) const override { return d_.vjp(z, u); }
    MatrixRf jvp(const MatrixRf& z, const MatrixRf& v) const override { return d_.jvp(z, v); }
    int max_kept_rows() const override { return d_.max_kept_rows(); }
    std::unique_ptr<ForwardCache> make_forward_cache(int slots) const override {
        return d_.make_forward_cache(slots);
    }
    bool keep_decoded(ForwardCache& cache, int row, int slot) const override {
        return d_.keep_decoded(cache, row, slot);
    }
    MatrixRf vjp_kept(const ForwardCache* cache, const std::vector<int>& slots, const MatrixRf& z,
                      const MatrixRf& u) const override {
        return d_.vjp_kept(cache, slots, z, u);
    }
    mutable long decode_calls = 0, cached_calls = 0;  // all decodes; those with a cache

  private:
    void count(const MatrixRf& z) const {
        REQUIRE(z.rows() <= d_.max_kept_rows());
        ++decode_calls;
    }
    const Vae& d_;
};

}  // namespace

TEST_CASE("vjp_kept over more than one 64-row chunk", "[model]") {
    Vae vae(small_config(), 8);
    const MatrixRf z = random_matrix(70, 3, 34);
    const MatrixRf u = random_matrix(70, vae.output_dim(), 35);
    const auto cache = vae.make_forward_cache(70);
    vae.decode(z.topRows(64));
    for (int r = 0; r < 64; ++r) REQUIRE(vae.keep_decoded(*cache, r, r));
    vae.decode(z.bottomRows(6));
    for (int r = 0; r < 6; ++r) REQUIRE(vae.keep_decoded(*cache, r, 64 + r));
    // Rows in reverse order: the second chunk reads slots 5..0.
    MatrixRf points(70, 3), gradients(70, vae.output_dim());
    std::vector<int> slots(70);
    for (int r = 0; r < 70; ++r) {
        slots[r] = 69 - r;
        points.row(r) = z.row(69 - r);
        gradients.row(r) = u.row(69 - r);
    }
    LayerProfile profile;
    set_layer_profile(&profile);
    const MatrixRf kept = vae.vjp_kept(cache.get(), slots, points, gradients);
    set_layer_profile(nullptr);
    CHECK(forward_calls(profile) == 0);
    const MatrixRf expected = vae.vjp(points, gradients);
    CHECK((kept - expected).norm() <= 1e-5f * expected.norm());
}

TEST_CASE("descent planners on the VAE take the same steps with and without kept forward passes",
          "[model]") {
    const Vae vae(small_config(16), 9);
    const Recomputing recomputing(vae);
    const MatrixRf ends = random_matrix(2, 3, 41, 2.0);
    PlanQuery query;
    query.from = ends.row(0);
    query.to = ends.row(1);
    PlannerOptions options;
    options.points = 13;
    options.sweeps = 8;
    options.tolerance = 0;
    LayerProfile profile;
    set_layer_profile(&profile);
    vae.decode(ends.topRows(1));
    const long per_pass = forward_calls(profile);  // one forward call per decoder layer
    profile.layers.clear();
    const auto fresh = vae.make_forward_cache(1);
    vae.decode_cached(fresh.get(), ends.topRows(1));
    const long per_cached_pass = forward_calls(profile);  // less the head's ReLU and Reshape
    CHECK(per_cached_pass < per_pass);
    set_layer_profile(nullptr);
    // The wavefront and one point per call (gd-length), and gd-energy, each with and without reuse.
    for (const auto& [method, sequential] :
         {std::pair{"gd-length", false}, {"gd-length", true}, {"gd-energy", false}}) {
        options.sequential = sequential;
        recomputing.vjp_calls = 0;
        const CountingDecodes counted(vae);
        profile.layers.clear();
        set_layer_profile(&profile);
        const PlanResult kept = make_planner(method, options)->plan(counted, query);
        const long kept_forwards = forward_calls(profile);
        const PlanResult plain = make_planner(method, options)->plan(recomputing, query);
        set_layer_profile(nullptr);
        INFO(method << (sequential ? ", one point per call" : "") << ": forward passes "
                    << kept_forwards << " for " << counted.decode_calls << " decodes");
        const std::vector<double>& objective =
            std::string(method) == "gd-energy" ? kept.energy_history : kept.length_history;
        CHECK(objective.back() < objective.front());
        // Every VJP reused its forward pass: only the decodes ran forward.
        CHECK(recomputing.vjp_calls > 0);
        CHECK(kept_forwards == counted.cached_calls * per_cached_pass +
                                   (counted.decode_calls - counted.cached_calls) * per_pass);
        // The same steps up to rounding: the kept run decodes through the affine pieces, which
        // round differently from the recomputing run's dense layers. gd-length's line search
        // compares lengths, so one comparison that falls within rounding (as under other build
        // flags, e.g. the sanitizer build) sends the two runs down different steps: for it,
        // only the end.
        REQUIRE(kept.length_history.size() == plain.length_history.size());
        if (std::string(method) == "gd-energy") {
            CHECK((kept.path - plain.path).cwiseAbs().maxCoeff() <= 1e-4f);
            CHECK(kept.length_history.back() == Approx(plain.length_history.back()).epsilon(1e-5));
        } else {
            CHECK(kept.length_history.back() == Approx(plain.length_history.back()).epsilon(1e-2));
        }
    }
}

namespace {

// The head Dense → ReLU → Dense in double precision, straight from the weights.
struct PlainHead {
    int latent = 3, hidden = 70, units = 1100;  // 70: two key words; 1100: a partial output block
    std::vector<float> w1, b1, w2t, b2;
    explicit PlainHead(std::uint64_t seed) {
        nn::Rng rng(seed);
        auto draw = [&](std::size_t size, double scale) {
            std::vector<float> v(size);
            for (float& x : v) x = float(scale * rng.normal());
            return v;
        };
        w1 = draw(std::size_t(hidden) * latent, 1.0);
        b1 = draw(hidden, 0.5);
        w2t = draw(std::size_t(hidden) * units, 0.2);
        b2 = draw(units, 0.1);
    }
    AffineHead head() const {
        return {w1.data(), b1.data(), w2t.data(), b2.data(), latent, hidden, units};
    }
    std::vector<std::uint8_t> active(const MatrixRf& z) const {
        std::vector<std::uint8_t> a(std::size_t(z.rows()) * hidden);
        for (Eigen::Index r = 0; r < z.rows(); ++r)
            for (int k = 0; k < hidden; ++k) a[std::size_t(r) * hidden + k] = pre(z, r, k) > 0;
        return a;
    }
    double pre(const MatrixRf& z, Eigen::Index r, int k) const {
        double h = b1[k];
        for (int d = 0; d < latent; ++d) h += double(w1[std::size_t(k) * latent + d]) * z(r, d);
        return h;
    }
    Eigen::MatrixXd forward(const MatrixRf& z) const {
        Eigen::MatrixXd y(z.rows(), units);
        for (Eigen::Index r = 0; r < z.rows(); ++r)
            for (int j = 0; j < units; ++j) {
                double sum = b2[j];
                for (int k = 0; k < hidden; ++k)
                    sum += double(w2t[std::size_t(k) * units + j]) * std::max(0.0, pre(z, r, k));
                y(r, j) = sum;
            }
        return y;
    }
    // dz = J^T dy, J = W2 diag(active) W1.
    Eigen::MatrixXd backward(const MatrixRf& z, const MatrixRf& dy) const {
        Eigen::MatrixXd dz = Eigen::MatrixXd::Zero(z.rows(), latent);
        for (Eigen::Index r = 0; r < z.rows(); ++r)
            for (int k = 0; k < hidden; ++k) {
                if (!(pre(z, r, k) > 0)) continue;
                double g = 0;
                for (int j = 0; j < units; ++j)
                    g += double(w2t[std::size_t(k) * units + j]) * dy(r, j);
                for (int d = 0; d < latent; ++d) dz(r, d) += g * w1[std::size_t(k) * latent + d];
            }
        return dz;
    }
};

double relative_error(const MatrixRf& got, const Eigen::MatrixXd& want) {
    return (got.cast<double>() - want).norm() / want.norm();
}

}  // namespace

TEST_CASE("affine pieces: the dense head's output and gradient, whatever the table held before",
          "[model]") {
    const PlainHead plain(51);
    const AffineHead head = plain.head();
    AffinePieces pieces(4);
    // Points along a line meet patterns one or a few units apart (entries derived from their
    // neighbours); far points are summed from the weights. 4 entries: most calls evict.
    const MatrixRf ends = random_matrix(2, plain.latent, 52, 2.0);
    const MatrixRf far = random_matrix(6, plain.latent, 53, 2.0);
    MatrixRf line(300, plain.latent);
    for (int i = 0; i < 300; ++i)
        line.row(i) = ends.row(0) + (ends.row(1) - ends.row(0)) * (i / 299.0f);
    int patterns = 1;
    const std::vector<std::uint8_t> line_active = plain.active(line);
    for (int i = 1; i < 300; ++i)
        patterns += !std::equal(line_active.begin() + (i - 1) * plain.hidden,
                                line_active.begin() + i * plain.hidden,
                                line_active.begin() + i * plain.hidden);
    INFO("patterns along the line: " << patterns);
    CHECK(patterns > 8);
    auto run = [&](const MatrixRf& z) {
        const std::vector<std::uint8_t> active = plain.active(z);
        MatrixRf y(z.rows(), plain.units);
        pieces.forward(head, int(z.rows()), z.data(), active.data(), y.data());
        CHECK(pieces.size() <= 4);
        return y;
    };
    const MatrixRf first_far = run(far.topRows(3));
    CHECK(relative_error(first_far, plain.forward(far.topRows(3))) < 1e-5);
    for (int i = 0; i < 300; i += 3) {
        const MatrixRf z = line.middleRows(i, 3);
        CHECK(relative_error(run(z), plain.forward(z)) < 1e-5);
    }
    // The far points again, after a long chain of updates and evictions: still the plain values.
    const MatrixRf again = run(far.topRows(3));
    CHECK(relative_error(again, plain.forward(far.topRows(3))) < 1e-5);
    CHECK(relative_error(run(far.bottomRows(3)), plain.forward(far.bottomRows(3))) < 1e-5);

    // Gradients for rows whose patterns are in the table; false when one is not.
    const MatrixRf z = line.middleRows(100, 3);
    run(z);
    const MatrixRf dy = random_matrix(3, plain.units, 54);
    const std::vector<std::uint8_t> active = plain.active(z);
    const std::uint8_t* rows[3] = {active.data(), active.data() + plain.hidden,
                                   active.data() + 2 * plain.hidden};
    MatrixRf dz(3, plain.latent);
    REQUIRE(pieces.backward(head, 3, rows, dy.data(), dz.data()));
    CHECK(relative_error(dz, plain.backward(z, dy)) < 1e-5);

    // With the ReLU after the head: its forward clamps at 0, its backward drops dy where the
    // output was not positive.
    MatrixRf rectified(3, plain.units);
    pieces.forward(head, 3, z.data(), active.data(), rectified.data(), true);
    const Eigen::MatrixXd y = plain.forward(z);
    CHECK(relative_error(rectified, y.cwiseMax(0.0)) < 1e-5);
    CHECK(rectified.minCoeff() == 0.f);
    std::vector<std::uint8_t> positive(3 * std::size_t(plain.units));
    MatrixRf masked_dy = dy;
    for (int r = 0; r < 3; ++r)
        for (int j = 0; j < plain.units; ++j) {
            positive[std::size_t(r) * plain.units + j] =
                rectified(r, j) > 0;  // as the Vae keeps it
            if (!(rectified(r, j) > 0)) masked_dy(r, j) = 0.f;
        }
    const std::uint8_t* outputs[3] = {positive.data(), positive.data() + plain.units,
                                      positive.data() + 2 * plain.units};
    REQUIRE(pieces.backward(head, 3, rows, dy.data(), dz.data(), outputs));
    CHECK(relative_error(dz, plain.backward(z, masked_dy)) < 1e-5);
    CHECK(relative_error(dz, plain.backward(z, dy)) > 1e-3);  // the mask mattered
    const std::vector<std::uint8_t> far_active = plain.active(far.topRows(1));
    const std::uint8_t* far_rows[1] = {far_active.data()};
    dz.setConstant(7.f);
    CHECK_FALSE(pieces.backward(head, 1, far_rows, dy.data(), dz.data()));
    CHECK(dz(0, 0) == 7.f);
    pieces.clear();
    CHECK(pieces.size() == 0);
}

TEST_CASE(
    "decode fuses each transposed convolution with its ReLU and gets the layers' values, bit for "
    "bit",
    "[model]") {
    for (const int filters : {4, 16}) {  // NCHW, and channel-blocked between the convolutions
        Vae vae(small_config(filters), 29);
        const MatrixRf z = random_matrix(5, 3, 71);
        const MatrixRf decoded = vae.decode(z);
        Vae::Impl same(small_config(filters));  // the model's layers and weights, to run by hand
        const NamedParams from = vae.named_parameters(), to = same.named_parameters();
        for (std::size_t i = 0; i < from.size(); ++i) to[i].second->value = from[i].second->value;
        auto& layers = same.decoder;
        for (auto& layer : layers)  // as decode has them: the dense layers' inference copies
            if (auto* dense = dynamic_cast<nn::Dense*>(layer.get()))
                dense->ensure_inference_weights();
        std::vector<nn::Tensor> acts(layers.size() + 1);
        acts[0].resize(5, layers[0]->input_shape());
        std::copy(z.data(), z.data() + z.size(), acts[0].ptr());
        int transposed = 0;
        for (std::size_t i = 0; i < layers.size(); ++i) {
            layers[i]->forward(acts[i], acts[i + 1], nn::Pass{});
            transposed +=
                layers[i]->kind() == "conv2d_transpose" && layers[i + 1]->kind() == "relu";
        }
        INFO(filters << " filters");
        CHECK(transposed == 3);
        CHECK(acts.back().matrix() == decoded);
    }
}

TEST_CASE("decode_cached equals decode, and vjp_kept then uses the same pieces", "[model]") {
    Vae vae(small_config(16), 23);
    const auto cache = vae.make_forward_cache(64);
    REQUIRE(cache);
    const MatrixRf z = random_matrix(40, 3, 61);
    const MatrixRf plain = vae.decode(z);
    const MatrixRf cached = vae.decode_cached(cache.get(), z);
    CHECK((cached - plain).norm() <= 1e-5f * plain.norm());
    // Another order, after the table is full of other patterns: the same images.
    MatrixRf reversed = z.colwise().reverse();
    vae.decode_cached(cache.get(), random_matrix(64, 3, 62));
    vae.decode_cached(cache.get(), random_matrix(64, 3, 63));
    const MatrixRf cached_reversed = vae.decode_cached(cache.get(), reversed);
    CHECK((cached_reversed.colwise().reverse() - plain).norm() <= 1e-5f * plain.norm());
    CHECK(vae.decode_cached(nullptr, z) == plain);

    // Kept rows of a decode_cached call: the VJP skips the forward pass and the head's layers.
    const MatrixRf again = vae.decode_cached(cache.get(), z.topRows(10));
    std::vector<int> slots;
    for (int r = 0; r < 10; ++r) {
        REQUIRE(vae.keep_decoded(*cache, r, r));
        slots.push_back(r);
    }
    const MatrixRf u = random_matrix(10, vae.output_dim(), 64);
    LayerProfile profile;
    set_layer_profile(&profile);
    const MatrixRf kept = vae.vjp_kept(cache.get(), slots, z.topRows(10), u);
    set_layer_profile(nullptr);
    CHECK(forward_calls(profile) == 0);
    const MatrixRf expected = vae.vjp(z.topRows(10), u);
    CHECK((kept - expected).norm() <= 1e-5f * expected.norm());
    long head_backward = 0;
    std::vector<const nn::Layer*> layers;
    for (const NamedLayer& l : vae.layers())
        if (l.part == "decoder") layers.push_back(l.layer);
    // Nor the head's ReLU and Reshape: the pieces' backward masks the gradient itself.
    for (int i = 0; i < 6; ++i) head_backward += profile.layers.count(layers[i]);
    CHECK(head_backward == 0);

    // New weights: the table is rebuilt from them.
    for (auto& [name, p] : vae.named_parameters())
        if (name.find("dense") != std::string::npos) p->value.array() *= 1.5f;
    const MatrixRf scaled = vae.decode(z);
    CHECK((scaled - plain).norm() > 1e-3f * plain.norm());
    CHECK((vae.decode_cached(cache.get(), z) - scaled).norm() <= 1e-5f * scaled.norm());
}

TEST_CASE("checkpoint round trip gives a bit-identical decode", "[model]") {
    test::TempDir dir("ckpt");
    Vae vae(small_config(), 21);
    const auto file = dir / "model.lmv";
    save_checkpoint(file, vae, nullptr, nullptr);
    Vae back = load_vae(file);
    const MatrixRf z = random_matrix(4, 3, 2);
    const MatrixRf a = vae.decode(z), b = back.decode(z), a2 = vae.decode(z);
    CHECK(std::memcmp(a.data(), a2.data(), sizeof(float) * a.size()) == 0);
    const MatrixRf a3 = vae.decode(z), b2 = back.decode(z);
    CHECK(std::memcmp(a3.data(), a2.data(), sizeof(float) * a.size()) == 0);
    CHECK(std::memcmp(b.data(), b2.data(), sizeof(float) * a.size()) == 0);
    CHECK(std::memcmp(a3.data(), b2.data(), sizeof(float) * a.size()) == 0);
    CHECK(a.allFinite());
    CHECK(vae.decode(z.topRows(1)).allFinite());
    CHECK(vae.jvp(z, z).allFinite());
    INFO("max diff " << (a - b).cwiseAbs().maxCoeff());
    CHECK(std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0);
    CHECK(back.config().filters == 4);
}

TEST_CASE("inference uses the weights as they are after every change through named_parameters()",
          "[model]") {
    // Inference keeps transposed copies of the dense weights; named_parameters() must drop them.
    Vae vae(small_config(), 23);
    const MatrixRf z = random_matrix(5, 3, 4);
    const MatrixRf before = vae.decode(z);
    MatrixRf mu_before, logvar_before, mu_after, logvar_after;
    const MatrixRf images = before;
    vae.encode(images, mu_before, logvar_before);
    for (auto& [name, p] : vae.named_parameters())
        if (name.find("weight") != std::string::npos) p->value.array() *= 1.5f;
    const MatrixRf after = vae.decode(z);
    vae.encode(images, mu_after, logvar_after);
    CHECK((after - before).cwiseAbs().maxCoeff() > 1e-3f);
    CHECK((mu_after - mu_before).cwiseAbs().maxCoeff() > 1e-3f);
    // A model loaded fresh with the same weights decodes the same images: the copies were
    // made from the changed weights, not kept from before.
    test::TempDir dir("kept");
    save_checkpoint(dir / "model.lmv", vae, nullptr, nullptr);
    const Vae fresh = load_vae(dir / "model.lmv");
    CHECK((fresh.decode(z) - after).cwiseAbs().maxCoeff() == 0.0f);
}

TEST_CASE("damaged checkpoints are rejected naming the file and the problem", "[model]") {
    test::TempDir dir("ckbad");
    Vae vae(small_config(), 21);
    const auto good = dir / "model.lmv";
    save_checkpoint(good, vae, nullptr, nlohmann::json{{"epoch", 1}});
    const std::string bytes = read_file(good);
    auto expect = [&](const std::string& name, const std::string& content,
                      const std::string& problem) {
        const auto file = dir / name;
        write_file_atomic(file, content);
        try {
            (void)load_vae(file);
            FAIL("accepted " << name);
        } catch (const InputError& e) {
            const std::string message = e.what();
            CHECK_THAT(message, Catch::Contains(file.string()));
            CHECK_THAT(message, Catch::Contains(problem));
        }
    };
    expect("truncated.lmv", bytes.substr(0, bytes.size() / 2), "truncated");
    expect("tiny.lmv", bytes.substr(0, 5), "truncated");
    std::string flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;
    expect("corrupted.lmv", flipped, "CRC");
    expect("foreign.lmv", "\x89PNG\r\n\x1a\n and then some more bytes here", "bad magic");
    std::string newer = bytes;
    newer[8] = 9;
    expect("newer.lmv", newer, "newer");
    try {
        (void)load_vae(dir / "missing.lmv");
        FAIL("accepted a missing file");
    } catch (const InputError& e) {
        CHECK_THAT(std::string(e.what()), Catch::Contains("missing.lmv"));
    }
}

#include "render/figures/synthetic.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <tuple>

#include "core/common/error.h"

namespace lm {

SigmoidDecoder::SigmoidDecoder(int latent_dim, const TileShape& shape, std::uint64_t seed)
    : latent_(latent_dim), shape_(shape) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> phase(0.f, 6.2831853f), amp(0.6f, 1.6f);
    const int plane = shape.width * shape.height;
    w_.resize(shape.size(), latent_dim);
    b_.resize(shape.size());
    // Each latent direction moves a smooth wave per channel: decoded images change gradually.
    for (int j = 0; j < latent_dim; ++j) {
        for (int c = 0; c < shape.channels; ++c) {
            const float fx = 1.f + float(rng() % 3), fy = 1.f + float(rng() % 3), p = phase(rng),
                        a = amp(rng);
            for (int y = 0; y < shape.height; ++y)
                for (int x = 0; x < shape.width; ++x) {
                    const float u = float(x) / shape.width, v = float(y) / shape.height;
                    w_(c * plane + y * shape.width + x, j) =
                        a * std::sin(6.2831853f * (fx * u + fy * v) / 2 + p);
                }
        }
    }
    for (int c = 0; c < shape.channels; ++c)
        for (int y = 0; y < shape.height; ++y)
            for (int x = 0; x < shape.width; ++x)
                b_(c * plane + y * shape.width + x) =
                    0.6f * (float(y) / shape.height - 0.5f) + 0.2f * (c - 1);
}

MatrixRf SigmoidDecoder::decode(const MatrixRf& z) const {
    LM_CHECK(z.cols() == latent_, "decode: latent size");
    MatrixRf a = z * w_.transpose();
    a.rowwise() += b_;
    return (1.f / (1.f + (-a.array()).exp())).matrix();
}

MatrixRf SigmoidDecoder::vjp(const MatrixRf& z, const MatrixRf& u) const {
    const MatrixRf s = decode(z);
    const MatrixRf d = (s.array() * (1.f - s.array()) * u.array()).matrix();
    return d * w_;
}

MatrixRf SigmoidDecoder::jvp(const MatrixRf& z, const MatrixRf& v) const {
    const MatrixRf s = decode(z);
    return (s.array() * (1.f - s.array()) * (v * w_.transpose()).array()).matrix();
}

namespace {

struct Box {
    const char* name;
    double x0, y0, x1, y1;
};
constexpr Box k_rooms[] = {{"hall", 0, 0, 4, 3},
                           {"kitchen", 4, 0, 8, 3},
                           {"bedroom", 4, 3, 8, 6},
                           {"living room", 0, 3, 4, 6}};

std::string room_of(double x, double y) {
    for (const Box& b : k_rooms)
        if (x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1) return b.name;
    return "";
}

FloorPlan synthetic_plan() {
    FloorPlan plan;
    for (const Box& b : k_rooms)
        plan.rooms.push_back({b.name, {{b.x0, b.y0}, {b.x1, b.y0}, {b.x1, b.y1}, {b.x0, b.y1}}});
    plan.walls = {{{0, 0}, {8, 0}}, {{8, 0}, {8, 6}}, {{8, 6}, {0, 6}},
                  {{0, 6}, {0, 0}}, {{4, 0}, {4, 6}}, {{0, 3}, {8, 3}}};
    plan.doors = {{{4, 1.1}, {4, 1.9}, "hall", "kitchen"},
                  {{5.6, 3}, {6.4, 3}, "kitchen", "bedroom"},
                  {{4, 4.1}, {4, 4.9}, "bedroom", "living room"}};
    return plan;
}

std::vector<int> nearest_frames(const MatrixRf& decoded, const MatrixRf& frames) {
    // argmin_j ||d_i - f_j||² = argmin_j (||f_j||² - 2 d_i·f_j)
    const Eigen::VectorXf norms = frames.rowwise().squaredNorm();
    const MatrixRf dots = decoded * frames.transpose();
    std::vector<int> out;
    for (Eigen::Index i = 0; i < decoded.rows(); ++i) {
        Eigen::Index best;
        (norms.transpose() - 2 * dots.row(i)).minCoeff(&best);
        out.push_back(int(best) + 1);
    }
    return out;
}

std::vector<double> neighbour_distances(const MatrixRf& rows) {
    std::vector<double> d;
    for (Eigen::Index i = 0; i + 1 < rows.rows(); ++i)
        d.push_back((rows.row(i + 1) - rows.row(i)).norm());
    return d;
}

// A loop through the four rooms: one pose per frame, and a latent code that follows the loop
// smoothly (rows of the returned matrix).
MatrixRf synthetic_tour(int frame_count, int latent, std::vector<Pose>& poses) {
    const std::vector<Vec2> corners = {{2, 1.5}, {6, 1.5}, {6, 4.5}, {2, 4.5}, {2, 1.5}};
    MatrixRf z(frame_count, latent);
    for (int i = 0; i < frame_count; ++i) {
        const double t = double(i) / frame_count * 4;
        const int leg = std::min(3, int(t));
        const double u = t - leg;
        const Vec2 a = corners[leg], b = corners[leg + 1];
        Pose pose;
        pose.frame = i + 1;
        pose.x = a.x + (b.x - a.x) * u;
        pose.y = a.y + (b.y - a.y) * u;
        pose.z = 1.5;
        pose.yaw_deg = std::atan2(b.y - a.y, b.x - a.x) * 180 / std::numbers::pi;
        pose.room = room_of(pose.x, pose.y);
        poses.push_back(pose);
        const double theta = 2 * std::numbers::pi * i / frame_count;
        for (int j = 0; j < latent; ++j) {
            const double base = j == 0   ? std::cos(theta)
                                : j == 1 ? std::sin(theta)
                                         : 0.4 * std::cos((j + 1) * theta);
            z(i, j) = float(1.4 * base);
        }
    }
    return z;
}

// Forty epochs of a loss that falls like a real run's: reconstruction down, KL up.
std::vector<EpochRow> synthetic_history() {
    std::vector<EpochRow> history;
    for (int e = 1; e <= 40; ++e) {
        EpochRow r;
        r.epoch = e;
        r.kl = 12 + 10 * (1 - std::exp(-e / 6.0));
        r.reconstruction = 4200 + 2600 * std::exp(-e / 8.0);
        r.loss = r.reconstruction + r.kl;
        r.seconds = 1.2;
        history.push_back(r);
    }
    return history;
}

// Layers shaped like the thesis network at this tile size.
std::vector<LayerSummary> thesis_layers(const TileShape& shape, int latent) {
    const int c = shape.channels, h = shape.height, w = shape.width, f = 32, hidden = 256;
    const int h2 = h / 2, w2 = w / 2;
    const std::int64_t flat = std::int64_t(f) * h2 * w2;
    return {
        {"encoder", "conv2d_1", "Conv2D 3→3 k2 same, ReLU", {c, h, w}, std::int64_t(c) * c * 4 + c},
        {"encoder",
         "conv2d_2",
         "Conv2D 3→32 k2 s2, ReLU",
         {f, h2, w2},
         std::int64_t(c) * f * 4 + f},
        {"encoder",
         "conv2d_3",
         "Conv2D 32→32 k3 same, ReLU",
         {f, h2, w2},
         std::int64_t(f) * f * 9 + f},
        {"encoder",
         "conv2d_4",
         "Conv2D 32→32 k3 same, ReLU",
         {f, h2, w2},
         std::int64_t(f) * f * 9 + f},
        {"encoder", "flatten", "Flatten", {int(flat)}, 0},
        {"encoder", "dense_1", "Dense 256, ReLU", {hidden}, flat * hidden + hidden},
        {"encoder", "dropout_1", "Dropout 0.5", {hidden}, 0},
        {"encoder", "z_mean", "Dense μ", {latent}, std::int64_t(hidden) * latent + latent},
        {"encoder", "z_log_var", "Dense log σ²", {latent}, std::int64_t(hidden) * latent + latent},
        {"decoder", "dense_2", "Dense 256, ReLU", {hidden}, std::int64_t(latent) * hidden + hidden},
        {"decoder", "dropout_2", "Dropout 0.5", {hidden}, 0},
        {"decoder", "dense_3", "Dense 28 800, ReLU", {int(flat)}, hidden * flat + flat},
        {"decoder", "reshape", "Reshape", {f, h2, w2}, 0},
        {"decoder",
         "deconv_1",
         "ConvTranspose 32 k3 same, ReLU",
         {f, h2, w2},
         std::int64_t(f) * f * 9 + f},
        {"decoder",
         "deconv_2",
         "ConvTranspose 32 k3 same, ReLU",
         {f, h2, w2},
         std::int64_t(f) * f * 9 + f},
        {"decoder",
         "deconv_3",
         "ConvTranspose 32 k3 s2 valid, ReLU",
         {f, 2 * h2 + 1, 2 * w2 + 1},
         std::int64_t(f) * f * 9 + f},
        {"decoder",
         "conv2d_5",
         "Conv2D 32→3 k2 valid, sigmoid",
         {c, h, w},
         std::int64_t(f) * c * 4 + c},
    };
}

// The case1 plan's ideal route (1 → middle of the tour) with its distances, shared by every
// planner's plan.
PlanFigureData ideal_plan(const SyntheticRun& run, int points, std::mt19937_64& rng) {
    const RunFigureInputs& in = run.inputs;
    const int frame_count = int(run.frames.rows()), latent = int(in.latent_mu.cols());
    const int from = 1, to = frame_count / 2;
    PlanFigureData ideal;
    ideal.name = "case1";
    for (int i = 0; i < points; ++i)
        ideal.ideal_route.push_back(from + int(std::lround(double(to - from) * i / (points - 1))));
    ideal.ideal_path.resize(points, latent);
    for (int i = 0; i < points; ++i)
        ideal.ideal_path.row(i) = in.latent_mu.row(ideal.ideal_route[i] - 1);
    MatrixRf ideal_frames(points, run.frames.cols());
    for (int i = 0; i < points; ++i) ideal_frames.row(i) = run.frames.row(ideal.ideal_route[i] - 1);
    ideal.ideal_image = neighbour_distances(ideal_frames);
    ideal.ideal_latent = neighbour_distances(ideal.ideal_path);
    const std::vector<double>& ideal_image = ideal.ideal_image;
    const std::vector<double>& ideal_latent = ideal.ideal_latent;
    std::uniform_int_distribution<int> any_frame(0, frame_count - 1);
    for (int i = 0; i < points; ++i) {
        const int r = any_frame(rng);
        ideal.distdiff_image.push_back(
            (i + 1 < points ? ideal_image[std::min(i, points - 2)] : ideal_image.back()) -
            (ideal_frames.row(i) - run.frames.row(r)).norm());
        ideal.distdiff_latent.push_back(
            (i + 1 < points ? ideal_latent[std::min(i, points - 2)] : ideal_latent.back()) -
            (ideal.ideal_path.row(i) - in.latent_mu.row(r)).norm());
    }
    return ideal;
}

// One planner's case1 plan: a straight line between the ends, or the ideal path with noise (a
// descent along the tour, a graph route); its route is the nearest frames of the decoded path.
// `noise` is the run's one normal distribution: it keeps a drawn value between calls.
PlanFigureData method_plan(const SyntheticRun& run, const PlanFigureData& ideal, const MatrixRf& z,
                           const std::string& method, std::mt19937_64& rng,
                           std::normal_distribution<float>& noise) {
    const int points = int(ideal.ideal_route.size()), latent = int(z.cols());
    const int from = 1, to = int(run.frames.rows()) / 2;
    PlanFigureData p = ideal;
    p.method = p.label = method;
    p.path.resize(points, latent);
    for (int i = 0; i < points; ++i) {
        const double t = double(i) / (points - 1);
        if (method == "straight")
            p.path.row(i) = (1 - t) * z.row(from - 1) + t * z.row(to - 1);
        else
            p.path.row(i) = p.ideal_path.row(i) + 0.05f * Eigen::RowVectorXf::NullaryExpr(
                                                              latent, [&] { return noise(rng); });
    }
    const MatrixRf decoded = run.decoder->decode(p.path);
    p.route = nearest_frames(decoded, run.frames);
    MatrixRf route_frames(points, run.frames.cols());
    for (int i = 0; i < points; ++i) route_frames.row(i) = run.frames.row(p.route[i] - 1);
    p.route_image = neighbour_distances(route_frames);
    p.route_latent = neighbour_distances(p.path);
    if (method == "gd-energy")
        for (int s = 0; s < 30; ++s) {
            p.history_length.push_back(40 + 25 * std::exp(-s / 5.0));
            p.history_energy.push_back(60 + 90 * std::exp(-s / 4.0));
        }
    return p;
}

std::vector<BenchmarkRow> synthetic_benchmark() {
    const std::tuple<const char*, double, double, double, double> rows[] = {
        {"straight", 0.1, 0.12, 0.4, 0.08},
        {"gd-length", 0.45, 0.5, 35, 0.4},
        {"gd-energy", 0.7, 0.78, 41, 0.6},
        {"graph", 0.92, 0.9, 6.5, 0.85},
        {"graph-tour", 0.97, 0.94, 7.2, 0.9}};
    std::vector<BenchmarkRow> benchmark;
    for (const auto& [method, followable, distinct, ms, spl] : rows) {
        BenchmarkRow r;
        r.method = method;
        r.followable_rate = followable;
        r.median_distinct_ratio = distinct;
        r.ms_per_plan = ms;
        r.spl = spl;
        r.spl_shortcut = 0.8 * spl;
        benchmark.push_back(r);
    }
    return benchmark;
}

std::vector<AblationPanel> synthetic_ablation() {
    std::vector<AblationPanel> panels;
    for (const char* house : {"default", "second"}) {
        AblationPanel panel{house, {}};
        for (const auto& [label, success, spl] : {std::tuple{"thesis VAE", 0.02, 0.02},
                                                  {"+ verified shortcuts", 1.0, 0.9},
                                                  {"+ temporal term", 0.03, 0.02},
                                                  {"both", 1.0, 0.91}}) {
            BenchmarkRow r;
            r.method = label;
            r.followable_rate = success;
            r.spl = spl;
            r.spl_shortcut = 0.9 * spl;
            panel.rows.push_back(r);
        }
        panels.push_back(panel);
    }
    return panels;
}

}  // namespace

std::unique_ptr<SyntheticRun> make_synthetic_run(int frame_count, int latent, int points,
                                                 const TileShape& shape, std::uint64_t seed) {
    LM_CHECK(frame_count >= 40 && latent >= 2 && points >= 2, "synthetic run too small");
    auto run = std::make_unique<SyntheticRun>();
    run->decoder = std::make_unique<SigmoidDecoder>(latent, shape, seed);
    RunFigureInputs& in = run->inputs;
    in.run_name = "synthetic";
    in.shape = shape;
    in.decoder = run->decoder.get();
    in.input_shape = {shape.channels, shape.height, shape.width};
    in.seed = seed;
    // One generator and one normal distribution for every draw, in this order: frame noise,
    // latent noise, the ideal route's random frames, the plans' path noise.
    std::mt19937_64 rng(seed + 1);
    std::normal_distribution<float> noise(0.f, 1.f);
    const MatrixRf z = synthetic_tour(frame_count, latent, in.poses);
    run->frames = run->decoder->decode(z);
    for (Eigen::Index i = 0; i < run->frames.size(); ++i)
        run->frames.data()[i] = std::clamp(run->frames.data()[i] + 0.02f * noise(rng), 0.f, 1.f);
    in.frames = &run->frames;
    in.latent_mu = z;
    for (Eigen::Index i = 0; i < z.size(); ++i) in.latent_mu.data()[i] += 0.05f * noise(rng);
    in.floorplan = synthetic_plan();
    in.history = synthetic_history();
    in.layers = thesis_layers(shape, latent);
    const PlanFigureData ideal = ideal_plan(*run, points, rng);
    for (const char* method : {"straight", "gd-energy", "graph"})
        in.plans.push_back(method_plan(*run, ideal, z, method, rng, noise));
    in.benchmark = synthetic_benchmark();
    in.ablation = synthetic_ablation();
    return run;
}

}  // namespace lm

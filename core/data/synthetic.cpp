#include "core/data/synthetic.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/nn/rng.h"

namespace lm {

namespace {
struct Blob {
    double phase, speed_x, speed_y, radius;
    double colour[3];
};
}  // namespace

MatrixRf synthetic_frames(int count, int size, std::uint64_t seed) {
    LM_CHECK(count >= 1 && size >= 2, "synthetic_frames: count >= 1, size >= 2");
    nn::Rng rng(seed);
    std::vector<Blob> blobs(4);
    for (auto& b : blobs) {
        b.phase = rng.uniform() * 2 * std::numbers::pi;
        b.speed_x = 1 + double(rng.below(2));
        b.speed_y = 1 + double(rng.below(3));
        b.radius = 0.12 + 0.1 * rng.uniform();
        // Saturated colours on a dark ground: near-binary pixels, as a BCE decoder likes.
        const std::uint64_t bits = 1 + rng.below(7);
        for (int c = 0; c < 3; ++c) b.colour[c] = (bits >> c) & 1 ? 0.95 : 0.04;
    }
    const double tint[3] = {0.05 + 0.1 * rng.uniform(), 0.05 + 0.1 * rng.uniform(),
                            0.05 + 0.1 * rng.uniform()};
    MatrixRf frames(count, 3 * size * size);
    const int plane = size * size;
    for (int i = 0; i < count; ++i) {
        const double t = 2 * std::numbers::pi * double(i) / double(count);
        float* out = frames.row(i).data();
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const double u = (x + 0.5) / size, v = (y + 0.5) / size;
                // Background: a horizon whose height and shade follow the tour.
                const double horizon = 0.5 + 0.15 * std::sin(t);
                double rgb[3];
                for (int c = 0; c < 3; ++c)
                    rgb[c] = v < horizon ? tint[c] : 0.02 + tint[2 - c] * (1 - v);
                for (const auto& b : blobs) {
                    const double cx = 0.5 + 0.32 * std::cos(b.speed_x * t + b.phase);
                    const double cy = 0.5 + 0.32 * std::sin(b.speed_y * t + 2 * b.phase);
                    const double d2 =
                        ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / (b.radius * b.radius);
                    const double w = std::exp(-d2);
                    for (int c = 0; c < 3; ++c) rgb[c] = (1 - w) * rgb[c] + w * b.colour[c];
                }
                for (int c = 0; c < 3; ++c)
                    out[c * plane + y * size + x] = float(std::clamp(rgb[c], 0.0, 1.0));
            }
    }
    return frames;
}

void write_synthetic_dataset(const std::filesystem::path& folder, int count, int size,
                             std::uint64_t seed) {
    const MatrixRf frames = synthetic_frames(count, size, seed);
    const int plane = size * size;
    for (int i = 0; i < count; ++i) {
        cv::Mat image(size, size, CV_8UC3);
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                for (int c = 0; c < 3; ++c)  // OpenCV stores BGR
                    image.at<cv::Vec3b>(y, x)[2 - c] = cv::saturate_cast<unsigned char>(
                        std::lround(255.0 * frames(i, c * plane + y * size + x)));
        std::vector<unsigned char> png;
        if (!cv::imencode(".png", image, png)) throw std::runtime_error("OpenCV cannot encode PNG");
        char name[32];
        std::snprintf(name, sizeof(name), "%06d.png", i + 1);
        write_file_atomic(folder / "frames" / name,
                          std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    }
    write_json_atomic(
        folder / "dataset.json",
        nlohmann::json{{"source", "synthetic"}, {"seed", seed}, {"size", size}, {"count", count}});
}

}  // namespace lm

#include "core/model/sharpness.h"

#include <cmath>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/nav/route.h"

namespace lm {

std::vector<int> sharpness_frames(int count) {
    std::vector<int> out;
    const int n = std::min(count, k_sharpness_frames);
    for (int i = 0; i < n; ++i) out.push_back(int(std::int64_t(i) * count / std::max(n, 1)));
    return out;
}

double mean_gradient_magnitude(const MatrixRf& images, int width, int height, int channels) {
    LM_CHECK(images.cols() == Eigen::Index(width) * height * channels,
             "mean_gradient_magnitude: image size");
    double sum = 0;
    std::int64_t count = 0;
    for (Eigen::Index r = 0; r < images.rows(); ++r)
        for (int c = 0; c < channels; ++c) {
            const float* p = images.row(r).data() + std::size_t(c) * width * height;
            for (int y = 0; y + 1 < height; ++y)
                for (int x = 0; x + 1 < width; ++x) {
                    const double v = p[y * width + x];
                    const double dx = p[y * width + x + 1] - v, dy = p[(y + 1) * width + x] - v;
                    sum += std::sqrt(dx * dx + dy * dy);
                    ++count;
                }
        }
    return count ? sum / double(count) : 0.0;
}

Sharpness measure_sharpness(const Vae& vae, const MatrixRf& frames) {
    const auto& c = vae.config();
    LM_CHECK(frames.rows() >= 1 && frames.cols() == vae.output_dim(), "measure_sharpness: frames");
    Sharpness out;
    out.frames = sharpness_frames(int(frames.rows()));
    MatrixRf picked(Eigen::Index(out.frames.size()), frames.cols());
    for (std::size_t i = 0; i < out.frames.size(); ++i)
        picked.row(Eigen::Index(i)) = frames.row(out.frames[i]);
    MatrixRf mu, logvar;
    vae.encode(picked, mu, logvar);
    const MatrixRf recon = vae.decode(mu);
    out.gradient_frames = mean_gradient_magnitude(picked, c.width, c.height, c.channels);
    out.gradient_reconstructions = mean_gradient_magnitude(recon, c.width, c.height, c.channels);
    out.gradient_ratio =
        out.gradient_frames > 0 ? out.gradient_reconstructions / out.gradient_frames : 0.0;
    const FrameMatcher matcher(picked, c.width, c.height, c.channels);
    double ssim = 0;
    for (Eigen::Index i = 0; i < picked.rows(); ++i)
        ssim += matcher.ssim(recon.row(i).data(), picked.row(i).data());
    out.ssim = ssim / double(picked.rows());
    return out;
}

nlohmann::json to_json(const Sharpness& s) {
    std::vector<int> numbers;
    for (int f : s.frames) numbers.push_back(f + 1);
    return {{"frames", numbers},
            {"count", int(s.frames.size())},
            {"gradient_frames", s.gradient_frames},
            {"gradient_reconstructions", s.gradient_reconstructions},
            {"gradient_ratio", s.gradient_ratio},
            {"ssim", s.ssim}};
}

void write_sharpness(const std::filesystem::path& file, const Sharpness& sharpness) {
    write_json_atomic(file, to_json(sharpness));
}

}  // namespace lm

#include "core/nav/route.h"

#include <algorithm>
#include <mutex>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/common/ssim.h"
#include "core/nav/curve.h"

namespace lm {

Similarity parse_similarity(const std::string& name) {
    if (name == "euclidean") return Similarity::euclidean;
    if (name == "ssim") return Similarity::ssim;
    if (name == "latent") return Similarity::latent;
    if (name == "feature") return Similarity::feature;
    throw_input_error("--similarity", "unknown similarity '" + name +
                                          "', expected euclidean, ssim, latent or feature");
}

std::vector<Similarity> parse_similarities(const std::string& list) {
    std::vector<Similarity> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = list.find(',', start);
        std::string name = list.substr(start, comma == std::string::npos ? comma : comma - start);
        name.erase(0, name.find_first_not_of(" \t"));  // "euclidean, feature" reads as typed
        name.erase(name.find_last_not_of(" \t") + 1);
        if (name.empty())
            throw_input_error("--similarity",
                              "expected similarity names separated by commas, got '" + list + "'");
        const Similarity s = parse_similarity(name);
        if (std::find(out.begin(), out.end(), s) != out.end())
            throw_input_error("--similarity", "'" + name + "' is named twice");
        out.push_back(s);
        if (comma == std::string::npos) return out;
        start = comma + 1;
    }
}

std::string similarity_name(Similarity similarity) {
    switch (similarity) {
        case Similarity::euclidean:
            return "euclidean";
        case Similarity::ssim:
            return "ssim";
        case Similarity::latent:
            return "latent";
        case Similarity::feature:
            return "feature";
    }
    return "euclidean";
}

namespace {

cv::Mat to_mat(const float* chw, int width, int height, int channels) {
    std::vector<cv::Mat> planes;
    for (int c = 0; c < channels; ++c)
        planes.emplace_back(height, width, CV_32F,
                            const_cast<float*>(chw) + static_cast<size_t>(c) * width * height);
    cv::Mat out;
    cv::merge(planes, out);
    return out;
}

cv::Mat blur(const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, cv::Size(k_ssim_window, k_ssim_window), k_ssim_sigma, k_ssim_sigma,
                     cv::BORDER_REFLECT);
    return out;
}

struct Stats {
    cv::Mat image, mu, mu2, sigma2;
};

Stats stats_of(const float* chw, int width, int height, int channels) {
    Stats s;
    s.image = to_mat(chw, width, height, channels);
    s.mu = blur(s.image);
    s.mu2 = s.mu.mul(s.mu);
    s.sigma2 = blur(s.image.mul(s.image)) - s.mu2;
    return s;
}

double ssim_of(const Stats& x, const Stats& y) {
    const cv::Mat mu_xy = x.mu.mul(y.mu);
    const cv::Mat sigma_xy = blur(x.image.mul(y.image)) - mu_xy;
    // Scalars are added with Scalar::all: a plain double would only reach the first channel.
    const cv::Scalar c1 = cv::Scalar::all(k_ssim_c1), c2 = cv::Scalar::all(k_ssim_c2);
    cv::Mat a, b, c, d, numerator, denominator;
    cv::add(2 * mu_xy, c1, a);
    cv::add(2 * sigma_xy, c2, b);
    cv::add(x.mu2 + y.mu2, c1, c);
    cv::add(x.sigma2 + y.sigma2, c2, d);
    cv::multiply(a, b, numerator);
    cv::multiply(c, d, denominator);
    cv::Mat map;
    cv::divide(numerator, denominator, map);
    const cv::Scalar mean = cv::mean(map);
    double total = 0;
    for (int c = 0; c < x.image.channels(); ++c) total += mean[c];
    return total / x.image.channels();
}

}  // namespace

struct FrameMatcher::SsimCache {
    std::once_flag once;
    std::vector<Stats> frames;
};

struct FrameMatcher::FeatureCache {
    std::once_flag once;
    FrameFeatures load;
    MatrixRf frames;
    Eigen::VectorXf norms;
};

FrameMatcher::FrameMatcher(MatrixRf frames, int width, int height, int channels, MatrixRf latents)
    : frames_(std::move(frames)),
      latents_(std::move(latents)),
      width_(width),
      height_(height),
      channels_(channels),
      ssim_cache_(std::make_unique<SsimCache>()) {
    LM_CHECK(frames_.cols() == static_cast<Eigen::Index>(width) * height * channels,
             "FrameMatcher: frame size");
    norms_ = frames_.rowwise().squaredNorm();
    if (latents_.size() > 0) {
        LM_CHECK(latents_.rows() == frames_.rows(), "FrameMatcher: one latent per frame");
        latent_norms_ = latents_.rowwise().squaredNorm();
    }
}

FrameMatcher::~FrameMatcher() = default;
FrameMatcher::FrameMatcher(FrameMatcher&&) noexcept = default;

std::vector<int> FrameMatcher::nearest_euclidean(const MatrixRf& images) const {
    LM_CHECK(images.cols() == frames_.cols(), "nearest_euclidean: image size");
    return nearest_rows(images, frames_, norms_);
}

std::vector<int> FrameMatcher::nearest_latent(const MatrixRf& z) const {
    LM_CHECK(latents_.size() > 0 && z.cols() == latents_.cols(),
             "nearest_latent: matcher has no latents");
    return nearest_rows(z, latents_, latent_norms_);
}

void FrameMatcher::use_features(const ImageFeatures* features, FrameFeatures frame_features) {
    LM_CHECK(features && frame_features, "use_features: no feature space");
    features_ = features;
    feature_cache_ = std::make_unique<FeatureCache>();
    feature_cache_->load = std::move(frame_features);
}

const FrameMatcher::FeatureCache& FrameMatcher::frame_features() const {
    FeatureCache& cache = *feature_cache_;
    std::call_once(cache.once, [&] {
        cache.frames = cache.load(frames_);
        LM_CHECK(cache.frames.rows() == frames_.rows(),
                 "nearest_feature: one feature row per frame");
        cache.norms = cache.frames.rowwise().squaredNorm();
    });
    return cache;
}

const FrameMatcher::SsimCache& FrameMatcher::ssim_frames() const {
    std::call_once(ssim_cache_->once, [this] {
        ssim_cache_->frames.resize(frames_.rows());
        for (Eigen::Index f = 0; f < frames_.rows(); ++f)
            ssim_cache_->frames[f] = stats_of(frames_.row(f).data(), width_, height_, channels_);
    });
    return *ssim_cache_;
}

void FrameMatcher::prepare(Similarity similarity) const {
    if (similarity == Similarity::feature && features_) frame_features();
    if (similarity == Similarity::ssim) ssim_frames();
}

std::vector<int> FrameMatcher::nearest_feature(const MatrixRf& images) const {
    if (!features_)
        throw_input_error("--similarity", "feature similarity needs a model with image features");
    LM_CHECK(images.cols() == frames_.cols(), "nearest_feature: image size");
    const FeatureCache& cache = frame_features();
    const MatrixRf f = features_->features(images);
    LM_CHECK(f.cols() == cache.frames.cols(), "nearest_feature: feature size");
    return nearest_rows(f, cache.frames, cache.norms);
}

double FrameMatcher::ssim(const float* a, const float* b) const {
    return ssim_of(stats_of(a, width_, height_, channels_),
                   stats_of(b, width_, height_, channels_));
}

std::vector<int> FrameMatcher::nearest_ssim(const MatrixRf& images) const {
    LM_CHECK(images.cols() == frames_.cols(), "nearest_ssim: image size");
    const std::vector<Stats>& frames = ssim_frames().frames;
    std::vector<int> out(images.rows(), 0);
    for (Eigen::Index r = 0; r < images.rows(); ++r) {
        const MatrixRf row = images.row(r);
        const Stats x = stats_of(row.data(), width_, height_, channels_);
        std::vector<double> score(frames_.rows());
#pragma omp parallel for schedule(static)
        for (Eigen::Index f = 0; f < frames_.rows(); ++f) score[f] = ssim_of(x, frames[f]);
        out[r] = static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
    }
    return out;
}

std::vector<int> FrameMatcher::route(const LatentDecoder& decoder, const MatrixRf& path,
                                     Similarity similarity) const {
    switch (similarity) {
        case Similarity::latent:
            return nearest_latent(path);
        case Similarity::ssim:
            return nearest_ssim(decoder.decode(path));
        case Similarity::feature:
            return nearest_feature(decoder.decode(path));
        case Similarity::euclidean:
            break;
    }
    return nearest_euclidean(decoder.decode(path));
}

}  // namespace lm

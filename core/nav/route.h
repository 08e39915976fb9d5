// Routes: the training frame that best matches each decoded path point (thesis Eq 5.4).
//   euclidean  squared Euclidean distance, all points against all frames as one matrix product
//              with precomputed frame norms (‖x‖² − 2x·y + ‖y‖²)
//   ssim       highest mean SSIM (Gaussian 11×11, σ 1.5, per channel; OpenCV), brute force
//   latent     nearest encoder mean to the path point itself (no decoding)
// Ties go to the lowest frame row. Rows returned are 0-based training-frame rows.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/nav/image_features.h"
#include "core/nav/latent_decoder.h"

namespace lm {

enum class Similarity { euclidean, ssim, latent, feature };
Similarity parse_similarity(const std::string& name);  // throws InputError("--similarity: ...")
// "euclidean,feature" -> both, in order; throws InputError("--similarity: ...") on an unknown,
// empty or repeated name.
std::vector<Similarity> parse_similarities(const std::string& list);
std::string similarity_name(Similarity similarity);

class FrameMatcher {
  public:
    // frames: one CHW-flattened image per row (width x height x channels); latents: encoder
    // means of the same frames (may be empty unless latent similarity is used).
    FrameMatcher(MatrixRf frames, int width, int height, int channels, MatrixRf latents = {});
    ~FrameMatcher();
    FrameMatcher(FrameMatcher&&) noexcept;

    int count() const { return static_cast<int>(frames_.rows()); }
    const MatrixRf& frames() const { return frames_; }

    std::vector<int> nearest_euclidean(const MatrixRf& images) const;
    std::vector<int> nearest_ssim(const MatrixRf& images) const;
    std::vector<int> nearest_latent(const MatrixRf& z) const;
    // Nearest in the feature space set by use_features. requires: use_features was called.
    std::vector<int> nearest_feature(const MatrixRf& images) const;

    // Feature similarity: `features` (must outlive the matcher), and what gives the frames'
    // features in it (one row per frame, e.g. the run's cache): asked on the first
    // nearest_feature call only, so matchers that never use features pay nothing.
    using FrameFeatures = std::function<MatrixRf(const MatrixRf& frames)>;
    void use_features(const ImageFeatures* features, FrameFeatures frame_features);
    bool has_features() const { return features_ != nullptr; }

    // Builds what `similarity` matches against (the frames' features or SSIM statistics), so
    // a timed loop measures matching alone; otherwise the first match builds it.
    void prepare(Similarity similarity) const;

    // Decodes the path when the similarity needs images, then matches.
    std::vector<int> route(const LatentDecoder& decoder, const MatrixRf& path,
                           Similarity similarity) const;

    // Mean SSIM of two CHW-flattened images of this matcher's size.
    double ssim(const float* a, const float* b) const;

  private:
    MatrixRf frames_;
    Eigen::VectorXf norms_;
    MatrixRf latents_;
    Eigen::VectorXf latent_norms_;
    const ImageFeatures* features_ = nullptr;
    struct FeatureCache;
    std::unique_ptr<FeatureCache> feature_cache_;  // the frames' features, on first use
    int width_, height_, channels_;
    struct SsimCache;
    mutable std::unique_ptr<SsimCache>
        ssim_cache_;                             // per-frame blurred statistics, built on first use
    const FeatureCache& frame_features() const;  // built once; requires use_features
    const SsimCache& ssim_frames() const;        // built once
};

}  // namespace lm

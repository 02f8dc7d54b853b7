// A per-scene model of what the floor looks like, learned online from the robot's own
// bird's-eye frames, and dirt as what that model finds improbable (novelty detection).
//
// What it does
//   Each frame's floor (the valid bird's-eye mask, eroded by edge_margin_px so that the black
//   outside the floor never enters) is area-downscaled by `scale` and lightly smoothed; every
//   pixel becomes a feature vector: its CIE Lab colour (OpenCV's 8-bit Lab, 0..255 per
//   channel). A Gaussian mixture of `components` full-covariance components (cv::ml::EM) is
//   fitted to a memory of the last `memory_samples` floor pixels, drawn `samples_per_frame`
//   at a time from every frame, and refitted after 1, 2, 4, ... frames, then every
//   `refit_every` frames. Dirt covers a small
//   fraction of the floor, so the mixture models the floor; to keep a component from settling
//   on the dirt itself, each fit is followed by a trimmed refit without the `trim_fraction`
//   least probable samples.
//
//   Novelty of a pixel x: the Mahalanobis-like distance d(x) = sqrt(2 (NLL(x) - c_best)),
//   NLL = -log sum_k w_k N(x; mu_k, Sigma_k + min_sigma^2 I), c_best = the smallest NLL any
//   component reaches at its own mean. For one Gaussian that is exactly the Mahalanobis
//   distance, so d is in "sigmas of the floor's colour". The output is
//   E = sigma_scale * max(d - offset_sigma, 0), in the units the local saliency
//   normalisation uses (0.04 per sigma: T_d 0.15 = 3.75 sigmas), so the two can be compared
//   or fused; it is upsampled to the bird's-eye size and zero off the restricted floor.
//
// Inputs: bird's-eye CV_8UC3 image and CV_8U valid mask (0/255) of the same size.
// Output: CV_32F evidence of that size, >= 0.
//
// Parameters (FloorModelParams)
//   scale              0.5    working size (fraction of the bird's-eye size)
//   smooth_sigma       1.0    Gaussian smoothing of the working image (working px); 0 = off
//   edge_margin_px     9      erosion of the valid mask before use (bird's-eye px)
//   components         4      mixture components
//   samples_per_frame  500    floor pixels taken into the memory per frame
//   memory_samples     3000   memory size (samples; the oldest are replaced)
//   refit_every        16     most frames between fits (the first frame is always fitted)
//   em_iterations      10     EM iterations per fit
//   trim_fraction      0.03   least probable share of the memory left out of the refit
//   min_sigma          3.0    floor of each component's standard deviation (Lab units)
//   offset_sigma       1.5    distance that counts as zero evidence (sigmas)
//   sigma_scale        0.04   evidence per sigma
//
// Thread safety: FloorModel is stateful and not thread-safe: one per scene, frames in order
// (the plugin is a stateful node). score() alone is const and reentrant.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dirtflow::stages {

struct FloorModelParams {
  double scale = 0.5;           ///< working size, fraction of the bird's-eye size; (0, 1]
  double smooth_sigma = 1.0;    ///< Gaussian smoothing at the working size (px); 0 = off
  int edge_margin_px = 9;       ///< erosion of the valid mask (bird's-eye px); >= 0
  int components = 4;           ///< mixture components; 1 .. 12
  int samples_per_frame = 500;  ///< samples taken per frame; >= 50
  int memory_samples = 3000;    ///< samples remembered; >= samples_per_frame
  int refit_every = 16;         ///< most frames between fits; >= 1
  int em_iterations = 10;       ///< EM iterations per fit; >= 1
  double trim_fraction = 0.03;  ///< share of samples left out of the refit; [0, 0.5)
  double min_sigma = 3.0;       ///< smallest standard deviation of a component (Lab units); > 0
  double offset_sigma = 1.5;    ///< distance giving zero evidence (sigmas); >= 0
  double sigma_scale = 0.04;    ///< evidence per sigma; > 0

  /// Empty when valid, else a sentence naming the first bad field.
  std::string validate() const;
};

/// A fitted mixture, ready to score: per component the log weight, the mean, the inverse
/// covariance and the NLL constant.
struct FloorMixture {
  struct Component {
    double log_weight = 0.0;
    cv::Vec3d mean;
    cv::Matx33d inverse_covariance;
    double log_normaliser = 0.0;  ///< log w - 0.5 log((2 pi)^3 |Sigma|)
  };
  std::vector<Component> components;
  double best_constant = 0.0;  ///< c_best: min over k of -log_normaliser_k

  /// -log p(x).
  double negative_log_likelihood(const cv::Vec3d& x) const;
  /// sqrt(2 (NLL(x) - c_best)), >= 0.
  double distance(const cv::Vec3d& x) const;
};

/// Fits a mixture to samples (rows of CV_64F, 3 columns) with cv::ml::EM, then refits without
/// the trim_fraction least probable samples. Deterministic for the same samples and seed.
/// Throws std::invalid_argument for fewer samples than 10 * components or bad params.
FloorMixture fit_floor_mixture(const cv::Mat& samples, const FloorModelParams& params,
                               std::uint64_t seed);

/// Per-frame working data (reused between frames).
struct FloorModelWorkspace {
  cv::Mat small_bgr, small_mask, eroded, lab, features, evidence_small;
  std::vector<cv::Point> floor_pixels;  ///< the working-size floor pixels of the last frame
};

class FloorModel {
 public:
  explicit FloorModel(const FloorModelParams& params);

  /// Learns from this frame (samples, refit when due) and returns its evidence map (CV_32F,
  /// image size). Frames must come in capture order. Throws std::invalid_argument on bad
  /// input (empty image, wrong type, mask size mismatch). A frame with too little floor to
  /// learn from is scored with the model so far (all zero before any fit).
  cv::Mat process(const cv::Mat& bgr, const cv::Mat& valid_mask, std::int64_t frame_index);

  bool fitted() const { return mixture_.has_value(); }
  const FloorMixture& mixture() const { return *mixture_; }
  int fits() const { return fits_; }

  /// The evidence of an image under a given mixture (no learning). CV_32F, image size.
  static cv::Mat score(const cv::Mat& bgr, const cv::Mat& valid_mask, const FloorMixture& mixture,
                       const FloorModelParams& params, FloorModelWorkspace& workspace);

 private:
  FloorModelParams params_;
  std::optional<FloorMixture> mixture_;
  cv::Mat memory_;    // CV_64F, memory_samples x 3
  int stored_ = 0;    // valid rows of memory_
  int next_row_ = 0;  // ring position
  int frames_since_fit_ = 0;
  int fits_ = 0;
  FloorModelWorkspace workspace_;
};

/// The working-size Lab features and eroded floor mask of a bird's-eye image (helpers shared
/// by learning and scoring). features: CV_32FC3 Lab; mask: CV_8U 0/255 at the working size.
void floor_features(const cv::Mat& bgr, const cv::Mat& valid_mask, const FloorModelParams& params,
                    FloorModelWorkspace& workspace);

}  // namespace dirtflow::stages

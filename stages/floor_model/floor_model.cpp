#include "floor_model/floor_model.h"

#include "saliency/spectral_residual.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

namespace {
constexpr double kLogTwoPi = 1.8378770664093453;  // log(2 pi)
constexpr int kFeatureDims = 3;                   // L, a, b
}  // namespace

std::string FloorModelParams::validate() const {
  std::ostringstream err;
  if (!(scale > 0.0 && scale <= 1.0))
    err << "scale must be in (0, 1], got " << scale;
  else if (!(smooth_sigma >= 0.0 && smooth_sigma <= 10.0))
    err << "smooth_sigma must be in [0, 10], got " << smooth_sigma;
  else if (edge_margin_px < 0 || edge_margin_px > 200)
    err << "edge_margin_px must be in [0, 200], got " << edge_margin_px;
  else if (components < 1 || components > 12)
    err << "components must be in [1, 12], got " << components;
  else if (samples_per_frame < 50)
    err << "samples_per_frame must be >= 50, got " << samples_per_frame;
  else if (memory_samples < samples_per_frame)
    err << "memory_samples must be >= samples_per_frame (" << samples_per_frame << "), got "
        << memory_samples;
  else if (refit_every < 1)
    err << "refit_every must be >= 1, got " << refit_every;
  else if (em_iterations < 1)
    err << "em_iterations must be >= 1, got " << em_iterations;
  else if (!(trim_fraction >= 0.0 && trim_fraction < 0.5))
    err << "trim_fraction must be in [0, 0.5), got " << trim_fraction;
  else if (!(min_sigma > 0.0 && std::isfinite(min_sigma)))
    err << "min_sigma must be > 0, got " << min_sigma;
  else if (!(offset_sigma >= 0.0 && std::isfinite(offset_sigma)))
    err << "offset_sigma must be >= 0, got " << offset_sigma;
  else if (!(sigma_scale > 0.0 && std::isfinite(sigma_scale)))
    err << "sigma_scale must be > 0, got " << sigma_scale;
  return err.str();
}

double FloorMixture::negative_log_likelihood(const cv::Vec3d& x) const {
  // log-sum-exp over the components.
  double terms[12];
  double best = -std::numeric_limits<double>::infinity();
  const std::size_t n = components.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Component& c = components[k];
    const cv::Vec3d d = x - c.mean;
    const cv::Vec3d s = c.inverse_covariance * d;
    terms[k] = c.log_normaliser - 0.5 * d.dot(s);
    best = std::max(best, terms[k]);
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += std::exp(terms[k] - best);
  return -(best + std::log(sum));
}

double FloorMixture::distance(const cv::Vec3d& x) const {
  return std::sqrt(std::max(0.0, 2.0 * (negative_log_likelihood(x) - best_constant)));
}

namespace {

FloorMixture mixture_from(const cv::Ptr<cv::ml::EM>& em, double min_sigma) {
  const cv::Mat means = em->getMeans();      // K x 3, CV_64F
  const cv::Mat weights = em->getWeights();  // 1 x K, CV_64F
  std::vector<cv::Mat> covs;
  em->getCovs(covs);
  FloorMixture m;
  m.best_constant = std::numeric_limits<double>::infinity();
  for (int k = 0; k < means.rows; ++k) {
    const double w = weights.at<double>(0, k);
    if (!(w > 0.0)) continue;  // an emptied component
    FloorMixture::Component c;
    c.mean = cv::Vec3d(means.at<double>(k, 0), means.at<double>(k, 1), means.at<double>(k, 2));
    cv::Matx33d sigma;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) sigma(i, j) = covs[k].at<double>(i, j);
    // A flat, noise-free texture gives a near-singular covariance; no real floor varies less
    // than min_sigma, and the floor keeps the novelty of a pixel finite.
    for (int i = 0; i < 3; ++i) sigma(i, i) += min_sigma * min_sigma;
    c.inverse_covariance = sigma.inv(cv::DECOMP_CHOLESKY);
    c.log_weight = std::log(w);
    c.log_normaliser =
        c.log_weight - 0.5 * (kFeatureDims * kLogTwoPi + std::log(cv::determinant(sigma)));
    m.best_constant = std::min(m.best_constant, -c.log_normaliser);
    m.components.push_back(c);
  }
  if (m.components.empty()) throw std::runtime_error("floor model: EM left no component");
  return m;
}

void throw_if_invalid(const FloorModelParams& params) {
  if (const std::string e = params.validate(); !e.empty())
    throw std::invalid_argument("floor_model: invalid params: " + e);
}

// Restores OpenCV's thread-local RNG after a seeded fit (k-means++ initialisation draws from it).
class SeededRng {
 public:
  explicit SeededRng(std::uint64_t seed) : saved_(cv::theRNG().state) {
    cv::theRNG().state = seed ? seed : 0x9e3779b97f4a7c15ULL;
  }
  ~SeededRng() { cv::theRNG().state = saved_; }

 private:
  std::uint64_t saved_;
};

}  // namespace

FloorMixture fit_floor_mixture(const cv::Mat& samples, const FloorModelParams& params,
                               std::uint64_t seed) {
  throw_if_invalid(params);
  if (samples.type() != CV_64F || samples.cols != kFeatureDims)
    throw std::invalid_argument("floor_model: samples must be CV_64F with 3 columns");
  if (samples.rows < 10 * params.components)
    throw std::invalid_argument("floor_model: " + std::to_string(samples.rows) +
                                " samples are too few for " + std::to_string(params.components) +
                                " components");
  const SeededRng rng(seed);
  cv::Ptr<cv::ml::EM> em = cv::ml::EM::create();
  em->setClustersNumber(params.components);
  em->setCovarianceMatrixType(cv::ml::EM::COV_MAT_GENERIC);
  em->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                                       params.em_iterations, 1e-4));
  if (!em->trainEM(samples)) throw std::runtime_error("floor model: EM did not converge");
  FloorMixture mixture = mixture_from(em, params.min_sigma);
  if (params.trim_fraction <= 0.0) return mixture;

  // Trimmed refit: the least probable samples (dirt, if any was learned) are left out.
  std::vector<double> nll(samples.rows);
  for (int r = 0; r < samples.rows; ++r)
    nll[r] = mixture.negative_log_likelihood(
        cv::Vec3d(samples.at<double>(r, 0), samples.at<double>(r, 1), samples.at<double>(r, 2)));
  std::vector<double> sorted = nll;
  const std::size_t cut =
      static_cast<std::size_t>((1.0 - params.trim_fraction) * (sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + cut, sorted.end());
  const double limit = sorted[cut];
  cv::Mat kept;
  kept.reserve(samples.rows);
  for (int r = 0; r < samples.rows; ++r)
    if (nll[r] <= limit) kept.push_back(samples.row(r));
  if (kept.rows < 10 * params.components) return mixture;
  std::vector<cv::Mat> covs;
  em->getCovs(covs);
  if (!em->trainE(kept, em->getMeans(), covs, em->getWeights())) return mixture;
  return mixture_from(em, params.min_sigma);
}

void floor_features(const cv::Mat& bgr, const cv::Mat& valid_mask, const FloorModelParams& params,
                    FloorModelWorkspace& ws) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("floor_model: the bird's-eye image must be non-empty CV_8UC3");
  if (!valid_mask.empty() && (valid_mask.type() != CV_8UC1 || valid_mask.size() != bgr.size()))
    throw std::invalid_argument("floor_model: the valid mask must be CV_8U of the image size");
  if (valid_mask.empty()) {
    ws.eroded.create(bgr.size(), CV_8U);
    ws.eroded.setTo(255);
  } else if (params.edge_margin_px > 0) {
    const int side = 2 * params.edge_margin_px + 1;
    cv::erode(valid_mask, ws.eroded, cv::getStructuringElement(cv::MORPH_RECT, {side, side}),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  } else {
    cv::compare(valid_mask, 0, ws.eroded, cv::CMP_NE);
  }
  const cv::Size small(std::max(1, static_cast<int>(std::lround(bgr.cols * params.scale))),
                       std::max(1, static_cast<int>(std::lround(bgr.rows * params.scale))));
  if (small == bgr.size()) {
    bgr.copyTo(ws.small_bgr);
    ws.eroded.copyTo(ws.small_mask);
  } else {
    cv::resize(bgr, ws.small_bgr, small, 0, 0, cv::INTER_AREA);
    cv::resize(ws.eroded, ws.small_mask, small, 0, 0, cv::INTER_AREA);
    // Only working pixels entirely on the floor.
    cv::compare(ws.small_mask, 254, ws.small_mask, cv::CMP_GE);
  }
  if (params.smooth_sigma > 0)
    cv::GaussianBlur(ws.small_bgr, ws.small_bgr, cv::Size(0, 0), params.smooth_sigma);
  cv::cvtColor(ws.small_bgr, ws.lab, cv::COLOR_BGR2Lab);
  ws.lab.convertTo(ws.features, CV_32FC3);
}

namespace {

cv::Mat score_features(const cv::Size& size, const FloorMixture& mixture,
                       const FloorModelParams& params, FloorModelWorkspace& ws) {
  ws.evidence_small.create(ws.features.size(), CV_32F);
  for (int y = 0; y < ws.features.rows; ++y) {
    const cv::Vec3f* f = ws.features.ptr<cv::Vec3f>(y);
    const uchar* m = ws.small_mask.ptr<uchar>(y);
    float* e = ws.evidence_small.ptr<float>(y);
    for (int x = 0; x < ws.features.cols; ++x) {
      if (!m[x]) {
        e[x] = 0.0f;
        continue;
      }
      const double d = mixture.distance(cv::Vec3d(f[x][0], f[x][1], f[x][2]));
      e[x] = static_cast<float>(params.sigma_scale * std::max(d - params.offset_sigma, 0.0));
    }
  }
  cv::Mat out;
  if (ws.evidence_small.size() == size)
    out = ws.evidence_small.clone();
  else
    cv::resize(ws.evidence_small, out, size, 0, 0, cv::INTER_LINEAR);
  apply_restriction_mask(out, ws.eroded);  // off the eroded floor: nothing
  return out;
}

}  // namespace

cv::Mat FloorModel::score(const cv::Mat& bgr, const cv::Mat& valid_mask,
                          const FloorMixture& mixture, const FloorModelParams& params,
                          FloorModelWorkspace& ws) {
  throw_if_invalid(params);
  floor_features(bgr, valid_mask, params, ws);
  return score_features(bgr.size(), mixture, params, ws);
}

FloorModel::FloorModel(const FloorModelParams& params) : params_(params) {
  throw_if_invalid(params_);
  memory_.create(params_.memory_samples, kFeatureDims, CV_64F);
}

cv::Mat FloorModel::process(const cv::Mat& bgr, const cv::Mat& valid_mask,
                            std::int64_t frame_index) {
  floor_features(bgr, valid_mask, params_, workspace_);
  // Remember samples_per_frame random floor pixels of this frame (seeded by the frame index, so
  // a scene gives the same model on every run).
  std::vector<cv::Point>& floor = workspace_.floor_pixels;  // reused: no allocation per frame
  cv::findNonZero(workspace_.small_mask, floor);
  if (!floor.empty()) {
    cv::RNG rng(static_cast<std::uint64_t>(frame_index) * 0x9e3779b97f4a7c15ULL + 1);
    const int take = std::min<int>(params_.samples_per_frame, static_cast<int>(floor.size()));
    for (int i = 0; i < take; ++i) {
      const cv::Point p = floor[rng.uniform(0, static_cast<int>(floor.size()))];
      const cv::Vec3f f = workspace_.features.at<cv::Vec3f>(p);
      double* row = memory_.ptr<double>(next_row_);
      row[0] = f[0];
      row[1] = f[1];
      row[2] = f[2];
      next_row_ = (next_row_ + 1) % memory_.rows;
      stored_ = std::min(stored_ + 1, memory_.rows);
    }
  }
  ++frames_since_fit_;
  // Fits after 1, 2, 4, ... frames, then every refit_every: the model settles quickly on a new
  // floor and costs little once it has.
  const int interval = std::min(params_.refit_every, 1 << std::min(fits_, 20));
  const bool due = !mixture_ || frames_since_fit_ >= interval;
  if (due && stored_ >= 10 * params_.components) {
    mixture_ = fit_floor_mixture(memory_.rowRange(0, stored_), params_,
                                 static_cast<std::uint64_t>(frame_index) + 1);
    frames_since_fit_ = 0;
    ++fits_;
  }
  if (!mixture_) return cv::Mat(bgr.size(), CV_32F, cv::Scalar(0));
  return score_features(bgr.size(), *mixture_, params_, workspace_);
}

}  // namespace dirtflow::stages

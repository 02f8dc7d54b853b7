#include "periodicity/periodic_texture.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dirtflow::stages {

namespace {

bool finite_in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// Offset of the vertex of the parabola through (-1, a), (0, b), (1, c), in [-0.5, 0.5].
double parabola_vertex(double a, double b, double c) {
  const double curvature = a - 2 * b + c;
  if (curvature >= 0) return 0;  // not a maximum: keep the integer lag
  return std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
}

// Autocorrelation of a real image (zero-padded, so lags up to the padding do not wrap) through
// its spectrum: IDFT(|DFT(x)|^2). Only the first `image_rows` rows of the input are non-zero and
// only lags with 0 <= y < `lag_rows` are read (the others follow by symmetry, A(-v) = A(v)):
// telling the DFT both skips most of its row passes.
void autocorrelate(const cv::Mat& padded, int image_rows, int lag_rows, cv::Mat& spectrum,
                   cv::Mat& power, cv::Mat& out) {
  cv::dft(padded, spectrum, 0, image_rows);
  cv::mulSpectrums(spectrum, spectrum, power, 0, /*conjB=*/true);
  cv::dft(power, out, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE, lag_rows);
}

}  // namespace

std::string PeriodicTextureParams::validate() const {
  const PeriodicTextureParams& p = *this;
  if (!finite_in(p.scale, 0.05, 1)) return "scale must be in [0.05, 1]";
  if (!finite_in(p.highpass_sigma_m, 0.001, 1)) return "highpass_sigma_m must be in [0.001, 1] m";
  if (!finite_in(p.min_period_m, 0.005, 10)) return "min_period_m must be in [0.005, 10] m";
  if (!finite_in(p.max_period_m, 0.005, 10) || p.max_period_m <= p.min_period_m)
    return "max_period_m must be in (min_period_m, 10] m";
  if (!finite_in(p.min_correlation, 0, 1)) return "min_correlation must be in [0, 1]";
  if (!finite_in(p.min_relative_correlation, 0, 1))
    return "min_relative_correlation must be in [0, 1]";
  if (!finite_in(p.min_overlap, 0.01, 1)) return "min_overlap must be in [0.01, 1]";
  if (p.max_periods < 0 || p.max_periods > 16) return "max_periods must be in [0, 16]";
  if (!finite_in(p.echo_radius_m, 0, 0.5)) return "echo_radius_m must be in [0, 0.5] m";
  if (!finite_in(p.min_evidence, 0, 1e6)) return "min_evidence must be >= 0";
  if (!finite_in(p.keep_ratio, 0, 100)) return "keep_ratio must be in [0, 100]";
  if (!finite_in(p.drop_ratio, 0, 100) || p.drop_ratio <= p.keep_ratio)
    return "drop_ratio must be greater than keep_ratio";
  return "";
}

std::vector<FloorPeriod> estimate_floor_periods(const cv::Mat& birdseye_bgr,
                                                const cv::Mat& valid_mask, double pixels_per_metre,
                                                const PeriodicTextureParams& params,
                                                PeriodicTextureWorkspace& ws) {
  if (birdseye_bgr.empty() || params.max_periods == 0) return {};
  if (birdseye_bgr.type() != CV_8UC3 || valid_mask.type() != CV_8U ||
      valid_mask.size() != birdseye_bgr.size())
    throw std::invalid_argument(
        "estimate_floor_periods: needs a CV_8UC3 view and a CV_8U mask of its size");
  if (!(pixels_per_metre > 0))
    throw std::invalid_argument("estimate_floor_periods: pixels_per_metre must be > 0");

  // Working size: the floor's period is a few tiles, far coarser than a pixel, and the DFTs
  // cost what their size does.
  // Grey first: converting is cheap, area resizing three channels is not.
  cv::cvtColor(birdseye_bgr, ws.grey, cv::COLOR_BGR2GRAY);
  cv::resize(ws.grey, ws.small, cv::Size(), params.scale, params.scale, cv::INTER_AREA);
  cv::resize(valid_mask, ws.mask_small, ws.small.size(), 0, 0, cv::INTER_AREA);
  // Only pixels wholly on the floor: the border of the view is an edge of its own.
  cv::threshold(ws.mask_small, ws.mask_small, 254, 1.0, cv::THRESH_BINARY);
  ws.mask_small.convertTo(ws.mask_f, CV_32F);
  const double floor_pixels = cv::sum(ws.mask_f)[0];
  if (floor_pixels < 16) return {};

  // High pass by normalised convolution: the blur of the floor alone (the black outside the
  // view must not darken the border), so tile colours and lighting do not correlate.
  ws.small.convertTo(ws.signal, CV_32F);
  cv::multiply(ws.signal, ws.mask_f, ws.signal);
  const double working_ppm = pixels_per_metre * params.scale;
  const double sigma = std::max(0.5, params.highpass_sigma_m * working_ppm);
  cv::GaussianBlur(ws.signal, ws.blurred, cv::Size(), sigma);
  cv::GaussianBlur(ws.mask_f, ws.blurred_mask, cv::Size(), sigma);
  cv::max(ws.blurred_mask, 1e-3, ws.blurred_mask);
  cv::divide(ws.blurred, ws.blurred_mask, ws.blurred);
  cv::subtract(ws.signal, ws.blurred, ws.signal);
  cv::multiply(ws.signal, ws.mask_f, ws.signal);
  const double energy = ws.signal.dot(ws.signal);
  if (!(energy > 1e-6 * floor_pixels)) return {};  // a flat floor has no period
  const double variance = energy / floor_pixels;

  const int max_lag = int(std::ceil(params.max_period_m * working_ppm)) + 2;
  const int padded_w = cv::getOptimalDFTSize(ws.signal.cols + max_lag);
  const int padded_h = cv::getOptimalDFTSize(ws.signal.rows + max_lag);
  cv::copyMakeBorder(ws.signal, ws.padded_signal, 0, padded_h - ws.signal.rows, 0,
                     padded_w - ws.signal.cols, cv::BORDER_CONSTANT, 0);
  cv::copyMakeBorder(ws.mask_f, ws.padded_mask, 0, padded_h - ws.mask_f.rows, 0,
                     padded_w - ws.mask_f.cols, cv::BORDER_CONSTANT, 0);
  const int lag_rows = max_lag + 2;  // lags 0 ... max_lag and the 3x3 neighbourhood beyond
  autocorrelate(ws.padded_signal, ws.signal.rows, lag_rows, ws.spectrum, ws.power,
                ws.autocorrelation);
  // The floor's outline changes little from frame to frame: its overlap is reused while the
  // working mask is the same.
  const bool same_mask = ws.previous_mask.size() == ws.mask_small.size() &&
                         cv::countNonZero(ws.previous_mask != ws.mask_small) == 0 &&
                         ws.overlap.size() == ws.padded_mask.size();
  if (!same_mask) {
    autocorrelate(ws.padded_mask, ws.mask_f.rows, lag_rows, ws.mask_spectrum, ws.power, ws.overlap);
    ws.mask_small.copyTo(ws.previous_mask);
  }

  // Correlation coefficient per lag; lags with too little overlap are not trusted.
  const double min_overlap = params.min_overlap * floor_pixels;
  auto coefficient = [&](int y, int x) -> double {
    if (y < 0) {  // A(-v) = A(v): only rows 0 ... lag_rows - 1 were computed
      y = -y;
      x = -x;
    }
    x = (x % padded_w + padded_w) % padded_w;
    const double overlap = ws.overlap.at<float>(y, x);
    if (overlap < min_overlap) return -1;
    return ws.autocorrelation.at<float>(y, x) / (overlap * variance);
  };

  const double min_lag = params.min_period_m * working_ppm;
  const double max_lag_len = params.max_period_m * working_ppm;
  std::vector<FloorPeriod> found;
  for (int vy = 0; vy <= max_lag; ++vy) {
    for (int vx = -max_lag; vx <= max_lag; ++vx) {
      if (vy == 0 && vx <= 0) continue;  // one of each +-v pair
      const double length = std::hypot(vx, vy);
      if (length < min_lag || length > max_lag_len) continue;
      const double c = coefficient(vy, vx);
      if (c < params.min_correlation) continue;
      bool is_peak = true;
      for (int dy = -1; dy <= 1 && is_peak; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if ((dy || dx) && coefficient(vy + dy, vx + dx) > c) {
            is_peak = false;
            break;
          }
      if (!is_peak) continue;
      const double sub_x = parabola_vertex(coefficient(vy, vx - 1), c, coefficient(vy, vx + 1));
      const double sub_y = parabola_vertex(coefficient(vy - 1, vx), c, coefficient(vy + 1, vx));
      found.push_back({cv::Point2d((vx + sub_x) / params.scale, (vy + sub_y) / params.scale), c});
    }
  }
  if (found.empty()) return {};

  // Every vector of a lattice correlates about as well as its shortest ones, and so does every
  // multiple of an exact repeat. Keep the lags that correlate nearly as well as the best, the
  // shortest first (their twins lie in view and an error in the estimate grows with the
  // multiple), and none that is a multiple of one already kept (it adds no new twin direction).
  double best = 0;
  for (const FloorPeriod& p : found) best = std::max(best, p.correlation);
  const double strong_enough = params.min_relative_correlation * best;
  std::vector<FloorPeriod> strong;
  for (const FloorPeriod& p : found)
    if (p.correlation >= strong_enough) strong.push_back(p);
  std::sort(strong.begin(), strong.end(), [](const FloorPeriod& a, const FloorPeriod& b) {
    return a.lag_px.dot(a.lag_px) < b.lag_px.dot(b.lag_px);
  });
  const double tolerance_px = 2.0 / params.scale;  // two working pixels
  std::vector<FloorPeriod> kept;
  for (const FloorPeriod& p : strong) {
    bool multiple = false;
    for (const FloorPeriod& k : kept)
      for (int m = -4; m <= 4 && !multiple; ++m) {
        const cv::Point2d d = p.lag_px - double(m) * k.lag_px;
        multiple = m != 0 && std::hypot(d.x, d.y) <= tolerance_px;
      }
    if (multiple) continue;
    kept.push_back(p);
    if (int(kept.size()) == params.max_periods) break;
  }
  return kept;
}

cv::Mat suppress_periodic_texture(const cv::Mat& evidence, const cv::Mat& valid_mask,
                                  const std::vector<FloorPeriod>& periods, double pixels_per_metre,
                                  const PeriodicTextureParams& params, PeriodicTextureWorkspace& ws,
                                  cv::Mat* echo) {
  if (evidence.type() != CV_32F)
    throw std::invalid_argument("suppress_periodic_texture: evidence must be CV_32F");
  if (!valid_mask.empty() && (valid_mask.type() != CV_8U || valid_mask.size() != evidence.size()))
    throw std::invalid_argument(
        "suppress_periodic_texture: the valid mask must be CV_8U of the evidence's size");
  if (echo) *echo = cv::Mat::zeros(evidence.size(), CV_32F);
  if (periods.empty() || evidence.empty()) return evidence;

  // Spots: connected regions of evidence >= min_evidence. A spot is judged as a whole, by its
  // peak, and its twins never include the spot itself (a hair longer than the period would
  // otherwise be its own twin).
  cv::compare(evidence, std::max(params.min_evidence, 1e-12), ws.spots, cv::CMP_GE);
  if (!valid_mask.empty()) cv::bitwise_and(ws.spots, valid_mask, ws.spots);
  const int spot_count = cv::connectedComponents(ws.spots, ws.labels, 8, CV_32S);
  if (spot_count <= 1) return evidence;

  struct Spot {
    float peak = 0;
    cv::Point at;
    float keep = 1;  // share of the spot's evidence that stays
  };
  std::vector<Spot> spots(spot_count);
  for (int y = 0; y < evidence.rows; ++y) {
    const float* e_row = evidence.ptr<float>(y);
    const int* label_row = ws.labels.ptr<int>(y);
    for (int x = 0; x < evidence.cols; ++x)
      if (label_row[x] && e_row[x] > spots[label_row[x]].peak)
        spots[label_row[x]] = {e_row[x], {x, y}};
  }

  const int radius = std::max(0, int(std::lround(params.echo_radius_m * pixels_per_metre)));
  const cv::Rect bounds(0, 0, evidence.cols, evidence.rows);
  // The strongest evidence near q that is not part of spot `self`; false when q is off the floor.
  auto twin = [&](cv::Point q, int self, float& value) {
    if (!bounds.contains(q)) return false;
    if (!valid_mask.empty() && !valid_mask.at<uchar>(q)) return false;
    const cv::Rect window =
        cv::Rect(q.x - radius, q.y - radius, 2 * radius + 1, 2 * radius + 1) & bounds;
    value = 0;
    for (int y = window.y; y < window.y + window.height; ++y) {
      const float* e_row = evidence.ptr<float>(y);
      const int* label_row = ws.labels.ptr<int>(y);
      for (int x = window.x; x < window.x + window.width; ++x)
        if (label_row[x] != self) value = std::max(value, e_row[x]);
    }
    return true;
  };

  const double ratio_span = params.drop_ratio - params.keep_ratio;
  std::vector<float> echoes(spot_count, 0.f);
  for (int label = 1; label < spot_count; ++label) {
    Spot& spot = spots[label];
    float strongest = 0;
    for (const FloorPeriod& period : periods) {
      const cv::Point v(int(std::lround(period.lag_px.x)), int(std::lround(period.lag_px.y)));
      float ahead = 0, behind = 0;
      const bool has_ahead = twin(spot.at + v, label, ahead);
      const bool has_behind = twin(spot.at - v, label, behind);
      // Both twins on the floor: both must repeat the spot; one: that one is all there is.
      const float pair = has_ahead && has_behind ? std::min(ahead, behind)
                         : has_ahead             ? ahead
                         : has_behind            ? behind
                                                 : 0.f;
      strongest = std::max(strongest, pair);
    }
    echoes[label] = strongest;
    const double w = std::clamp((strongest / spot.peak - params.keep_ratio) / ratio_span, 0.0, 1.0);
    spot.keep = float(1.0 - w);
  }

  cv::Mat out = evidence.clone();
  for (int y = 0; y < evidence.rows; ++y) {
    const int* label_row = ws.labels.ptr<int>(y);
    float* out_row = out.ptr<float>(y);
    float* echo_row = echo ? echo->ptr<float>(y) : nullptr;
    for (int x = 0; x < evidence.cols; ++x) {
      const int label = label_row[x];
      if (!label) continue;
      out_row[x] *= spots[label].keep;
      if (echo_row) echo_row[x] = echoes[label];
    }
  }
  return out;
}

}  // namespace dirtflow::stages

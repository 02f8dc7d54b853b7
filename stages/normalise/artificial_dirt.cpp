#include "normalise/artificial_dirt.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

std::optional<NormalisationMode> parse_normalisation_mode(std::string_view name) {
  if (name == "reference") return NormalisationMode::kReference;
  if (name == "paper") return NormalisationMode::kPaper;
  if (name == "local") return NormalisationMode::kLocal;
  return std::nullopt;
}

std::string to_string(NormalisationMode mode) {
  switch (mode) {
    case NormalisationMode::kReference:
      return "reference";
    case NormalisationMode::kPaper:
      return "paper";
    case NormalisationMode::kLocal:
      return "local";
  }
  return "unknown";
}

std::optional<DotShape> parse_dot_shape(std::string_view name) {
  if (name == "disc") return DotShape::kDisc;
  if (name == "square") return DotShape::kSquare;
  if (name == "ellipse") return DotShape::kEllipse;
  return std::nullopt;
}

std::string to_string(DotShape shape) {
  switch (shape) {
    case DotShape::kDisc:
      return "disc";
    case DotShape::kSquare:
      return "square";
    case DotShape::kEllipse:
      return "ellipse";
  }
  return "unknown";
}

std::optional<DotPlacement> parse_dot_placement(std::string_view name) {
  if (name == "move_onto_floor") return DotPlacement::kMoveOntoFloor;
  if (name == "fixed_in_mask") return DotPlacement::kFixedInMask;
  return std::nullopt;
}

std::string to_string(DotPlacement placement) {
  return placement == DotPlacement::kFixedInMask ? "fixed_in_mask" : "move_onto_floor";
}

namespace {
// Measured M for the squared variants (see default_max_response).
constexpr double kPaperMaxResponse = 1.15e7;      // measured 1.148e7
constexpr double kPhaseOnlyMaxResponse = 5.74e6;  // measured 5.742e6
}  // namespace

double default_max_response(SaliencyVariant variant) {
  // See README.md "How M was derived": M_v = max D_a(v) * 1500 / max D_a(reference), measured
  // on the representative clean floor of tests/stages/normalise_calibration_test.cpp.
  switch (variant) {
    case SaliencyVariant::kReference:
      return 1500.0;
    case SaliencyVariant::kPaper:
      return kPaperMaxResponse;
    case SaliencyVariant::kPhaseOnly:
      return kPhaseOnlyMaxResponse;
  }
  return 1500.0;
}

std::string ArtificialDirtParams::validate() const {
  std::ostringstream err;
  if (!(max_expected_response >= 0.0) || !std::isfinite(max_expected_response))
    err << "max_expected_response must be finite and >= 0 (0 = default), got "
        << max_expected_response;
  else if (!(dot_radius_px > 0.0) || !std::isfinite(dot_radius_px))
    err << "dot_radius_px must be > 0, got " << dot_radius_px;
  else if (!(local_window_px >= 3 && local_window_px <= 10000))
    err << "local_window_px must be in [3, 10000], got " << local_window_px;
  else if (!(local_guard_px >= 0 && local_guard_px < local_window_px))
    err << "local_guard_px must be >= 0 and below local_window_px (" << local_window_px << "), got "
        << local_guard_px;
  else if (!(local_sigma_scale > 0 && local_sigma_scale <= 10))
    err << "local_sigma_scale must be in (0, 10], got " << local_sigma_scale;
  else if (!(local_stats_ratio > 0 && local_stats_ratio <= 1))
    err << "local_stats_ratio must be in (0, 1], got " << local_stats_ratio;
  else
    for (const cv::Point2d& p : dot_positions)
      if (!(p.x >= 0.0 && p.x <= 1.0 && p.y >= 0.0 && p.y <= 1.0)) {
        err << "dot_positions must be fractions in [0, 1], got (" << p.x << ", " << p.y << ")";
        break;
      }
  return err.str();
}

namespace {

constexpr const char* kWho = "artificial_dirt_normalisation";

// Nearest non-zero pixel of `mask` to p (Euclidean), brute force: only called for the few dots
// whose default position is off floor.
std::optional<cv::Point> nearest_nonzero(const cv::Mat& mask, cv::Point p) {
  std::optional<cv::Point> best;
  long best_d2 = std::numeric_limits<long>::max();
  for (int y = 0; y < mask.rows; ++y) {
    const long dy2 = static_cast<long>(y - p.y) * (y - p.y);
    if (dy2 >= best_d2) continue;
    const uchar* m = mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (!m[x]) continue;
      const long d2 = dy2 + static_cast<long>(x - p.x) * (x - p.x);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = cv::Point(x, y);
      }
    }
  }
  return best;
}

int drawn_radius(const cv::Size& size, const ArtificialDirtParams& params) {
  const double scale = params.scale_dots_with_width ? size.width / 640.0 : 1.0;
  return std::max(1, static_cast<int>(std::lround(params.dot_radius_px * scale)));
}

void check_mask(const cv::Mat& mask, const cv::Size& size, const char* what) {
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1)
    throw std::invalid_argument(std::string(kWho) + ": " + what + " must be CV_8U");
  if (mask.size() != size) {
    std::ostringstream err;
    err << kWho << ": size mismatch: " << what << " " << mask.cols << "x" << mask.rows
        << ", colour image " << size.width << "x" << size.height;
    throw std::invalid_argument(err.str());
  }
}

// Sum of `src` over a size x size window around each pixel, minus the sum over the centred
// guard x guard window (guard 0 = none): the ring of background around a pixel.
void ring_sum(const cv::Mat& src, int size, int guard, cv::Mat& out, cv::Mat& scratch) {
  cv::boxFilter(src, out, CV_32F, cv::Size(size, size), cv::Point(-1, -1), false,
                cv::BORDER_CONSTANT);
  if (guard <= 0) return;
  cv::boxFilter(src, scratch, CV_32F, cv::Size(guard, guard), cv::Point(-1, -1), false,
                cv::BORDER_CONSTANT);
  out -= scratch;
}

int odd_window(double px_per_640, double scale) {
  if (px_per_640 <= 0) return 0;
  return std::max(3, 2 * static_cast<int>(std::lround(px_per_640 * scale / 2)) + 1);
}

}  // namespace

cv::Mat normalise_locally(const cv::Mat& saliency, const cv::Mat& restriction,
                          const ArtificialDirtParams& params, NormaliseWorkspace& ws) {
  const double ratio = params.local_stats_ratio;
  const bool reduced = ratio < 1.0;
  const double scale = (params.scale_dots_with_width ? saliency.cols / 640.0 : 1.0) * ratio;
  const int window = odd_window(params.local_window_px, scale);  // in statistics pixels
  const int guard = std::min(window - 2, odd_window(params.local_guard_px, scale));
  restriction.convertTo(ws.floor_weight, CV_32F, 1.0 / 255.0);
  // Work on D / mean(D) over the floor: the result does not depend on the raw scale, and
  // E[D^2] - E[D]^2 in float stays well conditioned for raw scales of 1e7 (phase_only).
  const bool any_floor = cv::countNonZero(restriction) > 0;
  const double floor_mean = any_floor ? cv::mean(saliency, restriction)[0] : 0.0;
  const double unit = floor_mean > 0 ? 1.0 / floor_mean : 1.0;
  cv::multiply(saliency, ws.floor_weight, ws.unit_saliency, unit);
  const cv::Mat& d = ws.unit_saliency;
  cv::multiply(d, d, ws.squared);
  // The statistics at local_stats_ratio of the size: the saliency holds nothing finer than its
  // own small DFT image, and the box filters then cost 1/16 at 0.25. Area averaging keeps the
  // sums exact up to the pixel grid: mean = A(D w) / A(w), E[D^2] = A(D^2 w) / A(w).
  const cv::Mat *weight = &ws.floor_weight, *sum_d = &d, *sum_d2 = &ws.squared;
  if (reduced) {
    const cv::Size small(std::max(1, static_cast<int>(std::lround(saliency.cols * ratio))),
                         std::max(1, static_cast<int>(std::lround(saliency.rows * ratio))));
    cv::resize(ws.floor_weight, ws.small_weight, small, 0, 0, cv::INTER_AREA);
    cv::resize(d, ws.small_d, small, 0, 0, cv::INTER_AREA);
    cv::resize(ws.squared, ws.small_d2, small, 0, 0, cv::INTER_AREA);
    weight = &ws.small_weight;
    sum_d = &ws.small_d;
    sum_d2 = &ws.small_d2;
  }
  // Ring statistics over the restricted floor only: sums of D, D^2 and of the floor weight.
  ring_sum(*weight, window, guard, ws.ring_count, ws.scratch);
  cv::max(ws.ring_count, 1e-3, ws.ring_count);
  ring_sum(*sum_d, window, guard, ws.ring_mean, ws.scratch);
  cv::divide(ws.ring_mean, ws.ring_count, ws.ring_mean);
  ring_sum(*sum_d2, window, guard, ws.ring_sigma, ws.scratch);
  cv::divide(ws.ring_sigma, ws.ring_count, ws.ring_sigma);
  // sigma = sqrt(E[D^2] - E[D]^2)
  cv::multiply(ws.ring_mean, ws.ring_mean, ws.scratch);
  cv::subtract(ws.ring_sigma, ws.scratch, ws.ring_sigma);
  cv::max(ws.ring_sigma, 0.0, ws.ring_sigma);
  cv::sqrt(ws.ring_sigma, ws.ring_sigma);
  if (reduced) {
    cv::resize(ws.ring_mean, ws.scratch, saliency.size(), 0, 0, cv::INTER_LINEAR);
    cv::swap(ws.ring_mean, ws.scratch);
    cv::resize(ws.ring_sigma, ws.scratch, saliency.size(), 0, 0, cv::INTER_LINEAR);
    cv::swap(ws.ring_sigma, ws.scratch);
  }
  // Floored at 10 % of its mean over the floor, so that a perfectly flat patch does not turn
  // its first speck of noise into dirt.
  const double mean_sigma = any_floor ? cv::mean(ws.ring_sigma, restriction)[0] : 0.0;
  cv::max(ws.ring_sigma, 0.1 * mean_sigma + 1e-12, ws.ring_sigma);
  cv::Mat result;
  cv::subtract(d, ws.ring_mean, result);
  cv::divide(result, ws.ring_sigma, result, params.local_sigma_scale);
  cv::max(result, 0.0, result);
  cv::min(result, 1.0, result);
  apply_restriction_mask(result, restriction);
  return result;
}

namespace {
cv::Point dot_position(const cv::Point2d& fraction, const cv::Size& size) {
  return cv::Point(
      std::min(static_cast<int>(std::lround(fraction.x * size.width)), size.width - 1),
      std::min(static_cast<int>(std::lround(fraction.y * size.height)), size.height - 1));
}
}  // namespace

std::array<ArtificialDot, 4> fixed_artificial_dirt(const cv::Size& size,
                                                   const ArtificialDirtParams& params) {
  std::array<ArtificialDot, 4> dots{};
  for (size_t i = 0; i < dots.size(); ++i) {
    dots[i].centre = dot_position(params.dot_positions[i], size);
    dots[i].white = (i == 0 || i == 3);
  }
  return dots;
}

std::optional<std::array<ArtificialDot, 4>> place_artificial_dirt(
    const cv::Mat& valid_mask, const cv::Mat& restriction, int radius,
    const ArtificialDirtParams& params, cv::Mat& fit) {
  if (restriction.empty() || restriction.type() != CV_8UC1)
    throw std::invalid_argument(std::string(kWho) + ": restriction mask must be non-empty CV_8U");
  check_mask(valid_mask, restriction.size(), "valid mask");
  const cv::Size size = restriction.size();
  // Where a whole dot lies on the restricted floor: erode by the dot's own shape; outside the
  // image is not floor.
  const int side = 2 * radius + 1;
  const cv::Mat kernel = cv::getStructuringElement(
      params.dot_shape == DotShape::kDisc ? cv::MORPH_ELLIPSE : cv::MORPH_RECT,
      cv::Size(side, side));
  cv::erode(restriction, fit, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));

  std::array<ArtificialDot, 4> dots{};
  for (size_t i = 0; i < dots.size(); ++i) {
    const cv::Point2d f = params.dot_positions[i];
    const cv::Point wanted = dot_position(f, size);
    dots[i].white = (i == 0 || i == 3);
    if (fit.at<uchar>(wanted)) {
      dots[i].centre = wanted;
      continue;
    }
    dots[i].moved = true;
    std::optional<cv::Point> p = nearest_nonzero(fit, wanted);
    if (!p) p = nearest_nonzero(restriction, wanted);
    if (!p) {
      if (valid_mask.empty())
        p = wanted;  // everything is floor
      else
        p = nearest_nonzero(valid_mask, wanted);
    }
    if (!p) return std::nullopt;
    dots[i].centre = *p;
  }
  return dots;
}

void draw_artificial_dirt(cv::Mat& image, const std::array<ArtificialDot, 4>& dots, int radius,
                          DotShape shape) {
  const bool mask = image.type() == CV_8UC1;
  for (const ArtificialDot& d : dots) {
    const cv::Scalar colour = d.white || mask ? cv::Scalar::all(255) : cv::Scalar::all(0);
    if (shape == DotShape::kDisc)
      cv::circle(image, d.centre, radius, colour, cv::FILLED, cv::LINE_8);
    else if (shape == DotShape::kEllipse)
      // The reference's stroke: the outline of an ellipse in an r x r box, drawn r px thick
      // (39 px at r = 3).
      cv::ellipse(image, cv::RotatedRect(cv::Point2f(d.centre), cv::Size2f(radius, radius), 0.0f),
                  colour, radius, cv::LINE_8);
    else
      cv::rectangle(
          image, cv::Rect(d.centre.x - radius, d.centre.y - radius, 2 * radius + 1, 2 * radius + 1),
          colour, cv::FILLED);
  }
}

cv::Mat normalise_saliency_with(const cv::Mat& bgr, const cv::Mat& valid_mask,
                                const cv::Mat& saliency, const cv::Mat& restriction,
                                const RawSaliencyFunction& raw_saliency,
                                const RestrictionFunction& restriction_of,
                                double max_expected_response, const ArtificialDirtParams& params,
                                NormaliseWorkspace& ws, NormaliseInfo* info) {
  check_saliency_inputs(bgr, valid_mask, kWho);
  if (saliency.empty()) throw std::invalid_argument(std::string(kWho) + ": the saliency is empty");
  if (saliency.type() != CV_32F)
    throw std::invalid_argument(std::string(kWho) + ": the saliency must be CV_32F");
  if (saliency.size() != bgr.size()) {
    std::ostringstream err;
    err << kWho << ": size mismatch: saliency " << saliency.cols << "x" << saliency.rows
        << ", colour image " << bgr.cols << "x" << bgr.rows;
    throw std::invalid_argument(err.str());
  }
  if (restriction.empty())
    throw std::invalid_argument(std::string(kWho) + ": the restriction mask is empty");
  check_mask(restriction, bgr.size(), "restriction mask");
  if (const std::string err = params.validate(); !err.empty())
    throw std::invalid_argument(std::string(kWho) + ": invalid params: " + err);
  if (!(max_expected_response > 0.0) || !std::isfinite(max_expected_response))
    throw std::invalid_argument(std::string(kWho) +
                                ": max_expected_response must be > 0 and finite");
  if (!raw_saliency) throw std::invalid_argument(std::string(kWho) + ": no saliency function");
  const bool fixed_dots = params.dot_placement == DotPlacement::kFixedInMask;
  if (fixed_dots && !restriction_of)
    throw std::invalid_argument(std::string(kWho) +
                                ": dot_placement fixed_in_mask needs the saliency's restriction");

  NormaliseInfo local;
  NormaliseInfo& out_info = info ? *info : local;
  out_info = NormaliseInfo{};
  out_info.max_expected_response = max_expected_response;
  out_info.dot_radius = drawn_radius(bgr.size(), params);
  if (params.mode == NormalisationMode::kLocal) {
    // No dots: the local statistics make the raw scale irrelevant (and save a saliency pass).
    if (cv::countNonZero(restriction) == 0) {
      out_info.reason = "no restricted floor pixel to take local statistics over";
      return cv::Mat(bgr.size(), CV_32F, cv::Scalar(0));
    }
    return normalise_locally(saliency, restriction, params, ws);
  }
  cv::Mat result(bgr.size(), CV_32F, cv::Scalar(0));

  std::optional<std::array<ArtificialDot, 4>> dots;
  if (fixed_dots)
    dots = fixed_artificial_dirt(bgr.size(), params);
  else
    dots = place_artificial_dirt(valid_mask, restriction, out_info.dot_radius, params, ws.fit);
  if (!dots) {
    out_info.reason = "no valid floor pixel to place the artificial dirt on";
    return result;
  }
  out_info.dots = *dots;

  bgr.copyTo(ws.with_dots);
  draw_artificial_dirt(ws.with_dots, *dots, out_info.dot_radius, params.dot_shape);
  raw_saliency(ws.with_dots, ws.artificial);
  if (ws.artificial.type() != CV_32F || ws.artificial.size() != bgr.size())
    throw std::invalid_argument(std::string(kWho) +
                                ": the saliency function must return CV_32F of the image size");
  // The floor mask the dots count in: as given (moved dots lie on it), or with the dots drawn
  // in (fixed_in_mask: the reference's mask, which the saliency then dilates and erodes).
  if (valid_mask.empty()) {
    ws.mask_with_dots.create(bgr.size(), CV_8U);
    ws.mask_with_dots.setTo(255);
  } else {
    cv::compare(valid_mask, 0, ws.mask_with_dots, cv::CMP_NE);
  }
  if (fixed_dots) {
    draw_artificial_dirt(ws.mask_with_dots, *dots, out_info.dot_radius, params.dot_shape);
    restriction_of(ws.mask_with_dots, ws.artificial_restriction);
    if (ws.artificial_restriction.type() != CV_8UC1 ||
        ws.artificial_restriction.size() != bgr.size())
      throw std::invalid_argument(std::string(kWho) +
                                  ": the restriction function must return CV_8U of the image size");
    apply_restriction_mask(ws.artificial, ws.artificial_restriction);
  } else {
    apply_restriction_mask(ws.artificial, restriction);
  }

  if (params.mode == NormalisationMode::kReference) {
    // min and max of D_a over the floor mask with the dots (where the eroded restriction has
    // zeroed D_a, min D_a = 0), no clamp of the result.
    cv::minMaxLoc(ws.artificial, &out_info.min_artificial, &out_info.max_artificial, nullptr,
                  nullptr, ws.mask_with_dots);
    const double range = out_info.max_artificial - out_info.min_artificial;
    if (!(range > 0.0) || !std::isfinite(range)) {
      out_info.reason = "the artificial dirt gave no saliency response (max D_a = min D_a)";
      return result;
    }
    out_info.cap = 1.0;
    out_info.divisor = range / std::min(1.0, out_info.max_artificial / max_expected_response);
    saliency.convertTo(result, CV_32F, 1.0 / out_info.divisor,
                       -out_info.min_artificial / out_info.divisor);
    return result;
  }

  const bool any_floor = cv::countNonZero(restriction) > 0;
  const cv::Mat stats_mask = any_floor ? restriction : cv::Mat();
  cv::minMaxLoc(ws.artificial, &out_info.min_artificial, &out_info.max_artificial, nullptr, nullptr,
                stats_mask);

  // Paper, eq. 15-17.
  out_info.cap = std::min(out_info.max_artificial / max_expected_response, 1.0);
  const double range = out_info.max_artificial - out_info.min_artificial;
  if (!(range > 0.0) || !std::isfinite(range)) {
    out_info.reason = "the artificial dirt gave no saliency response (max D_a = min D_a)";
    return result;
  }
  out_info.scale = out_info.cap / range;
  cv::minMaxLoc(saliency, &out_info.min_saliency, nullptr, nullptr, nullptr, stats_mask);
  saliency.convertTo(result, CV_32F, out_info.scale, -out_info.scale * out_info.min_saliency);
  cv::min(result, out_info.cap, result);
  cv::max(result, 0.0, result);
  if (any_floor) apply_restriction_mask(result, restriction);
  return result;
}

cv::Mat normalise_saliency(const cv::Mat& bgr, const cv::Mat& valid_mask, const cv::Mat& saliency,
                           const SpectralResidualParams& saliency_params,
                           const ArtificialDirtParams& params, NormaliseWorkspace& ws,
                           NormaliseInfo* info) {
  check_saliency_inputs(bgr, valid_mask, kWho);
  if (const std::string err = saliency_params.validate(); !err.empty())
    throw std::invalid_argument(std::string(kWho) + ": invalid saliency params: " + err);
  compute_restriction_mask(bgr.size(), valid_mask, saliency_params, ws.saliency, ws.restriction);
  const double m = params.max_expected_response > 0.0
                       ? params.max_expected_response
                       : default_max_response(saliency_params.variant);
  const RawSaliencyFunction raw = [&](const cv::Mat& image, cv::Mat& out) {
    compute_raw_saliency(image, saliency_params, ws.saliency, out);
  };
  const RestrictionFunction restriction_of = [&](const cv::Mat& mask, cv::Mat& out) {
    compute_restriction_mask(mask.size(), mask, saliency_params, ws.saliency, out);
  };
  return normalise_saliency_with(bgr, valid_mask, saliency, ws.restriction, raw, restriction_of, m,
                                 params, ws, info);
}

}  // namespace dirtflow::stages

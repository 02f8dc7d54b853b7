#include "saliency/spectral_residual.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

std::optional<SaliencyVariant> parse_saliency_variant(std::string_view name) {
  if (name == "reference") return SaliencyVariant::kReference;
  if (name == "paper") return SaliencyVariant::kPaper;
  if (name == "phase_only") return SaliencyVariant::kPhaseOnly;
  return std::nullopt;
}

std::string to_string(SaliencyVariant variant) {
  switch (variant) {
    case SaliencyVariant::kReference:
      return "reference";
    case SaliencyVariant::kPaper:
      return "paper";
    case SaliencyVariant::kPhaseOnly:
      return "phase_only";
  }
  return "unknown";
}

std::optional<DownscaleMethod> parse_downscale_method(std::string_view name) {
  if (name == "bilinear") return DownscaleMethod::kBilinear;
  if (name == "area") return DownscaleMethod::kArea;
  return std::nullopt;
}

std::string to_string(DownscaleMethod method) {
  return method == DownscaleMethod::kArea ? "area" : "bilinear";
}

std::optional<SaliencyChannels> parse_saliency_channels(std::string_view name) {
  if (name == "bgr") return SaliencyChannels::kBgr;
  if (name == "grey") return SaliencyChannels::kGrey;
  return std::nullopt;
}

std::string to_string(SaliencyChannels channels) {
  return channels == SaliencyChannels::kGrey ? "grey" : "bgr";
}

std::string SpectralResidualParams::validate() const {
  std::ostringstream err;
  if (!(image_size_ratio > 0.0 && image_size_ratio <= 1.0))
    err << "image_size_ratio must be in (0, 1], got " << image_size_ratio;
  else if (blur_iterations < 0)
    err << "blur_iterations must be >= 0, got " << blur_iterations;
  else if (!(blur_sigma >= 0.0) || !std::isfinite(blur_sigma))
    err << "blur_sigma must be finite and >= 0 (0 = OpenCV's fixed 3-tap kernel), got "
        << blur_sigma;
  else if (!(log_epsilon >= 0.0) || !std::isfinite(log_epsilon))
    err << "log_epsilon must be finite and >= 0, got " << log_epsilon;
  else if (mask_dilate_iterations < 0 || mask_erode_iterations < 0 ||
           mask_vertical_erode_iterations < 0)
    err << "mask iteration counts must be >= 0, got dilate " << mask_dilate_iterations << ", erode "
        << mask_erode_iterations << ", vertical erode " << mask_vertical_erode_iterations;
  else if (!(border_fraction >= 0.0 && border_fraction < 0.5))
    err << "border_fraction must be in [0, 0.5), got " << border_fraction;
  else if (!(edge_padding >= 0.0 && edge_padding <= 0.5))
    err << "edge_padding must be in [0, 0.5], got " << edge_padding;
  return err.str();
}

void check_saliency_inputs(const cv::Mat& bgr, const cv::Mat& valid_mask, std::string_view who) {
  const std::string prefix(who);
  if (bgr.empty()) throw std::invalid_argument(prefix + ": the colour image is empty");
  if (bgr.type() != CV_8UC3)
    throw std::invalid_argument(prefix + ": the colour image must be CV_8UC3 (BGR), got type " +
                                std::to_string(bgr.type()));
  if (!valid_mask.empty()) {
    if (valid_mask.type() != CV_8UC1)
      throw std::invalid_argument(prefix + ": the valid mask must be CV_8U, got type " +
                                  std::to_string(valid_mask.type()));
    if (valid_mask.size() != bgr.size()) {
      std::ostringstream err;
      err << prefix << ": size mismatch: valid mask " << valid_mask.cols << "x" << valid_mask.rows
          << ", colour image " << bgr.cols << "x" << bgr.rows;
      throw std::invalid_argument(err.str());
    }
  }
}

cv::Size downscaled_size(const cv::Size& size, double ratio) {
  // Truncation, as the reference sizes its small image (int(W * ratio), int(H * ratio)).
  return cv::Size(static_cast<int>(size.width * ratio), static_cast<int>(size.height * ratio));
}

namespace {

// cv::log(0) in OpenCV 4.6 (its polynomial on the smallest exponent): -88.0297.
constexpr float kOpenCvLogOfZero = -88.0296936f;

void throw_if_invalid(const SpectralResidualParams& params) {
  if (const std::string err = params.validate(); !err.empty())
    throw std::invalid_argument("spectral_residual_saliency: invalid params: " + err);
}

// spectrum <- exp(R) e^{i Phi} (or e^{i Phi} for PFT), in place. Works on the complex value
// directly (F * exp(R) / A) instead of via an angle: cv::phase / cartToPolar are only accurate
// to about 0.3 degrees. Where A = 0, Phi = atan2(0, 0) = 0, so the result is (exp(R), 0).
void apply_residual_gain(const SpectralResidualParams& params, SaliencyWorkspace& ws) {
  cv::Mat& spec = ws.spectrum;
  const bool residual = params.variant != SaliencyVariant::kPhaseOnly;
  if (residual) {
    ws.amplitude.create(spec.size(), CV_32F);
    ws.log_amplitude.create(spec.size(), CV_32F);
    const float eps = static_cast<float>(params.log_epsilon);
    for (int y = 0; y < spec.rows; ++y) {
      const cv::Vec2f* f = spec.ptr<cv::Vec2f>(y);
      float* a = ws.amplitude.ptr<float>(y);
      float* l = ws.log_amplitude.ptr<float>(y);
      for (int x = 0; x < spec.cols; ++x) {
        a[x] = std::sqrt(f[x][0] * f[x][0] + f[x][1] * f[x][1]);
        const float guarded = a[x] + eps;
        // Without a guard (the reference) log 0 is what the reference gets from cv::log: a
        // finite -88.03, so a uniform image never yields -inf and NaN.
        l[x] = guarded > 0.0f ? std::log(guarded) : kOpenCvLogOfZero;
      }
    }
    // Mean filter on the unshifted spectrum, OpenCV default border (see header).
    cv::blur(ws.log_amplitude, ws.log_mean, cv::Size(3, 3));
  }
  for (int y = 0; y < spec.rows; ++y) {
    cv::Vec2f* f = spec.ptr<cv::Vec2f>(y);
    const float* a = residual ? ws.amplitude.ptr<float>(y) : nullptr;
    const float* l = residual ? ws.log_amplitude.ptr<float>(y) : nullptr;
    const float* m = residual ? ws.log_mean.ptr<float>(y) : nullptr;
    for (int x = 0; x < spec.cols; ++x) {
      float amp;
      float target;  // the new amplitude
      if (residual) {
        amp = a[x];
        target = std::exp(l[x] - m[x]);
      } else {
        amp = std::sqrt(f[x][0] * f[x][0] + f[x][1] * f[x][1]);
        target = 1.0f;
      }
      if (amp > 0.0f) {
        const float g = target / amp;
        f[x][0] *= g;
        f[x][1] *= g;
      } else {
        f[x][0] = target;
        f[x][1] = 0.0f;
      }
    }
  }
}

// One complex value of a phase-only spectrum: c / |c|, and 1 where c = 0 (as the complex path
// makes it: the phase of 0 is taken as 0).
inline void unit_phase(float& re, float& im) {
  const float amp = std::sqrt(re * re + im * im);
  if (amp > 0.0f) {
    re /= amp;
    im /= amp;
  } else {
    re = 1.0f;
    im = 0.0f;
  }
}

// spectrum <- e^{i Phi}, in place, on the packed (CCS) spectrum of a real image that cv::dft
// returns without DFT_COMPLEX_OUTPUT. The phase-only spectrum keeps the Hermitian symmetry of a
// real image's, so its inverse is real: the packed forward and the real-output inverse give
// the complex pair's map with less work (18 % fewer instructions for the whole map of a
// 900 x 900 view, callgrind). Packing: row 0
// of column 0 (and of column N-1 for an even width N) is real, and so is its last row for an
// even height; the rest of those columns holds (Re, Im) pairs down the rows; the other columns
// hold (Re, Im) pairs along each row.
void apply_phase_only_packed(cv::Mat& packed) {
  const int rows = packed.rows;
  const int cols = packed.cols;
  const bool even_width = cols % 2 == 0;
  auto real_only = [](float& v) { v = v < 0.0f ? -1.0f : 1.0f; };
  auto packed_column = [&](int x) {
    real_only(packed.at<float>(0, x));
    for (int y = 1; y + 1 < rows; y += 2)
      unit_phase(packed.at<float>(y, x), packed.at<float>(y + 1, x));
    if (rows % 2 == 0) real_only(packed.at<float>(rows - 1, x));
  };
  packed_column(0);
  if (even_width && cols > 1) packed_column(cols - 1);
  const int pairs_end = even_width ? cols - 1 : cols;  // one past the last paired column
  for (int y = 0; y < rows; ++y) {
    float* row = packed.ptr<float>(y);
    for (int x = 1; x + 1 < pairs_end; x += 2) unit_phase(row[x], row[x + 1]);
  }
}

}  // namespace

void compute_raw_saliency(const cv::Mat& bgr, const SpectralResidualParams& params,
                          SaliencyWorkspace& ws, cv::Mat& out) {
  check_saliency_inputs(bgr, cv::Mat(), "spectral_residual_saliency");
  throw_if_invalid(params);

  const cv::Size small = downscaled_size(bgr.size(), params.image_size_ratio);
  if (small.width < 1 || small.height < 1) {
    std::ostringstream err;
    err << "spectral_residual_saliency: image " << bgr.cols << "x" << bgr.rows
        << " downscaled by image_size_ratio " << params.image_size_ratio << " is empty";
    throw std::invalid_argument(err.str());
  }

  // Step 1. Resizing the three channels at once equals resizing each channel.
  if (params.image_size_ratio == 1.0)
    bgr.copyTo(ws.small_bgr);
  else
    cv::resize(bgr, ws.small_bgr, small, 0, 0,
               params.downscale == DownscaleMethod::kArea ? cv::INTER_AREA : cv::INTER_LINEAR);
  if (params.channels == SaliencyChannels::kGrey) {
    ws.small_channels.resize(1);
    cv::cvtColor(ws.small_bgr, ws.small_channels[0], cv::COLOR_BGR2GRAY);
  } else {
    cv::split(ws.small_bgr, ws.small_channels);
  }

  // Mirrored margins: `edge_padding` of the size on the left and top, at least that much on the
  // right and bottom, up to the next size OpenCV's DFT is fast at (a prime size is ~30x slower).
  const int pad_x = static_cast<int>(std::lround(params.edge_padding * small.width));
  const int pad_y = static_cast<int>(std::lround(params.edge_padding * small.height));
  const bool padded = pad_x > 0 || pad_y > 0;
  const cv::Size padded_size = padded ? cv::Size(cv::getOptimalDFTSize(small.width + 2 * pad_x),
                                                 cv::getOptimalDFTSize(small.height + 2 * pad_y))
                                      : small;
  ws.accumulator.create(padded_size, CV_32F);
  ws.accumulator.setTo(0.0f);
  const bool reference = params.variant == SaliencyVariant::kReference;
  const bool phase_only = params.variant == SaliencyVariant::kPhaseOnly;
  for (const cv::Mat& c : ws.small_channels) {
    c.convertTo(ws.channel, CV_32F, 1.0 / 255.0);
    // Both buffers keep their sizes from frame to frame: nothing is reallocated per channel.
    if (padded)
      cv::copyMakeBorder(ws.channel, ws.padded, pad_y, padded_size.height - small.height - pad_y,
                         pad_x, padded_size.width - small.width - pad_x, cv::BORDER_REFLECT_101);
    const cv::Mat& dft_input = padded ? ws.padded : ws.channel;
    // Step 2-5.
    if (phase_only) {
      cv::dft(dft_input, ws.spectrum, 0);  // packed (CCS)
      apply_phase_only_packed(ws.spectrum);
      cv::dft(ws.spectrum, ws.back, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT);  // unscaled
      // Step 6: combine (the imaginary part of the inverse is zero).
      for (int y = 0; y < ws.back.rows; ++y) {
        const float* d = ws.back.ptr<float>(y);
        float* acc = ws.accumulator.ptr<float>(y);
        for (int x = 0; x < ws.back.cols; ++x) acc[x] += d[x] * d[x];
      }
      continue;
    }
    cv::dft(dft_input, ws.spectrum, cv::DFT_COMPLEX_OUTPUT);
    apply_residual_gain(params, ws);
    cv::dft(ws.spectrum, ws.back, cv::DFT_INVERSE | cv::DFT_COMPLEX_OUTPUT);  // unscaled
    // Step 6: combine.
    for (int y = 0; y < ws.back.rows; ++y) {
      const cv::Vec2f* d = ws.back.ptr<cv::Vec2f>(y);
      float* acc = ws.accumulator.ptr<float>(y);
      if (reference)
        for (int x = 0; x < ws.back.cols; ++x) acc[x] += std::abs(d[x][0]);
      else
        for (int x = 0; x < ws.back.cols; ++x) acc[x] += d[x][0] * d[x][0] + d[x][1] * d[x][1];
    }
  }
  if (reference) ws.accumulator *= 1.0 / static_cast<double>(ws.small_channels.size());

  // blur_sigma 0 lets OpenCV pick the sigma for the 3x3 size, i.e. its fixed [1/4 1/2 1/4]
  // taps: what the reference gets by passing 0.
  for (int i = 0; i < params.blur_iterations; ++i) {
    cv::GaussianBlur(ws.accumulator, ws.smoothed, cv::Size(3, 3), params.blur_sigma,
                     params.blur_sigma);
    cv::swap(ws.accumulator, ws.smoothed);
  }
  const cv::Mat inside = ws.accumulator(cv::Rect(pad_x, pad_y, small.width, small.height));
  if (inside.size() == bgr.size())
    inside.copyTo(out);
  else
    cv::resize(inside, out, bgr.size(), 0, 0, cv::INTER_LINEAR);
}

void compute_restriction_mask(const cv::Size& size, const cv::Mat& valid_mask,
                              const SpectralResidualParams& params, SaliencyWorkspace& ws,
                              cv::Mat& restriction) {
  throw_if_invalid(params);
  if (size.width <= 0 || size.height <= 0)
    throw std::invalid_argument("spectral_residual_saliency: restriction mask size is empty");
  if (!valid_mask.empty()) {
    if (valid_mask.type() != CV_8UC1)
      throw std::invalid_argument("spectral_residual_saliency: the valid mask must be CV_8U");
    if (valid_mask.size() != size) {
      std::ostringstream err;
      err << "spectral_residual_saliency: size mismatch: valid mask " << valid_mask.cols << "x"
          << valid_mask.rows << ", image " << size.width << "x" << size.height;
      throw std::invalid_argument(err.str());
    }
  }

  restriction.create(size, CV_8U);
  if (params.restrict_to_mask && !valid_mask.empty()) {
    const double scale = params.scale_mask_with_width ? size.width / 640.0 : 1.0;
    const int dilations = static_cast<int>(std::lround(params.mask_dilate_iterations * scale));
    const int erosions = static_cast<int>(std::lround(params.mask_erode_iterations * scale));
    const int vertical =
        static_cast<int>(std::lround(params.mask_vertical_erode_iterations * scale));
    const cv::Mat square = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
    const cv::Mat column = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, 3));
    cv::compare(valid_mask, 0, ws.mask_a, cv::CMP_NE);
    // Default morphology border: outside the image counts as floor for erosion, so the image
    // edge itself does not erode the mask (the border band below handles it).
    if (dilations > 0) {
      cv::dilate(ws.mask_a, ws.mask_b, square, cv::Point(-1, -1), dilations);
      cv::swap(ws.mask_a, ws.mask_b);
    }
    if (erosions > 0) {
      cv::erode(ws.mask_a, ws.mask_b, square, cv::Point(-1, -1), erosions);
      cv::swap(ws.mask_a, ws.mask_b);
    }
    if (vertical > 0) {
      cv::erode(ws.mask_a, ws.mask_b, column, cv::Point(-1, -1), vertical);
      cv::swap(ws.mask_a, ws.mask_b);
    }
    ws.mask_a.copyTo(restriction);
  } else {
    restriction.setTo(255);
  }

  if (params.zero_border) {
    // Integer band widths like the reference's W/20, H/20.
    const int bx = std::min(static_cast<int>(size.width * params.border_fraction), size.width);
    const int by = std::min(static_cast<int>(size.height * params.border_fraction), size.height);
    if (by > 0) {
      restriction.rowRange(0, by).setTo(0);
      restriction.rowRange(size.height - by, size.height).setTo(0);
    }
    if (bx > 0) {
      restriction.colRange(0, bx).setTo(0);
      restriction.colRange(size.width - bx, size.width).setTo(0);
    }
  }
}

void apply_restriction_mask(cv::Mat& saliency, const cv::Mat& restriction) {
  if (saliency.type() != CV_32F || restriction.type() != CV_8U ||
      saliency.size() != restriction.size())
    throw std::invalid_argument(
        "apply_restriction_mask: needs a CV_32F saliency and a CV_8U mask of the same size");
  for (int y = 0; y < saliency.rows; ++y) {
    float* s = saliency.ptr<float>(y);
    const uchar* m = restriction.ptr<uchar>(y);
    for (int x = 0; x < saliency.cols; ++x)
      if (!m[x]) s[x] = 0.0f;
  }
}

cv::Mat compute_saliency(const cv::Mat& bgr, const cv::Mat& valid_mask,
                         const SpectralResidualParams& params, SaliencyWorkspace& workspace) {
  check_saliency_inputs(bgr, valid_mask, "spectral_residual_saliency");
  cv::Mat out;
  compute_raw_saliency(bgr, params, workspace, out);
  compute_restriction_mask(bgr.size(), valid_mask, params, workspace, workspace.restriction);
  apply_restriction_mask(out, workspace.restriction);
  return out;
}

}  // namespace dirtflow::stages

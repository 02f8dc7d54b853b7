#include "thin_structure/thin_structure.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

std::string ThinStructureParams::validate() const {
  std::ostringstream err;
  if (!(std::isfinite(scale_px) && scale_px > 0 && scale_px <= 10))
    err << "scale_px must be in (0, 10] (got " << scale_px << "); ";
  if (!(std::isfinite(integrate_px) && integrate_px >= 0 && integrate_px <= 20))
    err << "integrate_px must be in [0, 20] (got " << integrate_px << "); ";
  if (window_px < 3 || window_px % 2 == 0)
    err << "window_px must be odd and >= 3 (got " << window_px << "); ";
  if (!(std::isfinite(offset_sigma) && offset_sigma >= 0))
    err << "offset_sigma must be >= 0 (got " << offset_sigma << "); ";
  if (!(std::isfinite(sigma_scale) && sigma_scale > 0))
    err << "sigma_scale must be > 0 (got " << sigma_scale << "); ";
  if (edge_margin_px < 0) err << "edge_margin_px must be >= 0 (got " << edge_margin_px << "); ";
  std::string s = err.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

void thin_structure_evidence(const cv::Mat& bgr, const cv::Mat& valid,
                             const ThinStructureParams& params, ThinStructureWorkspace& ws,
                             cv::Mat& out) {
  if (const std::string e = params.validate(); !e.empty())
    throw std::invalid_argument("thin_structure: invalid parameters: " + e);
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("thin_structure: the view must be a non-empty CV_8UC3 image");
  if (valid.type() != CV_8UC1 || valid.size() != bgr.size())
    throw std::invalid_argument(
        "thin_structure: the valid mask must be CV_8UC1 of the view's size");

  // 1-2. Curvature of the smoothed luminance: the largest |eigenvalue| of the Hessian,
  // |dxx + dyy| / 2 + sqrt(((dxx - dyy) / 2)^2 + dxy^2), scale-normalised.
  cv::cvtColor(bgr, ws.grey, cv::COLOR_BGR2GRAY);
  ws.grey.convertTo(ws.smooth, CV_32F);
  cv::GaussianBlur(ws.smooth, ws.smooth, {0, 0}, params.scale_px, params.scale_px,
                   cv::BORDER_REPLICATE);
  cv::Sobel(ws.smooth, ws.dxx, CV_32F, 2, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(ws.smooth, ws.dyy, CV_32F, 0, 2, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(ws.smooth, ws.dxy, CV_32F, 1, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  const float normalisation = static_cast<float>(params.scale_px * params.scale_px);
  ws.curvature.create(bgr.size(), CV_32F);
  for (int r = 0; r < bgr.rows; ++r) {
    const float* xx = ws.dxx.ptr<float>(r);
    const float* yy = ws.dyy.ptr<float>(r);
    const float* xy = ws.dxy.ptr<float>(r);
    float* c = ws.curvature.ptr<float>(r);
    for (int x = 0; x < bgr.cols; ++x) {
      const float half_trace = 0.5f * (xx[x] + yy[x]);
      const float half_diff = 0.5f * (xx[x] - yy[x]);
      c[x] =
          normalisation * (std::abs(half_trace) + std::sqrt(half_diff * half_diff + xy[x] * xy[x]));
    }
  }
  // 3. A chain of weak responses along a hair adds up; one noisy pixel does not.
  if (params.integrate_px > 0)
    cv::GaussianBlur(ws.curvature, ws.curvature, {0, 0}, params.integrate_px, params.integrate_px,
                     cv::BORDER_REPLICATE);

  // The floor that counts: the valid mask without the band along its edge, where the step
  // from floor to nothing is a curvature of its own.
  if (params.edge_margin_px > 0) {
    const int side = 2 * params.edge_margin_px + 1;
    cv::erode(valid, ws.core, cv::getStructuringElement(cv::MORPH_RECT, {side, side}), {-1, -1}, 1,
              cv::BORDER_CONSTANT, cv::Scalar(0));
  } else {
    cv::compare(valid, 0, ws.core, cv::CMP_NE);
  }

  // 4. Mean and spread of the curvature over the core in each window (box sums of c, c^2 and
  // the count of core pixels).
  ws.core.convertTo(ws.weight, CV_32F, 1.0 / 255.0);
  cv::multiply(ws.curvature, ws.weight, ws.curvature);
  const cv::Size window(params.window_px, params.window_px);
  cv::boxFilter(ws.curvature, ws.sum, CV_32F, window, {-1, -1}, false, cv::BORDER_CONSTANT);
  cv::sqrBoxFilter(ws.curvature, ws.sum_sq, CV_32F, window, {-1, -1}, false, cv::BORDER_CONSTANT);
  cv::boxFilter(ws.weight, ws.count, CV_32F, window, {-1, -1}, false, cv::BORDER_CONSTANT);

  // 5. Standard deviations above this floor's mean, in the saliency normalisation's units.
  out.create(bgr.size(), CV_32F);
  const float offset = static_cast<float>(params.offset_sigma);
  const float scale = static_cast<float>(params.sigma_scale);
  // Fewer than a tenth of a window of floor: too little to say what the floor looks like.
  const float min_count = 0.1f * static_cast<float>(params.window_px * params.window_px);
  for (int r = 0; r < bgr.rows; ++r) {
    const float* c = ws.curvature.ptr<float>(r);
    const float* s1 = ws.sum.ptr<float>(r);
    const float* s2 = ws.sum_sq.ptr<float>(r);
    const float* n = ws.count.ptr<float>(r);
    const std::uint8_t* core = ws.core.ptr<std::uint8_t>(r);
    float* e = out.ptr<float>(r);
    for (int x = 0; x < bgr.cols; ++x) {
      e[x] = 0.0f;
      if (!core[x] || n[x] < min_count) continue;
      const float mean = s1[x] / n[x];
      const float variance = s2[x] / n[x] - mean * mean;
      if (!(variance > 1e-6f)) continue;
      const float z = (c[x] - mean) / std::sqrt(variance);
      if (z > offset) e[x] = scale * (z - offset);
    }
  }
}

}  // namespace dirtflow::stages

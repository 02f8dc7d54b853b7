#include "saliency/opencv_spectral_residual.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/saliency.hpp>

#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

struct OpenCvSaliencyWorkspace::Impl {
  cv::Ptr<cv::saliency::StaticSaliencySpectralResidual> algorithm =
      cv::saliency::StaticSaliencySpectralResidual::create();
  cv::Mat map;
};

OpenCvSaliencyWorkspace::OpenCvSaliencyWorkspace() : impl(cv::makePtr<Impl>()) {}
OpenCvSaliencyWorkspace::~OpenCvSaliencyWorkspace() = default;
OpenCvSaliencyWorkspace::OpenCvSaliencyWorkspace(OpenCvSaliencyWorkspace&&) noexcept = default;
OpenCvSaliencyWorkspace& OpenCvSaliencyWorkspace::operator=(OpenCvSaliencyWorkspace&&) noexcept =
    default;

SpectralResidualParams OpenCvSpectralResidualParams::restriction_params() const {
  SpectralResidualParams p;
  p.restrict_to_mask = restrict_to_mask;
  p.mask_dilate_iterations = mask_dilate_iterations;
  p.mask_erode_iterations = mask_erode_iterations;
  p.mask_vertical_erode_iterations = mask_vertical_erode_iterations;
  p.scale_mask_with_width = scale_mask_with_width;
  p.zero_border = zero_border;
  p.border_fraction = border_fraction;
  return p;
}

std::string OpenCvSpectralResidualParams::validate() const {
  if (resized_width < 1 || resized_height < 1) {
    std::ostringstream err;
    err << "resized_width and resized_height must be >= 1, got " << resized_width << "x"
        << resized_height;
    return err.str();
  }
  return restriction_params().validate();
}

void compute_opencv_raw_saliency(const cv::Mat& bgr, const OpenCvSpectralResidualParams& params,
                                 OpenCvSaliencyWorkspace& ws, cv::Mat& out) {
  check_saliency_inputs(bgr, cv::Mat(), "opencv_spectral_residual_saliency");
  if (const std::string err = params.validate(); !err.empty())
    throw std::invalid_argument("opencv_spectral_residual_saliency: invalid params: " + err);
  if (!ws.impl) ws.impl = cv::makePtr<OpenCvSaliencyWorkspace::Impl>();
  auto& algorithm = *ws.impl->algorithm;
  algorithm.setImageWidth(params.resized_width);
  algorithm.setImageHeight(params.resized_height);
  if (!algorithm.computeSaliency(bgr, ws.impl->map) || ws.impl->map.empty())
    throw std::runtime_error("opencv_spectral_residual_saliency: OpenCV computeSaliency failed");
  // Keep the contract whatever OpenCV's version returns: CV_32F of the input size.
  cv::Mat& map = ws.impl->map;
  if (map.type() != CV_32F) map.convertTo(map, CV_32F);
  if (map.size() != bgr.size())
    cv::resize(map, out, bgr.size(), 0, 0, cv::INTER_LINEAR);
  else
    map.copyTo(out);
}

cv::Mat compute_opencv_saliency(const cv::Mat& bgr, const cv::Mat& valid_mask,
                                const OpenCvSpectralResidualParams& params,
                                OpenCvSaliencyWorkspace& ws) {
  check_saliency_inputs(bgr, valid_mask, "opencv_spectral_residual_saliency");
  cv::Mat out;
  compute_opencv_raw_saliency(bgr, params, ws, out);
  compute_restriction_mask(bgr.size(), valid_mask, params.restriction_params(), ws.mask_workspace,
                           ws.restriction);
  apply_restriction_mask(out, ws.restriction);
  return out;
}

}  // namespace dirtflow::stages

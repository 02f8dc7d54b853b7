#include "saliency/saliency_settings.h"

namespace dirtflow::stages {

void compute_raw_saliency(const cv::Mat& bgr, const SaliencySettings& settings,
                          AnySaliencyWorkspace& workspace, cv::Mat& out) {
  if (const auto* spectral = std::get_if<SpectralResidualParams>(&settings))
    compute_raw_saliency(bgr, *spectral, workspace.spectral, out);
  else
    compute_opencv_raw_saliency(bgr, std::get<OpenCvSpectralResidualParams>(settings),
                                workspace.opencv, out);
}

void compute_restriction_mask(const cv::Mat& valid_mask, const SaliencySettings& settings,
                              AnySaliencyWorkspace& workspace, cv::Mat& restriction) {
  if (const auto* spectral = std::get_if<SpectralResidualParams>(&settings))
    compute_restriction_mask(valid_mask.size(), valid_mask, *spectral, workspace.spectral,
                             restriction);
  else
    compute_restriction_mask(valid_mask.size(), valid_mask,
                             std::get<OpenCvSpectralResidualParams>(settings).restriction_params(),
                             workspace.opencv.mask_workspace, restriction);
}

}  // namespace dirtflow::stages

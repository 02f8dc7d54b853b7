// Which saliency computation made a map, as data. Normalisation repeats that computation on
// the image with artificial dirt drawn in; it gets the settings with the map and calls these
// functions itself, so the repeat runs (and is timed) in the normalisation stage, and a frame
// slot carries data only.
#pragma once

#include <opencv2/core.hpp>

#include <variant>

#include "saliency/opencv_spectral_residual.h"
#include "saliency/spectral_residual.h"

namespace dirtflow::stages {

/// The parameters of one of the saliency implementations.
using SaliencySettings = std::variant<SpectralResidualParams, OpenCvSpectralResidualParams>;

/// Scratch buffers for either implementation (one per thread).
struct AnySaliencyWorkspace {
  SaliencyWorkspace spectral;
  OpenCvSaliencyWorkspace opencv;
};

/// Unrestricted raw saliency of `bgr` with `settings` (compute_raw_saliency or
/// compute_opencv_raw_saliency), CV_32F of bgr's size.
void compute_raw_saliency(const cv::Mat& bgr, const SaliencySettings& settings,
                          AnySaliencyWorkspace& workspace, cv::Mat& out);

/// The restriction mask (CV_8U 0/255) that implementation makes of the floor mask `valid_mask`.
void compute_restriction_mask(const cv::Mat& valid_mask, const SaliencySettings& settings,
                              AnySaliencyWorkspace& workspace, cv::Mat& restriction);

}  // namespace dirtflow::stages

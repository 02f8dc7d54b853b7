// Spectral residual saliency by OpenCV contrib (cv::saliency::StaticSaliencySpectralResidual),
// wrapped to the same output contract as compute_saliency (spectral_residual.h), so a graph can
// swap in an independent implementation for comparison.
//
// What it does
//   OpenCV's implementation: grey image, resized to resized_width x resized_height (64x64 by
//   default, aspect ratio NOT kept), DFT, log amplitude residual against a 3x3 mean, inverse
//   DFT, magnitude, 5x5 Gaussian (sigma 8) BEFORE squaring, divided by its own maximum, resized
//   back. Then the same floor restriction as compute_saliency (eroded mask, border band).
//   Note: OpenCV divides by the per-image maximum, so the raw output is in [0, 1] and the
//   artificial-dirt normalisation sees max D_a = 1 on every image (see normalise/README.md).
//
// Inputs
//   bgr        CV_8UC3 warped floor image; valid_mask CV_8U same size or empty (= all floor).
// Outputs
//   CV_32F map of the input size in [0, 1], zero outside the restricted floor.
//
// Parameters (OpenCvSpectralResidualParams)
//   resized_width, resized_height  64, 64   OpenCV's working size (px)
//   restrict_to_mask ... border_fraction     as in SpectralResidualParams (same defaults)
//
// Thread safety: reentrant given one OpenCvSaliencyWorkspace per thread (it owns the OpenCV
// algorithm object, whose computeSaliency is not const).
//
// Graph node example:
//   - name: saliency
//     plugin: opencv_saliency
//     params: {resized_width: 64, resized_height: 64}
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "saliency/spectral_residual.h"

namespace dirtflow::stages {

struct OpenCvSpectralResidualParams {
  int resized_width = 64;   ///< OpenCV's working width (px); >= 1
  int resized_height = 64;  ///< OpenCV's working height (px); >= 1

  bool restrict_to_mask = true;             ///< zero the map outside the eroded floor mask
  int mask_dilate_iterations = 2;           ///< 3x3 dilations per 640 px of width (count)
  int mask_erode_iterations = 25;           ///< 3x3 erosions per 640 px of width (count)
  int mask_vertical_erode_iterations = 15;  ///< 3x1 vertical erosions per 640 px width (count)
  bool scale_mask_with_width = true;        ///< scale the iteration counts by width/640
  bool zero_border = true;                  ///< zero a band at the image border
  double border_fraction = 0.05;            ///< band width W*f, H*f (1)

  /// The mask-restriction fields as SpectralResidualParams (for compute_restriction_mask).
  SpectralResidualParams restriction_params() const;
  /// Empty string when valid, else a sentence naming the bad field.
  std::string validate() const;
};

struct OpenCvSaliencyWorkspace {
  OpenCvSaliencyWorkspace();
  ~OpenCvSaliencyWorkspace();
  OpenCvSaliencyWorkspace(OpenCvSaliencyWorkspace&&) noexcept;
  OpenCvSaliencyWorkspace& operator=(OpenCvSaliencyWorkspace&&) noexcept;

  struct Impl;
  cv::Ptr<Impl> impl;                // the OpenCV algorithm object (kept out of this header)
  SaliencyWorkspace mask_workspace;  // morphology buffers
  cv::Mat restriction;               // restriction mask of the last call
};

/// Unrestricted OpenCV map, CV_32F of bgr's size. Throws std::invalid_argument on bad input.
void compute_opencv_raw_saliency(const cv::Mat& bgr, const OpenCvSpectralResidualParams& params,
                                 OpenCvSaliencyWorkspace& workspace, cv::Mat& out);

/// The whole stage: OpenCV map restricted to the floor like compute_saliency.
cv::Mat compute_opencv_saliency(const cv::Mat& bgr, const cv::Mat& valid_mask,
                                const OpenCvSpectralResidualParams& params,
                                OpenCvSaliencyWorkspace& workspace);

}  // namespace dirtflow::stages

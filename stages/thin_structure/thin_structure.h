// Evidence for thin and tiny items at the bird's-eye view's full resolution: hair, fir needles,
// pencil lead, staples, crumbs and grounds, 0.4-3 mm wide. The saliency works at a quarter of
// the view's size (13 mm pixels), where such an item is averaged into the floor; here the
// curvature of the grey image at a scale of a pixel or two finds it, and the floor around it
// says how unusual that curvature is.
//
// What it does, per frame
//   1. grey = the view's luminance (CV_32F, 0-255), smoothed by a Gaussian of `scale_px`;
//   2. curvature = the larger magnitude of the two eigenvalues of its Hessian, times scale_px²
//      (scale-normalised): a line or a dot darker or brighter than the floor beside it, of
//      either polarity; a straight edge between two flat areas gives half of a line's value;
//   3. optionally, the curvature is averaged over a Gaussian of `integrate_px` (off by
//      default: on a noisy plain floor a 1 px hair stood 2.3x above the noise's highest peak
//      without it and 1.5x with 1.5 px; the average mixes the line with its flanks);
//   4. z = (curvature - mean) / standard deviation, both taken over the valid floor in the
//      `window_px` square around the pixel: grain, grout and print raise the floor's own
//      spread, so only what stands out from this floor's texture scores;
//   5. evidence = sigma_scale * max(0, z - offset_sigma) (the curvature's magnitude has a long
//      tail on pure noise, 5 sigma over a 240 px square: the offset keeps that below T_d),
//      0 outside the valid floor and within
//      `edge_margin_px` of its edge (the edge of the view is a step the Hessian sees).
//   The units are those of the local saliency normalisation (sigma_scale per sigma), so the
//   map can be fused with its evidence (stages/fusion) and T_d means the same.
//
// Graph node example:
//   - name: thin
//     plugin: thin_structure_evidence
//     after: [warp]
//     params: {output: thin_evidence, scale_px: 0.7, window_px: 61}
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace dirtflow::stages {

struct ThinStructureParams {
  double scale_px = 0.7;      ///< Gaussian sigma of the Hessian (bird's-eye px, > 0)
  double integrate_px = 0.0;  ///< Gaussian sigma the curvature is averaged over (px, 0 = off)
  int window_px = 61;         ///< side of the square the floor's statistics come from (px, odd)
  double offset_sigma = 2.0;  ///< standard deviations above the floor's mean that give 0
  double sigma_scale = 0.04;  ///< evidence per standard deviation
  int edge_margin_px = 4;     ///< band inside the valid floor's edge left at 0 (px)

  /// Empty when valid, else every problem, naming the parameter.
  std::string validate() const;
};

/// Scratch buffers, reused between frames (one per thread).
struct ThinStructureWorkspace {
  cv::Mat grey, smooth, dxx, dyy, dxy, curvature, core, weight;
  cv::Mat sum, sum_sq, count;
};

/// The evidence map of `bgr` (CV_8UC3 bird's-eye view) over `valid` (CV_8UC1, nonzero =
/// floor), written to `out` (CV_32F of bgr's size, >= 0). Throws std::invalid_argument on
/// invalid parameters or inputs.
void thin_structure_evidence(const cv::Mat& bgr, const cv::Mat& valid,
                             const ThinStructureParams& params, ThinStructureWorkspace& workspace,
                             cv::Mat& out);

}  // namespace dirtflow::stages

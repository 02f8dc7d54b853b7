// Periodic texture suppression: evidence that repeats with the floor's own period is texture.
//
// Why
//   Tiles, laminate prints, carpet tiles and parquet repeat: grout crossings, the corners of
//   each tile, the same printed knot every 40 cm. The saliency of a bird's-eye view flags such
//   spots as strongly as dirt, and no local test tells them apart: a grout crossing looks like a
//   crumb. What tells them apart is the floor: a texture spot has twins one period away in
//   every direction the floor repeats, dirt lies where it fell and has none. The bird's-eye
//   view has no perspective, so the floor's period is the same everywhere in it.
//
// What it does (per frame)
//   1. Periods: the grey bird's-eye view at `scale` of its size, high-passed (minus a Gaussian
//      blur of `highpass_sigma_m`) inside the valid floor, and its normalised autocorrelation
//      by DFT (each lag divided by the floor's overlap at that lag and by the variance: a
//      correlation coefficient). Local maxima with a length in [min_period_m, max_period_m] and
//      a coefficient >= min_correlation are candidates; those within min_relative_correlation
//      of the best are the floor's periods, shortest first, multiples of a kept one left out, at
//      most max_periods (one of each +-v pair). A floor that does not repeat has none, and
//      nothing is suppressed.
//   2. Twins: spots are 8-connected regions of evidence >= min_evidence. For a spot's peak p and
//      each period v, the largest evidence within echo_radius_m of p + v and of p - v that is
//      not part of the spot itself. A twin off the valid floor does not count; with both twins on
//      the floor the pair gives the smaller (the spot must repeat both ways), with one that one.
//      echo = the largest pair over the periods.
//   3. The spot's pixels times 1 - w, w = clamp((echo / peak - keep_ratio) /
//      (drop_ratio - keep_ratio), 0, 1): a spot whose twins are at most keep_ratio of it is kept
//      in full (dirt on a periodic floor: its twins are floor), one whose twins are as strong
//      (drop_ratio) is dropped.
//
// Graph node example (after the local normalisation, which writes saliency_evidence):
//   - name: periodic
//     plugin: periodic_texture_suppression
//     after: [normalise]
//     params: {input: saliency_evidence, output: dirt_saliency, min_correlation: 0.3}
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace dirtflow::stages {

struct PeriodicTextureParams {
  double scale = 0.25;             ///< working size of the period estimate, fraction of the view
  double highpass_sigma_m = 0.02;  ///< m: the blur subtracted before the autocorrelation
  double min_period_m = 0.08;      ///< m: shortest period (shorter lags are the spots themselves)
  double max_period_m = 0.8;       ///< m: longest period
  double min_correlation = 0.3;    ///< autocorrelation coefficient that makes a lag a period
  double min_relative_correlation = 0.8;  ///< share of the best lag's coefficient a period needs
  double min_overlap = 0.25;              ///< share of the floor that must overlap its shifted copy
  int max_periods = 4;                    ///< periods used (one per +-v pair)
  double echo_radius_m = 0.015;  ///< m: a twin is the largest evidence this close to p +- v
  double min_evidence = 0.05;    ///< evidence below this is passed through untouched
  double keep_ratio = 0.5;       ///< echo / evidence up to which the evidence is kept in full
  double drop_ratio = 1.0;       ///< echo / evidence from which the evidence is dropped

  /// Empty string when the parameters are usable, else what is wrong.
  std::string validate() const;
};

/// One period of the floor: a lag of the bird's-eye view (px, x right, y down) and its
/// autocorrelation coefficient.
struct FloorPeriod {
  cv::Point2d lag_px;
  double correlation = 0;
};

/// Per-thread scratch buffers (reused between frames).
struct PeriodicTextureWorkspace {
  cv::Mat grey, small, blurred, blurred_mask, mask_small, signal, mask_f, padded_signal,
      padded_mask, spectrum, mask_spectrum, power, autocorrelation, overlap, previous_mask, spots,
      labels;
};

/// The floor's periods in a bird's-eye colour view (CV_8UC3) with its valid mask (CV_8U),
/// strongest first; empty when the floor does not repeat. Lengths in bird's-eye pixels.
std::vector<FloorPeriod> estimate_floor_periods(const cv::Mat& birdseye_bgr,
                                                const cv::Mat& valid_mask, double pixels_per_metre,
                                                const PeriodicTextureParams& params,
                                                PeriodicTextureWorkspace& workspace);

/// The suppressed evidence (CV_32F, size of `evidence`); `echo`, when not null, receives the
/// echo map (CV_32F, 0 where not computed). Throws std::invalid_argument on mismatched sizes.
cv::Mat suppress_periodic_texture(const cv::Mat& evidence, const cv::Mat& valid_mask,
                                  const std::vector<FloorPeriod>& periods, double pixels_per_metre,
                                  const PeriodicTextureParams& params,
                                  PeriodicTextureWorkspace& workspace, cv::Mat* echo = nullptr);

}  // namespace dirtflow::stages

// Dirt thresholding: normalised saliency -> dirt blobs (docs/algorithm.md section 5).
//
// The binary map D_s > T_d (restricted to an optional valid mask) is split into contours;
// each contour becomes a rotated rectangle (cv::minAreaRect) in bird's-eye pixels with its
// pixel area and a score (peak and mean of D_s over the blob's pixels). to_world() maps a
// blob through the BirdseyeMapping into a WorldDetection for the dirt map and the writers.
//
// Inputs:  normalised saliency D_s, CV_32FC1, values in [0, 1];
//          valid mask (optional), CV_8UC1 same size, nonzero = may hold dirt.
// Outputs: std::vector<DirtBlob> (bird's-eye px), or WorldDetections via to_world().
//
// Parameters (DirtThresholdParams):
//   dirt_threshold  0.15   T_d, [0, 1] (paper's evaluated value; reference configs 0.2)
//   extent_fraction 1      hysteresis (1 = off): a blob is a connected region above
//                          extent_fraction * T_d that holds a pixel above T_d, so that T_d
//                          decides whether there is dirt and the lower threshold how far it
//                          reaches; (0, 1].
//   min_area_px     4      blobs with fewer pixels are dropped (px; reference 0 = none, so
//                          single noise pixels become detections). 4 px = 0.44 cm^2 at 300 px/m.
//   include_holes   false  also return hole contours as blobs (reference: true)
//   pixel_area_rect true   grow the rectangle by 1 px in width and height so it covers the
//                          pixel areas, not just the pixel centres (a single pixel -> 1x1 px
//                          instead of 0x0). Reference: false (plain minAreaRect of the contour).
//   min_contrast_sigma 0   the visible-contrast test (0 = off): a blob is kept only if some of
//                          its pixels differ in colour from the floor around it by at least
//                          this many of that floor's standard deviations (below).
//   spot_reach_px      0   the bounded-spot test (0 = off): a blob is dropped when what makes
//                          it different reaches this far beyond it (below).
//
// The visible-contrast test. The saliency is blind to amplitude: whitening makes a faint
// blotch in the grain as salient as a sheet of paper. With the bird's-eye colour image, each
// blob's pixels are compared, in CIE Lab (8-bit scale, 3x3 box-smoothed against sensor noise),
// with a ring of valid floor `contrast_gap_px` to `contrast_gap_px + contrast_ring_px` outside
// the blob: per channel, (pixel - ring mean) / max(ring std, contrast_min_std), the Euclidean
// norm of the three, and the mean of the `contrast_top_px` largest over the blob is its
// contrast. A blob whose ring has fewer than contrast_ring_px valid pixels is kept (nothing to
// compare with).
//
// The spot's colour (describe_colour): in CIE L*a*b* (L* 0-100; a difference of 1 is about the
// smallest a person sees), the mean difference between the contrast_top_px blob pixels most
// different from the same floor ring and that ring's mean colour, for dirt_map's common-spot
// test: a floor's own specks and blotches are many spots of one colour difference, an item is
// one of few. NaN when the ring has too little valid floor.
//
// The bounded-spot test (spot_reach_px). An item is a bounded thing on the floor: around it
// there is floor. Many of a floor's own salient spots are a piece of something larger: the
// crossing of two grout lines, the corner of a dark inlay, a bend of a crack or of a dark vein.
// The spot's colour is the mean of the contrast_top_px blob pixels most different (BGR) from
// the mean of the floor ring above; a pixel is like the spot when its difference from the ring's
// mean, projected on the spot's, is at least `spot_like_fraction` of the spot's. The blob is
// dropped when the 4-connected like-the-spot region that holds those most different pixels
// reaches spot_reach_px beyond the blob's bounding box on any side (within the view and its
// valid mask; a region cut by the view's edge counts as bounded). A blob whose ring has too
// little floor, or whose spot differs from it by less than spot_min_difference, is kept.
//
// Reentrant: scratch in DirtThresholdWorkspace (one per thread).
//
// YAML example:
//   - name: threshold
//     plugin: dirt_threshold
//     params: {dirt_threshold: 0.15, min_area_px: 4, include_holes: false}
#pragma once

#include "common/birdseye_mapping.h"
#include "common/world_detection.h"

#include <opencv2/core.hpp>

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace dirtflow::stages {

struct DirtThresholdParams {
  double dirt_threshold = 0.15;      ///< T_d: D_s strictly above it is dirt ([0, 1])
  double min_area_px = 4.0;          ///< smallest blob kept (pixels, >= 0; 0 = keep all)
  double extent_fraction = 1.0;      ///< blob extent: above this share of T_d (1 = T_d itself)
  bool include_holes = false;        ///< also return hole contours (reference behaviour: true)
  bool pixel_area_rect = true;       ///< grow rect by 1 px per side pair (reference: false)
  double min_contrast_sigma = 0.0;   ///< visible-contrast test: floor sigmas a blob needs (0 = off)
  int contrast_gap_px = 2;           ///< gap between the blob and its floor ring (px)
  int contrast_ring_px = 12;         ///< width of the floor ring (px)
  int contrast_top_px = 5;           ///< blob pixels whose contrast is averaged (the largest)
  double contrast_min_std = 2.0;     ///< smallest floor std per Lab channel (8-bit units)
  bool describe_colour = false;      ///< each blob's L*a*b* difference to its floor ring
  int spot_reach_px = 0;             ///< bounded-spot test: largest reach of the spot (px; 0 = off)
  double spot_like_fraction = 0.7;   ///< bounded-spot test: share of the spot's difference
  double spot_min_difference = 6.0;  ///< bounded-spot test: smallest spot difference tested (BGR)

  /// Empty when valid, else a description of every problem.
  std::string validate() const;
  /// The reference implementation's behaviour (T_d 0.2 as in its configs, no size filter,
  /// holes included, plain minAreaRect).
  static DirtThresholdParams reference();
};

struct DirtBlob {
  cv::RotatedRect rect;   ///< bird's-eye pixels (pixel centres at integer coordinates)
  double area_px = 0.0;   ///< pixels of the blob (inside its contour, above its extent threshold)
  double peak = 0.0;      ///< max D_s over the blob's pixels
  double mean = 0.0;      ///< mean D_s over the blob's pixels
  double contrast = 0.0;  ///< visible contrast in floor sigmas (0 when the test is off)
  bool hole = false;      ///< true for a hole contour (only with include_holes)
  /// L*a*b* difference of the blob's most different pixels to its floor ring (describe_colour,
  /// above); NaN when not described or the ring has too little valid floor.
  cv::Vec3f colour_difference = cv::Vec3f::all(std::numeric_limits<float>::quiet_NaN());
};

/// Scratch buffers, reused across frames.
struct DirtThresholdWorkspace {
  cv::Mat binary;
  cv::Mat blob_mask;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::Mat lab, lab_float, inner, outer, ring, blob_in_roi;  ///< visible-contrast test
  std::vector<float> blob_contrasts;  ///< visible-contrast test: one blob's pixels, in floor sigmas
  cv::Mat bgr_float;                  ///< describe_colour: the blob's neighbourhood, BGR in [0, 1]
  /// describe_colour: one blob's pixels, squared distance and L*a*b* difference to the floor
  std::vector<std::pair<float, cv::Vec3f>> blob_differences;
  cv::Mat gap_kernel, reach_kernel;  ///< visible-contrast test: the floor ring's discs
  cv::Mat like_spot, spot_labels, spot_stats, spot_centroids;  ///< bounded-spot test
  std::vector<std::pair<float, cv::Point>> spot_core;  ///< bounded-spot test: the blob's core
};

/// Throws std::invalid_argument on an empty or non-CV_32FC1 map, a mask of another size or
/// type, or invalid params. NaN in D_s counts as no dirt. `bgr` is the bird's-eye colour image
/// (CV_8UC3 of the map's size) the visible-contrast test, describe_colour and the bounded-spot
/// test need; it may be empty when all three are off.
std::vector<DirtBlob> find_dirt_blobs(const cv::Mat& normalised, const cv::Mat& valid_mask,
                                      const DirtThresholdParams& params,
                                      DirtThresholdWorkspace& workspace, const cv::Mat& bgr = {});
/// Convenience overload with a temporary workspace (allocates per call).
std::vector<DirtBlob> find_dirt_blobs(const cv::Mat& normalised, const cv::Mat& valid_mask,
                                      const DirtThresholdParams& params);

/// Blob -> world: centre and the four rectangle corners through pixel -> plane -> camera ->
/// world; area_m2 = area_px / rho^2; score = peak, mean_score = mean. For a projective mapping
/// (mapping.projective(): the camera-image view) area_m2 = area_px * (world area of the four
/// corners / rect area in px), or the world area of the centre pixel for a degenerate rect;
/// NaN where part of the blob lies beyond the horizon.
WorldDetection to_world(const DirtBlob& blob, const BirdseyeMapping& mapping);
WorldDetections to_world(const std::vector<DirtBlob>& blobs, const BirdseyeMapping& mapping);

}  // namespace dirtflow::stages

// The 2012 "no warp" view (docs/algorithm.md section 2, last bullet): the camera image itself,
// handed downstream as a BirdseyeView so that saliency, normalisation, line removal,
// thresholding and the dirt map run on it unchanged.
//
// The image is the camera colour image (non-floor pixels black, like the reference's plane
// colour image); the valid mask is the floor mask eroded by `valid_erode_px`. The mapping is the
// same plane frame as the bird's-eye warp's (R, t, m_P, rho, size = the camera image size) plus
// a projective step: mapping.image_to_birdseye = the closed-form homography camera pixel ->
// affine bird's-eye pixel (from K, R, t; K estimated from the cloud when no intrinsics are
// given). So mapping.pixel_to_world(camera pixel) is the floor point seen at that pixel, and
// world_to_pixel() the camera pixel of a floor point. view.homography is the same matrix.
//
// Inputs : OrganizedCloud (points + colour), floor mask (CV_8U 0/255, cloud size), the floor
//          plane (a, b, c, d) in the camera frame, optional intrinsics, the camera pose T_WC.
// Outputs: BirdseyeView: ok/reason, image (CV_8UC3, camera size), valid_mask (CV_8U 0/255),
//          mapping (projective), homography, intrinsics_estimated, floor_pixels.
//
// Parameters (CameraViewParams; reference values in brackets):
//   pixels_per_metre  px/m  rho of the plane frame behind the mapping (only B's scale; the
//                           image is not resampled) [300]
//   max_distance      m     floor pixels within this distance centre the plane frame and are
//                           counted for min_floor_pixels [3.0]
//   min_floor_pixels  -     floor pixels within max_distance needed [100]
//   valid_erode_px    px    erosion of the floor mask for the valid mask (3x3 passes) [1]
//   black_outside_floor -   non-floor pixels black in the image (the reference's plane colour
//                           image) [true]
//
// Downstream caveats: the view is projective, so m^2 per pixel varies over the image (the
// threshold stage's to_world() handles it); the saliency's mask erosion and border, the
// artificial dots and line widths are in camera pixels. Consumers that linearise
// world_to_pixel over the whole view (the mosaic, the dirt map's visible_view rule) are only
// approximately right on such a view; the dirt map's floor_inliers rule is exact.
//
// YAML (graph node):
//   - name: view
//     plugin: camera_view
//     params: {pixels_per_metre: 300, max_distance: 3.0, valid_erode_px: 1}
//
// Thread safety: camera_view() is reentrant; each thread passes its own CameraViewWorkspace.
#pragma once

#include <dirtflow/rgbd.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "warp/birdseye_warp.h"

namespace dirtflow::stages {

struct CameraViewParams {
  double pixels_per_metre = 300.0;  ///< px/m: rho of the plane frame behind the mapping
  double max_distance = 3.0;        ///< m: floor pixels within it centre the frame and count
  int min_floor_pixels = 100;       ///< floor pixels within max_distance needed
  int valid_erode_px = 1;           ///< px: 3x3 erosions of the floor mask for the valid mask
  bool black_outside_floor = true;  ///< non-floor pixels black (reference plane colour image)

  /// Empty if valid, else a sentence naming the first bad field.
  std::string validate() const;
};

/// Per-thread output buffers (reused when no earlier result still holds them).
struct CameraViewWorkspace {
  cv::Mat image;
  cv::Mat valid_mask;
};

/// The camera image as a (projective) BirdseyeView. Never throws on bad input: ok = false with
/// a reason.
BirdseyeView camera_view(const OrganizedCloud& cloud, const cv::Mat& floor_mask,
                         const Eigen::Vector4d& plane,
                         const std::optional<CameraIntrinsics>& intrinsics,
                         const Pose& world_from_camera, const CameraViewParams& params,
                         CameraViewWorkspace& workspace);

}  // namespace dirtflow::stages

// Perspective normalisation: the bird's-eye warp (docs/algorithm.md section 2).
//
// Re-renders the floor as seen by a virtual camera looking straight down along the floor
// normal, at a fixed `pixels_per_metre`, so that dirt has the same size everywhere and parallel
// floor lines stay parallel. The plane frame P has x_P = camera x projected onto the floor,
// z_P = the floor normal (away from the camera), y_P = z_P x x_P (a right-handed, not mirrored
// view: far floor at the top, as in the camera image). The view is centred over the middle of
// the plane-coordinate bounding box of the floor pixels within `max_distance` of the camera.
//
// The homography H (camera pixel -> bird's-eye pixel) is either
//   closed_form:   exact, from K, R, t: the floor is a plane, H = A * (K [r1 r2 t])^-1 with
//                  A = [rho 0 W/2 - rho m_x; 0 rho H/2 - rho m_y; 0 0 1];
//   fitted:        the reference: ~`fit_samples` evenly spaced floor pixels, their 3-D points
//                  projected to the plane, plain least squares (cv::findHomography(..., 0));
//   fitted_robust: the same samples with cv::RANSAC (robust against depth outliers).
// Without intrinsics (ROS bags carry none) closed_form estimates K from the organised cloud
// (least squares u = fx x/z + cx, v = fy y/z + cy over valid points).
//
// Inputs : OrganizedCloud (points + colour), floor mask (CV_8U 0/255, cloud size), the floor
//          plane (a, b, c, d) in the camera frame (unit normal, c >= 0), optional intrinsics,
//          the camera pose T_WC.
// Outputs: BirdseyeView: ok/reason, image (CV_8UC3), valid_mask (CV_8U 0/255, pixels fully
//          inside the warped floor), mapping (BirdseyeMapping: R, t, m_P, rho, size, T_WC),
//          homography (camera pixel -> bird's-eye pixel).
//
// Parameters (BirdseyeWarpParams; reference values in brackets):
//   pixels_per_metre   px/m  bird's-eye resolution rho [300]
//   max_distance       m     floor pixels used for centring / fitting, distance from camera [3.0]
//   output_size        px    bird's-eye size; 0x0 = input size [reference: input size]
//   method             -     closed_form | fitted | fitted_robust [reference: fitted]
//   min_floor_pixels   -     floor pixels within max_distance needed [100]
//   fit_samples        -     correspondences for the fitted methods [100]
//   ransac_reprojection_px px inlier threshold of fitted_robust [3]
//   black_outside_floor -    warp the colour with non-floor pixels black (the reference warps
//                            its plane colour image) [true]
//
// YAML (graph node):
//   - name: warp
//     plugin: birdseye_warp
//     params: {pixels_per_metre: 300, max_distance: 3.0, output_size: [0, 0],
//              method: closed_form}
//
// Thread safety: warp_to_birdseye() is reentrant; each thread passes its own BirdseyeWorkspace.
// Output images reuse the workspace's buffers only when no earlier result still holds them.
#pragma once

#include <dirtflow/rgbd.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/birdseye_mapping.h"

namespace dirtflow::stages {

enum class HomographyMethod {
  closed_form,    ///< exact, from intrinsics and the plane
  fitted,         ///< reference: least squares over evenly spaced floor samples
  fitted_robust,  ///< RANSAC over the same samples
};

std::optional<HomographyMethod> parse_homography_method(std::string_view text);
std::string to_string(HomographyMethod value);

struct BirdseyeWarpParams {
  double pixels_per_metre = 300.0;  ///< px/m: bird's-eye resolution rho
  double max_distance = 3.0;        ///< m: floor pixels farther from the camera are not used
  cv::Size output_size{0, 0};       ///< px: bird's-eye image size; 0x0 = input size (reference)
  HomographyMethod method = HomographyMethod::closed_form;  ///< how H is computed
  int min_floor_pixels = 100;           ///< floor pixels within max_distance needed
  int fit_samples = 100;                ///< correspondences for the fitted methods
  double ransac_reprojection_px = 3.0;  ///< px: inlier threshold of fitted_robust
  bool black_outside_floor = true;      ///< warp colour with non-floor pixels black (reference)

  /// Empty if valid, else a sentence naming the first bad field.
  std::string validate() const;

  /// The reference implementation's behaviour: least-squares fit over ~100 floor samples.
  static BirdseyeWarpParams reference() {
    BirdseyeWarpParams p;
    p.method = HomographyMethod::fitted;
    return p;
  }
};

struct BirdseyeView {
  bool ok = false;
  std::string reason;       ///< why no view was made (empty when ok)
  cv::Mat image;            ///< CV_8UC3 bird's-eye colour
  cv::Mat valid_mask;       ///< CV_8U 0/255: pixels fully inside the warped floor
  BirdseyeMapping mapping;  ///< bird's-eye pixel <-> plane <-> camera <-> world
  cv::Matx33d homography = cv::Matx33d::eye();  ///< camera pixel -> bird's-eye pixel
  bool intrinsics_estimated = false;            ///< K came from the cloud (no intrinsics given)
  int floor_pixels = 0;                         ///< floor pixels within max_distance
};

/// Per-thread scratch and output buffers.
struct BirdseyeWorkspace {
  cv::Mat masked_colour;
  cv::Mat warped_mask;
  cv::Mat image;
  cv::Mat valid_mask;
  std::vector<int> near_pixels;  // linear index of floor pixels within max_distance
  std::vector<cv::Point2f> camera_samples;
  std::vector<cv::Point2f> birdseye_samples;
};

/// Warps the floor to the bird's-eye view. Never throws on bad input: ok = false with a reason.
BirdseyeView warp_to_birdseye(const OrganizedCloud& cloud, const cv::Mat& floor_mask,
                              const Eigen::Vector4d& plane,
                              const std::optional<CameraIntrinsics>& intrinsics,
                              const Pose& world_from_camera, const BirdseyeWarpParams& params,
                              BirdseyeWorkspace& workspace);

/// The plane frame of the spec for a floor plane in the camera frame: R = [x_P y_P z_P] with
/// x_P = camera x projected onto the plane, z_P = normal; t = the foot of the perpendicular
/// from the camera centre. nullopt for a degenerate plane (zero or non-finite normal, normal
/// along camera x, camera on the plane).
struct PlaneFrame {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d origin;
};
std::optional<PlaneFrame> plane_frame(const Eigen::Vector4d& plane);

/// Closed-form homography camera pixel -> bird's-eye pixel for a mapping and intrinsics K.
cv::Matx33d closed_form_homography(const BirdseyeMapping& mapping,
                                   const cv::Matx33d& camera_matrix);

/// Least-squares intrinsics from an organised cloud (u = fx x/z + cx, v = fy y/z + cy over the
/// valid points, every `stride`-th pixel). nullopt if too few valid points or a degenerate fit.
std::optional<CameraIntrinsics> estimate_intrinsics(const cv::Mat& points, int stride = 4);

/// Grey (CV_8U) version of the bird's-eye image, for line detection downstream.
cv::Mat floor_grey(const BirdseyeView& view);

}  // namespace dirtflow::stages

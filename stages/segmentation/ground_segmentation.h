// Ground plane segmentation (docs/algorithm.md section 1).
//
// Finds the floor in an organised RGB-D cloud: a RANSAC plane fit (PCL SACSegmentation,
// plane model) on the valid points, accepted only if it is large enough, horizontal in the
// world and near world height 0; otherwise its inliers are removed and the search repeated.
// The floor mask is every valid pixel within `inlier_distance` of the accepted plane,
// computed on the full organised cloud. Optionally, small depth holes (NaN pixels) inside the
// floor are added to the mask (a morphological close restricted to pixels without a reading).
//
// A second entry point, fixed_floor_plane(), takes the plane from the camera pose instead
// (world z = floor_height) and only computes the mask: faster, never fails on texture-less
// floors, but loses ramps.
//
// Inputs : OrganizedCloud (points CV_32FC3 camera frame, NaN = no reading; colour CV_8UC3
//          BGR of the same size), the camera pose T_WC.
// Outputs: FloorSegmentation: found/reason, plane (a, b, c, d) in the camera frame with unit
//          normal oriented c >= 0, floor_mask (CV_8U 0/255), plane_colour (colour, non-floor
//          black), inlier count, number of RANSAC attempts.
//
// Parameters (GroundSegmentationParams; reference values in brackets):
//   inlier_distance        m    RANSAC inlier band and floor mask band [0.05]
//   ransac_iterations      -    RANSAC iterations per attempt [100]
//   refine_coefficients    -    least-squares refit of the plane on its full-cloud inliers [true]
//   refine_distance        m    two more refits on the points this close to the plane, so
//                               that wall and box feet in the 5 cm band do not tilt it;
//                               0 = off [reference: off; default 0.02]
//   min_plane_points       -    minimum full-cloud inliers of an accepted plane [100]
//   max_normal_angle_deg   deg  max angle between the plane normal and world vertical
//                               [60: reference test z_W(normal) < -0.5; the paper says 30]
//   max_floor_height       m    max |z_W| of the inliers' centroid [0.3; paper 0.5]
//   floor_search_iterations -   RANSAC attempts before giving up [3]
//   fit_subsample          -    full | stride | voxel: which points RANSAC sees [reference: full;
//                               later reference versions: voxel 1 cm; default: stride]
//   fit_sample_points      -    target sample size for `stride` [5000]
//   refit_sample_points    -    the least-squares refits see about this many valid points (every
//                               k-th); 0 = all of them [reference: 0; default 20000]
//   voxel_leaf_size        m    leaf for `voxel` [0.01]
//   close_holes_px         px   radius of the hole-closing close; 0 = off (reference) [default 4]
//
// YAML (graph node):
//   - name: segmentation
//     plugin: ground_segmentation
//     params: {inlier_distance: 0.05, ransac_iterations: 100, max_normal_angle_deg: 60,
//              max_floor_height: 0.3, fit_subsample: stride, close_holes_px: 4}
//
//   - name: segmentation
//     plugin: fixed_floor_plane
//     params: {floor_height: 0.0, inlier_distance: 0.05}
//
// Thread safety: segment_ground() and fixed_floor_plane() are reentrant; each thread passes
// its own GroundSegmentationWorkspace.
#pragma once

#include <dirtflow/rgbd.h>

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace dirtflow::stages {

/// Which points the RANSAC fit sees (inliers are always recomputed on the full cloud).
enum class FitSubsample {
  full,    ///< every valid point (the original reference behaviour)
  stride,  ///< every k-th valid point, k chosen to give about `fit_sample_points`
  voxel,   ///< pcl::VoxelGrid centroids at `voxel_leaf_size` (later reference versions)
};

std::optional<FitSubsample> parse_fit_subsample(std::string_view text);
std::string to_string(FitSubsample value);

struct GroundSegmentationParams {
  double inlier_distance = 0.05;       ///< m: RANSAC threshold and floor-mask band
  int ransac_iterations = 100;         ///< RANSAC iterations per attempt
  bool refine_coefficients = true;     ///< least-squares refit on the full-cloud inliers
  double refine_distance = 0.02;       ///< m: band of two extra refits; 0 = off (reference)
  int min_plane_points = 100;          ///< minimum full-cloud inliers of an accepted plane
  double max_normal_angle_deg = 60.0;  ///< deg from world vertical (reference 60, paper 30)
  double max_floor_height = 0.3;       ///< m: max |z_W| of the inliers' centroid
  int floor_search_iterations = 3;     ///< plane attempts before giving up
  FitSubsample fit_subsample = FitSubsample::stride;  ///< points RANSAC fits on
  int fit_sample_points = 5000;                       ///< target RANSAC sample size for `stride`
  int refit_sample_points = 20000;  ///< target size of the refits' sample; 0 = every inlier
  double voxel_leaf_size = 0.01;    ///< m: voxel edge for `voxel`
  int close_holes_px = 4;           ///< px: close radius for depth holes in the floor; 0 = off

  /// Empty if valid, else a sentence naming the first bad field.
  std::string validate() const;

  /// The reference implementation's behaviour: RANSAC on every valid point, one refinement on
  /// the 5 cm inliers, depth holes left out of the floor.
  static GroundSegmentationParams reference() {
    GroundSegmentationParams p;
    p.fit_subsample = FitSubsample::full;
    p.refit_sample_points = 0;
    p.refine_distance = 0.0;
    p.close_holes_px = 0;
    return p;
  }
};

struct FixedPlaneParams {
  double floor_height = 0.0;      ///< m: world z of the floor
  double inlier_distance = 0.05;  ///< m: floor-mask band around the plane
  int close_holes_px = 4;         ///< px: close radius for depth holes in the floor; 0 = off

  std::string validate() const;
};

struct FloorSegmentation {
  bool found = false;
  std::string reason;  ///< why no floor was found (empty when found)
  /// a, b, c, d in the camera frame: a x + b y + c z + d = 0, unit normal, c >= 0
  /// (the normal points away from the camera, into the floor).
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();
  cv::Mat floor_mask;    ///< CV_8U 0/255, cloud size
  cv::Mat plane_colour;  ///< CV_8UC3, colour with non-floor pixels black
  int inliers = 0;       ///< valid pixels within inlier_distance of the plane
  int filled_holes = 0;  ///< pixels without depth added to the mask by close_holes_px
  int attempts = 0;      ///< RANSAC fits tried
};

/// Per-thread scratch buffers (the valid-point cloud, sample indices, output buffers).
/// Opaque so that PCL headers stay out of this header.
struct GroundSegmentationWorkspace {
  GroundSegmentationWorkspace();
  ~GroundSegmentationWorkspace();
  GroundSegmentationWorkspace(GroundSegmentationWorkspace&&) noexcept;
  GroundSegmentationWorkspace& operator=(GroundSegmentationWorkspace&&) noexcept;

  struct Impl;
  std::unique_ptr<Impl> impl;
};

/// RANSAC floor search. Never throws on bad input: found = false with a reason.
FloorSegmentation segment_ground(const OrganizedCloud& cloud, const Pose& world_from_camera,
                                 const GroundSegmentationParams& params,
                                 GroundSegmentationWorkspace& workspace);

/// The floor as the known world plane z = floor_height, expressed in the camera frame.
FloorSegmentation fixed_floor_plane(const OrganizedCloud& cloud, const Pose& world_from_camera,
                                    const FixedPlaneParams& params);

/// Plane (a, b, c, d) in the camera frame of the world plane z = floor_height, normal pointing
/// away from the camera (down in the world). nullopt if the pose is invalid or the camera is on
/// or below the floor.
std::optional<Eigen::Vector4d> world_floor_in_camera(const Pose& world_from_camera,
                                                     double floor_height);

}  // namespace dirtflow::stages

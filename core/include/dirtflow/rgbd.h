// Plain data types of an RGB-D frame, shared by the engine (which carries them in
// every Frame) and by the stages (which compute on them). No engine logic here:
// stages may include this header without depending on the engine.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <optional>

namespace dirtflow {

/// Pinhole intrinsics of the depth/colour camera (pixels). Pixel centres are at
/// integer coordinates (OpenCV convention): u = fx * x / z + cx.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;

  /// 3x3 camera matrix K.
  cv::Matx33d matrix() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }
  bool valid() const {
    return width > 0 && height > 0 && std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0 &&
           std::isfinite(cx) && std::isfinite(cy);
  }
};

/// An organised point cloud stored as two aligned images, so that stages use
/// OpenCV on it directly and the engine needs no PCL:
///   points: CV_32FC3, (x, y, z) in metres in the camera optical frame
///           (x right, y down, z forward); NaN in all three where there is no reading;
///   colour: CV_8UC3, BGR, registered to `points` (same size).
struct OrganizedCloud {
  cv::Mat points;
  cv::Mat colour;

  int width() const { return points.cols; }
  int height() const { return points.rows; }
  bool empty() const { return points.empty(); }
};

/// A rigid transform; `world_from_camera` maps camera-frame points to the world
/// frame (z up, floor near z = 0), i.e. the camera pose T_WC.
using Pose = Eigen::Isometry3d;

/// True if every entry of the pose is finite and its rotation is orthonormal.
inline bool is_valid_pose(const Pose& pose, double tolerance = 1e-3) {
  if (!pose.matrix().allFinite()) return false;
  const Eigen::Matrix3d r = pose.linear();
  return (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < tolerance &&
         r.determinant() > 0;
}

}  // namespace dirtflow

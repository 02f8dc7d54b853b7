#include "segmentation/ground_segmentation.h"

#include "common/buffer_reuse.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace dirtflow::stages {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Below this |c| the plane contains the optical axis direction: "away from the camera" is then
// no longer decided by the sign of c, and nothing downstream can look at it.
constexpr double kMinAbsC = 1e-3;

std::string fmt(double value, int precision = 3) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(precision);
  out << value;
  return out.str();
}

// Empty string if the cloud and pose can be processed.
std::string check_input(const OrganizedCloud& cloud, const Pose& world_from_camera) {
  if (cloud.points.empty()) return "empty point cloud";
  if (cloud.points.type() != CV_32FC3)
    return "point cloud must be CV_32FC3 (x, y, z float metres), got type " +
           std::to_string(cloud.points.type());
  if (cloud.colour.empty()) return "empty colour image";
  if (cloud.colour.type() != CV_8UC3)
    return "colour image must be CV_8UC3 (BGR), got type " + std::to_string(cloud.colour.type());
  if (cloud.colour.size() != cloud.points.size())
    return "colour image size " + std::to_string(cloud.colour.cols) + "x" +
           std::to_string(cloud.colour.rows) + " differs from point cloud size " +
           std::to_string(cloud.points.cols) + "x" + std::to_string(cloud.points.rows);
  if (!is_valid_pose(world_from_camera))
    return "camera pose is not a finite rigid transform (NaN or non-orthonormal rotation)";
  return {};
}

struct MaskBuffers {
  cv::Mat invalid;
  cv::Mat closed;
};

// Writes the floor mask (valid pixels within `band` of `plane`) and the plane colour image;
// returns the inlier count and sets `filled` to the hole pixels added by the close.
int make_floor_mask(const OrganizedCloud& cloud, const Eigen::Vector4d& plane, double band,
                    int close_holes_px, cv::Mat& mask, cv::Mat& plane_colour, MaskBuffers& buffers,
                    int& filled) {
  const cv::Size size = cloud.points.size();
  reuse_or_create(mask, size, CV_8U);
  const float a = static_cast<float>(plane[0]), b = static_cast<float>(plane[1]),
              c = static_cast<float>(plane[2]), d = static_cast<float>(plane[3]);
  const float fband = static_cast<float>(band);
  const bool want_holes = close_holes_px > 0;
  if (want_holes) buffers.invalid.create(size, CV_8U);
  int inliers = 0;
  for (int r = 0; r < size.height; ++r) {
    const cv::Vec3f* p = cloud.points.ptr<cv::Vec3f>(r);
    uchar* m = mask.ptr<uchar>(r);
    uchar* inv = want_holes ? buffers.invalid.ptr<uchar>(r) : nullptr;
    for (int col = 0; col < size.width; ++col) {
      const float dist = a * p[col][0] + b * p[col][1] + c * p[col][2] + d;
      // NaN compares false: pixels without a reading are never inliers.
      const bool in = std::fabs(dist) <= fband;
      m[col] = in ? 255 : 0;
      inliers += in;
      if (inv) inv[col] = std::isfinite(p[col][2]) ? 0 : 255;
    }
  }
  filled = 0;
  if (want_holes) {
    const cv::Mat kernel = cv::getStructuringElement(
        cv::MORPH_ELLIPSE, cv::Size(2 * close_holes_px + 1, 2 * close_holes_px + 1));
    cv::morphologyEx(mask, buffers.closed, cv::MORPH_CLOSE, kernel);
    // Only pixels without a reading may join: a pixel with depth that is off the plane is an
    // obstacle, however small.
    cv::bitwise_and(buffers.closed, buffers.invalid, buffers.closed);
    filled = cv::countNonZero(buffers.closed);
    cv::bitwise_or(mask, buffers.closed, mask);
  }
  reuse_or_create(plane_colour, size, CV_8UC3);
  plane_colour.setTo(cv::Scalar::all(0));
  cloud.colour.copyTo(plane_colour, mask);
  return inliers;
}

}  // namespace

std::optional<FitSubsample> parse_fit_subsample(std::string_view text) {
  if (text == "full") return FitSubsample::full;
  if (text == "stride") return FitSubsample::stride;
  if (text == "voxel") return FitSubsample::voxel;
  return std::nullopt;
}

std::string to_string(FitSubsample value) {
  switch (value) {
    case FitSubsample::full:
      return "full";
    case FitSubsample::stride:
      return "stride";
    case FitSubsample::voxel:
      return "voxel";
  }
  return "unknown";
}

std::string GroundSegmentationParams::validate() const {
  if (!(inlier_distance > 0.0 && std::isfinite(inlier_distance)))
    return "inlier_distance must be > 0 m, got " + fmt(inlier_distance);
  if (ransac_iterations < 1)
    return "ransac_iterations must be >= 1, got " + std::to_string(ransac_iterations);
  if (min_plane_points < 3)
    return "min_plane_points must be >= 3, got " + std::to_string(min_plane_points);
  if (!(max_normal_angle_deg >= 0.0 && max_normal_angle_deg <= 90.0))
    return "max_normal_angle_deg must be in [0, 90] deg, got " + fmt(max_normal_angle_deg);
  if (!(max_floor_height > 0.0 && std::isfinite(max_floor_height)))
    return "max_floor_height must be > 0 m, got " + fmt(max_floor_height);
  if (floor_search_iterations < 1)
    return "floor_search_iterations must be >= 1, got " + std::to_string(floor_search_iterations);
  if (fit_sample_points < 3)
    return "fit_sample_points must be >= 3, got " + std::to_string(fit_sample_points);
  if (refit_sample_points != 0 && refit_sample_points < 100)
    return "refit_sample_points must be 0 (every inlier) or >= 100, got " +
           std::to_string(refit_sample_points);
  if (!(voxel_leaf_size > 0.0 && std::isfinite(voxel_leaf_size)))
    return "voxel_leaf_size must be > 0 m, got " + fmt(voxel_leaf_size);
  if (close_holes_px < 0 || close_holes_px > 50)
    return "close_holes_px must be in [0, 50] px, got " + std::to_string(close_holes_px);
  if (!(refine_distance >= 0.0 && refine_distance <= inlier_distance))
    return "refine_distance must be in [0, inlier_distance] m, got " + fmt(refine_distance);
  return {};
}

std::string FixedPlaneParams::validate() const {
  if (!std::isfinite(floor_height)) return "floor_height must be finite";
  if (!(inlier_distance > 0.0 && std::isfinite(inlier_distance)))
    return "inlier_distance must be > 0 m, got " + fmt(inlier_distance);
  if (close_holes_px < 0 || close_holes_px > 50)
    return "close_holes_px must be in [0, 50] px, got " + std::to_string(close_holes_px);
  return {};
}

struct GroundSegmentationWorkspace::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr valid{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxels{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::IndicesPtr remaining{new pcl::Indices};
  pcl::Indices next_remaining;
  pcl::Indices full_inliers;
  pcl::PointIndices ransac_inliers;
  pcl::ModelCoefficients coefficients;
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  pcl::VoxelGrid<pcl::PointXYZ> voxel_grid;
  MaskBuffers mask_buffers;
  cv::Mat mask;
  cv::Mat plane_colour;
};

GroundSegmentationWorkspace::GroundSegmentationWorkspace() : impl(std::make_unique<Impl>()) {}
GroundSegmentationWorkspace::~GroundSegmentationWorkspace() = default;
GroundSegmentationWorkspace::GroundSegmentationWorkspace(GroundSegmentationWorkspace&&) noexcept =
    default;
GroundSegmentationWorkspace& GroundSegmentationWorkspace::operator=(
    GroundSegmentationWorkspace&&) noexcept = default;

namespace {

// Inliers of `plane` among every `stride`-th point of `cloud` (indices into `cloud`); returns
// their count.
int collect_inliers(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector4d& plane,
                    double band, int stride, pcl::Indices& out) {
  out.clear();
  const float a = static_cast<float>(plane[0]), b = static_cast<float>(plane[1]),
              c = static_cast<float>(plane[2]), d = static_cast<float>(plane[3]);
  const float fband = static_cast<float>(band);
  const int n = static_cast<int>(cloud.size());
  for (int i = 0; i < n; i += stride) {
    const pcl::PointXYZ& p = cloud[i];
    if (std::fabs(a * p.x + b * p.y + c * p.z + d) <= fband) out.push_back(i);
  }
  return static_cast<int>(out.size());
}

Eigen::Vector4d oriented(Eigen::Vector4d plane) {
  const double norm = plane.head<3>().norm();
  plane /= norm;
  if (plane[2] < 0.0) plane = -plane;
  return plane;
}

}  // namespace

FloorSegmentation segment_ground(const OrganizedCloud& cloud, const Pose& world_from_camera,
                                 const GroundSegmentationParams& params,
                                 GroundSegmentationWorkspace& workspace) {
  FloorSegmentation result;
  if (std::string error = params.validate(); !error.empty()) {
    result.reason = "invalid parameters: " + error;
    return result;
  }
  if (std::string error = check_input(cloud, world_from_camera); !error.empty()) {
    result.reason = error;
    return result;
  }
  if (!workspace.impl) workspace.impl = std::make_unique<GroundSegmentationWorkspace::Impl>();
  GroundSegmentationWorkspace::Impl& ws = *workspace.impl;

  // 1. Valid (finite) points only: PCL's plane model must never see NaN.
  pcl::PointCloud<pcl::PointXYZ>& valid = *ws.valid;
  valid.clear();
  valid.reserve(static_cast<std::size_t>(cloud.points.total()));
  for (int r = 0; r < cloud.points.rows; ++r) {
    const cv::Vec3f* p = cloud.points.ptr<cv::Vec3f>(r);
    for (int c = 0; c < cloud.points.cols; ++c) {
      if (std::isfinite(p[c][0]) && std::isfinite(p[c][1]) && std::isfinite(p[c][2]))
        valid.push_back(pcl::PointXYZ(p[c][0], p[c][1], p[c][2]));
    }
  }
  const int n_valid = static_cast<int>(valid.size());
  if (n_valid < params.min_plane_points) {
    result.reason = n_valid == 0 ? "point cloud has no valid (finite) points"
                                 : "point cloud has only " + std::to_string(n_valid) +
                                       " valid points, fewer than min_plane_points = " +
                                       std::to_string(params.min_plane_points);
    return result;
  }

  // 2. The points RANSAC fits on.
  pcl::PointCloud<pcl::PointXYZ>::Ptr fit_cloud = ws.valid;
  pcl::Indices& remaining = *ws.remaining;
  remaining.clear();
  if (params.fit_subsample == FitSubsample::voxel) {
    ws.voxel_grid.setInputCloud(ws.valid);
    ws.voxel_grid.setLeafSize(static_cast<float>(params.voxel_leaf_size),
                              static_cast<float>(params.voxel_leaf_size),
                              static_cast<float>(params.voxel_leaf_size));
    ws.voxel_grid.filter(*ws.voxels);
    fit_cloud = ws.voxels;
    for (int i = 0; i < static_cast<int>(ws.voxels->size()); ++i) remaining.push_back(i);
  } else {
    const int stride = params.fit_subsample == FitSubsample::stride
                           ? std::max(1, n_valid / params.fit_sample_points)
                           : 1;
    for (int i = 0; i < n_valid; i += stride) remaining.push_back(i);
  }
  const double sample_ratio = static_cast<double>(remaining.size()) / n_valid;
  // The least-squares refits see every refit_stride-th valid point: a plane from tens of
  // thousands of points is as good as one from all of them, at a fraction of the passes.
  const int refit_stride =
      params.refit_sample_points > 0 ? std::max(1, n_valid / params.refit_sample_points) : 1;
  // Fewer sample points than this cannot hold min_plane_points full-cloud inliers.
  const std::size_t min_sample =
      std::max<std::size_t>(3, static_cast<std::size_t>(params.min_plane_points * sample_ratio));

  pcl::SACSegmentation<pcl::PointXYZ>& sac = ws.sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(params.inlier_distance);
  sac.setMaxIterations(params.ransac_iterations);
  sac.setOptimizeCoefficients(params.refine_coefficients);
  sac.setInputCloud(fit_cloud);

  const double min_down = std::cos(params.max_normal_angle_deg * kPi / 180.0);
  const Eigen::Matrix3d r_wc = world_from_camera.linear();
  std::string rejections;
  for (int attempt = 0; attempt < params.floor_search_iterations; ++attempt) {
    if (remaining.size() < min_sample) {
      rejections += (rejections.empty() ? "" : "; ") + std::string("too few points left (") +
                    std::to_string(remaining.size()) + " of the fit sample)";
      break;
    }
    ++result.attempts;
    sac.setIndices(ws.remaining);
    sac.segment(ws.ransac_inliers, ws.coefficients);
    const std::string label = "attempt " + std::to_string(attempt + 1) + ": ";
    if (ws.ransac_inliers.indices.size() < 3 || ws.coefficients.values.size() != 4) {
      rejections += (rejections.empty() ? "" : "; ") + label + "RANSAC found no plane";
      break;
    }
    Eigen::Vector4d plane(ws.coefficients.values[0], ws.coefficients.values[1],
                          ws.coefficients.values[2], ws.coefficients.values[3]);
    if (!plane.allFinite() || plane.head<3>().norm() < 1e-9) {
      rejections += (rejections.empty() ? "" : "; ") + label + "degenerate plane coefficients";
      break;
    }
    plane = oriented(plane);
    const Eigen::Vector4d ransac_plane = plane;

    // Inliers on the full cloud (or on the refit sample); refit on them (the RANSAC sample's
    // refinement saw only that sample), then optionally in a tighter band: the 5 cm band
    // includes the foot of every wall and box, which tilts a least-squares plane by up to a
    // degree.
    if (params.refine_coefficients) {
      collect_inliers(valid, plane, params.inlier_distance, refit_stride, ws.full_inliers);
      const bool wide_refit = params.fit_subsample != FitSubsample::full;
      const int passes = (wide_refit ? 1 : 0) + (params.refine_distance > 0.0 ? 2 : 0);
      for (int pass = 0; pass < passes; ++pass) {
        const bool tight = params.refine_distance > 0.0 && (pass > 0 || !wide_refit);
        if (tight)
          collect_inliers(valid, plane, params.refine_distance, refit_stride, ws.full_inliers);
        if (ws.full_inliers.size() < 3) break;
        Eigen::Matrix3d covariance;
        Eigen::Vector4d centroid;
        pcl::computeMeanAndCovarianceMatrix(valid, ws.full_inliers, covariance, centroid);
        double eigen_value = 0.0;
        Eigen::Vector3d normal;
        pcl::eigen33(covariance, eigen_value, normal);
        if (!normal.allFinite() || normal.norm() < 0.5) break;
        plane = oriented(
            Eigen::Vector4d(normal.x(), normal.y(), normal.z(), -normal.dot(centroid.head<3>())));
      }
    }
    // The acceptance tests count the full cloud's inliers.
    const int count = collect_inliers(valid, plane, params.inlier_distance, 1, ws.full_inliers);

    std::string why;
    Eigen::Vector3d centroid_w = Eigen::Vector3d::Zero();
    const Eigen::Vector3d normal_w = r_wc * plane.head<3>();
    if (count < params.min_plane_points) {
      why = std::to_string(count) +
            " inliers, fewer than min_plane_points = " + std::to_string(params.min_plane_points);
    } else if (std::fabs(plane[2]) < kMinAbsC) {
      why = "plane is parallel to the optical axis";
    } else if (!(-normal_w.z() >= min_down)) {
      why = "normal " + fmt(std::acos(std::clamp(-normal_w.z(), -1.0, 1.0)) * 180.0 / kPi, 1) +
            " deg from world down, more than max_normal_angle_deg = " +
            fmt(params.max_normal_angle_deg, 1);
    } else {
      Eigen::Vector4d centroid;
      pcl::compute3DCentroid(valid, ws.full_inliers, centroid);
      centroid_w = world_from_camera * centroid.head<3>();
      if (!(std::fabs(centroid_w.z()) < params.max_floor_height))
        why = "plane centroid at world height " + fmt(centroid_w.z()) +
              " m, beyond max_floor_height = " + fmt(params.max_floor_height) + " m";
    }
    if (why.empty()) {
      result.found = true;
      result.plane = plane;
      result.inliers =
          make_floor_mask(cloud, plane, params.inlier_distance, params.close_holes_px, ws.mask,
                          ws.plane_colour, ws.mask_buffers, result.filled_holes);
      result.floor_mask = ws.mask;
      result.plane_colour = ws.plane_colour;
      return result;
    }
    rejections += (rejections.empty() ? "" : "; ") + label + "plane rejected: " + why;

    // Drop the rejected plane's points from the sample and search again.
    ws.next_remaining.clear();
    const float a = static_cast<float>(ransac_plane[0]), b = static_cast<float>(ransac_plane[1]),
                c = static_cast<float>(ransac_plane[2]), d = static_cast<float>(ransac_plane[3]);
    const float band = static_cast<float>(params.inlier_distance);
    for (const auto i : remaining) {
      const pcl::PointXYZ& p = (*fit_cloud)[i];
      if (!(std::fabs(a * p.x + b * p.y + c * p.z + d) <= band)) ws.next_remaining.push_back(i);
    }
    remaining.swap(ws.next_remaining);
  }
  result.reason = "no floor plane found: " + rejections;
  return result;
}

std::optional<Eigen::Vector4d> world_floor_in_camera(const Pose& world_from_camera,
                                                     double floor_height) {
  if (!is_valid_pose(world_from_camera) || !std::isfinite(floor_height)) return std::nullopt;
  const double height = world_from_camera.translation().z() - floor_height;
  if (!(height > 0.0)) return std::nullopt;
  // World down in the camera frame; plane n . p + d = 0 with the camera at distance `height`.
  const Eigen::Vector3d n = world_from_camera.linear().transpose() * Eigen::Vector3d(0, 0, -1);
  return Eigen::Vector4d(n.x(), n.y(), n.z(), -height);
}

FloorSegmentation fixed_floor_plane(const OrganizedCloud& cloud, const Pose& world_from_camera,
                                    const FixedPlaneParams& params) {
  FloorSegmentation result;
  if (std::string error = params.validate(); !error.empty()) {
    result.reason = "invalid parameters: " + error;
    return result;
  }
  if (std::string error = check_input(cloud, world_from_camera); !error.empty()) {
    result.reason = error;
    return result;
  }
  const auto plane = world_floor_in_camera(world_from_camera, params.floor_height);
  if (!plane) {
    result.reason = "camera (world z = " + fmt(world_from_camera.translation().z()) +
                    " m) is not above the floor (z = " + fmt(params.floor_height) + " m)";
    return result;
  }
  if ((*plane)[2] < kMinAbsC) {
    result.reason = (*plane)[2] < -kMinAbsC
                        ? "camera looks away from the floor (optical axis points up)"
                        : "floor plane is parallel to the optical axis";
    return result;
  }
  result.plane = *plane;
  MaskBuffers buffers;
  result.inliers =
      make_floor_mask(cloud, *plane, params.inlier_distance, params.close_holes_px,
                      result.floor_mask, result.plane_colour, buffers, result.filled_holes);
  if (result.inliers == 0) {
    result.reason =
        "no valid point within " + fmt(params.inlier_distance) + " m of the fixed floor plane";
    return result;
  }
  result.found = true;
  return result;
}

}  // namespace dirtflow::stages

#include "warp/view_inputs.h"

#include <sstream>

namespace dirtflow::stages::warp_detail {

std::string size_text(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

std::string fixed(double value, int precision) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(precision);
  out << value;
  return out.str();
}

std::string check_view_inputs(const OrganizedCloud& cloud, const cv::Mat& floor_mask,
                              const std::optional<CameraIntrinsics>& intrinsics,
                              const Pose& world_from_camera) {
  if (cloud.points.empty()) return "empty point cloud";
  if (cloud.points.type() != CV_32FC3) return "point cloud must be CV_32FC3 (x, y, z float metres)";
  const cv::Size size = cloud.points.size();
  if (cloud.colour.empty() || cloud.colour.type() != CV_8UC3)
    return "colour image must be a non-empty CV_8UC3 (BGR) image";
  if (cloud.colour.size() != size)
    return "colour image size " + size_text(cloud.colour.size()) +
           " differs from point cloud size " + size_text(size);
  if (floor_mask.empty() || floor_mask.type() != CV_8U)
    return "floor mask must be a non-empty CV_8U image";
  if (floor_mask.size() != size)
    return "floor mask size " + size_text(floor_mask.size()) + " differs from point cloud size " +
           size_text(size);
  if (!is_valid_pose(world_from_camera))
    return "camera pose is not a finite rigid transform (NaN or non-orthonormal rotation)";
  if (intrinsics && !intrinsics->valid()) return "camera intrinsics are invalid";
  if (intrinsics && (intrinsics->width != size.width || intrinsics->height != size.height))
    return "camera intrinsics size " + std::to_string(intrinsics->width) + "x" +
           std::to_string(intrinsics->height) + " differs from point cloud size " + size_text(size);
  return {};
}

}  // namespace dirtflow::stages::warp_detail

// Input checks and message helpers shared by the bird's-eye warp and the camera
// view (internal to the warp stage).
#pragma once

#include <dirtflow/rgbd.h>

#include <opencv2/core.hpp>

#include <optional>
#include <string>

namespace dirtflow::stages::warp_detail {

/// "640x480".
std::string size_text(cv::Size s);
/// Fixed-point text of a number ("3.000").
std::string fixed(double value, int precision = 3);
/// Empty if the cloud, floor mask, intrinsics and pose can be turned into a
/// view, else the reason (naming sizes and types).
std::string check_view_inputs(const OrganizedCloud& cloud, const cv::Mat& floor_mask,
                              const std::optional<CameraIntrinsics>& intrinsics,
                              const Pose& world_from_camera);

}  // namespace dirtflow::stages::warp_detail

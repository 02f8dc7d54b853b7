// sensor_msgs/PointCloud2 -> OrganizedCloud: the cloud layout the bag reader and the ROS topic
// source accept (docs/formats.md section 2): organised (height > 1), float32 x, y, z
// and rgb or rgba (float32 or uint32 holding 0x00RRGGBB) inside point_step, little-endian, data
// at least row_step x height bytes. Points with a non-finite coordinate become NaN in all three.
//
// Includes a ROS message header: C++17 only (ROS 1 headers use std::allocator<void>::rebind).
#pragma once

#include <dirtflow/rgbd.h>
#include <sensor_msgs/PointCloud2.h>

#include <string>

namespace dirtflow::stages {

enum class CloudProblem {
  kNone,
  kUnorganised,  ///< height <= 1 (or no columns): no pixel grid to warp
  kLayout,       ///< a field missing, of the wrong type or outside the point; data too short
};

struct CloudConversion {
  CloudProblem problem = CloudProblem::kNone;
  std::string reason;  ///< "cloud lacks the 'rgb' field"; empty when problem is kNone
  bool ok() const { return problem == CloudProblem::kNone; }
};

/// Fills `out` (reusing its buffers when it owns them alone) or says why the cloud cannot be used.
CloudConversion organized_cloud_from_msg(const sensor_msgs::PointCloud2& cloud,
                                         OrganizedCloud& out);

}  // namespace dirtflow::stages

// The dirt map and a frame's detections as ROS messages.
//
// The OccupancyGrid: one cell per dirt-map cell (same origin, resolution and size, row 0 at the
// grid's lowest y), each cell the degree of dirtiness in percent, detections / observations of
// the cell, or -1 while the cell is undecided (observed fewer than min_observations times) or
// excluded. The values are made consistent with the map's own rule: a cell is dirty exactly
// when its value is at least dirty_level(map) (T_c in percent, rounded up), so a planner that
// thresholds there sees the cells `dirtflow run` writes as dirty.
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <visualization_msgs/MarkerArray.h>

#include <opencv2/core.hpp>
#include <string>

#include "common/world_detection.h"
#include "dirt_map/dirt_map.h"

namespace dirtflow::ros_node {

/// The smallest published value of a dirty cell: ceil(100 T_c), at least 1.
int dirty_level(const stages::DirtMapParams& params);

/// `excluded`: CV_8U of the grid's size, nonzero = never reported (empty = none).
nav_msgs::OccupancyGrid occupancy_grid(const stages::DirtMap& map, const cv::Mat& excluded,
                                       const std::string& frame_id, const ros::Time& stamp);

/// A DELETEALL marker, then one closed line strip per detection (its rectangle on the floor).
visualization_msgs::MarkerArray detection_markers(const stages::WorldDetections& detections,
                                                  const std::string& frame_id,
                                                  const ros::Time& stamp);

}  // namespace dirtflow::ros_node

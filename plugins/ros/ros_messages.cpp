#include "ros_messages.h"

#include <algorithm>
#include <cmath>

namespace dirtflow::ros_node {

int dirty_level(const stages::DirtMapParams& params) {
  return std::clamp(static_cast<int>(std::ceil(100.0 * params.dirty_ratio - 1e-9)), 1, 100);
}

nav_msgs::OccupancyGrid occupancy_grid(const stages::DirtMap& map, const cv::Mat& excluded,
                                       const std::string& frame_id, const ros::Time& stamp) {
  const stages::GridSpec& grid = map.grid();
  nav_msgs::OccupancyGrid msg;
  msg.header.frame_id = frame_id;
  msg.header.stamp = stamp;
  msg.info.map_load_time = stamp;
  msg.info.resolution = static_cast<float>(grid.cell);
  msg.info.width = static_cast<std::uint32_t>(std::max(grid.cols, 0));
  msg.info.height = static_cast<std::uint32_t>(std::max(grid.rows, 0));
  msg.info.origin.position.x = grid.origin.x();
  msg.info.origin.position.y = grid.origin.y();
  msg.info.origin.orientation.w = 1.0;
  if (grid.empty()) return msg;

  const int level = dirty_level(map.params());
  const cv::Mat ratio = map.ratio();  // NaN where undecided
  const cv::Mat dirty = map.dirty();
  const bool has_exclusion = !excluded.empty() && excluded.size() == ratio.size();
  msg.data.assign(static_cast<std::size_t>(grid.cols) * grid.rows, -1);
  for (int row = 0; row < grid.rows; ++row) {
    const float* r = ratio.ptr<float>(row);
    const std::uint8_t* d = dirty.ptr<std::uint8_t>(row);
    const std::uint8_t* x = has_exclusion ? excluded.ptr<std::uint8_t>(row) : nullptr;
    for (int col = 0; col < grid.cols; ++col) {
      if (x && x[col]) continue;
      const bool is_dirty = d[col] != 0;
      if (std::isnan(r[col]) && !is_dirty) continue;
      int value = std::isnan(r[col]) ? level : static_cast<int>(std::lround(100.0 * r[col]));
      value = std::clamp(value, 0, 100);
      // The map's rule decides (with a sliding history it is not the ratio alone).
      if (is_dirty) value = std::max(value, level);
      if (!is_dirty) value = std::min(value, level - 1);
      msg.data[static_cast<std::size_t>(row) * grid.cols + col] = static_cast<std::int8_t>(value);
    }
  }
  return msg;
}

visualization_msgs::MarkerArray detection_markers(const stages::WorldDetections& detections,
                                                  const std::string& frame_id,
                                                  const ros::Time& stamp) {
  visualization_msgs::MarkerArray array;
  visualization_msgs::Marker clear;
  clear.header.frame_id = frame_id;
  clear.header.stamp = stamp;
  clear.ns = "dirt_detections";
  clear.action = visualization_msgs::Marker::DELETEALL;
  array.markers.push_back(clear);
  int id = 0;
  for (const stages::WorldDetection& d : detections) {
    visualization_msgs::Marker m;
    m.header = clear.header;
    m.ns = clear.ns;
    m.id = id++;
    m.type = visualization_msgs::Marker::LINE_STRIP;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = 0.01;  // line width (m)
    m.color.r = 1.0f;
    m.color.g = 0.2f;
    m.color.a = 1.0f;
    for (int i = 0; i <= 4; ++i) {  // closed: back to the first corner
      const Eigen::Vector3d& c = d.corners[static_cast<std::size_t>(i % 4)];
      geometry_msgs::Point p;
      p.x = c.x();
      p.y = c.y();
      p.z = c.z() + 0.01;  // just above the floor, so RViz draws it over the map
      m.points.push_back(p);
    }
    array.markers.push_back(std::move(m));
  }
  return array;
}

}  // namespace dirtflow::ros_node

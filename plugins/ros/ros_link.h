// What the ros_topic source and the `dirtflow ros` node share inside one process: the ROS node
// handles, the tf buffer, whether detection is active, and the counters of every reason a cloud
// did not become a frame, which the node reports on /diagnostics.
//
// The node puts one RosLink into the run's scene (kRosLink) before the graph starts; a
// ros_topic source in a plain `dirtflow run` makes its own (ros::init, a spinner).
#pragma once

#include <dirtflow/slot_map.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

namespace spdlog {
class logger;
}

namespace dirtflow::ros_node {

/// Counter names, one per fact the diagnostics report.
inline constexpr const char* kCloudsReceived = "clouds_received";
inline constexpr const char* kFramesQueued = "frames_queued";  ///< became frames
inline constexpr const char* kDroppedBusy = "dropped_busy";    ///< max_in_flight busy
/// Gaps in header.seq: messages the subscriber's queue of one let go because the callback was
/// still busy with the previous one (or the network lost them).
inline constexpr const char* kDroppedTransport = "dropped_transport";
inline constexpr const char* kIgnoredInactive = "ignored_inactive";      ///< detection deactivated
inline constexpr const char* kRejectedNoTf = "rejected_no_tf";           ///< no camera pose in time
inline constexpr const char* kRejectedLayout = "rejected_cloud_layout";  ///< fields, types, sizes
inline constexpr const char* kRejectedUnorganised = "rejected_unorganised_cloud";
inline constexpr const char* kRejectedImages = "rejected_images";  ///< depth/colour/info pair

class RosLink {
 public:
  /// Uses the process's ROS node (ros::init done by the caller).
  explicit RosLink(std::shared_ptr<spdlog::logger> log);
  ~RosLink();

  ros::NodeHandle& node() { return *node_; }
  ros::NodeHandle& private_node() { return *private_node_; }
  tf2_ros::Buffer& tf() { return *tf_; }

  std::atomic<bool> active{true};  ///< false: clouds are counted and ignored

  /// Counts `n` occurrences of `counter`.
  void count(const std::string& counter, std::uint64_t n = 1);
  /// Counts `counter` and logs `reason` at warn level the first time this counter is hit,
  /// so a broken input stream says what is wrong once instead of 30 times a second.
  void problem(const std::string& counter, const std::string& reason);
  std::map<std::string, std::uint64_t> counters() const;
  /// The last reason given for each counter that has one.
  std::map<std::string, std::string> last_reasons() const;
  spdlog::logger& log() { return *log_; }

 private:
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<ros::NodeHandle> node_;
  std::unique_ptr<ros::NodeHandle> private_node_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> listener_;
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> counters_;
  std::map<std::string, std::string> reasons_;
};

inline constexpr Slot<std::shared_ptr<RosLink>> kRosLink{"ros_link"};

}  // namespace dirtflow::ros_node

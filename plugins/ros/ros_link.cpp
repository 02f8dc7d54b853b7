#include "ros_link.h"

#include <spdlog/spdlog.h>

namespace dirtflow::ros_node {

RosLink::RosLink(std::shared_ptr<spdlog::logger> log)
    : log_(std::move(log)),
      node_(std::make_unique<ros::NodeHandle>()),
      private_node_(std::make_unique<ros::NodeHandle>("~")),
      tf_(std::make_unique<tf2_ros::Buffer>()),
      // Its own spinner thread: tf arrives while the cloud callback waits for it.
      listener_(std::make_unique<tf2_ros::TransformListener>(*tf_, *node_, true)) {}

RosLink::~RosLink() = default;

void RosLink::count(const std::string& counter, std::uint64_t n) {
  std::lock_guard lock(mutex_);
  counters_[counter] += n;
}

void RosLink::problem(const std::string& counter, const std::string& reason) {
  bool first = false;
  {
    std::lock_guard lock(mutex_);
    first = counters_[counter]++ == 0;
    reasons_[counter] = reason;
  }
  if (first) log_->warn("{} (counted as '{}' on /diagnostics; logged once)", reason, counter);
}

std::map<std::string, std::uint64_t> RosLink::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

std::map<std::string, std::string> RosLink::last_reasons() const {
  std::lock_guard lock(mutex_);
  return reasons_;
}

}  // namespace dirtflow::ros_node

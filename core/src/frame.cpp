#include <dirtflow/frame.h>

namespace dirtflow {

const char* to_string(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk:
      return "ok";
    case FrameStatus::kSkipped:
      return "skipped";
    case FrameStatus::kFailed:
      return "failed";
  }
  return "?";
}

void Frame::skip(const std::string& node, const std::string& reason) {
  std::lock_guard lock(status_mutex_);
  if (status_ != FrameStatus::kOk) return;  // the first reason is the one to report
  status_ = FrameStatus::kSkipped;
  status_node_ = node;
  status_reason_ = reason;
}

void Frame::fail(const std::string& node, const std::string& message) {
  std::lock_guard lock(status_mutex_);
  if (status_ == FrameStatus::kFailed) return;
  status_ = FrameStatus::kFailed;
  status_node_ = node;
  status_reason_ = message;
}

FrameStatus Frame::status() const {
  std::lock_guard lock(status_mutex_);
  return status_;
}

std::string Frame::status_node() const {
  std::lock_guard lock(status_mutex_);
  return status_node_;
}

std::string Frame::status_reason() const {
  std::lock_guard lock(status_mutex_);
  return status_reason_;
}

}  // namespace dirtflow

// The frame packet: one per captured RGB-D frame, created by the source and
// shared (never copied) by every node of the graph.
#pragma once

#include <dirtflow/rgbd.h>
#include <dirtflow/slot_map.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace dirtflow {

enum class FrameStatus {
  kOk,       ///< every node so far processed it
  kSkipped,  ///< a node decided it cannot be processed (no floor, too few pixels...)
  kFailed,   ///< a node threw; the frame carries the node and the message
};
const char* to_string(FrameStatus status);

class Frame {
 public:
  using Clock = std::chrono::steady_clock;

  Frame() = default;
  Frame(const Frame&) = delete;
  Frame& operator=(const Frame&) = delete;

  // ---- Inputs, filled by the source before the frame enters the graph ----
  std::uint64_t index = 0;  ///< capture order, 0-based, no gaps (the runner assigns it)
  double timestamp = 0.0;   ///< capture time (s)
  OrganizedCloud cloud;     ///< organised XYZ + registered colour, camera optical frame
  Pose world_from_camera = Pose::Identity();   ///< camera pose T_WC in the world (map) frame
  std::optional<CameraIntrinsics> intrinsics;  ///< when the source knows them

  // ---- Slots, filled by the nodes ----
  template <class T>
  void set(const Slot<T>& slot, T value) {
    slots_.set(slot, std::move(value));
  }
  template <class T>
  const T& get(const Slot<T>& slot) const {
    return slots_.get(slot);
  }
  template <class T>
  const T* find(const Slot<T>& slot) const {
    return slots_.find(slot);
  }
  template <class T>
  T* find_mutable(const Slot<T>& slot) {
    return slots_.find_mutable(slot);
  }
  bool has(const char* slot_name) const { return slots_.has(slot_name); }
  const SlotMap& slots() const { return slots_; }

  // ---- Status: a skipped or failed frame still travels to the end ----
  /// Marks the frame skipped by `node` (first reason wins). Downstream nodes pass it through.
  void skip(const std::string& node, const std::string& reason);
  /// Marks the frame failed by `node` (a failure overrides a skip).
  void fail(const std::string& node, const std::string& message);
  FrameStatus status() const;
  bool ok() const { return status() == FrameStatus::kOk; }
  std::string status_node() const;    ///< node that skipped/failed it, empty if ok
  std::string status_reason() const;  ///< why, empty if ok

  Clock::time_point created_at = Clock::now();  ///< when the source produced it

 private:
  SlotMap slots_;
  mutable std::mutex status_mutex_;
  FrameStatus status_ = FrameStatus::kOk;
  std::string status_node_;
  std::string status_reason_;
};

using FramePtr = std::shared_ptr<Frame>;

}  // namespace dirtflow

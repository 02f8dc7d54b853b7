// FrameTee: one source read once for several graph runs that take the same frames.
//
// A parameter study runs several graph variants on one scene. Their sources are identical, and
// reading a recorded bag (bz2 chunks) costs more than many graphs: the tee reads each frame
// once and hands it to every run. The runs go side by side (each GraphRunner in its own
// thread), so memory stays bounded whatever the length of the recording: the tee keeps at most
// `window` frames that some run has not taken yet; a run that gets that far ahead of the
// slowest waits for it. A frame is copied for each run but the last one that takes it (which
// gets it moved): runs never share a frame's data, so no node of one run can change what
// another sees.
//
// What each run sees is what its own read would have given: the same frames in the same
// order, the same end of stream, the same source error at the same frame (rethrown in every
// run that reaches it), the source's own scene data (every run still creates its own source
// instance, which publishes labels and grid into that run's RunContext; only the first
// instance's frames are read) and the source's report.
//
// Usage:
//   FrameTee tee(graphs.size(), 8);
//   for (std::size_t i = 0; i < graphs.size(); ++i) {
//     graphs[i].source = tee.source_for(graphs[i].source, i);  // the same source config each
//     runners.push_back(std::make_unique<GraphRunner>(graphs[i], options));
//   }
//   // run every runner in its own thread, then tee.release(i) in it; join them all. The tee
//   // outlives the runners.
//
// Only a frame's inputs travel (index, timestamp, cloud, pose, intrinsics): a source that also
// writes frame slots fails the frame's read with a message saying so.
#pragma once

#include <dirtflow/graph.h>
#include <dirtflow/plugin.h>

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace dirtflow {

/// What the tee read, for logs and benchmarks.
struct FrameTeeStats {
  std::uint64_t frames_read = 0;        ///< frames taken from the source (once each)
  std::uint64_t frames_handed_out = 0;  ///< frames given to the runs (each run counts)
  double read_seconds = 0;              ///< time spent in the source's next()
  std::size_t peak_buffered = 0;        ///< most frames held at once
};

class FrameTee {
 public:
  /// A tee for `consumers` runs that holds at most `window` (>= 1) frames not yet taken by all.
  FrameTee(std::size_t consumers, std::size_t window);
  ~FrameTee();
  FrameTee(const FrameTee&) = delete;
  FrameTee& operator=(const FrameTee&) = delete;

  /// `source` (a graph's validated source node) for run `consumer`: the same plugin,
  /// parameters and contract, with a factory that reads frames through this tee. Every
  /// consumer must get a source of the same plugin and parameters (the caller checks it:
  /// same_source). The tee must outlive the runners.
  NodeConfig source_for(const NodeConfig& source, std::size_t consumer);

  /// Run `consumer` takes no more frames (its run() returned, or threw before it read any):
  /// the others stop waiting for it. Call it once each run is over; its source's destructor
  /// calls it too. Until then a run that stops early holds the others back by `window`.
  void release(std::size_t consumer);

  FrameTeeStats stats() const;

  /// Whether two source nodes read the same frames (same plugin, same parameter values), and
  /// if not a sentence saying how they differ ("" when they are the same).
  static std::string source_difference(const NodeConfig& a, const NodeConfig& b);

 private:
  class ConsumerSource;
  struct Inputs;

  // Called by consumer `consumer`'s source, serially per consumer.
  bool next(std::size_t consumer, const std::shared_ptr<Source>& own, Frame& frame);
  std::vector<std::string> report(const std::shared_ptr<Source>& own);
  std::uint64_t slowest_position() const;  // the least position of the attached consumers
  void drop_taken();

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  const std::size_t window_;
  std::vector<std::unique_ptr<PluginSpec>> specs_;  // the consumers' source plugin copies
  std::vector<std::uint64_t> position_;             // next frame each consumer takes
  std::vector<bool> attached_;                      // false once released
  std::shared_ptr<Source> reader_;                  // the instance whose frames everyone gets
  bool reading_ = false;                            // a consumer is in reader_->next() (unlocked)
  bool ended_ = false;                              // the stream ended at `first_ + buffer_.size()`
  std::string error_;        // ... with this source error ("" = end of stream)
  std::uint64_t first_ = 0;  // index of buffer_.front()
  std::deque<std::unique_ptr<Inputs>> buffer_;
  FrameTeeStats stats_;
};

}  // namespace dirtflow

// Runs a validated graph on a oneTBB flow graph.
//
// Structure built for a graph (see runner.cpp for the details):
//
//   input_node(source) -> limiter(max_in_flight) -> nodes ... -> exit -> limiter.decrement
//
// - Every node is a function_node<FramePtr, FramePtr>; stateless nodes run with
//   unlimited concurrency, stateful ones serially behind a sequencer_node keyed
//   by frame index, so they see frames in capture order.
// - A node with several upstream nodes gets a key-matching join by frame index.
// - Every frame, also skipped and failed ones, traverses every node (the body
//   passes it through untouched) and reaches the single exit node, which returns
//   its limiter token: frame accounting stays exact and sequencers never starve.
// - An exception in a node body is caught, the frame marked failed with the node
//   name and message; nothing escapes into the flow graph.
#pragma once

#include <dirtflow/graph.h>
#include <dirtflow/stats.h>

#include <functional>
#include <optional>

namespace dirtflow {

struct RunProgress {
  std::uint64_t frames_done = 0;  ///< frames that left the graph (any status)
  std::optional<std::size_t> frames_total;
  double elapsed_seconds = 0;
};

struct RunOptions {
  int threads = 0;                          ///< > 0 overrides the graph's `threads`
  int max_in_flight = 0;                    ///< > 0 overrides the graph's `max_in_flight`
  bool fail_fast = false;                   ///< stop at the first failed frame
  std::optional<std::uint64_t> max_frames;  ///< stop after this many frames
  std::filesystem::path output_dir = ".";
  /// > 0: the graph's threads run this many steps nicer (Linux nice, at most 19) than the
  /// thread that calls run(), so that threads outside the graph, such as a live source's
  /// reader, get the cores first when the graph falls behind. Where the process may not raise
  /// a priority again (no CAP_SYS_NICE or RLIMIT_NICE), the threads stay nicer after the run.
  int worker_nice = 0;
  /// Called from the exit node (serially) after each frame.
  std::function<void(const RunProgress&)> progress;
  /// Called from the exit node (serially) for every frame leaving the graph.
  std::function<void(const Frame&)> on_frame;
};

/// Thrown when the graph cannot start (a factory threw, output dir unusable...).
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GraphRunner {
 public:
  /// Keeps a reference to `graph`, which must outlive the runner.
  GraphRunner(const GraphConfig& graph, RunOptions options);
  /// A temporary graph would be gone before run(): keep it in a variable.
  GraphRunner(GraphConfig&& graph, RunOptions options) = delete;
  ~GraphRunner();

  /// Creates the nodes, runs every frame of the source, calls finish() on every
  /// node and returns the statistics. Throws RunError if the graph cannot start
  /// (a factory threw, the output folder cannot be made); errors after the start
  /// (source failure, a finish() that threw) are in RunStats::errors.
  RunStats run();

  /// Asks a running graph to stop taking frames (frames in flight complete).
  /// Safe to call from a signal-handling thread.
  void request_stop();

  RunContext& context();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dirtflow

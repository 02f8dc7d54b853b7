// Run statistics: per node and end to end.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace dirtflow {

struct LatencySummary {
  std::size_t count = 0;
  double mean = 0, p50 = 0, p95 = 0, p99 = 0, max = 0;  ///< seconds
  /// Exact summary of a list of samples.
  static LatencySummary of(std::vector<double> samples);
};

/// Latency samples of one node (seconds), safe to add from several threads.
/// Memory is bounded for runs of any length: count, mean and max are exact; the
/// percentiles come from every sample up to `capacity`, then from a uniform
/// random subset of that size (reservoir sampling, Vitter's algorithm R).
class LatencyRecorder {
 public:
  explicit LatencyRecorder(std::size_t capacity = 1 << 16) : capacity_(capacity) {}
  void add(double seconds);
  LatencySummary summary() const;
  std::size_t count() const;

 private:
  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::size_t count_ = 0;
  double sum_ = 0, max_ = 0;
  std::uint64_t rng_ = 0x9E3779B97F4A7C15ull;  // xorshift state
  std::vector<double> reservoir_;
};

struct NodeStats {
  std::string name;
  std::string plugin;
  std::uint64_t frames = 0;          ///< frames this node processed (ok on entry)
  std::uint64_t skipped = 0;         ///< frames this node skipped
  std::uint64_t failed = 0;          ///< frames that failed in this node
  std::uint64_t passed_through = 0;  ///< frames already skipped/failed upstream
  LatencySummary latency;            ///< of process() calls
  double busy_seconds = 0;           ///< sum of process() time
};

struct FrameFailure {
  std::uint64_t frame = 0;
  std::string node;
  std::string message;
};

struct RunStats {
  std::string graph;
  int threads = 0;
  int max_in_flight = 0;
  std::uint64_t frames_in = 0;
  std::uint64_t frames_done = 0;  ///< reached the end with status ok
  std::uint64_t frames_skipped = 0;
  std::uint64_t frames_failed = 0;
  std::uint64_t max_frames_in_flight = 0;  ///< observed
  double wall_seconds = 0;
  double frames_per_second = 0;
  LatencySummary end_to_end;  ///< source -> end of graph
  std::vector<NodeStats> nodes;
  std::vector<FrameFailure> failures;     ///< first 100 failures
  std::vector<std::string> skip_reasons;  ///< "node: reason (n frames)"
  std::vector<std::string> source_report;
  bool aborted = false;  ///< stopped early (signal or --fail-fast)
  std::string abort_reason;
  /// Run-time errors that are not one frame's failure: the source failed, a
  /// node's finish() (writing outputs) failed. Non-empty = the run failed.
  std::vector<std::string> errors;

  /// A plain-text table for the terminal.
  std::string table() const;
  /// JSON text (for --stats FILE).
  std::string json() const;
};

}  // namespace dirtflow

// Per-frame detections as JSON Lines (docs/formats.md section 6), one object
// per frame:
//   {"frame": 12, "timestamp": 1305031102.175304, "detections": [
//     {"centre": [x, y, z], "corners": [[x, y, z] x4], "area_m2": a, "score": s,
//      "mean_score": m}, ...]}
// world coordinates in metres; non-finite numbers are written as null.
//
// Atomic output: lines are appended to a temporary file beside `path`
// (".<name>.tmp-<pid>-<n>") and the file appears at `path` only when close() renames
// it; until then readers see the previous file or none. The destructor of a writer that
// was not closed calls close() too (so an orderly shutdown keeps what was written),
// unless discard() was called.
//
// Stateful: call write_frame serially, in frame order.
//
// YAML example (the sink plugin):
//   sinks:
//     - name: detections
//       plugin: detections_writer
//       params: {out: results/carpet-food-detections.jsonl}
#pragma once

#include "common/world_detection.h"
#include "io/atomic_file.h"

#include <cstddef>
#include <filesystem>
#include <string>

namespace dirtflow::stages {

class DetectionsWriter {
 public:
  explicit DetectionsWriter(const std::filesystem::path& path);  ///< throws OutputError
  ~DetectionsWriter();
  DetectionsWriter(const DetectionsWriter&) = delete;
  DetectionsWriter& operator=(const DetectionsWriter&) = delete;

  void write_frame(std::size_t frame_index, double timestamp, const WorldDetections& detections);
  void close();    ///< flush, fsync, rename into place. Idempotent.
  void discard();  ///< drop everything written; nothing appears at path
  std::size_t frames_written() const { return frames_; }

  /// The JSON line (without newline) of one frame.
  static std::string format_frame(std::size_t frame_index, double timestamp,
                                  const WorldDetections& detections);

 private:
  AtomicFileStream out_;
  std::size_t frames_ = 0;
  bool done_ = false;
};

}  // namespace dirtflow::stages

// The dirt map: a stateful world grid that accumulates per-frame dirt detections
// (docs/algorithm.md section 6).
//
// Two counters per square cell:
//   detections   +1 per detection per frame for every cell the detection's footprint touches
//                (independent of how many pixels map into the cell). Two detections of one
//                frame touching the same cell add 2: the spec says "once per detection per
//                frame", and we follow it.
//   observations +1 per frame for every cell that was visible floor in that frame:
//                - visible_view (default): the cell centre, dropped vertically onto the floor
//                  plane, lands on a valid pixel of the bird's-eye view (nearest pixel of
//                  `birdseye_valid`); exact and cheap (the world -> bird's-eye map is affine);
//                - floor_inliers (reference): every cell holding at least one floor inlier
//                  point, even outside the warped view (lowers the ratio near the view edge).
// A cell is dirty when observations >= min_observations and detections / observations >=
// dirty_ratio (T_c). Cells observed fewer than min_observations times (default 1: every
// observed cell decides, as the reference) are undecided: not dirty, and reported as not
// observed by decided_observations(), which the map writers and the evaluation use. A cell at
// the fringe of the path, seen in one or two frames, otherwise turns dirty on one detection.
// With detections_need_observation, a detection counts only in cells observed in the same
// frame (so detections <= observations, and a footprint that pokes out of the view does not
// raise the ratio of a cell it was never seen in).
// With view_margin > 0 (m), a frame observes, and detects in, only the part of its view at least
// that far inside the view's edge: along the edge the detector has no floor on one side to
// compare a spot with, and the cells at the fringe of the path are judged on those views alone.
// A cell there waits for a frame that sees it well inside the view (or stays undecided).
//
// Common-spot test (common_spot_density > 0): a floor's own specks and blotches are many spots
// of one kind spread over the floor, an item is one of few. Every detection with a colour
// (WorldDetection::colour_difference, from dirt_threshold's describe_colour) adds that colour
// to the cell of its centre. At query time a cell's spot colour is the mean of the colours
// centred within two cells of it; the cell's detections do not count (dirt_detections(), and so
// ratio() and dirty()) when the cells more than spot_separation_m away whose mean colour lies
// within spot_colour_distance of it number at least common_spot_density per m^2 of the floor
// decided so far. With spot_area_ratio > 0 only spots at least that fraction of the cell's
// spot's mean area count: a floor's specks make a sheet of paper of their colour no commoner.
// The counters themselves (detections()) are kept as they were.
//
// Optional sliding history (later reference versions, for online use): with history_frames
// N > 0, each cell keeps the last N frames in which it was observed or detected, one bit each
// (detected in that frame or not); the cell is dirty when more than history_dirty_fraction of
// those entries are detections. A cleaned spot thereby disappears after about N frames of
// clean observations. The counters keep accumulating either way.
//
// Footprints:
//   filled (default): every cell the rotated rectangle overlaps (exact polygon/square test);
//   cross (reference): the "+" of the rectangle's two axes through its centre, sampled at 11
//     points per axis (21 distinct points), each marking its cell, so <= 21 cells, not filled.
//
// Grid growth (grow_to_fit = true): the grid starts empty (or at `grid`) and, whenever a frame
// needs cells outside it (view, detections, floor points), it is re-allocated to the union of
// the old extent and the frame's extent plus `grow_margin_m` on the growing sides, aligned to
// the old cells (origin moves by whole cells), and the counts are copied over unchanged. A first
// origin is snapped to a multiple of the cell size. Growth beyond `max_extent_m` per axis is
// refused (a bad pose) and the frame is ignored with a reason. With grow_to_fit = false the
// grid is fixed and anything outside it is ignored.
//
// Stateful: call add_frame serially, in frame order.
//
// YAML example:
//   - name: dirt_map
//     plugin: dirt_map
//     params: {cell: 0.05, grow_to_fit: true, footprint: filled, observations: visible_view,
//              dirty_ratio: 0.25, min_observations: 1, detections_need_observation: false,
//              history_frames: 0, history_dirty_fraction: 0.25}
#pragma once

#include "common/birdseye_mapping.h"
#include "common/grid_spec.h"
#include "common/world_detection.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dirtflow::stages {

enum class Footprint { filled, cross };
enum class ObservationRule { visible_view, floor_inliers };

std::optional<Footprint> parse_footprint(std::string_view s);
std::string to_string(Footprint f);
std::optional<ObservationRule> parse_observation_rule(std::string_view s);
std::string to_string(ObservationRule r);

struct DirtMapParams {
  GridSpec grid;                ///< initial/fixed grid; may be empty when grow_to_fit
  bool grow_to_fit = true;      ///< grow the grid to cover what each frame sees
  double cell = 0.05;           ///< cell edge when the grid starts empty (m; reference 0.05)
  double grow_margin_m = 1.0;   ///< extra extent added on a growing side (m)
  double max_extent_m = 200.0;  ///< refuse to grow beyond this per axis (m)
  Footprint footprint = Footprint::filled;                       ///< reference: cross
  ObservationRule observations = ObservationRule::visible_view;  ///< reference: floor_inliers
  double dirty_ratio = 0.25;  ///< T_c: dirty when detections/observations >= it ([0, 1])
  int min_observations = 1;   ///< cells observed fewer times stay undecided (frames, >= 1)
  bool detections_need_observation = false;  ///< count detections only in cells seen this frame
  double view_margin = 0.0;  ///< band along the view's edge not observed (m; visible_view)
  int history_frames = 0;    ///< sliding window length (frames, 0 = off, max 64)
  double history_dirty_fraction = 0.25;  ///< dirty when > this fraction of the window ([0, 1])
  double common_spot_density = 0.0;      ///< common-spot test: similar spots per m^2 (0 = off)
  double spot_colour_distance = 6.0;     ///< common-spot test: same colour within (delta E)
  double spot_separation_m = 0.15;       ///< common-spot test: nearer spots are the cell's own (m)
  /// common-spot test: another spot is like the cell's only when its mean area is at least
  /// this fraction of the cell's (0 = any size)
  double spot_area_ratio = 0.0;

  std::string validate() const;
  /// The reference implementation: cross footprint, floor-inlier observations, 5 cm cells.
  static DirtMapParams reference();
};

/// Outcome of one add_frame call.
struct DirtMapUpdate {
  bool ok = true;              ///< false: the frame was ignored, see reason
  std::string reason;          ///< why the frame (or part of it) was ignored; empty if all used
  int detections_used = 0;     ///< detections that touched at least one grid cell
  int detections_ignored = 0;  ///< non-finite or entirely outside a fixed grid
  int cells_observed = 0;      ///< cells whose observation counter was incremented
  bool grid_grew = false;      ///< the grid was re-allocated in this call
};

class DirtMap {
 public:
  /// Throws std::invalid_argument if params.validate() fails.
  explicit DirtMap(const DirtMapParams& params = {});

  /// Adds one frame.
  ///  detections:      this frame's detections in world coordinates;
  ///  mapping:         the frame's bird's-eye mapping (with T_WC);
  ///  birdseye_valid:  CV_8UC1 of mapping.size, nonzero where a detection could have happened
  ///                   (needed for the visible_view rule);
  ///  floor_points:    CV_32FC3 camera-frame points (organised cloud or N x 1), needed for the
  ///                   floor_inliers rule; floor_mask (optional, CV_8UC1, same size) selects
  ///                   the inliers; NaN points are skipped.
  /// Never throws on bad frame data: returns ok = false with a reason instead.
  DirtMapUpdate add_frame(const WorldDetections& detections, const BirdseyeMapping& mapping,
                          const cv::Mat& birdseye_valid, const cv::Mat& floor_points = {},
                          const cv::Mat& floor_mask = {});

  const GridSpec& grid() const { return grid_; }
  const DirtMapParams& params() const { return params_; }
  int frames() const { return frames_; }
  /// CV_32S rows x cols: every detection counted.
  const cv::Mat& detections() const { return detections_; }
  /// CV_32S: detections() without the cells the common-spot test finds common (the same as
  /// detections() when the test is off). What ratio() and dirty() use.
  cv::Mat dirt_detections() const;
  /// CV_8U, 255 where the common-spot test finds the cell's spots common; all 0 when off.
  cv::Mat common_spots() const;
  /// CV_32S rows x cols.
  const cv::Mat& observations() const { return observations_; }
  /// CV_32S: observations() where a cell was observed at least min_observations times, else 0
  /// (undecided cells are reported as not observed).
  cv::Mat decided_observations() const;
  /// CV_32F detections / observations; NaN where not decided (observed < min_observations).
  cv::Mat ratio() const;
  /// CV_8U, 255 = dirty (ratio rule, or the history rule when history_frames > 0), else 0.
  cv::Mat dirty() const;
  /// CV_32F fraction of detections in each cell's history window; NaN where empty. Empty Mat
  /// when history is off.
  cv::Mat history_fraction() const;
  /// Cells the footprint of one detection touches (exposed for tests and the writers).
  std::vector<Eigen::Vector2i> footprint_cells(const WorldDetection& d) const;
  /// Forget everything (grid extent kept when fixed, dropped when growing from empty).
  void reset();

 private:
  void allocate(const GridSpec& g);
  bool ensure_contains(double min_x, double min_y, double max_x, double max_y,
                       DirtMapUpdate& update);
  void push_history(int idx, bool detected);

  DirtMapParams params_;
  GridSpec grid_;
  int frames_ = 0;
  cv::Mat detections_;
  cv::Mat observations_;
  /// CV_32FC4: colour differences (L*, a*, b*) and areas (m^2) of the detections centred in
  /// each cell, summed
  cv::Mat spot_sum_;
  cv::Mat spot_count_;  ///< CV_32S: how many were added to spot_sum_
  std::vector<std::uint64_t> history_bits_;
  std::vector<std::uint8_t> history_len_;
  // Per-frame scratch (serial use): frame stamp of the last observation / detection per cell.
  std::vector<int> observed_stamp_;
  std::vector<int> detected_stamp_;
  std::vector<int> touched_;  ///< cell indices touched this frame (for the history)
  cv::Mat view_core_;         ///< the valid mask shrunk by view_margin (reused between frames)
};

}  // namespace dirtflow::stages

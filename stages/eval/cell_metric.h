// The IPA cell metric of the 2012 evaluation tool (docs/algorithm.md section 7), its
// strict variant and the operating points read off its recall-precision curve.
//
// Per observed cell c (observations(c) > 0; cells never observed are skipped):
//   r(c) = 100 * detections(c) / observations(c)           (percent; compared exactly:
//                                                            100 * det >= T_c * obs)
//   N(c) = some ground-truth cell within +-tolerance cells (Chebyshev; the 2012 tool: 2 = 10 cm)
//   TP: N(c) and r >= T_c        FP: not N(c) and r >= T_c
//   TN: gt(c) = 0 and r < T_c    FN: gt(c) > 0 and r < T_c
// for every T_c = 1 ... 100 %. The tolerance is asymmetric: it helps TP/FP, never FN. With
// tolerance 0 (strict) N(c) = gt(c) > 0 and the four counts partition the observed cells.
//   recall = TP / (TP + FN) (1 if there are no positives); precision = TP / (TP + FP) (1 if
//   nothing was detected); F1 = 2 p r / (p + r) (0 if p + r = 0).
//
// Inputs: detections, observations, ground truth: single-channel grids of the same size,
//   integer-valued, >= 0 (CV_32S from DirtMap / rasterise_labels, CV_64F from read_map_text).
// Outputs: CellCurve (the four counts at every T_c), summable over scenes.
//
// Parameters: tolerance_cells (cells, >= 0; 2 = the 2012 tool, 0 = strict).
//
// Used by `dirtflow eval` (plugins/eval); a graph node does not run it:
//   dirtflow eval --graph graphs/default.yaml --synthetic --out results/eval
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dirtflow::stages {

inline constexpr int kMaxCellThreshold = 100;  ///< T_c runs 1 ... 100 (%)
inline constexpr int kIpaToleranceCells = 2;   ///< the 2012 tool's +-2 cells (10 cm at 5 cm)

struct CellCounts {
  std::int64_t tp = 0, fp = 0, tn = 0, fn = 0;
  double recall() const { return tp + fn == 0 ? 1.0 : double(tp) / double(tp + fn); }
  double precision() const { return tp + fp == 0 ? 1.0 : double(tp) / double(tp + fp); }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r == 0 ? 0.0 : 2 * p * r / (p + r);
  }
  CellCounts& operator+=(const CellCounts& o) {
    tp += o.tp, fp += o.fp, tn += o.tn, fn += o.fn;
    return *this;
  }
  bool operator==(const CellCounts& o) const {
    return tp == o.tp && fp == o.fp && tn == o.tn && fn == o.fn;
  }
};

/// The counts at every T_c = 1 ... 100 %.
struct CellCurve {
  std::array<CellCounts, kMaxCellThreshold> counts{};
  /// Counts at T_c (1 ... 100); throws std::out_of_range otherwise.
  const CellCounts& at(int cell_threshold) const;
  CellCurve& operator+=(const CellCurve& o) {
    for (int i = 0; i < kMaxCellThreshold; ++i) counts[i] += o.counts[i];
    return *this;
  }
};

struct CellMetricParams {
  int tolerance_cells = kIpaToleranceCells;  ///< N(c) window half-size (cells; 0 = strict)
  std::string validate() const;              ///< empty when valid
};

/// The curve of one scene. Throws std::invalid_argument on empty grids, size or channel
/// mismatch, negative or non-finite values, or invalid params.
CellCurve cell_curve(const cv::Mat& detections, const cv::Mat& observations,
                     const cv::Mat& ground_truth, const CellMetricParams& params = {});

/// CV_8U 255 where observed and 100 * det >= T_c * obs (the same rule as the metric), else 0.
cv::Mat dirty_cells(const cv::Mat& detections, const cv::Mat& observations, int cell_threshold);

/// One point of a curve.
struct CurvePoint {
  int cell_threshold = 0;  ///< T_c (%)
  double recall = 0, precision = 0, f1 = 0;
};
CurvePoint curve_point(const CellCurve& curve, int cell_threshold);
/// The highest precision among the points with recall >= min_recall (ties: the higher
/// recall, then the lower T_c); nullopt when no T_c reaches that recall.
std::optional<CurvePoint> precision_at_recall(const CellCurve& curve, double min_recall = 0.9);
/// The point of highest F1 (ties: lowest T_c).
CurvePoint best_f1(const CellCurve& curve);
/// Distance from (precision, recall) = (1, 1) to the closest point of the curve.
double distance_to_corner(const CellCurve& curve);
/// Index of the curve passing closest to (1, 1) (the paper's per-floor T_d choice; ties: the
/// first). Throws std::invalid_argument on an empty list.
std::size_t closest_to_corner(const std::vector<CellCurve>& curves);

}  // namespace dirtflow::stages

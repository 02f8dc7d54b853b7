#include "eval/cell_metric.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace dirtflow::stages {
namespace {

// A grid as CV_64F, checked: single channel, finite, >= 0, integer-valued.
cv::Mat as_counts(const cv::Mat& m, const char* what) {
  if (m.empty()) throw std::invalid_argument(std::string("cell metric: empty ") + what + " grid");
  if (m.channels() != 1)
    throw std::invalid_argument(std::string("cell metric: ") + what +
                                " grid must have one channel");
  cv::Mat d;
  m.convertTo(d, CV_64F);
  for (int r = 0; r < d.rows; ++r) {
    const double* p = d.ptr<double>(r);
    for (int c = 0; c < d.cols; ++c) {
      if (!std::isfinite(p[c]) || p[c] < 0 || p[c] != std::floor(p[c]))
        throw std::invalid_argument(std::string("cell metric: ") + what + " grid cell (" +
                                    std::to_string(c) + ", " + std::to_string(r) +
                                    ") is not a count >= 0");
    }
  }
  return d;
}

void check_sizes(const cv::Mat& a, const cv::Mat& b, const char* what) {
  if (a.size() != b.size())
    throw std::invalid_argument(std::string("cell metric: ") + what + " grid is " +
                                std::to_string(b.cols) + "x" + std::to_string(b.rows) +
                                ", detections " + std::to_string(a.cols) + "x" +
                                std::to_string(a.rows));
}

// Highest T_c (0 ... 100) at which the cell is detected: 100 * det >= T_c * obs.
int passing_threshold(double det, double obs) {
  if (100.0 * det >= kMaxCellThreshold * obs) return kMaxCellThreshold;
  return int(std::floor(100.0 * det / obs));  // exact for integer counts below 2^46
}

}  // namespace

const CellCounts& CellCurve::at(int cell_threshold) const {
  if (cell_threshold < 1 || cell_threshold > kMaxCellThreshold)
    throw std::out_of_range("T_c " + std::to_string(cell_threshold) + " outside 1 ... 100");
  return counts[cell_threshold - 1];
}

std::string CellMetricParams::validate() const {
  if (tolerance_cells < 0 || tolerance_cells > 1000)
    return "tolerance_cells must be in [0, 1000], got " + std::to_string(tolerance_cells);
  return {};
}

CellCurve cell_curve(const cv::Mat& detections, const cv::Mat& observations,
                     const cv::Mat& ground_truth, const CellMetricParams& params) {
  if (auto e = params.validate(); !e.empty()) throw std::invalid_argument("cell metric: " + e);
  const cv::Mat det = as_counts(detections, "detections");
  const cv::Mat obs = as_counts(observations, "observations");
  const cv::Mat gt = as_counts(ground_truth, "ground-truth");
  check_sizes(det, obs, "observations");
  check_sizes(det, gt, "ground-truth");

  // N(c): the ground truth dilated by the tolerance window (outside the grid = no label).
  cv::Mat positive = gt > 0, near;
  if (params.tolerance_cells > 0) {
    const int k = 2 * params.tolerance_cells + 1;
    cv::dilate(positive, near, cv::Mat::ones(k, k, CV_8U), cv::Point(-1, -1), 1,
               cv::BORDER_CONSTANT, cv::Scalar(0));
  } else {
    near = positive;
  }

  // Histograms over the highest passing T_c k (0 ... 100): a cell is detected at T_c <= k.
  std::array<std::int64_t, kMaxCellThreshold + 1> h_near{}, h_far{}, h_gt0{}, h_gt1{};
  for (int r = 0; r < det.rows; ++r) {
    const double* pd = det.ptr<double>(r);
    const double* po = obs.ptr<double>(r);
    const uchar* pp = positive.ptr<uchar>(r);
    const uchar* pn = near.ptr<uchar>(r);
    for (int c = 0; c < det.cols; ++c) {
      if (po[c] <= 0) continue;  // never observed: skipped
      const int k = passing_threshold(pd[c], po[c]);
      (pn[c] ? h_near : h_far)[k]++;
      (pp[c] ? h_gt1 : h_gt0)[k]++;
    }
  }
  CellCurve curve;
  // TP(T) = sum_{k >= T} h_near[k], FP likewise; TN(T) = sum_{k < T} h_gt0[k], FN likewise.
  std::int64_t above_near = 0, above_far = 0;
  for (int k = kMaxCellThreshold; k >= 1; --k) {
    above_near += h_near[k];
    above_far += h_far[k];
    curve.counts[k - 1].tp = above_near;
    curve.counts[k - 1].fp = above_far;
  }
  std::int64_t below_gt0 = 0, below_gt1 = 0;
  for (int t = 1; t <= kMaxCellThreshold; ++t) {
    below_gt0 += h_gt0[t - 1];
    below_gt1 += h_gt1[t - 1];
    curve.counts[t - 1].tn = below_gt0;
    curve.counts[t - 1].fn = below_gt1;
  }
  return curve;
}

cv::Mat dirty_cells(const cv::Mat& detections, const cv::Mat& observations, int cell_threshold) {
  if (cell_threshold < 1 || cell_threshold > kMaxCellThreshold)
    throw std::invalid_argument("dirty cells: T_c " + std::to_string(cell_threshold) +
                                " outside 1 ... 100");
  const cv::Mat det = as_counts(detections, "detections");
  const cv::Mat obs = as_counts(observations, "observations");
  check_sizes(det, obs, "observations");
  cv::Mat dirty(det.size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < det.rows; ++r) {
    const double* pd = det.ptr<double>(r);
    const double* po = obs.ptr<double>(r);
    uchar* out = dirty.ptr<uchar>(r);
    for (int c = 0; c < det.cols; ++c)
      if (po[c] > 0 && 100.0 * pd[c] >= cell_threshold * po[c]) out[c] = 255;
  }
  return dirty;
}

CurvePoint curve_point(const CellCurve& curve, int cell_threshold) {
  const CellCounts& n = curve.at(cell_threshold);
  return {cell_threshold, n.recall(), n.precision(), n.f1()};
}

std::optional<CurvePoint> precision_at_recall(const CellCurve& curve, double min_recall) {
  std::optional<CurvePoint> best;
  for (int t = 1; t <= kMaxCellThreshold; ++t) {
    const CurvePoint p = curve_point(curve, t);
    if (p.recall < min_recall) continue;
    if (!best || p.precision > best->precision ||
        (p.precision == best->precision && p.recall > best->recall))
      best = p;
  }
  return best;
}

CurvePoint best_f1(const CellCurve& curve) {
  CurvePoint best = curve_point(curve, 1);
  for (int t = 2; t <= kMaxCellThreshold; ++t) {
    const CurvePoint p = curve_point(curve, t);
    if (p.f1 > best.f1) best = p;
  }
  return best;
}

double distance_to_corner(const CellCurve& curve) {
  double best = std::numeric_limits<double>::infinity();
  for (int t = 1; t <= kMaxCellThreshold; ++t) {
    const CurvePoint p = curve_point(curve, t);
    best = std::min(best, std::hypot(1.0 - p.precision, 1.0 - p.recall));
  }
  return best;
}

std::size_t closest_to_corner(const std::vector<CellCurve>& curves) {
  if (curves.empty()) throw std::invalid_argument("closest_to_corner: no curves");
  std::size_t best = 0;
  double best_d = distance_to_corner(curves[0]);
  for (std::size_t i = 1; i < curves.size(); ++i) {
    const double d = distance_to_corner(curves[i]);
    if (d < best_d) best = i, best_d = d;
  }
  return best;
}

}  // namespace dirtflow::stages

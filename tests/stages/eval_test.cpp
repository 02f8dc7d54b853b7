// The IPA cell metric on hand-made grids whose counts are worked out here.
#include "eval/cell_metric.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace dirtflow::stages {
namespace {

// One row of ten cells, the label in column 5 (tolerance 2: columns 3 ... 7 are "near").
//   col      0    1    2    3    4    5    6    7    8    9
//   obs      0    4    4   10   10   10    0    5    5    2
//   det      0    4    1    5    0    3    0    5    0    3
//   r (%)    -  100   25   50    0   30    -  100    0  150
//   gt       0    0    0    0    0    1    0    0    0    0
struct Row {
  cv::Mat det = (cv::Mat_<int>(1, 10) << 0, 4, 1, 5, 0, 3, 0, 5, 0, 3);
  cv::Mat obs = (cv::Mat_<int>(1, 10) << 0, 4, 4, 10, 10, 10, 0, 5, 5, 2);
  cv::Mat gt = (cv::Mat_<int>(1, 10) << 0, 0, 0, 0, 0, 1, 0, 0, 0, 0);
};

void expect_counts(const CellCounts& c, int tp, int fp, int tn, int fn) {
  EXPECT_EQ(c.tp, tp);
  EXPECT_EQ(c.fp, fp);
  EXPECT_EQ(c.tn, tn);
  EXPECT_EQ(c.fn, fn);
}

TEST(CellMetric, IpaToleranceCountsWorkedOut) {
  Row g;
  const CellCurve c = cell_curve(g.det, g.obs, g.gt);
  // T_c 25: TP cols 3 (50), 5 (30), 7 (100); FP 1 (100), 2 (25), 9 (150); TN 4, 8.
  expect_counts(c.at(25), 3, 3, 2, 0);
  // T_c 26: col 2 (25 %) drops to TN.
  expect_counts(c.at(26), 3, 2, 3, 0);
  // T_c 31: the label cell (30 %) is a miss: FN. Col 3 (50 %) is still TP.
  expect_counts(c.at(31), 2, 2, 3, 1);
  EXPECT_DOUBLE_EQ(c.at(31).recall(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c.at(31).precision(), 0.5);
  // T_c 51: col 3 below threshold is TN, not FN: the tolerance helps TP/FP only.
  expect_counts(c.at(51), 1, 2, 4, 1);
  // T_c 100: cols 1, 7 (exactly 100 %) and 9 (150 %, clipped) still pass.
  expect_counts(c.at(100), 1, 2, 4, 1);
  expect_counts(c.at(1), 3, 3, 2, 0);  // every r > 0 passes; only cols 4, 8 below
}

TEST(CellMetric, StrictHasNoToleranceAndPartitionsObservedCells) {
  Row g;
  const CellCurve c = cell_curve(g.det, g.obs, g.gt, {0});
  expect_counts(c.at(25), 1, 5, 2, 0);  // cols 3 and 7 are now false positives
  expect_counts(c.at(51), 0, 3, 4, 1);
  for (int t = 1; t <= 100; ++t) {
    const CellCounts& k = c.at(t);
    EXPECT_EQ(k.tp + k.fp + k.tn + k.fn, 8) << "T_c " << t;  // 8 observed cells
  }
}

TEST(CellMetric, UnobservedCellsAreSkippedEvenWhenDetected) {
  // An unobserved label cell is no FN; an unobserved "detection" is no FP.
  const cv::Mat det = (cv::Mat_<int>(1, 3) << 5, 0, 0);
  const cv::Mat obs = (cv::Mat_<int>(1, 3) << 0, 0, 3);
  const cv::Mat gt = (cv::Mat_<int>(1, 3) << 1, 0, 0);
  const CellCurve c = cell_curve(det, obs, gt, {0});
  expect_counts(c.at(10), 0, 0, 1, 0);
  EXPECT_DOUBLE_EQ(c.at(10).recall(), 1.0);     // no positives
  EXPECT_DOUBLE_EQ(c.at(10).precision(), 1.0);  // no detections
}

TEST(CellMetric, ToleranceIsASquareWindowClippedAtTheBorder) {
  // 6 x 6, label at (row 2, col 2): (0, 0) is 2 cells away diagonally (near),
  // (5, 5) is 3 away (far), (2, 5) is 3 away in x (far).
  cv::Mat det(6, 6, CV_32S, cv::Scalar(0)), obs(6, 6, CV_32S, cv::Scalar(1));
  cv::Mat gt(6, 6, CV_32S, cv::Scalar(0));
  gt.at<int>(2, 2) = 1;
  det.at<int>(0, 0) = 1;
  det.at<int>(5, 5) = 1;
  det.at<int>(2, 5) = 1;
  const CellCurve c = cell_curve(det, obs, gt);
  expect_counts(c.at(50), 1, 2, 32, 1);  // label cell itself not detected: FN
}

TEST(CellMetric, ExactRatioComparison) {
  // 1 / 3 = 33.33 %: passes T_c 33, fails 34; 1 / 4 = 25 % passes 25 exactly.
  const cv::Mat det = (cv::Mat_<int>(1, 2) << 1, 1);
  const cv::Mat obs = (cv::Mat_<int>(1, 2) << 3, 4);
  const cv::Mat gt = (cv::Mat_<int>(1, 2) << 1, 1);
  const CellCurve c = cell_curve(det, obs, gt, {0});
  expect_counts(c.at(25), 2, 0, 0, 0);
  expect_counts(c.at(26), 1, 0, 0, 1);
  expect_counts(c.at(33), 1, 0, 0, 1);
  expect_counts(c.at(34), 0, 0, 0, 2);
  // The 2012 .map files read back as doubles give the same counts.
  cv::Mat det64, obs64, gt64;
  det.convertTo(det64, CV_64F), obs.convertTo(obs64, CV_64F), gt.convertTo(gt64, CV_64F);
  const CellCurve d = cell_curve(det64, obs64, gt64, {0});
  for (int t = 1; t <= 100; ++t) EXPECT_EQ(c.at(t), d.at(t));
}

TEST(CellMetric, CurvesSumOverScenes) {
  Row g;
  CellCurve sum = cell_curve(g.det, g.obs, g.gt);
  sum += cell_curve(g.det, g.obs, g.gt);
  expect_counts(sum.at(31), 4, 4, 6, 2);
}

TEST(CellMetric, DirtyCellsUseTheSameRule) {
  Row g;
  const cv::Mat d = dirty_cells(g.det, g.obs, 30);
  const cv::Mat expected = (cv::Mat_<uchar>(1, 10) << 0, 255, 0, 255, 0, 255, 0, 255, 0, 255);
  EXPECT_EQ(cv::norm(d, expected, cv::NORM_INF), 0.0);
  EXPECT_THROW(dirty_cells(g.det, g.obs, 0), std::invalid_argument);
}

TEST(CellMetric, BadInputIsRefusedWithAReason) {
  Row g;
  EXPECT_THROW(cell_curve(cv::Mat(), g.obs, g.gt), std::invalid_argument);
  EXPECT_THROW(cell_curve(g.det, cv::Mat(1, 9, CV_32S, cv::Scalar(1)), g.gt),
               std::invalid_argument);
  EXPECT_THROW(cell_curve(g.det, g.obs, cv::Mat(2, 10, CV_32S, cv::Scalar(0))),
               std::invalid_argument);
  cv::Mat negative = g.det.clone();
  negative.at<int>(0, 3) = -1;
  EXPECT_THROW(cell_curve(negative, g.obs, g.gt), std::invalid_argument);
  cv::Mat nan(1, 10, CV_64F, cv::Scalar(0));
  nan.at<double>(0, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(cell_curve(g.det, nan, g.gt), std::invalid_argument);
  EXPECT_THROW(cell_curve(cv::Mat(1, 10, CV_32SC2, cv::Scalar(0)), g.obs, g.gt),
               std::invalid_argument);
  EXPECT_THROW(cell_curve(g.det, g.obs, g.gt, {-1}), std::invalid_argument);
  try {
    cell_curve(g.det, cv::Mat(1, 9, CV_32S, cv::Scalar(1)), g.gt);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observations grid is 9x1"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(CellCurve().at(0), std::out_of_range);
  EXPECT_THROW(CellCurve().at(101), std::out_of_range);
}

// A curve made by hand: recall falls and precision rises with T_c.
CellCurve ramp() {
  CellCurve c;
  for (int t = 1; t <= 100; ++t) {
    // positives 100: tp = 100 - t, fn = t; detections of nothing: fp = 100 - t (t < 50), 0 after.
    c.counts[t - 1] = {100 - t, t < 50 ? 100 - 2 * t : 0, 0, t};
  }
  return c;
}

TEST(OperatingPoints, PrecisionAtRecallAndBestF1) {
  const CellCurve c = ramp();
  // recall >= 0.9 for T_c <= 10; precision (100-t)/(200-3t) grows with t: best at 10.
  const auto p = precision_at_recall(c, 0.9);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->cell_threshold, 10);
  EXPECT_DOUBLE_EQ(p->recall, 0.9);
  EXPECT_DOUBLE_EQ(p->precision, 90.0 / 170.0);
  EXPECT_FALSE(precision_at_recall(c, 0.995).has_value());
  // From T_c 50 on precision is 1 and recall (100-t)/100 falls: F1 best at 50 (r 0.5, F1 2/3)
  // unless some T_c < 50 beats it: at t = 49, p = 51/53, r = 0.51 -> F1 0.667; check by scan.
  const CurvePoint b = best_f1(c);
  double best = 0;
  for (int t = 1; t <= 100; ++t) best = std::max(best, c.at(t).f1());
  EXPECT_DOUBLE_EQ(b.f1, best);
  EXPECT_DOUBLE_EQ(c.at(b.cell_threshold).f1(), best);
}

TEST(OperatingPoints, ClosestToCornerPicksTheBetterCurve) {
  CellCurve perfect, poor;
  for (int t = 1; t <= 100; ++t) {
    perfect.counts[t - 1] = {10, 0, 90, 0};
    poor.counts[t - 1] = {5, 5, 85, 5};
  }
  EXPECT_DOUBLE_EQ(distance_to_corner(perfect), 0.0);
  EXPECT_DOUBLE_EQ(distance_to_corner(poor), std::hypot(0.5, 0.5));
  EXPECT_EQ(closest_to_corner({poor, perfect, poor}), 1u);
  EXPECT_THROW(closest_to_corner({}), std::invalid_argument);
}

}  // namespace
}  // namespace dirtflow::stages

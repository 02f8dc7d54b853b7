// Object-level matching on a hand-made 20 x 20 grid of 5 cm cells.
#include "eval/object_metric.h"

#include <gtest/gtest.h>

namespace dirtflow::stages {
namespace {

DirtLabel item(double x, double y, const std::string& name, double half = 0.01) {
  DirtLabel l;
  l.centre = {x, y, 0};
  l.width_end = {x + half, y, 0};
  l.height_end = {x, y + half, 0};
  l.text = name;
  return l;
}

struct Scene {
  GridSpec grid{Eigen::Vector2d(0, 0), 20, 20, 0.05};
  cv::Mat dirty = cv::Mat(20, 20, CV_8U, cv::Scalar(0));
  cv::Mat obs = cv::Mat(20, 20, CV_32S, cv::Scalar(3));
  DirtLabels labels;
  Scene() {
    labels.push_back(item(0.275, 0.275, "green paper snippet"));  // cell (col 5, row 5)
    labels.push_back(item(0.775, 0.275, "pencil lead"));          // cell (15, 5)
    labels.push_back(item(0.275, 0.775, "fuzz"));                 // cell (5, 15), never seen
    labels.push_back(item(5.0, 5.0, "far away crumbs"));          // outside the grid
    obs(cv::Rect(0, 12, 10, 8)).setTo(0);  // cols 0-9, rows 12-19 never observed
    dirty.at<uchar>(7, 7) = 255;           // 2 cells diagonally from the snippet: found
    dirty.at<uchar>(10, 15) = 255;         // 5 rows from the pencil lead: a false alarm
    dirty.at<uchar>(18, 18) = 255;         // a diagonal pair: one region, a false alarm
    dirty.at<uchar>(19, 19) = 255;
    dirty.at<uchar>(15, 5) = 255;  // on the fuzz, but unobserved: ignored
  }
};

TEST(ObjectMetric, FoundMissedUnseenOutsideAndFalseAlarms) {
  Scene s;
  const ObjectResult r = object_metric(s.dirty, s.obs, s.labels, s.grid);
  ASSERT_EQ(r.items.size(), 4u);
  EXPECT_EQ(r.items[0].status, ItemStatus::found);
  EXPECT_EQ(r.items[1].status, ItemStatus::missed);
  EXPECT_EQ(r.items[2].status, ItemStatus::not_observed);
  EXPECT_EQ(r.items[3].status, ItemStatus::outside_grid);
  EXPECT_EQ(r.items[1].name, "pencil lead");
  EXPECT_EQ(r.counts.items, 2);
  EXPECT_EQ(r.counts.found, 1);
  EXPECT_EQ(r.counts.not_observed, 1);
  EXPECT_EQ(r.counts.outside_grid, 1);
  EXPECT_EQ(r.counts.dirty_regions, 3);
  EXPECT_EQ(r.counts.false_alarms, 2);
  EXPECT_NEAR(r.counts.observed_m2, 320 * 0.0025, 1e-12);
  EXPECT_NEAR(r.counts.false_alarms_per_m2(), 2.5, 1e-12);
  EXPECT_DOUBLE_EQ(r.counts.found_fraction(), 0.5);
}

TEST(ObjectMetric, ZeroToleranceNeedsOverlap) {
  Scene s;
  const ObjectResult r = object_metric(s.dirty, s.obs, s.labels, s.grid, LabelRaster::filled, {0});
  EXPECT_EQ(r.counts.found, 0);
  EXPECT_EQ(r.counts.false_alarms, 3);  // the region near the snippet is now about nothing
  s.dirty.at<uchar>(5, 15) = 255;       // on the pencil lead
  const ObjectResult r2 = object_metric(s.dirty, s.obs, s.labels, s.grid, LabelRaster::filled, {0});
  EXPECT_EQ(r2.counts.found, 1);
  EXPECT_EQ(r2.items[1].status, ItemStatus::found);
}

TEST(ObjectMetric, OneRegionOverTwoItemsFindsBoth) {
  GridSpec grid{Eigen::Vector2d(0, 0), 10, 3, 0.05};
  DirtLabels labels{item(0.075, 0.075, "a"), item(0.425, 0.075, "b")};  // cols 1 and 8
  cv::Mat dirty(3, 10, CV_8U, cv::Scalar(0)), obs(3, 10, CV_32S, cv::Scalar(1));
  dirty.row(1).setTo(255);  // one long region
  const ObjectResult r = object_metric(dirty, obs, labels, grid, LabelRaster::filled, {0});
  EXPECT_EQ(r.counts.found, 2);
  EXPECT_EQ(r.counts.dirty_regions, 1);
  EXPECT_EQ(r.counts.false_alarms, 0);
}

TEST(ObjectMetric, CountsSum) {
  Scene s;
  ObjectCounts sum = object_metric(s.dirty, s.obs, s.labels, s.grid).counts;
  sum += object_metric(s.dirty, s.obs, s.labels, s.grid).counts;
  EXPECT_EQ(sum.items, 4);
  EXPECT_EQ(sum.found, 2);
  EXPECT_EQ(sum.false_alarms, 4);
  EXPECT_NEAR(sum.false_alarms_per_m2(), 2.5, 1e-12);
}

TEST(ObjectMetric, BadInput) {
  Scene s;
  EXPECT_THROW(object_metric(cv::Mat(), s.obs, s.labels, s.grid), std::invalid_argument);
  EXPECT_THROW(object_metric(s.dirty, s.obs(cv::Rect(0, 0, 19, 20)).clone(), s.labels, s.grid),
               std::invalid_argument);
  GridSpec other = s.grid;
  other.cols = 21;
  EXPECT_THROW(object_metric(s.dirty, s.obs, s.labels, other), std::invalid_argument);
  DirtLabels bad = s.labels;
  bad[0].centre.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(object_metric(s.dirty, s.obs, bad, s.grid), std::invalid_argument);
  EXPECT_THROW(object_metric(s.dirty, s.obs, s.labels, s.grid, LabelRaster::filled, {-2}),
               std::invalid_argument);
  EXPECT_EQ(to_string(ItemStatus::not_observed), "not_observed");
}

}  // namespace
}  // namespace dirtflow::stages

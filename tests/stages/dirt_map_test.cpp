#include "dirt_map/dirt_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>
#include <stdexcept>

namespace ds = dirtflow::stages;

namespace {

// A camera 1 m above the floor looking straight down, at world (x, y). Bird's-eye view
// 100 x 100 px at 100 px/m: world x in [x - 0.505, x + 0.495], y in [y - 0.495, y + 0.505].
ds::BirdseyeMapping looking_down(double x, double y) {
  ds::BirdseyeMapping m;
  m.plane_rotation = Eigen::Matrix3d::Identity();
  m.plane_origin = Eigen::Vector3d(0, 0, 1.0);
  m.view_centre = Eigen::Vector2d::Zero();
  m.pixels_per_metre = 100.0;
  m.size = {100, 100};
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  m.world_from_camera = Eigen::Isometry3d::Identity();
  m.world_from_camera.linear() = r;
  m.world_from_camera.translation() = Eigen::Vector3d(x, y, 1.0);
  return m;
}

cv::Mat all_valid() { return cv::Mat(100, 100, CV_8UC1, cv::Scalar(255)); }

// Axis-aligned world rectangle [x0, x1] x [y0, y1] as a detection.
ds::WorldDetection rect(double x0, double y0, double x1, double y1) {
  ds::WorldDetection d;
  d.centre = {(x0 + x1) / 2, (y0 + y1) / 2, 0};
  d.corners = {Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x1, y0, 0), Eigen::Vector3d(x1, y1, 0),
               Eigen::Vector3d(x0, y1, 0)};
  d.score = 0.5;
  return d;
}

ds::DirtMapParams fixed_grid() {
  ds::DirtMapParams p;
  p.grow_to_fit = false;
  p.grid.origin = {0, 0};
  p.grid.cols = 40;
  p.grid.rows = 40;
  p.grid.cell = 0.05;
  return p;
}

std::set<std::pair<int, int>> as_set(const std::vector<Eigen::Vector2i>& v) {
  std::set<std::pair<int, int>> s;
  for (const auto& c : v) s.insert({c.x(), c.y()});
  return s;
}

}  // namespace

TEST(DirtMap, EnumsRoundTrip) {
  EXPECT_EQ(ds::parse_footprint("cross"), ds::Footprint::cross);
  EXPECT_EQ(ds::parse_footprint("filled"), ds::Footprint::filled);
  EXPECT_FALSE(ds::parse_footprint("plus").has_value());
  EXPECT_EQ(ds::to_string(ds::Footprint::cross), "cross");
  EXPECT_EQ(ds::parse_observation_rule(ds::to_string(ds::ObservationRule::floor_inliers)),
            ds::ObservationRule::floor_inliers);
  EXPECT_EQ(ds::parse_observation_rule("visible_view"), ds::ObservationRule::visible_view);
  EXPECT_FALSE(ds::parse_observation_rule("all").has_value());
}

TEST(DirtMap, VisibleViewObservesExactlyTheView) {
  ds::DirtMap map(fixed_grid());
  const auto up = map.add_frame({}, looking_down(1.0, 1.0), all_valid());
  ASSERT_TRUE(up.ok) << up.reason;
  EXPECT_EQ(up.cells_observed, 400);
  const cv::Mat& obs = map.observations();
  for (int r = 0; r < 40; ++r)
    for (int c = 0; c < 40; ++c) {
      const bool inside = c >= 10 && c < 30 && r >= 10 && r < 30;
      ASSERT_EQ(obs.at<int>(r, c), inside ? 1 : 0) << c << "," << r;
    }
}

TEST(DirtMap, DetectionSeenInKOfNFrames) {
  ds::DirtMap map(fixed_grid());
  const auto d = rect(1.01, 1.01, 1.09, 1.04);  // cells (20, 20) and (21, 20)
  const int n = 5;
  for (int f = 0; f < n; ++f) {
    ds::WorldDetections dets;
    if (f % 2 == 0) dets.push_back(d);  // frames 0, 2, 4
    ASSERT_TRUE(map.add_frame(dets, looking_down(1.0, 1.0), all_valid()).ok);
  }
  EXPECT_EQ(map.frames(), n);
  EXPECT_EQ(map.detections().at<int>(20, 20), 3);
  EXPECT_EQ(map.detections().at<int>(20, 21), 3);
  EXPECT_EQ(map.observations().at<int>(20, 20), n);
  EXPECT_EQ(cv::countNonZero(map.detections()), 2);
  EXPECT_NEAR(map.ratio().at<float>(20, 20), 0.6, 1e-6);
  EXPECT_TRUE(std::isnan(map.ratio().at<float>(0, 0)));
  EXPECT_EQ(cv::countNonZero(map.dirty()), 2);
  EXPECT_EQ(map.dirty().at<uint8_t>(20, 21), 255);

  auto p = fixed_grid();
  p.dirty_ratio = 0.7;
  ds::DirtMap strict(p);
  for (int f = 0; f < n; ++f)
    strict.add_frame(f % 2 == 0 ? ds::WorldDetections{d} : ds::WorldDetections{},
                     looking_down(1.0, 1.0), all_valid());
  EXPECT_EQ(cv::countNonZero(strict.dirty()), 0);
}

TEST(DirtMap, TwoDetectionsInOneCellCountTwice) {
  ds::DirtMap map(fixed_grid());
  map.add_frame({rect(1.01, 1.01, 1.02, 1.02), rect(1.03, 1.03, 1.04, 1.04)},
                looking_down(1.0, 1.0), all_valid());
  EXPECT_EQ(map.detections().at<int>(20, 20), 2);
  EXPECT_EQ(map.observations().at<int>(20, 20), 1);
}

TEST(DirtMap, CrossVersusFilledFootprint) {
  // 0.3 m x 0.2 m centred on the centre of cell (20, 20): cols 17..23, rows 18..22.
  const auto d = rect(0.875, 0.925, 1.175, 1.125);
  ds::DirtMap filled(fixed_grid());
  EXPECT_EQ(filled.footprint_cells(d).size(), 35u);
  auto p = fixed_grid();
  p.footprint = ds::Footprint::cross;
  ds::DirtMap cross(p);
  const auto cc = as_set(cross.footprint_cells(d));
  EXPECT_EQ(cc.size(), 7u + 5u - 1u);
  for (int c = 17; c <= 23; ++c) EXPECT_TRUE(cc.count({c, 20})) << c;
  for (int r = 18; r <= 22; ++r) EXPECT_TRUE(cc.count({20, r})) << r;
  EXPECT_FALSE(cc.count({17, 18}));

  // A big cross never exceeds 21 cells.
  EXPECT_LE(cross.footprint_cells(rect(0.1, 0.1, 1.9, 1.9)).size(), 21u);

  cross.add_frame({d}, looking_down(1.0, 1.0), all_valid());
  EXPECT_EQ(cv::countNonZero(cross.detections()), 11);
}

TEST(DirtMap, FilledRotatedFootprintCoversTheRectangle) {
  ds::DirtMap map(fixed_grid());
  const double a = 30.0 * M_PI / 180.0;
  const Eigen::Vector2d c(1.0, 1.0), u(std::cos(a) * 0.2, std::sin(a) * 0.2),
      v(-std::sin(a) * 0.07, std::cos(a) * 0.07);
  ds::WorldDetection d;
  d.centre = {c.x(), c.y(), 0};
  const Eigen::Vector2d k[4] = {c - u - v, c + u - v, c + u + v, c - u + v};
  for (int i = 0; i < 4; ++i) d.corners[i] = {k[i].x(), k[i].y(), 0};
  const auto cells = as_set(map.footprint_cells(d));
  // Every cell holding a point of the rectangle is in the footprint ...
  std::set<std::pair<int, int>> sampled;
  for (double s = -1; s <= 1; s += 0.01)
    for (double t = -1; t <= 1; t += 0.01) {
      const auto cell = map.grid().cell_of(c + s * u + t * v);
      ASSERT_TRUE(cell.has_value());
      sampled.insert({cell->x(), cell->y()});
    }
  for (const auto& s : sampled) EXPECT_TRUE(cells.count(s)) << s.first << "," << s.second;
  // ... and nothing more than cells the sampling only just missed.
  EXPECT_LE(cells.size(), sampled.size() + 2);
  EXPECT_FALSE(cells.count({20 + 6, 20 - 4}));
}

TEST(DirtMap, ReferenceObservationRuleCountsOutsideTheView) {
  // Floor points in the camera frame: one under the view centre, one 0.8 m to the side (outside
  // the 1 m x 1 m bird's-eye view), one NaN, one masked out.
  cv::Mat pts(1, 4, CV_32FC3);
  pts.at<cv::Vec3f>(0, 0) = {0.0f, 0.0f, 1.0f};  // world (1.0, 1.0) -> cell (20, 20)
  pts.at<cv::Vec3f>(0, 1) = {0.8f, 0.0f, 1.0f};  // world (1.8, 1.0) -> cell (36, 20)
  pts.at<cv::Vec3f>(0, 2) = {NAN, NAN, NAN};
  pts.at<cv::Vec3f>(0, 3) = {0.0f, -0.5f, 1.0f};  // world (1.0, 1.5) -> cell (20, 30), masked
  cv::Mat mask(1, 4, CV_8UC1, cv::Scalar(255));
  mask.at<uint8_t>(0, 3) = 0;

  auto p = fixed_grid();
  p.observations = ds::ObservationRule::floor_inliers;
  ds::DirtMap ref(p);
  const auto up = ref.add_frame({}, looking_down(1.0, 1.0), {}, pts, mask);
  ASSERT_TRUE(up.ok) << up.reason;
  EXPECT_EQ(up.cells_observed, 2);
  EXPECT_EQ(ref.observations().at<int>(20, 36), 1);
  EXPECT_EQ(ref.observations().at<int>(20, 20), 1);
  EXPECT_EQ(ref.observations().at<int>(30, 20), 0);

  ds::DirtMap vis(fixed_grid());
  vis.add_frame({}, looking_down(1.0, 1.0), all_valid(), pts, mask);
  EXPECT_EQ(vis.observations().at<int>(20, 36), 0);
}

TEST(DirtMap, InvalidPartOfTheViewIsNotObserved) {
  ds::DirtMap map(fixed_grid());
  cv::Mat valid = all_valid();
  valid(cv::Rect(0, 0, 50, 100)).setTo(0);  // left half (world x < 0.995) invalid
  map.add_frame({}, looking_down(1.0, 1.0), valid);
  EXPECT_EQ(map.observations().at<int>(20, 15), 0);
  EXPECT_EQ(map.observations().at<int>(20, 25), 1);
  EXPECT_EQ(cv::countNonZero(map.observations()), 200);
}

TEST(DirtMap, HistoryWindowForgetsACleanedSpot) {
  auto p = fixed_grid();
  p.history_frames = 4;
  ds::DirtMap map(p);
  const auto d = rect(1.01, 1.01, 1.04, 1.04);
  for (int f = 0; f < 4; ++f) map.add_frame({d}, looking_down(1.0, 1.0), all_valid());
  EXPECT_EQ(map.dirty().at<uint8_t>(20, 20), 255);
  EXPECT_NEAR(map.history_fraction().at<float>(20, 20), 1.0, 1e-6);
  // Cleaned: 2 clean frames -> 2 of 4 still dirty; 3 -> 1 of 4 = 25 %, not > 25 %: clean.
  map.add_frame({}, looking_down(1.0, 1.0), all_valid());
  map.add_frame({}, looking_down(1.0, 1.0), all_valid());
  EXPECT_EQ(map.dirty().at<uint8_t>(20, 20), 255);
  map.add_frame({}, looking_down(1.0, 1.0), all_valid());
  EXPECT_EQ(map.dirty().at<uint8_t>(20, 20), 0);
  // The counters keep everything: 4 of 7.
  EXPECT_EQ(map.detections().at<int>(20, 20), 4);
  EXPECT_EQ(map.observations().at<int>(20, 20), 7);

  ds::DirtMap plain(fixed_grid());
  EXPECT_TRUE(plain.history_fraction().empty());
}

TEST(DirtMap, GrowthKeepsCounts) {
  ds::DirtMapParams p;  // grow_to_fit from an empty grid
  p.grow_margin_m = 0.5;
  ds::DirtMap map(p);
  EXPECT_TRUE(map.grid().empty());
  const auto d = rect(1.01, 1.01, 1.04, 1.04);
  const Eigen::Vector2d spot(1.025, 1.025);
  auto up = map.add_frame({d}, looking_down(1.0, 1.0), all_valid());
  ASSERT_TRUE(up.ok) << up.reason;
  EXPECT_TRUE(up.grid_grew);
  const ds::GridSpec g1 = map.grid();
  ASSERT_FALSE(g1.empty());
  EXPECT_NEAR(std::remainder(g1.origin.x(), 0.05), 0.0, 1e-9);  // snapped origin
  const auto c1 = g1.cell_of(spot);
  ASSERT_TRUE(c1.has_value());
  EXPECT_EQ(map.detections().at<int>(c1->y(), c1->x()), 1);
  const int total_obs = cv::sum(map.observations())[0];

  // Same view again: no growth.
  up = map.add_frame({}, looking_down(1.0, 1.0), all_valid());
  EXPECT_FALSE(up.grid_grew);
  // Far away in -x, +y: grows both ways, the old counts move with the world.
  up = map.add_frame({}, looking_down(-3.0, 6.0), all_valid());
  ASSERT_TRUE(up.ok) << up.reason;
  EXPECT_TRUE(up.grid_grew);
  const ds::GridSpec g2 = map.grid();
  EXPECT_LT(g2.origin.x(), g1.origin.x());
  EXPECT_GT(g2.cols, g1.cols);
  EXPECT_GT(g2.rows, g1.rows);
  const auto c2 = g2.cell_of(spot);
  ASSERT_TRUE(c2.has_value());
  EXPECT_EQ(map.detections().at<int>(c2->y(), c2->x()), 1);
  EXPECT_EQ(map.observations().at<int>(c2->y(), c2->x()), 2);
  EXPECT_EQ(cv::sum(map.observations())[0], 2 * total_obs + 400);
  EXPECT_EQ(map.observations().at<int>(g2.cell_of({-3.0, 6.0})->y(), g2.cell_of({-3.0, 6.0})->x()),
            1);
}

TEST(DirtMap, GrowthBeyondMaxExtentIsRefused) {
  ds::DirtMapParams p;
  p.max_extent_m = 20;
  ds::DirtMap map(p);
  ASSERT_TRUE(map.add_frame({}, looking_down(1.0, 1.0), all_valid()).ok);
  const auto up = map.add_frame({}, looking_down(500.0, 1.0), all_valid());
  EXPECT_FALSE(up.ok);
  EXPECT_NE(up.reason.find("max_extent_m"), std::string::npos);
  EXPECT_EQ(map.frames(), 1);
}

TEST(DirtMap, OutOfGridDetectionsIgnored) {
  ds::DirtMap map(fixed_grid());
  ds::WorldDetection nan_det = rect(1, 1, 1.02, 1.02);
  nan_det.corners[2].x() = NAN;
  const auto up = map.add_frame({rect(100, 100, 100.1, 100.1), rect(1.96, 1.0, 2.2, 1.04), nan_det},
                                looking_down(1.0, 1.0), all_valid());
  ASSERT_TRUE(up.ok);
  EXPECT_EQ(up.detections_ignored, 2);
  EXPECT_EQ(up.detections_used, 1);
  EXPECT_NE(up.reason.find("ignored"), std::string::npos);
  // The straddling one touches only the grid's last column.
  EXPECT_EQ(cv::countNonZero(map.detections()), 1);
  EXPECT_EQ(map.detections().at<int>(20, 39), 1);
  // A view entirely outside a fixed grid observes nothing, without error.
  const auto far = map.add_frame({}, looking_down(50.0, 50.0), all_valid());
  EXPECT_TRUE(far.ok);
  EXPECT_EQ(far.cells_observed, 0);
}

TEST(DirtMap, BadFramesGiveReasons) {
  ds::DirtMap map(fixed_grid());
  auto m = looking_down(1, 1);
  m.world_from_camera.translation().x() = NAN;
  auto up = map.add_frame({}, m, all_valid());
  EXPECT_FALSE(up.ok);
  EXPECT_NE(up.reason.find("pose"), std::string::npos);

  up = map.add_frame({}, looking_down(1, 1), cv::Mat(50, 50, CV_8UC1, cv::Scalar(1)));
  EXPECT_FALSE(up.ok);
  EXPECT_NE(up.reason.find("differs"), std::string::npos);
  up = map.add_frame({}, looking_down(1, 1), {});
  EXPECT_FALSE(up.ok);
  EXPECT_NE(up.reason.find("valid mask"), std::string::npos);

  m = looking_down(1, 1);
  m.pixels_per_metre = 0;
  EXPECT_FALSE(map.add_frame({}, m, all_valid()).ok);
  m = looking_down(1, 1);
  m.plane_rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  up = map.add_frame({}, m, all_valid());
  EXPECT_FALSE(up.ok);
  EXPECT_NE(up.reason.find("vertical"), std::string::npos);

  auto p = fixed_grid();
  p.observations = ds::ObservationRule::floor_inliers;
  ds::DirtMap ref(p);
  up = ref.add_frame({}, looking_down(1, 1), {});
  EXPECT_FALSE(up.ok);
  EXPECT_NE(up.reason.find("floor points"), std::string::npos);
  EXPECT_EQ(map.frames(), 0);
  EXPECT_EQ(cv::countNonZero(map.observations()), 0);
}

TEST(DirtMap, ValidateRejectsOutOfRange) {
  EXPECT_EQ(ds::DirtMapParams{}.validate(), "");
  EXPECT_EQ(ds::DirtMapParams::reference().validate(), "");
  ds::DirtMapParams p;
  p.dirty_ratio = 0;
  EXPECT_NE(p.validate().find("dirty_ratio"), std::string::npos);
  p = {};
  p.history_frames = 65;
  EXPECT_NE(p.validate().find("history_frames"), std::string::npos);
  p = {};
  p.grow_to_fit = false;
  EXPECT_NE(p.validate().find("grid"), std::string::npos);
  EXPECT_THROW(ds::DirtMap{p}, std::invalid_argument);
  p = {};
  p.cell = -1;
  EXPECT_NE(p.validate().find("cell"), std::string::npos);
}

// A cell seen in fewer than min_observations frames stays undecided: not dirty, and reported as
// not observed (what the writers and the evaluation use), however many of its few observations
// held a detection. Cell A (20, 20) is seen in all 6 frames, cell B (11, 20) only in the first 2
// (the view then moves right, to x in [0.995, 1.995]).
TEST(DirtMap, MinObservationsLeavesRarelySeenCellsUndecided) {
  const auto run = [](int min_observations) {
    auto p = fixed_grid();
    p.dirty_ratio = 0.5;
    p.min_observations = min_observations;
    auto map = std::make_unique<ds::DirtMap>(p);
    const auto a = rect(1.01, 1.01, 1.04, 1.04), b = rect(0.56, 1.01, 0.59, 1.04);
    for (int f = 0; f < 6; ++f) {
      ds::WorldDetections dets;
      if (f % 2 == 0) dets.push_back(a);  // A in frames 0, 2, 4: 3 of 6
      if (f < 2) dets.push_back(b);       // B in frames 0, 1: 2 of 2
      const auto view = f < 2 ? looking_down(1.0, 1.0) : looking_down(1.5, 1.0);
      EXPECT_TRUE(map->add_frame(dets, view, all_valid()).ok);
    }
    return map;
  };
  const auto strict = run(4);
  EXPECT_EQ(strict->observations().at<int>(20, 20), 6);
  EXPECT_EQ(strict->observations().at<int>(20, 11), 2);  // the raw counter is kept
  EXPECT_EQ(strict->decided_observations().at<int>(20, 20), 6);
  EXPECT_EQ(strict->decided_observations().at<int>(20, 11), 0);
  EXPECT_EQ(strict->dirty().at<uint8_t>(20, 20), 255);
  EXPECT_EQ(strict->dirty().at<uint8_t>(20, 11), 0);
  EXPECT_NEAR(strict->ratio().at<float>(20, 20), 0.5, 1e-6);
  EXPECT_TRUE(std::isnan(strict->ratio().at<float>(20, 11)));

  const auto lenient = run(1);  // the reference: every observed cell decides
  EXPECT_EQ(lenient->dirty().at<uint8_t>(20, 11), 255);
  EXPECT_EQ(lenient->decided_observations().at<int>(20, 11), 2);
  EXPECT_NEAR(lenient->ratio().at<float>(20, 11), 1.0, 1e-6);
}

// A detection whose rectangle pokes out of the view (cols 28..31; the view ends at col 29)
// counts in the cells it was not seen in only without detections_need_observation.
TEST(DirtMap, DetectionsNeedObservationKeepsCountsWithinTheView) {
  for (bool need : {false, true}) {
    auto p = fixed_grid();
    p.detections_need_observation = need;
    ds::DirtMap map(p);
    ASSERT_TRUE(
        map.add_frame({rect(1.42, 1.01, 1.56, 1.04)}, looking_down(1.0, 1.0), all_valid()).ok);
    for (int c = 28; c <= 31; ++c) {
      const bool observed = c <= 29;
      EXPECT_EQ(map.observations().at<int>(20, c), observed ? 1 : 0) << c;
      EXPECT_EQ(map.detections().at<int>(20, c), observed || !need ? 1 : 0)
          << c << " need " << need;
    }
  }
}

TEST(DirtMap, MinObservationsMustBePositive) {
  auto p = fixed_grid();
  p.min_observations = 0;
  EXPECT_NE(p.validate().find("min_observations must be >= 1"), std::string::npos) << p.validate();
  EXPECT_THROW(ds::DirtMap{p}, std::invalid_argument);
}

// view_margin 0.1 m = 10 px: a cell is observed only where its centre pixel lies at least 10 px
// inside the view (pixels 10..89; the view's cells 10..29 have centres at pixels 3, 8, ..., 98),
// and a detection in the band is dropped even without detections_need_observation.
TEST(DirtMap, ViewMarginLeavesTheBandAlongTheViewEdgeUnobserved) {
  auto p = fixed_grid();
  p.view_margin = 0.1;
  ds::DirtMap map(p);
  const auto up = map.add_frame({rect(1.01, 1.01, 1.04, 1.04), rect(1.41, 1.01, 1.49, 1.04)},
                                looking_down(1.0, 1.0), all_valid());
  ASSERT_TRUE(up.ok) << up.reason;
  EXPECT_EQ(up.cells_observed, 16 * 16);
  const cv::Mat& obs = map.observations();
  for (int c = 10; c < 30; ++c) {
    const bool core = c >= 12 && c <= 27;
    EXPECT_EQ(obs.at<int>(20, c), core ? 1 : 0) << c;
    EXPECT_EQ(obs.at<int>(c, 20), core ? 1 : 0) << c;
  }
  EXPECT_EQ(map.detections().at<int>(20, 20), 1);  // well inside
  EXPECT_EQ(map.detections().at<int>(20, 28), 0);  // in the band
  EXPECT_EQ(map.detections().at<int>(20, 29), 0);
  EXPECT_EQ(cv::countNonZero(map.detections()), 1);

  // The part of the view that is not floor has an edge too.
  ds::DirtMap half(p);
  cv::Mat valid = all_valid();
  valid(cv::Rect(0, 0, 50, 100)).setTo(0);  // pixels 0..49 invalid: the core starts at 60
  half.add_frame({}, looking_down(1.0, 1.0), valid);
  EXPECT_EQ(half.observations().at<int>(20, 21), 0);  // centre pixel 58
  EXPECT_EQ(half.observations().at<int>(20, 22), 1);  // centre pixel 63
}

TEST(DirtMap, ViewMarginIsCheckedAndNeedsTheVisibleViewRule) {
  auto p = fixed_grid();
  p.view_margin = -0.01;
  EXPECT_NE(p.validate().find("view_margin must be >= 0 m"), std::string::npos) << p.validate();
  p.view_margin = 0.05;
  p.observations = ds::ObservationRule::floor_inliers;
  EXPECT_NE(p.validate().find("view_margin needs observations: visible_view"), std::string::npos)
      << p.validate();
}

TEST(DirtMap, CommonSpotsDoNotCountAndARareOneDoes) {
  // One square metre of floor seen in 5 frames: 12 spots of the floor's own dark-brown speck
  // colour, 20 cm apart, and one yellow item.
  auto spot = [](double x, double y, const Eigen::Vector3f& colour) {
    ds::WorldDetection d = rect(x - 0.01, y - 0.01, x + 0.01, y + 0.01);
    d.colour_difference = colour;
    return d;
  };
  const Eigen::Vector3f speck(-8.0f, -1.0f, -4.0f), yellow(20.0f, -15.0f, 25.0f);
  ds::WorldDetections frame;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) frame.push_back(spot(0.625 + 0.2 * i, 0.625 + 0.25 * j, speck));
  frame.push_back(spot(1.375, 1.375, yellow));
  const ds::WorldDetection item = frame.back();

  auto map_with = [&](double density) {
    ds::DirtMapParams p = fixed_grid();
    p.dirty_ratio = 0.5;
    p.common_spot_density = density;  // per m^2; the floor seen is 1 m^2
    p.spot_colour_distance = 6.0;
    p.spot_separation_m = 0.15;
    auto map = std::make_unique<ds::DirtMap>(p);
    for (int f = 0; f < 5; ++f) {
      const auto up = map->add_frame(frame, looking_down(1.0, 1.0), all_valid());
      EXPECT_TRUE(up.ok) << up.reason;
    }
    return map;
  };
  auto dirty_at = [](const ds::DirtMap& map, const ds::WorldDetection& d) {
    const auto cell = map.grid().cell_of(d.centre.head<2>());
    return map.dirty().at<std::uint8_t>(cell->y(), cell->x()) != 0;
  };

  const auto off = map_with(0.0);
  EXPECT_EQ(cv::countNonZero(off->dirty()), 13);
  EXPECT_EQ(cv::countNonZero(off->common_spots()), 0);

  // Each speck has 11 of its colour elsewhere: common when 5 per m^2 are, the item is not.
  const auto on = map_with(5.0);
  EXPECT_EQ(cv::countNonZero(on->dirty()), 1);
  EXPECT_TRUE(dirty_at(*on, item));
  EXPECT_FALSE(dirty_at(*on, frame.front()));
  EXPECT_EQ(cv::countNonZero(on->common_spots()), 12);
  // The counters are kept; only what counts as dirt changes.
  EXPECT_EQ(cv::countNonZero(on->detections()), 13);
  EXPECT_EQ(cv::countNonZero(on->dirt_detections()), 1);
  EXPECT_EQ(cv::countNonZero(on->ratio() > 0), 1);

  // Needing 12 per m^2, 11 others are not common.
  EXPECT_EQ(cv::countNonZero(map_with(12.0)->dirty()), 13);
}

TEST(DirtMap, CommonSpotTestWithAreasKeepsALargeItemOfTheSpecksColour) {
  // One square metre seen in 5 frames: 12 specks of 2 x 2 cm and one 6 x 6 cm item of the same
  // colour (a brown paper snippet on wood with brown specks), at least 20 cm from every speck.
  auto spot = [](double x, double y, double half_size) {
    ds::WorldDetection d = rect(x - half_size, y - half_size, x + half_size, y + half_size);
    d.area_m2 = 4 * half_size * half_size;
    d.colour_difference = Eigen::Vector3f(-8.0f, -1.0f, -4.0f);
    return d;
  };
  ds::WorldDetections frame;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) frame.push_back(spot(0.625 + 0.2 * i, 0.625 + 0.25 * j, 0.01));
  frame.push_back(spot(1.35, 1.38, 0.03));
  const ds::WorldDetection item = frame.back();

  auto map_with = [&](double area_ratio) {
    ds::DirtMapParams p = fixed_grid();
    p.dirty_ratio = 0.5;
    p.common_spot_density = 5.0;
    p.spot_area_ratio = area_ratio;
    auto map = std::make_unique<ds::DirtMap>(p);
    for (int f = 0; f < 5; ++f)
      EXPECT_TRUE(map->add_frame(frame, looking_down(1.0, 1.0), all_valid()).ok);
    return map;
  };
  auto common_at = [](const ds::DirtMap& map, const ds::WorldDetection& d) {
    const auto cell = map.grid().cell_of(d.centre.head<2>());
    return map.common_spots().at<std::uint8_t>(cell->y(), cell->x()) != 0;
  };

  // By colour alone the item is one more speck.
  const auto any_size = map_with(0.0);
  EXPECT_TRUE(common_at(*any_size, item));
  EXPECT_TRUE(common_at(*any_size, frame.front()));
  // Specks of a ninth of its area are not like it; the specks stay common among themselves.
  const auto sized = map_with(0.5);
  EXPECT_FALSE(common_at(*sized, item));
  EXPECT_TRUE(common_at(*sized, frame.front()));
  const auto cell = sized->grid().cell_of(item.centre.head<2>());
  EXPECT_NE(sized->dirty().at<std::uint8_t>(cell->y(), cell->x()), 0);
  // Up to their own area, the specks are like each other.
  EXPECT_TRUE(common_at(*map_with(0.9), frame.front()));

  ds::DirtMapParams bad = fixed_grid();
  bad.spot_area_ratio = -0.5;
  EXPECT_NE(bad.validate().find("spot_area_ratio must be >= 0"), std::string::npos);
}

TEST(DirtMap, CommonSpotTestLeavesDetectionsWithoutAColourAndIsChecked) {
  ds::DirtMapParams p = fixed_grid();
  p.common_spot_density = 0.5;
  ds::DirtMap map(p);
  ds::WorldDetections frame;
  for (int i = 0; i < 4; ++i) frame.push_back(rect(0.61 + 0.2 * i, 0.61, 0.63 + 0.2 * i, 0.63));
  ASSERT_TRUE(map.add_frame(frame, looking_down(1.0, 1.0), all_valid()).ok);
  EXPECT_EQ(cv::countNonZero(map.dirty()), 4);  // no colours: nothing to call common

  ds::DirtMapParams bad = fixed_grid();
  bad.common_spot_density = -1;
  bad.spot_colour_distance = 0;
  bad.spot_separation_m = std::nan("");
  const std::string e = bad.validate();
  EXPECT_NE(e.find("common_spot_density must be >= 0"), std::string::npos) << e;
  EXPECT_NE(e.find("spot_colour_distance must be > 0"), std::string::npos) << e;
  EXPECT_NE(e.find("spot_separation_m must be >= 0"), std::string::npos) << e;
}

#include "threshold/dirt_blobs.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ds = dirtflow::stages;

namespace {

void fill_rotated(cv::Mat& img, const cv::RotatedRect& r, float v) {
  cv::Point2f p[4];
  r.points(p);
  std::vector<cv::Point> poly;
  for (auto& q : p) poly.emplace_back(cvRound(q.x), cvRound(q.y));
  cv::fillConvexPoly(img, poly, cv::Scalar(v));
}

// Angle-independent description of a rotated rectangle: long side, short side, direction of
// the long side in [0, 180) degrees.
struct Shape {
  double longer, shorter, angle;
};
Shape shape(const cv::RotatedRect& r) {
  double w = r.size.width, h = r.size.height, a = r.angle;
  if (w < h) {
    std::swap(w, h);
    a += 90;
  }
  a = std::fmod(std::fmod(a, 180.0) + 180.0, 180.0);
  return {w, h, a};
}
double angle_diff(double a, double b) {
  double d = std::fabs(a - b);
  return std::min(d, 180.0 - d);
}

}  // namespace

TEST(Threshold, AxisAlignedRectangle) {
  cv::Mat d(200, 300, CV_32FC1, cv::Scalar(0.05f));
  d(cv::Rect(100, 50, 40, 20)).setTo(0.5f);  // pixels x 100..139, y 50..69
  d.at<float>(60, 120) = 0.9f;
  const auto blobs = ds::find_dirt_blobs(d, {}, {});
  ASSERT_EQ(blobs.size(), 1u);
  const ds::DirtBlob& b = blobs[0];
  EXPECT_NEAR(b.rect.center.x, 119.5, 1e-4);
  EXPECT_NEAR(b.rect.center.y, 59.5, 1e-4);
  const Shape s = shape(b.rect);
  EXPECT_NEAR(s.longer, 40.0, 1e-4);  // pixel-area rectangle: exactly the 40 x 20 pixels
  EXPECT_NEAR(s.shorter, 20.0, 1e-4);
  EXPECT_NEAR(angle_diff(s.angle, 0.0), 0.0, 1e-3);
  EXPECT_EQ(b.area_px, 800.0);
  EXPECT_FLOAT_EQ(b.peak, 0.9f);
  EXPECT_NEAR(b.mean, (799 * 0.5 + 0.9) / 800.0, 1e-6);
  EXPECT_FALSE(b.hole);

  // Reference rectangles span the pixel centres only.
  auto ref = ds::DirtThresholdParams::reference();
  ref.dirt_threshold = 0.15;
  const auto rb = ds::find_dirt_blobs(d, {}, ref);
  ASSERT_EQ(rb.size(), 1u);
  EXPECT_NEAR(shape(rb[0].rect).longer, 39.0, 1e-4);
  EXPECT_NEAR(shape(rb[0].rect).shorter, 19.0, 1e-4);
}

TEST(Threshold, RotatedRectangles) {
  for (double angle : {0.0, 20.0, 45.0, 70.0, 110.0, 160.0}) {
    cv::Mat d(400, 400, CV_32FC1, cv::Scalar(0.0f));
    const cv::RotatedRect truth({200.0f, 180.0f}, {80.0f, 30.0f}, static_cast<float>(angle));
    fill_rotated(d, truth, 0.6f);
    const auto blobs = ds::find_dirt_blobs(d, {}, {});
    ASSERT_EQ(blobs.size(), 1u) << angle;
    const Shape s = shape(blobs[0].rect);
    EXPECT_NEAR(blobs[0].rect.center.x, 200.0, 1.0) << angle;
    EXPECT_NEAR(blobs[0].rect.center.y, 180.0, 1.0) << angle;
    EXPECT_NEAR(s.longer, 80.0, 2.5) << angle;  // rasterisation: about 1 px per side
    EXPECT_NEAR(s.shorter, 30.0, 2.5) << angle;
    EXPECT_LT(angle_diff(s.angle, angle), 2.0) << angle;
    EXPECT_NEAR(blobs[0].area_px, 80.0 * 30.0, 0.06 * 80 * 30) << angle;
  }
}

TEST(Threshold, ThresholdIsStrict) {
  cv::Mat d(50, 50, CV_32FC1, cv::Scalar(0.0f));
  d(cv::Rect(10, 10, 5, 5)).setTo(0.15f);  // equal to T_d: not dirt
  d(cv::Rect(30, 30, 5, 5)).setTo(0.151f);
  const auto blobs = ds::find_dirt_blobs(d, {}, {});
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].rect.center.x, 32.0, 1e-4);
}

TEST(Threshold, MinAreaFilter) {
  cv::Mat d(100, 100, CV_32FC1, cv::Scalar(0.0f));
  d.at<float>(10, 10) = 1.0f;             // 1 px
  d(cv::Rect(30, 30, 2, 1)).setTo(1.0f);  // 2 px
  d(cv::Rect(50, 50, 2, 2)).setTo(1.0f);  // 4 px
  d(cv::Rect(70, 70, 5, 5)).setTo(1.0f);  // 25 px
  ds::DirtThresholdParams p;
  EXPECT_EQ(ds::find_dirt_blobs(d, {}, p).size(), 2u);  // default min 4 px
  p.min_area_px = 0;
  const auto all = ds::find_dirt_blobs(d, {}, p);
  ASSERT_EQ(all.size(), 4u);
  // A single pixel is a 1 x 1 px rectangle with the pixel-area rule.
  for (const auto& b : all)
    if (b.area_px == 1) {
      EXPECT_NEAR(b.rect.size.width, 1.0, 1e-5);
      EXPECT_NEAR(b.rect.size.height, 1.0, 1e-5);
    }
  p.min_area_px = 5;
  const auto big = ds::find_dirt_blobs(d, {}, p);
  ASSERT_EQ(big.size(), 1u);
  EXPECT_EQ(big[0].area_px, 25);
}

// Hysteresis: T_d decides which blobs there are, extent_fraction * T_d how far each reaches.
TEST(Threshold, ExtentFractionGrowsBlobsThatPassTdAndAddsNone) {
  cv::Mat d(100, 100, CV_32FC1, cv::Scalar(0.0f));
  // An item: a core of 0.5 (10 x 10) in a fringe of 0.2 (20 x 20 in all).
  d(cv::Rect(10, 10, 20, 20)).setTo(0.2f);
  d(cv::Rect(15, 15, 10, 10)).setTo(0.5f);
  // A spot that never passes T_d = 0.3: 0.2 only.
  d(cv::Rect(60, 60, 12, 12)).setTo(0.2f);
  // Above T_d but with nothing around it.
  d(cv::Rect(60, 20, 6, 6)).setTo(0.4f);
  ds::DirtThresholdParams p;
  p.dirt_threshold = 0.3;
  const auto plain = ds::find_dirt_blobs(d, {}, p);
  ASSERT_EQ(plain.size(), 2u);
  p.extent_fraction = 0.5;  // extent above 0.15
  const auto grown = ds::find_dirt_blobs(d, {}, p);
  ASSERT_EQ(grown.size(), 2u);
  auto blob_at = [](const std::vector<ds::DirtBlob>& blobs, float x) {
    return *std::min_element(blobs.begin(), blobs.end(), [x](const auto& a, const auto& b) {
      return std::fabs(a.rect.center.x - x) < std::fabs(b.rect.center.x - x);
    });
  };
  EXPECT_EQ(blob_at(plain, 19.5f).area_px, 100);
  EXPECT_EQ(blob_at(grown, 19.5f).area_px, 400);
  EXPECT_NEAR(shape(blob_at(grown, 19.5f).rect).longer, 20.0, 1e-4);
  EXPECT_FLOAT_EQ(blob_at(grown, 19.5f).peak, 0.5f);
  EXPECT_EQ(blob_at(plain, 62.5f).area_px, 36);
  EXPECT_EQ(blob_at(grown, 62.5f).area_px, 36);
  // The spot that never passes T_d stays out however low the extent goes.
  p.extent_fraction = 0.1;
  for (const auto& b : ds::find_dirt_blobs(d, {}, p)) EXPECT_LT(b.rect.center.y, 50.0f);
  p.extent_fraction = 0.0;
  EXPECT_NE(p.validate().find("extent_fraction"), std::string::npos);
  p.extent_fraction = 1.5;
  EXPECT_NE(p.validate().find("extent_fraction"), std::string::npos);
}

TEST(Threshold, HolesOnOff) {
  // A ring: 30 x 30 square with a 10 x 10 hole.
  cv::Mat d(100, 100, CV_32FC1, cv::Scalar(0.0f));
  d(cv::Rect(20, 20, 30, 30)).setTo(0.7f);
  d(cv::Rect(30, 30, 10, 10)).setTo(0.0f);
  ds::DirtThresholdParams p;
  const auto outer = ds::find_dirt_blobs(d, {}, p);
  ASSERT_EQ(outer.size(), 1u);
  EXPECT_EQ(outer[0].area_px, 900 - 100);  // the hole's pixels are not part of the blob
  EXPECT_FALSE(outer[0].hole);

  p.include_holes = true;
  const auto both = ds::find_dirt_blobs(d, {}, p);
  ASSERT_EQ(both.size(), 2u);
  const auto hole_it = std::find_if(both.begin(), both.end(), [](auto& b) { return b.hole; });
  ASSERT_NE(hole_it, both.end());
  EXPECT_NEAR(hole_it->rect.center.x, 34.5, 1e-4);
  EXPECT_NEAR(hole_it->rect.center.y, 34.5, 1e-4);
  // The hole contour runs over the dirt pixels around the hole: 12 x 12 pixel centres span.
  EXPECT_NEAR(shape(hole_it->rect).longer, 12.0, 1.0);
}

TEST(Threshold, ValidMaskRestricts) {
  cv::Mat d(100, 100, CV_32FC1, cv::Scalar(0.0f));
  d(cv::Rect(10, 10, 10, 10)).setTo(1.0f);
  d(cv::Rect(60, 60, 10, 10)).setTo(1.0f);
  cv::Mat valid(100, 100, CV_8UC1, cv::Scalar(0));
  valid(cv::Rect(0, 0, 50, 50)).setTo(1);
  const auto blobs = ds::find_dirt_blobs(d, valid, {});
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].rect.center.x, 14.5, 1e-4);
}

TEST(Threshold, NaNIsNoDirt) {
  cv::Mat d(20, 20, CV_32FC1, cv::Scalar(std::nanf("")));
  EXPECT_TRUE(ds::find_dirt_blobs(d, {}, {}).empty());
}

TEST(Threshold, ValidateRejectsOutOfRange) {
  ds::DirtThresholdParams p;
  EXPECT_EQ(p.validate(), "");
  p.dirt_threshold = 1.5;
  EXPECT_NE(p.validate().find("dirt_threshold"), std::string::npos);
  p.dirt_threshold = -0.1;
  EXPECT_NE(p.validate().find("dirt_threshold"), std::string::npos);
  p.dirt_threshold = std::nan("");
  EXPECT_NE(p.validate().find("dirt_threshold"), std::string::npos);
  p = {};
  p.min_area_px = -1;
  EXPECT_NE(p.validate().find("min_area_px"), std::string::npos);
  cv::Mat d(10, 10, CV_32FC1, cv::Scalar(0));
  EXPECT_THROW(ds::find_dirt_blobs(d, {}, p), std::invalid_argument);
}

TEST(Threshold, BadInputIsRejected) {
  EXPECT_THROW(ds::find_dirt_blobs(cv::Mat(), {}, {}), std::invalid_argument);
  EXPECT_THROW(ds::find_dirt_blobs(cv::Mat(10, 10, CV_8UC1), {}, {}), std::invalid_argument);
  cv::Mat d(10, 10, CV_32FC1, cv::Scalar(0));
  EXPECT_THROW(ds::find_dirt_blobs(d, cv::Mat(5, 5, CV_8UC1), {}), std::invalid_argument);
  EXPECT_THROW(ds::find_dirt_blobs(d, cv::Mat(10, 10, CV_32FC1), {}), std::invalid_argument);
}

TEST(Threshold, ToWorld) {
  // Camera looking straight down from 1 m: plane frame = camera frame shifted to the floor.
  ds::BirdseyeMapping m;
  m.plane_rotation = Eigen::Matrix3d::Identity();
  m.plane_origin = Eigen::Vector3d(0, 0, 1.0);
  m.view_centre = Eigen::Vector2d(0.0, 0.0);
  m.pixels_per_metre = 100.0;
  m.size = {200, 100};
  // World: camera at (5, 2, 1), x_C = x_W, y_C = -y_W, z_C = -z_W.
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  m.world_from_camera = Eigen::Isometry3d::Identity();
  m.world_from_camera.linear() = r;
  m.world_from_camera.translation() = Eigen::Vector3d(5, 2, 1);

  ds::DirtBlob b;
  b.rect = cv::RotatedRect({150.0f, 50.0f}, {20.0f, 10.0f}, 0.0f);  // 0.5 m right of centre
  b.area_px = 200;
  b.peak = 0.8;
  b.mean = 0.4;
  const ds::WorldDetection w = ds::to_world(b, m);
  EXPECT_NEAR((w.centre - Eigen::Vector3d(5.5, 2.0, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(w.area_m2, 0.02, 1e-12);
  EXPECT_EQ(w.score, 0.8);
  EXPECT_EQ(w.mean_score, 0.4);
  double minx = 1e9, maxx = -1e9, miny = 1e9, maxy = -1e9;
  for (const auto& c : w.corners) {
    minx = std::min(minx, c.x());
    maxx = std::max(maxx, c.x());
    miny = std::min(miny, c.y());
    maxy = std::max(maxy, c.y());
    EXPECT_NEAR(c.z(), 0.0, 1e-9);
  }
  EXPECT_NEAR(maxx - minx, 0.2, 1e-6);
  EXPECT_NEAR(maxy - miny, 0.1, 1e-6);
  EXPECT_EQ(ds::to_world(std::vector<ds::DirtBlob>{b, b}, m).size(), 2u);

  m.world_from_camera.translation().x() = std::nan("");
  EXPECT_THROW(ds::to_world(b, m), std::invalid_argument);
}

// The visible-contrast test: two blobs of equal saliency, one over a dark item on the floor and
// one over a faint blotch of the floor's own grain (2 grey levels on grain of sigma 8). Only
// the item is kept at 4 floor sigmas; with the test off both are.
TEST(Threshold, VisibleContrastKeepsTheItemAndDropsTheFaintBlotch) {
  cv::Mat grain(200, 300, CV_32F);
  cv::RNG(3).fill(grain, cv::RNG::NORMAL, 150.0, 8.0);
  cv::circle(grain, {80, 100}, 6, cv::Scalar(60), cv::FILLED);  // the item
  cv::Mat blotch = cv::Mat::zeros(grain.size(), CV_32F);
  cv::circle(blotch, {220, 100}, 10, cv::Scalar(-2), cv::FILLED);  // the blotch
  grain += blotch;
  cv::Mat grey, bgr;
  grain.convertTo(grey, CV_8U);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  cv::Mat saliency = cv::Mat::zeros(grain.size(), CV_32F);
  cv::circle(saliency, {80, 100}, 12, cv::Scalar(0.5), cv::FILLED);
  cv::circle(saliency, {220, 100}, 12, cv::Scalar(0.5), cv::FILLED);

  ds::DirtThresholdParams p;
  ds::DirtThresholdWorkspace ws;
  EXPECT_EQ(ds::find_dirt_blobs(saliency, {}, p, ws, bgr).size(), 2u);
  p.min_contrast_sigma = 4.0;
  const auto kept = ds::find_dirt_blobs(saliency, {}, p, ws, bgr);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_NEAR(kept[0].rect.center.x, 80.0, 1.5);
  EXPECT_GT(kept[0].contrast, 8.0);  // 90 grey levels on grain of sigma 8

  // The ring lies on valid floor only: with no floor around the blob there is nothing to
  // compare with, and the blob is kept.
  cv::Mat valid = cv::Mat::zeros(grain.size(), CV_8UC1);
  cv::circle(valid, {220, 100}, 13, cv::Scalar(255), cv::FILLED);
  const auto alone = ds::find_dirt_blobs(saliency, valid, p, ws, bgr);
  ASSERT_EQ(alone.size(), 1u);
  EXPECT_NEAR(alone[0].rect.center.x, 220.0, 1.5);
}

TEST(Threshold, VisibleContrastNeedsTheColourImageAndValidParameters) {
  const cv::Mat saliency(50, 50, CV_32F, cv::Scalar(0.5));
  ds::DirtThresholdParams p;
  p.min_contrast_sigma = 3.0;
  ds::DirtThresholdWorkspace ws;
  EXPECT_THROW(ds::find_dirt_blobs(saliency, {}, p, ws), std::invalid_argument);
  p.contrast_ring_px = 0;
  p.contrast_min_std = 0;
  const std::string e = p.validate();
  EXPECT_NE(e.find("contrast_ring_px must be >= 1"), std::string::npos) << e;
  EXPECT_NE(e.find("contrast_min_std must be > 0"), std::string::npos) << e;
}

TEST(Threshold, DescribesTheSpotsColourAgainstTheFloorAroundIt) {
  // A grey floor with a small dark-blue item; the saliency blob is wider than the item, as a
  // blurred quarter-resolution saliency is.
  const cv::Vec3b floor_bgr(128, 128, 128), item_bgr(120, 40, 30);
  cv::Mat bgr(120, 160, CV_8UC3, cv::Scalar(floor_bgr[0], floor_bgr[1], floor_bgr[2]));
  cv::circle(bgr, {60, 60}, 4, cv::Scalar(item_bgr[0], item_bgr[1], item_bgr[2]), cv::FILLED);
  cv::Mat saliency = cv::Mat::zeros(bgr.size(), CV_32F);
  cv::circle(saliency, {60, 60}, 10, cv::Scalar(0.5), cv::FILLED);

  ds::DirtThresholdParams p;
  ds::DirtThresholdWorkspace ws;
  const auto plain = ds::find_dirt_blobs(saliency, {}, p, ws, bgr);
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_TRUE(std::isnan(plain[0].colour_difference[0]));  // not asked for

  p.describe_colour = true;
  const auto described = ds::find_dirt_blobs(saliency, {}, p, ws, bgr);
  ASSERT_EQ(described.size(), 1u);
  // The known answer: L*a*b* of the item's colour minus the floor's (the item's 5 most
  // different pixels are all item; the ring all floor).
  auto lab = [](const cv::Vec3b& c) {
    cv::Mat px(1, 1, CV_32FC3, cv::Scalar(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0));
    cv::cvtColor(px, px, cv::COLOR_BGR2Lab);
    return px.at<cv::Vec3f>(0, 0);
  };
  const cv::Vec3f expected = lab(item_bgr) - lab(floor_bgr);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(described[0].colour_difference[c], expected[c], 0.5) << "channel " << c;
  EXPECT_LT(expected[0], -20.0f);  // darker than the floor
  EXPECT_LT(expected[2], -20.0f);  // bluer

  // Carried to the world detection.
  ds::BirdseyeMapping m;
  m.plane_rotation = Eigen::Matrix3d::Identity();
  m.plane_origin = Eigen::Vector3d(0, 0, 1.0);
  m.view_centre = Eigen::Vector2d(0.0, 0.0);
  m.pixels_per_metre = 300.0;
  m.size = bgr.size();
  m.world_from_camera = Eigen::Isometry3d::Identity();
  const ds::WorldDetection w = ds::to_world(described[0], m);
  EXPECT_FLOAT_EQ(w.colour_difference.z(), described[0].colour_difference[2]);

  // No floor around the blob: nothing to compare with, no colour.
  cv::Mat valid = cv::Mat::zeros(bgr.size(), CV_8UC1);
  cv::circle(valid, {60, 60}, 11, cv::Scalar(255), cv::FILLED);
  const auto alone = ds::find_dirt_blobs(saliency, valid, p, ws, bgr);
  ASSERT_EQ(alone.size(), 1u);
  EXPECT_TRUE(std::isnan(alone[0].colour_difference[0]));

  // It needs the colour image.
  EXPECT_THROW(ds::find_dirt_blobs(saliency, {}, p, ws), std::invalid_argument);
}

// The bounded-spot test on a noisy tile floor (grey 170, noise sigma 6) with dark grout lines
// (grey 70, 4 px) every 120 px and four blobs of equal saliency: over a grout crossing, over
// the corner of a 90 px dark inlay (grey 60) inside a tile, over a small dark crumb and over a
// white paper snippet (30 x 20 px), each of the last three inside a tile of its own. At a
// reach of 30 px the crossing and the corner are dropped (their dark region runs on), the crumb
// and the paper kept; with the test off all four are kept.
TEST(Threshold, BoundedSpotTestDropsPiecesOfGroutAndInlaysAndKeepsItems) {
  cv::Mat grey(360, 480, CV_32F);
  cv::RNG(5).fill(grey, cv::RNG::NORMAL, 170.0, 6.0);
  for (int at = 60; at < 480; at += 120) {
    grey(cv::Rect(at - 2, 0, 4, grey.rows)).setTo(70.0f);
    if (at < 360) grey(cv::Rect(0, at - 2, grey.cols, 4)).setTo(70.0f);
  }
  // Tiles span 62-177, 182-297, 302-417 px between the grout lines.
  const cv::Point crossing(180, 180), inlay_corner(310, 70), crumb(120, 120), paper(240, 240);
  grey(cv::Rect(inlay_corner.x, inlay_corner.y, 90, 90)).setTo(60.0f);  // down and right
  cv::circle(grey, crumb, 5, cv::Scalar(50), cv::FILLED);
  cv::rectangle(grey, paper - cv::Point(15, 10), paper + cv::Point(15, 10), cv::Scalar(250),
                cv::FILLED);
  cv::Mat grey8, bgr;
  grey.convertTo(grey8, CV_8U);
  cv::cvtColor(grey8, bgr, cv::COLOR_GRAY2BGR);
  cv::Mat saliency = cv::Mat::zeros(grey.size(), CV_32F);
  for (const cv::Point& at : {crossing, inlay_corner, crumb, paper})
    cv::circle(saliency, at, 12, cv::Scalar(0.5), cv::FILLED);
  auto kept_centres = [&](const cv::Mat& valid, const ds::DirtThresholdParams& p) {
    ds::DirtThresholdWorkspace ws;
    std::vector<cv::Point> centres;
    for (const ds::DirtBlob& b : ds::find_dirt_blobs(saliency, valid, p, ws, bgr))
      centres.emplace_back(cvRound(b.rect.center.x), cvRound(b.rect.center.y));
    std::sort(centres.begin(), centres.end(),
              [](const cv::Point& a, const cv::Point& b) { return a.x < b.x; });
    return centres;
  };
  using Points = std::vector<cv::Point>;

  ds::DirtThresholdParams p;
  EXPECT_EQ(kept_centres({}, p), (Points{crumb, crossing, paper, inlay_corner}));
  p.spot_reach_px = 30;
  EXPECT_EQ(kept_centres({}, p), (Points{crumb, paper}));

  // A reach longer than the inlay (100 px beyond the blob's box; the inlay runs on 78 px
  // beyond it) takes the inlay for a bounded thing; the grout network still reaches.
  p.spot_reach_px = 100;
  EXPECT_EQ(kept_centres({}, p), (Points{crumb, paper, inlay_corner}));

  // The view's edge cuts a region, it does not make it reach: grout lines that leave the valid
  // floor 22 px beyond the crossing's blob are bounded there (the other blobs lie off it).
  cv::Mat valid = cv::Mat::zeros(grey.size(), CV_8UC1);
  cv::circle(valid, crossing, 34, cv::Scalar(255), cv::FILLED);
  p.spot_reach_px = 30;
  EXPECT_EQ(kept_centres(valid, p), (Points{crossing}));
}

TEST(Threshold, BoundedSpotTestNeedsTheColourImageAndValidParameters) {
  const cv::Mat saliency(50, 50, CV_32F, cv::Scalar(0.5));
  ds::DirtThresholdParams p;
  p.spot_reach_px = 20;
  ds::DirtThresholdWorkspace ws;
  EXPECT_THROW(ds::find_dirt_blobs(saliency, {}, p, ws), std::invalid_argument);
  p.spot_reach_px = -1;
  p.spot_like_fraction = 0.0;
  p.spot_min_difference = -1.0;
  const std::string e = p.validate();
  EXPECT_NE(e.find("spot_reach_px must be >= 0"), std::string::npos) << e;
  EXPECT_NE(e.find("spot_like_fraction must be in (0, 1]"), std::string::npos) << e;
  EXPECT_NE(e.find("spot_min_difference must be >= 0"), std::string::npos) << e;
}

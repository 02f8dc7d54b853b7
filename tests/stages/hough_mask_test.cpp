#include "hough_mask/line_mask.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ds = dirtflow::stages;

namespace {

// Two floor halves: dark left (x < 320), bright right. The edge is the vertical line x = 319.5.
cv::Mat two_halves(cv::Size size = {640, 480}) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(60, 60, 60));
  img(cv::Rect(size.width / 2, 0, size.width - size.width / 2, size.height))
      .setTo(cv::Scalar(200, 200, 200));
  return img;
}

// Stand-in for the normalised saliency of that image: a strong response in a 5 px band along
// the edge (as the spectral residual gives), plus a dirt blob far from the edge.
cv::Mat saliency_stand_in(cv::Size size, bool with_blob) {
  cv::Mat s(size, CV_32FC1, cv::Scalar(0.02f));
  s(cv::Rect(size.width / 2 - 3, 0, 5, size.height)).setTo(0.9f);
  if (with_blob) cv::circle(s, {120, 240}, 6, cv::Scalar(0.8f), cv::FILLED);
  return s;
}

int count_above(const cv::Mat& s, double t) {
  cv::Mat b;
  cv::compare(s, t, b, cv::CMP_GT);
  return cv::countNonZero(b);
}

}  // namespace

TEST(HoughMask, DefaultsAreReference) {
  ds::LineMaskParams p;
  EXPECT_EQ(p.canny_low, 90);
  EXPECT_EQ(p.canny_high, 170);
  EXPECT_EQ(p.canny_aperture, 3);
  EXPECT_EQ(p.votes, 80);
  EXPECT_EQ(p.min_length_px, 30);
  EXPECT_EQ(p.max_gap_px, 10);
  EXPECT_EQ(p.thickness_px, 13);
  EXPECT_EQ(p.validate(), "");
}

TEST(HoughMask, StraightEdgeGivesVerticalLine) {
  ds::LineMaskWorkspace ws;
  const cv::Mat img = two_halves();
  const auto lines = ds::detect_lines(img, {}, ws);
  ASSERT_FALSE(lines.empty());
  for (const cv::Vec4i& l : lines) {
    // Canny marks the edge at x = 319 or 320; every segment is vertical there.
    EXPECT_NEAR(l[0], 319.5, 1.0);
    EXPECT_NEAR(l[2], 319.5, 1.0);
    EXPECT_GE(std::abs(l[3] - l[1]), 30);
  }
}

TEST(HoughMask, UniformFloorHasNoLines) {
  ds::LineMaskWorkspace ws;
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_TRUE(ds::detect_lines(img, {}, ws).empty());
}

TEST(HoughMask, GreyInputWorksToo) {
  ds::LineMaskWorkspace ws;
  cv::Mat grey;
  cv::cvtColor(two_halves(), grey, cv::COLOR_BGR2GRAY);
  EXPECT_FALSE(ds::detect_lines(grey, {}, ws).empty());
}

TEST(HoughMask, PaintingZeroesTheBand) {
  cv::Mat s(100, 100, CV_32FC1, cv::Scalar(1.0f));
  ds::paint_out_lines(s, {cv::Vec4i(50, 0, 50, 99)}, 13);
  // A 13 px thick vertical line centred on x = 50 covers x = 44 ... 56.
  for (int x = 44; x <= 56; ++x) EXPECT_EQ(s.at<float>(50, x), 0.0f) << "x=" << x;
  EXPECT_EQ(s.at<float>(50, 42), 1.0f);
  EXPECT_EQ(s.at<float>(50, 58), 1.0f);
  const cv::Mat m = ds::line_mask(s.size(), {cv::Vec4i(50, 0, 50, 99)}, 13);
  cv::Mat expected;
  cv::compare(s, 0.0, expected, cv::CMP_EQ);
  EXPECT_EQ(cv::norm(m, expected, cv::NORM_INF), 0.0);
}

TEST(HoughMask, EdgeDetectionRemovedBlobSurvives) {
  const cv::Size size(640, 480);
  const cv::Mat img = two_halves(size);
  const double t_d = 0.15;

  // Without line removal the edge band is "dirt".
  cv::Mat without = saliency_stand_in(size, true);
  const int edge_px = count_above(without(cv::Rect(300, 0, 40, 480)), t_d);
  EXPECT_GT(edge_px, 1000);

  // With line removal the band is painted out, the blob stays intact.
  cv::Mat with = saliency_stand_in(size, true);
  ds::LineMaskWorkspace ws;
  const auto lines = ds::remove_lines(img, with, {}, ws);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(count_above(with(cv::Rect(300, 0, 40, 480)), t_d), 0);
  EXPECT_EQ(count_above(with(cv::Rect(80, 200, 80, 80)), t_d),
            count_above(without(cv::Rect(80, 200, 80, 80)), t_d));
  EXPECT_GT(count_above(with, t_d), 100);
}

TEST(HoughMask, WorkspaceReuseGivesSameResult) {
  ds::LineMaskWorkspace ws;
  const auto a = ds::detect_lines(two_halves(), {}, ws);
  const auto b = ds::detect_lines(two_halves(), {}, ws);
  EXPECT_EQ(a, b);
}

TEST(HoughMask, BadInputIsRejected) {
  ds::LineMaskWorkspace ws;
  EXPECT_THROW(ds::detect_lines(cv::Mat(), {}, ws), std::invalid_argument);
  EXPECT_THROW(ds::detect_lines(cv::Mat(10, 10, CV_32FC1), {}, ws), std::invalid_argument);
  cv::Mat empty;
  EXPECT_THROW(ds::paint_out_lines(empty, {}, 13), std::invalid_argument);
  cv::Mat u8(10, 10, CV_8UC1);
  EXPECT_THROW(ds::paint_out_lines(u8, {}, 13), std::invalid_argument);
  cv::Mat f(10, 10, CV_32FC1);
  EXPECT_THROW(ds::paint_out_lines(f, {}, 0), std::invalid_argument);
  cv::Mat small(10, 10, CV_32FC1);
  EXPECT_THROW(ds::remove_lines(two_halves(), small, {}, ws), std::invalid_argument);

  ds::LineMaskParams p;
  p.canny_aperture = 4;
  EXPECT_NE(p.validate().find("canny_aperture"), std::string::npos);
  EXPECT_THROW(ds::detect_lines(two_halves(), p, ws), std::invalid_argument);
  p = {};
  p.canny_high = 10;
  EXPECT_NE(p.validate().find("canny_high"), std::string::npos);
  p = {};
  p.votes = 0;
  p.theta_deg = -1;
  const std::string e = p.validate();
  EXPECT_NE(e.find("votes"), std::string::npos);
  EXPECT_NE(e.find("theta_deg"), std::string::npos);
}

namespace {

// A busy floor (random grey speckle of 2x2 px grains, like granite or roughcast seen sharply)
// with one dark groove 3 px wide along y = 240.
cv::Mat speckle_with_groove() {
  cv::Mat grains(240, 320, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(grains, cv::RNG::UNIFORM, 40, 220);
  cv::Mat grey;
  cv::resize(grains, grey, {640, 480}, 0, 0, cv::INTER_NEAREST);
  grey(cv::Rect(0, 239, 640, 3)).setTo(0);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

bool is_the_groove(const cv::Vec4i& l) {
  return std::abs(l[1] - 240) <= 3 && std::abs(l[3] - 240) <= 3;
}

}  // namespace

TEST(HoughMask, EdgeAlignmentOfAStraightEdgeIsOne) {
  ds::LineMaskParams p;
  ds::LineMaskWorkspace ws;
  const cv::Mat img = two_halves();
  const auto lines = ds::detect_lines(img, p, ws);
  ASSERT_FALSE(lines.empty());
  cv::Mat grey, gx, gy;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  cv::Sobel(grey, gx, CV_16S, 1, 0, 3);
  cv::Sobel(grey, gy, CV_16S, 0, 1, 3);
  // Every pixel of the vertical edge has a horizontal gradient: perpendicular to the segment.
  for (const cv::Vec4i& l : lines)
    EXPECT_DOUBLE_EQ(ds::edge_alignment(l, ws.edges, gx, gy, 15), 1.0);
  // A horizontal segment crossing that edge meets one edge pixel whose gradient runs along it.
  EXPECT_DOUBLE_EQ(ds::edge_alignment({0, 100, 639, 100}, ws.edges, gx, gy, 15), 0.0);
  EXPECT_DOUBLE_EQ(ds::edge_alignment({5, 5, 5, 5}, ws.edges, gx, gy, 15), 0.0);
}

// On speckle the Hough transform chains random edges into many "lines"; the alignment test
// keeps the groove and drops (nearly) all of them, so the floor around the groove is no longer
// painted out.
TEST(HoughMask, AlignmentDropsLinesChainedFromTextureAndKeepsTheGroove) {
  ds::LineMaskParams p;
  p.canny_low = 40;
  p.canny_high = 90;
  p.min_length_px = 60;
  ds::LineMaskWorkspace ws;
  const cv::Mat img = speckle_with_groove();
  const auto all = ds::detect_lines(img, p, ws);
  const auto groove_count = [](const std::vector<cv::Vec4i>& ls) {
    return std::count_if(ls.begin(), ls.end(), is_the_groove);
  };
  ASSERT_GE(groove_count(all), 1);
  const long texture_lines = long(all.size()) - groove_count(all);
  EXPECT_GE(texture_lines, 100) << "the speckle should fool the plain Hough transform";

  p.min_alignment = 0.5;
  const auto kept = ds::detect_lines(img, p, ws);
  EXPECT_GE(groove_count(kept), 1);
  EXPECT_LE(long(kept.size()) - groove_count(kept), texture_lines / 100);
  // Painted out: the plain mask covers much of the floor, the aligned one little beyond the
  // groove's band.
  const double floor_px = 640.0 * 480.0;
  const double plain = cv::countNonZero(ds::line_mask(img.size(), all, 7)) / floor_px;
  const double aligned = cv::countNonZero(ds::line_mask(img.size(), kept, 7)) / floor_px;
  EXPECT_GT(plain, 0.5);
  EXPECT_LT(aligned, 0.05);

  p.min_alignment = 1.5;
  EXPECT_NE(p.validate().find("min_alignment"), std::string::npos);
  p.min_alignment = 0.5;
  p.alignment_tolerance_deg = 0;
  EXPECT_NE(p.validate().find("alignment_tolerance_deg"), std::string::npos);
}

// At half scale the lines come back in full-resolution pixels: the edge of the two halves where
// it is at full scale, the groove in the speckle kept and the texture's chained lines dropped.
TEST(HoughMask, HalfScaleFindsTheSameLinesInFullResolutionPixels) {
  ds::LineMaskParams p;
  p.detect_scale = 0.5;
  ds::LineMaskWorkspace ws;
  const auto edge = ds::detect_lines(two_halves(), p, ws);
  ASSERT_FALSE(edge.empty());
  for (const cv::Vec4i& l : edge) {
    EXPECT_NEAR(l[0], 319.5, 1.5);
    EXPECT_NEAR(l[2], 319.5, 1.5);
    EXPECT_GE(std::abs(l[3] - l[1]), 30);
  }
  // A floor of one grey: nothing.
  cv::Mat uniform(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_TRUE(ds::detect_lines(uniform, p, ws).empty());

  p.canny_low = 40;
  p.canny_high = 90;
  p.min_length_px = 60;
  p.min_alignment = 0.5;
  const auto kept = ds::detect_lines(speckle_with_groove(), p, ws);
  const long grooves = std::count_if(kept.begin(), kept.end(), is_the_groove);
  EXPECT_GE(grooves, 1);
  EXPECT_LE(long(kept.size()) - grooves, 2);
  // Along the groove's row, the columns its segments cover (the Hough transform gives pieces).
  std::vector<bool> covered(640, false);
  for (const cv::Vec4i& l : kept)
    if (is_the_groove(l))
      for (int x = std::max(0, std::min(l[0], l[2])); x <= std::min(639, std::max(l[0], l[2])); ++x)
        covered[x] = true;
  EXPECT_GE(std::count(covered.begin(), covered.end(), true), 600);

  p.detect_scale = 0;
  EXPECT_NE(p.validate().find("detect_scale"), std::string::npos);
  p.detect_scale = 1.5;
  EXPECT_NE(p.validate().find("detect_scale"), std::string::npos);
}

// Tests of periodic texture suppression (stages/periodicity): the periods of tiled floors,
// none on a floor that does not repeat, texture spots dropped and dirt kept.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "periodicity/periodic_texture.h"

namespace dirtflow::stages {
namespace {

constexpr double kPixelsPerMetre = 300.0;
constexpr int kTilePx = 48;  // 16 cm tiles
constexpr int kGroutPx = 3;

// A bird's-eye view of a tiled floor: tiles of kTilePx with dark grout, the lattice turned by
// `angle_deg`, every tile with its own brightness and grain (tiles differ, the lattice repeats).
cv::Mat tiled_floor(double angle_deg, unsigned seed = 7) {
  cv::Mat grain(480, 640, CV_32F);
  cv::RNG rng(seed);
  rng.fill(grain, cv::RNG::NORMAL, 0.0, 12.0);
  cv::GaussianBlur(grain, grain, cv::Size(), 1.5);
  const double a = angle_deg * CV_PI / 180.0;
  cv::Mat grey(480, 640, CV_8U);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const double u = std::cos(a) * x + std::sin(a) * y + 1000.0;
      const double v = -std::sin(a) * x + std::cos(a) * y + 1000.0;
      const bool grout = std::fmod(u, kTilePx) < kGroutPx || std::fmod(v, kTilePx) < kGroutPx;
      const int tile = int(u / kTilePx) * 131 + int(v / kTilePx) * 71;
      const double tile_brightness = 150.0 + (tile % 23) - 11.0;
      grey.at<uchar>(y, x) =
          cv::saturate_cast<uchar>(grout ? 80.0 : tile_brightness + grain.at<float>(y, x));
    }
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Mat all_valid(const cv::Mat& image) { return cv::Mat(image.size(), CV_8U, cv::Scalar(255)); }

// Distance from `lag` to the nearest non-zero vector of the lattice spanned by the tile edges.
double distance_to_lattice(cv::Point2d lag, double angle_deg) {
  const double a = angle_deg * CV_PI / 180.0;
  const double u = (std::cos(a) * lag.x + std::sin(a) * lag.y) / kTilePx;
  const double v = (-std::sin(a) * lag.x + std::cos(a) * lag.y) / kTilePx;
  if (std::lround(u) == 0 && std::lround(v) == 0) return 1e9;
  return std::hypot(u - std::round(u), v - std::round(v)) * kTilePx;
}

void add_spot(cv::Mat& evidence, cv::Point2d at, float peak, double sigma = 3.0) {
  const int reach = int(std::ceil(4 * sigma));
  const int y0 = std::max(0, int(at.y) - reach),
            y1 = std::min(evidence.rows - 1, int(at.y) + reach);
  const int x0 = std::max(0, int(at.x) - reach),
            x1 = std::min(evidence.cols - 1, int(at.x) + reach);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double d2 = (x - at.x) * (x - at.x) + (y - at.y) * (y - at.y);
      evidence.at<float>(y, x) =
          std::max(evidence.at<float>(y, x), float(peak * std::exp(-d2 / (2 * sigma * sigma))));
    }
}

TEST(PeriodicTexture, FindsTheTileLatticeOfATiledFloor) {
  for (double angle : {0.0, 20.0, 45.0}) {
    SCOPED_TRACE(angle);
    const cv::Mat floor = tiled_floor(angle);
    PeriodicTextureWorkspace ws;
    const auto periods = estimate_floor_periods(floor, all_valid(floor), kPixelsPerMetre,
                                                PeriodicTextureParams{}, ws);
    ASSERT_GE(periods.size(), 2u);
    for (const FloorPeriod& p : periods) {
      EXPECT_LT(distance_to_lattice(p.lag_px, angle), 2.0) << p.lag_px;
      EXPECT_GE(p.correlation, 0.3);
      const double length_m = std::hypot(p.lag_px.x, p.lag_px.y) / kPixelsPerMetre;
      EXPECT_GE(length_m, 0.08);
      EXPECT_LE(length_m, 0.8);
    }
    // Shortest first, and the shortest no longer than a tile's diagonal (the twins of a spot
    // are its neighbour tiles, not tiles far away).
    auto length = [](const FloorPeriod& p) { return std::hypot(p.lag_px.x, p.lag_px.y); };
    EXPECT_LE(length(periods.front()), 1.5 * kTilePx);
    for (size_t i = 1; i < periods.size(); ++i)
      EXPECT_LE(length(periods[i - 1]), length(periods[i]));
  }
}

TEST(PeriodicTexture, AFloorThatDoesNotRepeatHasNoPeriod) {
  cv::Mat grain(480, 640, CV_32F);
  cv::RNG(3).fill(grain, cv::RNG::NORMAL, 140.0, 25.0);
  cv::GaussianBlur(grain, grain, cv::Size(), 2.0);
  cv::Mat grey, bgr;
  grain.convertTo(grey, CV_8U);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  PeriodicTextureWorkspace ws;
  EXPECT_TRUE(estimate_floor_periods(bgr, all_valid(bgr), kPixelsPerMetre, {}, ws).empty());
  // A flat floor, and a view with no floor at all, neither.
  const cv::Mat flat(480, 640, CV_8UC3, cv::Scalar(120, 120, 120));
  EXPECT_TRUE(estimate_floor_periods(flat, all_valid(flat), kPixelsPerMetre, {}, ws).empty());
  EXPECT_TRUE(
      estimate_floor_periods(bgr, cv::Mat::zeros(bgr.size(), CV_8U), kPixelsPerMetre, {}, ws)
          .empty());
}

TEST(PeriodicTexture, DropsSpotsAtEveryGroutCrossingAndKeepsTheDirt) {
  const cv::Mat floor = tiled_floor(0.0);
  const cv::Mat valid = all_valid(floor);
  PeriodicTextureWorkspace ws;
  const PeriodicTextureParams params;
  const auto periods = estimate_floor_periods(floor, valid, kPixelsPerMetre, params, ws);
  ASSERT_FALSE(periods.empty());

  // Evidence of the texture: a spot on every grout crossing (the lattice is offset by the
  // 1000 px of tiled_floor: 1000 mod 48 = 40, so crossings lie at 8 + 48 k). One crumb in the
  // middle of a tile and one hair longer than three tiles along a row of tile centres.
  cv::Mat evidence = cv::Mat::zeros(floor.size(), CV_32F);
  for (int y = 9; y < floor.rows; y += kTilePx)
    for (int x = 9; x < floor.cols; x += kTilePx) add_spot(evidence, {double(x), double(y)}, 0.3f);
  const cv::Point crumb(9 + 5 * kTilePx + 24, 9 + 4 * kTilePx + 24);
  add_spot(evidence, crumb, 0.3f);
  const int hair_y = 9 + 2 * kTilePx + 24;
  cv::line(evidence, {60, hair_y}, {60 + 3 * kTilePx + 20, hair_y}, cv::Scalar(0.25), 3);

  cv::Mat echo;
  const cv::Mat out =
      suppress_periodic_texture(evidence, valid, periods, kPixelsPerMetre, params, ws, &echo);
  ASSERT_EQ(out.size(), evidence.size());
  ASSERT_EQ(out.type(), CV_32F);
  // Crossings, inner and at the border of the view (only one twin in view there): dropped.
  for (cv::Point crossing : {cv::Point(9 + 3 * kTilePx, 9 + 3 * kTilePx), cv::Point(9, 9),
                             cv::Point(9 + 13 * kTilePx, 9 + 9 * kTilePx)}) {
    SCOPED_TRACE(crossing);
    EXPECT_NEAR(evidence.at<float>(crossing), 0.3f, 1e-3);
    EXPECT_LT(out.at<float>(crossing), 0.01f);
    EXPECT_GT(echo.at<float>(crossing), 0.25f);
  }
  // The crumb's twins are plain tile: kept in full.
  EXPECT_FLOAT_EQ(out.at<float>(crumb), evidence.at<float>(crumb));
  EXPECT_LT(echo.at<float>(crumb), 0.05f);
  // The hair is longer than the period but is not its own twin.
  EXPECT_FLOAT_EQ(out.at<float>(hair_y, 100), 0.25f);
  // Nothing is added: the output never exceeds the input.
  cv::Mat excess;
  cv::subtract(out, evidence, excess);
  double largest_excess = 0;
  cv::minMaxLoc(excess, nullptr, &largest_excess);
  EXPECT_LE(largest_excess, 0.0);
}

TEST(PeriodicTexture, WithoutPeriodsTheEvidencePassesUnchanged) {
  cv::Mat evidence = cv::Mat::zeros(100, 100, CV_32F);
  add_spot(evidence, {50, 50}, 0.4f);
  PeriodicTextureWorkspace ws;
  const cv::Mat out =
      suppress_periodic_texture(evidence, all_valid(evidence), {}, kPixelsPerMetre, {}, ws);
  EXPECT_EQ(cv::norm(out, evidence, cv::NORM_INF), 0.0);
}

TEST(PeriodicTexture, BadInputIsNamed) {
  PeriodicTextureWorkspace ws;
  const cv::Mat floor = tiled_floor(0.0);
  EXPECT_THROW(
      estimate_floor_periods(floor, cv::Mat::zeros(10, 10, CV_8U), kPixelsPerMetre, {}, ws),
      std::invalid_argument);
  EXPECT_THROW(estimate_floor_periods(floor, all_valid(floor), 0.0, {}, ws), std::invalid_argument);
  const cv::Mat doubles = cv::Mat::zeros(10, 10, CV_64F);
  EXPECT_THROW(suppress_periodic_texture(doubles, cv::Mat(), {}, kPixelsPerMetre, {}, ws),
               std::invalid_argument);
  PeriodicTextureParams p;
  EXPECT_EQ(p.validate(), "");
  p.drop_ratio = p.keep_ratio;
  EXPECT_NE(p.validate().find("drop_ratio"), std::string::npos);
  p = {};
  p.max_period_m = p.min_period_m;
  EXPECT_NE(p.validate().find("max_period_m"), std::string::npos);
}

}  // namespace
}  // namespace dirtflow::stages

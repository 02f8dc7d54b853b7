// to_world() on a projective mapping (the camera-image view of the 2012 "no warp" graph):
// m^2 per pixel follows the homography, the affine case stays area_px / rho^2 exactly.
#include "threshold/dirt_blobs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace dirtflow::stages {
namespace {

constexpr double kRho = 300.0;

// Plane frame = camera frame shifted 2 m forward, world = camera: world (x, y) = plane (x, y).
BirdseyeMapping flat_mapping() {
  BirdseyeMapping m;
  m.plane_origin = Eigen::Vector3d(0.0, 0.0, 2.0);
  m.pixels_per_metre = kRho;
  m.size = {640, 480};
  return m;
}

DirtBlob blob_at(double u, double v, double w, double h, double area_px) {
  DirtBlob b;
  b.rect = cv::RotatedRect(cv::Point2f(float(u), float(v)), cv::Size2f(float(w), float(h)), 0.f);
  b.area_px = area_px;
  b.peak = 0.9;
  b.mean = 0.5;
  return b;
}

TEST(ThresholdProjective, IdentityStepKeepsTheAffineArea) {
  const BirdseyeMapping m = flat_mapping();
  ASSERT_FALSE(m.projective());
  const WorldDetection d = to_world(blob_at(100, 100, 10, 6, 60), m);
  EXPECT_EQ(d.area_m2, 60 / (kRho * kRho));
}

TEST(ThresholdProjective, ScalingHomographyScalesTheArea) {
  BirdseyeMapping m = flat_mapping();
  m.image_to_birdseye.diagonal() << 2.0, 2.0, 1.0;  // one image pixel = 2 x 2 bird's-eye pixels
  ASSERT_TRUE(m.projective());
  const WorldDetection d = to_world(blob_at(100, 100, 10, 6, 60), m);
  EXPECT_NEAR(d.area_m2, 60 * 4 / (kRho * kRho), 1e-12);
  // Centre through the homography: image (100, 100) -> B (200, 200) -> plane.
  const Eigen::Vector2d expected = (Eigen::Vector2d(200, 200) - m.image_centre()) / kRho;
  EXPECT_NEAR(d.centre.x(), expected.x(), 1e-12);
  EXPECT_NEAR(d.centre.y(), expected.y(), 1e-12);
  EXPECT_NEAR(d.centre.z(), 2.0, 1e-12);
  EXPECT_EQ(d.score, 0.9);
}

TEST(ThresholdProjective, PerspectiveAreaFollowsTheJacobian) {
  BirdseyeMapping m = flat_mapping();
  m.image_to_birdseye(2, 1) = 0.002;  // w = 1 + 0.002 v: pixels shrink on the floor downwards
  // |det J| of x -> (H x)_xy / w is det(H) / w^3 (det H = 1): m^2 per pixel = 1 / (rho^2 w^3).
  const double w = 1.0 + 0.002 * 240.0;
  const double per_px = 1.0 / (kRho * kRho * w * w * w);
  const WorldDetection d = to_world(blob_at(320, 240, 8, 8, 64), m);
  EXPECT_NEAR(d.area_m2 / (64 * per_px), 1.0, 1e-3);
  // Degenerate rectangle (a single pixel, plain minAreaRect): the centre pixel's area.
  const WorldDetection one = to_world(blob_at(320, 240, 0, 0, 1), m);
  EXPECT_NEAR(one.area_m2 / per_px, 1.0, 1e-3);
  // Much smaller than the affine formula would say.
  EXPECT_LT(d.area_m2, 0.5 * 64 / (kRho * kRho));
}

TEST(ThresholdProjective, BeyondTheHorizonIsNaN) {
  BirdseyeMapping m = flat_mapping();
  m.image_to_birdseye(2, 1) = -0.01;  // w <= 0 from row 100 on
  const WorldDetection d = to_world(blob_at(320, 200, 8, 8, 64), m);
  EXPECT_FALSE(d.centre.allFinite());
  EXPECT_TRUE(std::isnan(d.area_m2));
  m.image_to_birdseye(0, 0) = std::nan("");
  EXPECT_THROW(to_world(blob_at(320, 50, 8, 8, 64), m), std::invalid_argument);
}

}  // namespace
}  // namespace dirtflow::stages

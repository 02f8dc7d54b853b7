// Tests of the floor appearance model (stages/floor_model): a Gaussian mixture of the floor's
// colours learned online, dirt as what it finds improbable.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "floor_model/floor_model.h"

namespace dirtflow::stages {
namespace {

const cv::Size kSize(640, 480);

// Wood-like floor: planks of two browns with grain stripes and pixel noise, reproducible.
cv::Mat plank_floor(int seed) {
  cv::Mat img(kSize, CV_8UC3);
  cv::RNG rng(seed);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x) {
      const bool dark_plank = (y / 60) % 2 == 1;
      const double grain = 12.0 * std::sin(2.0 * CV_PI * (x + 7 * (y / 60)) / 23.0);
      const double base = dark_plank ? 95.0 : 140.0;
      const double v = base + grain + rng.gaussian(4.0);
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(0.55 * v), cv::saturate_cast<uchar>(0.8 * v),
                    cv::saturate_cast<uchar>(1.05 * v));
    }
  return img;
}

double mean_in(const cv::Mat& m, const cv::Rect& r) { return cv::mean(m(r))[0]; }

TEST(FloorModel, FlagsAPatchOfAnotherMaterialAndNotTheTexture) {
  FloorModelParams params;
  FloorModel model(params);
  const cv::Mat valid(kSize, CV_8U, cv::Scalar(255));
  // Learn on three clean frames of the floor, then show it a frame with a 3 cm bluish-grey
  // patch (paper, a stone) on a light plank.
  for (int f = 0; f < 3; ++f) model.process(plank_floor(f), valid, f);
  ASSERT_TRUE(model.fitted());
  cv::Mat frame = plank_floor(10);
  const cv::Rect patch(300, 10, 9, 9);  // 3 cm at 300 px/m, on the first (light) plank
  frame(patch).setTo(cv::Scalar(150, 140, 135));
  const cv::Mat e = model.process(frame, valid, 3);
  ASSERT_EQ(e.type(), CV_32F);
  ASSERT_EQ(e.size(), kSize);
  const double threshold = 0.15;  // T_d
  // The patch is far outside the floor's colours: well above T_d at its centre.
  EXPECT_GT(e.at<float>(patch.y + 4, patch.x + 4), 2 * threshold);
  // The texture (grain, both plank colours, the plank edges) stays below T_d everywhere else.
  cv::Mat away = e.clone();
  away(cv::Rect(patch.x - 12, 0, patch.width + 24, patch.y + patch.height + 12)).setTo(0);
  double texture_max = 0.0;
  cv::minMaxLoc(away, nullptr, &texture_max);
  EXPECT_LT(texture_max, threshold);
  EXPECT_LT(mean_in(e, cv::Rect(0, 100, 640, 300)), 0.01);
}

TEST(FloorModel, DirtSeenWhileLearningIsTrimmedAway) {
  // The same dark item in every learning frame (a robot standing in front of it): the trimmed
  // refit keeps it improbable.
  FloorModelParams params;
  params.refit_every = 1;
  FloorModel model(params);
  const cv::Mat valid(kSize, CV_8U, cv::Scalar(255));
  const cv::Rect item(200, 200, 12, 12);
  cv::Mat e;
  for (int f = 0; f < 4; ++f) {
    cv::Mat frame = plank_floor(f);
    frame(item).setTo(cv::Scalar(20, 25, 30));
    e = model.process(frame, valid, f);
  }
  EXPECT_GT(e.at<float>(item.y + 6, item.x + 6), 0.15);
}

TEST(FloorModel, EvidenceIsZeroOffTheFloorAndAtItsEdge) {
  FloorModelParams params;
  FloorModel model(params);
  cv::Mat valid(kSize, CV_8U, cv::Scalar(0));
  valid(cv::Rect(0, 0, 400, 480)).setTo(255);
  cv::Mat frame = plank_floor(1);
  frame.colRange(400, 640).setTo(cv::Scalar(0, 0, 0));  // the warp's black outside the floor
  const cv::Mat e = model.process(frame, valid, 0);
  // Off the floor, and within edge_margin_px of its edge, nothing.
  EXPECT_EQ(cv::countNonZero(e.colRange(400 - params.edge_margin_px, 640)), 0);
  double hi = 0.0;
  cv::minMaxLoc(e, nullptr, &hi);
  EXPECT_LT(hi, 0.15);  // the black never entered the model or the features
}

TEST(FloorModel, MixtureDistanceIsMahalanobisForOneGaussian) {
  // One component fitted to an isotropic cloud: d(x) = |x - mu| / sigma (with min_sigma added).
  cv::Mat samples(4000, 3, CV_64F);
  cv::RNG rng(3);
  for (int r = 0; r < samples.rows; ++r)
    for (int c = 0; c < 3; ++c) samples.at<double>(r, c) = 100.0 + rng.gaussian(5.0);
  FloorModelParams params;
  params.components = 1;
  params.trim_fraction = 0.0;
  params.min_sigma = 0.01;
  const FloorMixture m = fit_floor_mixture(samples, params, 1);
  ASSERT_EQ(m.components.size(), 1u);
  const cv::Vec3d mu = m.components[0].mean;
  EXPECT_NEAR(m.distance(mu), 0.0, 1e-9);
  EXPECT_NEAR(m.distance(mu + cv::Vec3d(20, 0, 0)), 4.0, 0.15);  // 20 / 5 = 4 sigmas
  EXPECT_NEAR(m.distance(mu + cv::Vec3d(0, -10, 0)), 2.0, 0.08);
}

TEST(FloorModel, SameFramesGiveTheSameModel) {
  const cv::Mat valid(kSize, CV_8U, cv::Scalar(255));
  FloorModel a{FloorModelParams{}}, b{FloorModelParams{}};
  cv::Mat ea, eb;
  for (int f = 0; f < 3; ++f) {
    ea = a.process(plank_floor(f), valid, f);
    eb = b.process(plank_floor(f), valid, f);
  }
  EXPECT_EQ(cv::norm(ea, eb, cv::NORM_INF), 0.0);
}

TEST(FloorModel, BadParamsAndInputAreNamed) {
  FloorModelParams p;
  p.components = 0;
  EXPECT_NE(p.validate().find("components"), std::string::npos);
  p = {};
  p.memory_samples = 10;
  EXPECT_NE(p.validate().find("memory_samples"), std::string::npos);
  p = {};
  p.trim_fraction = 0.5;
  EXPECT_NE(p.validate().find("trim_fraction"), std::string::npos);
  FloorModel model{FloorModelParams{}};
  EXPECT_THROW(model.process(cv::Mat(), cv::Mat(), 0), std::invalid_argument);
  EXPECT_THROW(model.process(cv::Mat(kSize, CV_8UC3), cv::Mat(10, 10, CV_8U), 0),
               std::invalid_argument);
  cv::Mat few(5, 3, CV_64F, cv::Scalar(1));
  EXPECT_THROW(fit_floor_mixture(few, FloorModelParams{}, 1), std::invalid_argument);
}

}  // namespace
}  // namespace dirtflow::stages

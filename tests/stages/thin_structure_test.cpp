#include "thin_structure/thin_structure.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace ds = dirtflow::stages;

namespace {

constexpr int kSide = 240;

// A grey floor with the sensor's noise (sigma 3 grey levels, fixed seed).
cv::Mat noisy_floor(int grey) {
  cv::Mat noise(kSide, kSide, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, grey, 3.0);
  cv::Mat floor;
  noise.convertTo(floor, CV_8U);
  cv::Mat bgr;
  cv::cvtColor(floor, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// A hair: a 1 px wide dark line, 30 px (1 cm at 300 px/m) long, 40 grey levels below the floor.
void draw_hair(cv::Mat& bgr, cv::Point from, int grey) {
  cv::line(bgr, from, from + cv::Point(22, 20), cv::Scalar(grey, grey, grey), 1, cv::LINE_8);
}

cv::Mat all_valid() { return cv::Mat(kSide, kSide, CV_8UC1, cv::Scalar(255)); }

double max_in(const cv::Mat& m, cv::Rect r) {
  double v = 0;
  cv::minMaxLoc(m(r), nullptr, &v);
  return v;
}

}  // namespace

// On a plain floor the hair stands far above the floor's spread; nothing else reaches T_d 0.15.
TEST(ThinStructure, AHairOnAPlainFloorIsFlaggedAndTheNoiseIsNot) {
  cv::Mat view = noisy_floor(140);
  draw_hair(view, {100, 100}, 100);
  ds::ThinStructureWorkspace ws;
  cv::Mat evidence;
  ds::thin_structure_evidence(view, all_valid(), {}, ws, evidence);
  ASSERT_EQ(evidence.type(), CV_32F);
  ASSERT_EQ(evidence.size(), view.size());
  const cv::Rect hair(96, 96, 32, 30);
  EXPECT_GT(max_in(evidence, hair), 0.3);  // > 9.5 sigma
  cv::Mat elsewhere = evidence.clone();
  elsewhere(hair).setTo(0);
  EXPECT_LT(max_in(elsewhere, {0, 0, kSide, kSide}), 0.15);
}

// The same hair on a floor whose grain is made of such lines (every 6 px) is part of the
// texture: the floor's own spread hides it. Where the grain stops, it shows again.
TEST(ThinStructure, TheSameHairInGrainOfItsOwnKindIsNotFlagged) {
  cv::Mat view = noisy_floor(140);
  for (int x = 0; x < kSide / 2; x += 6)
    cv::line(view, {x, 0}, {x + 40, kSide - 1}, cv::Scalar(100, 100, 100), 1, cv::LINE_8);
  draw_hair(view, {30, 100}, 100);   // in the grain
  draw_hair(view, {180, 100}, 100);  // on the plain half
  ds::ThinStructureWorkspace ws;
  cv::Mat evidence;
  ds::thin_structure_evidence(view, all_valid(), {}, ws, evidence);
  EXPECT_LT(max_in(evidence, {0, 0, 80, kSide}), 0.15);
  EXPECT_GT(max_in(evidence, {176, 96, 32, 30}), 0.25);
}

// The step from floor to nothing at the edge of the valid view is not an item.
TEST(ThinStructure, TheEdgeOfTheValidFloorGivesNoEvidence) {
  cv::Mat view = noisy_floor(140);
  cv::Mat valid = all_valid();
  valid(cv::Rect(0, 0, 80, kSide)).setTo(0);
  view(cv::Rect(0, 0, 80, kSide)).setTo(cv::Scalar(0, 0, 0));  // what the warp leaves outside
  ds::ThinStructureWorkspace ws;
  cv::Mat evidence;
  ds::thin_structure_evidence(view, valid, {}, ws, evidence);
  EXPECT_EQ(max_in(evidence, {0, 0, 84, kSide}), 0.0);  // outside and the 4 px band
  EXPECT_LT(max_in(evidence, {84, 0, kSide - 84, kSide}), 0.15);
}

TEST(ThinStructure, BadParametersAndInputsAreNamed) {
  ds::ThinStructureParams p;
  p.window_px = 60;
  p.scale_px = 0;
  const std::string e = p.validate();
  EXPECT_NE(e.find("window_px must be odd"), std::string::npos) << e;
  EXPECT_NE(e.find("scale_px"), std::string::npos) << e;
  ds::ThinStructureWorkspace ws;
  cv::Mat out;
  EXPECT_THROW(ds::thin_structure_evidence(noisy_floor(100), cv::Mat(10, 10, CV_8UC1), {}, ws, out),
               std::invalid_argument);
  EXPECT_THROW(ds::thin_structure_evidence(noisy_floor(100), all_valid(), p, ws, out),
               std::invalid_argument);
}

// Single nodes of the real plugins, run by NodeHarness on hand-made frames (no graph, no TBB):
// the saliency plugins hand normalisation their settings as data, and normalisation repeats
// the saliency with them exactly as the stage functions do; the threshold node publishes its
// T_d and finds a hand-drawn blob; bad parameters are refused with their name; the dirt map
// declares the scene only when its grid must come from it.
#include <dirtflow/plugin_loader.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "../support/node_harness.h"
#include "common/slots.h"
#include "normalise/artificial_dirt.h"
#include "saliency/saliency_settings.h"
#include "threshold/dirt_blobs.h"
#include "warp/birdseye_warp.h"

namespace dirtflow {
namespace {

using ::testing::HasSubstr;
using testing::NodeHarness;

const Registry& registry() {
  static Registry registry;
  static PluginLoader loader(registry);  // keeps the libraries for the whole test
  static const bool loaded = (loader.load_directory(DIRTFLOW_PLUGIN_DIR), true);
  (void)loaded;
  return registry;
}

// A grey textured floor, 320 x 240, with a dark disc of dirt at the centre.
stages::BirdseyeView floor_view() {
  stages::BirdseyeView view;
  view.ok = true;
  view.image.create(240, 320, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(view.image, cv::RNG::NORMAL, cv::Scalar::all(128), cv::Scalar::all(12));
  cv::circle(view.image, {160, 120}, 6, cv::Scalar::all(30), cv::FILLED);
  view.valid_mask = cv::Mat(view.image.size(), CV_8U, cv::Scalar(255));
  view.mapping.size = view.image.size();
  return view;
}

TEST(NodeHarness, NormaliseRepeatsTheSpectralSaliencyLikeTheStage) {
  Frame frame;
  frame.set(slots::kBirdseye, floor_view());
  NodeHarness saliency(registry(), "spectral_residual_saliency", "{blur_iterations: 2}");
  NodeHarness normalise(registry(), "artificial_dirt_normalise", "{mode: reference}");
  saliency.process(frame);
  normalise.process(frame);
  ASSERT_TRUE(frame.ok()) << frame.status_reason();

  const auto& view = frame.get(slots::kBirdseye);
  const auto& out = frame.get(slots::kSaliency);
  stages::SpectralResidualParams sp;
  sp.blur_iterations = 2;
  ASSERT_TRUE(std::holds_alternative<stages::SpectralResidualParams>(out.settings));
  EXPECT_EQ(std::get<stages::SpectralResidualParams>(out.settings).blur_iterations, 2);
  stages::ArtificialDirtParams np;
  np.mode = stages::NormalisationMode::kReference;
  stages::NormaliseWorkspace ws;
  const cv::Mat expected =
      stages::normalise_saliency(view.image, view.valid_mask, out.map, sp, np, ws);
  const cv::Mat& got = frame.get(slots::kDirtSaliency);
  ASSERT_EQ(got.size(), expected.size());
  EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0);
  double peak = 0;
  cv::minMaxLoc(got(cv::Rect(150, 110, 21, 21)), nullptr, &peak);
  EXPECT_GT(peak, 0.15) << "the dirt disc stands out after normalisation";
}

TEST(NodeHarness, NormaliseRepeatsTheOpenCvSaliencyWithItsOwnRestriction) {
  Frame frame;
  frame.set(slots::kBirdseye, floor_view());
  NodeHarness saliency(registry(), "opencv_saliency");
  // fixed_in_mask draws the dots into the floor mask, so the restriction is recomputed too.
  NodeHarness normalise(registry(), "artificial_dirt_normalise",
                        "{mode: paper, dot_placement: fixed_in_mask}");
  saliency.process(frame);
  normalise.process(frame);
  ASSERT_TRUE(frame.ok()) << frame.status_reason();

  const auto& view = frame.get(slots::kBirdseye);
  const auto& out = frame.get(slots::kSaliency);
  ASSERT_TRUE(std::holds_alternative<stages::OpenCvSpectralResidualParams>(out.settings));
  const stages::OpenCvSpectralResidualParams cp;
  stages::OpenCvSaliencyWorkspace sw;
  const auto raw = [&](const cv::Mat& bgr, cv::Mat& r) {
    stages::compute_opencv_raw_saliency(bgr, cp, sw, r);
  };
  const auto restriction_of = [&](const cv::Mat& mask, cv::Mat& r) {
    stages::compute_restriction_mask(mask.size(), mask, cp.restriction_params(), sw.mask_workspace,
                                     r);
  };
  stages::ArtificialDirtParams np;
  np.mode = stages::NormalisationMode::kPaper;
  np.dot_placement = stages::DotPlacement::kFixedInMask;
  stages::NormaliseWorkspace ws;
  const cv::Mat expected =
      stages::normalise_saliency_with(view.image, view.valid_mask, out.map, out.restriction, raw,
                                      restriction_of, out.max_expected_response, np, ws);
  EXPECT_EQ(out.max_expected_response, 1.0);
  EXPECT_EQ(cv::norm(frame.get(slots::kDirtSaliency), expected, cv::NORM_INF), 0.0);
}

TEST(NodeHarness, ThresholdPublishesItsTdAndFindsAHandDrawnBlob) {
  NodeHarness threshold(registry(), "dirt_threshold", "{dirt_threshold: 0.2, remove_lines: false}");
  threshold.node();
  EXPECT_EQ(threshold.run().scene.get(slots::kDirtThreshold), 0.2);

  Frame frame;
  stages::BirdseyeView view = floor_view();
  cv::Mat saliency(view.image.size(), CV_32F, cv::Scalar(0.1));
  saliency(cv::Rect(40, 30, 10, 10)).setTo(0.5);
  frame.set(slots::kBirdseye, std::move(view));
  frame.set(slots::kDirtSaliency, saliency);
  threshold.process(frame);
  const auto& blobs = frame.get(slots::kDirtBlobs);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].rect.center.x, 44.5, 0.01);
  EXPECT_NEAR(blobs[0].rect.center.y, 34.5, 0.01);
  EXPECT_DOUBLE_EQ(blobs[0].peak, 0.5);
  EXPECT_EQ(frame.get(slots::kDetections).size(), 1u);
}

TEST(NodeHarness, RefusesBadParametersByName) {
  try {
    NodeHarness h(registry(), "dirt_threshold", "{dirt_threshold: 2}");
    FAIL() << "a T_d of 2 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("dirt_threshold"));
    EXPECT_THAT(e.what(), HasSubstr("above the maximum 1"));
  }
  EXPECT_THROW(NodeHarness(registry(), "dirt_threshold", "{thresh: 0.2}"), std::invalid_argument);
  // The plugin's own cross-parameter check runs too (validate_node).
  try {
    NodeHarness h(registry(), "periodic_texture_suppression", "{input: a, output: a}");
    FAIL() << "output == input was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("output 'a' is also the input"));
  }
}

// The dirt map declares the scene as a run value it needs only when its grid can come from
// nowhere else: a growing map (a live source publishes no scene) or a fixed grid of its own
// validates without one.
TEST(NodeHarness, TheDirtMapNeedsTheScenesGridOnlyWhenItHasNoOtherGrid) {
  auto needs_scene = [](const char* params) {
    const NodeHarness map(registry(), "dirt_map", params);
    const auto& reads = map.contract().scene_reads;
    return std::any_of(reads.begin(), reads.end(),
                       [](const SlotUse& use) { return use.name == slots::kScene.name; });
  };
  EXPECT_FALSE(needs_scene("{}"));  // grows; starts from the scene's grid when there is one
  EXPECT_TRUE(needs_scene("{grow_to_fit: false}"));
  EXPECT_FALSE(needs_scene("{grow_to_fit: false, grid_size: [40, 30]}"));
}

}  // namespace
}  // namespace dirtflow

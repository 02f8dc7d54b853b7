// Tests of evidence fusion (stages/fusion).
#include <gtest/gtest.h>

#include "fusion/evidence_fusion.h"

namespace dirtflow::stages {
namespace {

TEST(EvidenceFusion, EachModeOnKnownValues) {
  const cv::Mat a = (cv::Mat_<float>(1, 3) << 0.4f, 0.1f, 0.0f);
  const cv::Mat b = (cv::Mat_<float>(1, 3) << 0.1f, 0.1f, 0.3f);
  const cv::Mat mean = fuse_evidence({a, b}, {}, FusionMode::kMean);
  EXPECT_NEAR(mean.at<float>(0), 0.25, 1e-6);
  EXPECT_NEAR(mean.at<float>(2), 0.15, 1e-6);
  const cv::Mat weighted = fuse_evidence({a, b}, {3, 1}, FusionMode::kMean);
  EXPECT_NEAR(weighted.at<float>(0), 0.75 * 0.4 + 0.25 * 0.1, 1e-6);
  const cv::Mat geo = fuse_evidence({a, b}, {}, FusionMode::kGeometricMean);
  EXPECT_NEAR(geo.at<float>(0), 0.2, 1e-6);  // sqrt(0.4 * 0.1)
  EXPECT_NEAR(geo.at<float>(1), 0.1, 1e-6);
  EXPECT_EQ(geo.at<float>(2), 0.0f);  // one input says nothing: no evidence
  EXPECT_NEAR(fuse_evidence({a, b}, {}, FusionMode::kMin).at<float>(0), 0.1, 1e-7);
  EXPECT_NEAR(fuse_evidence({a, b}, {}, FusionMode::kMax).at<float>(2), 0.3, 1e-7);
  // max with weights [0.5, 1]: the first input counts half: max(0.2, 0.1) and max(0, 0.3).
  const cv::Mat weighted_max = fuse_evidence({a, b}, {0.5, 1}, FusionMode::kMax);
  EXPECT_NEAR(weighted_max.at<float>(0), 0.2, 1e-7);
  EXPECT_NEAR(weighted_max.at<float>(2), 0.3, 1e-7);
  EXPECT_NEAR(fuse_evidence({a, b}, {2, 4}, FusionMode::kMin).at<float>(0), 0.1, 1e-7);
}

TEST(EvidenceFusion, GatedKeepsAShareWhereTheGateSeesNothing) {
  const cv::Mat e = (cv::Mat_<float>(1, 3) << 0.4f, 0.4f, 0.4f);
  const cv::Mat gate = (cv::Mat_<float>(1, 3) << 0.0f, 0.075f, 0.3f);
  const cv::Mat out = fuse_evidence({e, gate}, {}, FusionMode::kGated, FusionGate{0.5, 0.15});
  EXPECT_NEAR(out.at<float>(0), 0.2, 1e-6);  // closed: half of the evidence
  EXPECT_NEAR(out.at<float>(1), 0.3, 1e-6);  // half open: 0.4 * (0.5 + 0.5 * 0.5)
  EXPECT_NEAR(out.at<float>(2), 0.4, 1e-6);  // fully open (0.3 >= 0.15)
  EXPECT_THROW(fuse_evidence({e}, {}, FusionMode::kGated), std::invalid_argument);
  EXPECT_THROW(fuse_evidence({e, gate}, {}, FusionMode::kGated, FusionGate{0.0, 0.15}),
               std::invalid_argument);
}

TEST(EvidenceFusion, BadInputIsNamed) {
  const cv::Mat a(2, 2, CV_32F, cv::Scalar(0)), small(1, 1, CV_32F, cv::Scalar(0));
  EXPECT_THROW(fuse_evidence({}, {}, FusionMode::kMean), std::invalid_argument);
  EXPECT_THROW(fuse_evidence({a, small}, {}, FusionMode::kMean), std::invalid_argument);
  EXPECT_THROW(fuse_evidence({a, a}, {1}, FusionMode::kMean), std::invalid_argument);
  EXPECT_THROW(fuse_evidence({a, a}, {1, -1}, FusionMode::kMean), std::invalid_argument);
  for (FusionMode m : {FusionMode::kMean, FusionMode::kGeometricMean, FusionMode::kMin,
                       FusionMode::kMax, FusionMode::kGated})
    EXPECT_EQ(parse_fusion_mode(to_string(m)), m);
}

}  // namespace
}  // namespace dirtflow::stages

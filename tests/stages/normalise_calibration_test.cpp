// How default_max_response() was derived: the response to the four artificial dots on a
// representative clean floor, per saliency variant. M_v is chosen so that the dots map to the
// same fraction of M_v as they do of the reference's M = 1500:
//   M_v = max D_a(v) * 1500 / max D_a(reference).
// The test prints the measurement and checks the shipped constants still agree with it
// (within 15 %: the constants are rounded and the floor is one example).
#include <gtest/gtest.h>

#include <cstdio>

#include "normalise/artificial_dirt.h"
#include "normalise_test_floor.h"

namespace dirtflow::stages {
namespace {

double dots_response(const cv::Mat& floor, SaliencyVariant variant) {
  SpectralResidualParams sp;
  sp.variant = variant;
  NormaliseWorkspace ws;
  const cv::Mat d = compute_saliency(floor, cv::Mat(), sp, ws.saliency);
  NormaliseInfo info;
  normalise_saliency(floor, cv::Mat(), d, sp, ArtificialDirtParams{}, ws, &info);
  double max_d = 0.0;
  cv::minMaxLoc(d, nullptr, &max_d);
  std::printf("%-10s  max D (clean) = %12.6g   max D_a (dots) = %12.6g   ratio = %.3f\n",
              to_string(variant).c_str(), max_d, info.max_artificial, max_d / info.max_artificial);
  return info.max_artificial;
}

TEST(NormaliseCalibration, DefaultMaxResponseMatchesMeasuredDotResponse) {
  const cv::Mat floor = testing::representative_floor({640, 480}, 1);
  const double ref = dots_response(floor, SaliencyVariant::kReference);
  ASSERT_GT(ref, 0.0);
  std::printf("reference dots / 1500 = %.4f\n", ref / 1500.0);
  for (SaliencyVariant v : {SaliencyVariant::kPaper, SaliencyVariant::kPhaseOnly}) {
    const double measured_m = dots_response(floor, v) * 1500.0 / ref;
    std::printf("%-10s  measured M = %.6g   shipped M = %.6g\n", to_string(v).c_str(), measured_m,
                default_max_response(v));
    EXPECT_NEAR(default_max_response(v) / measured_m, 1.0, 0.15) << to_string(v);
  }
  EXPECT_EQ(default_max_response(SaliencyVariant::kReference), 1500.0);
}

}  // namespace
}  // namespace dirtflow::stages

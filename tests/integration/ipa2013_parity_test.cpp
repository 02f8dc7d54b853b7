// graphs/ipa2013.yaml's saliency and normalisation against an independent re-computation of
// the reference arithmetic (shared spec, docs/algorithm.md sections 3-4), written here from the
// spec's steps in double precision and sharing no code with the stages: on 640x480 bird's-eye
// frames of synthetic scenes, warped by the real segmentation and warp stages.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <complex>
#include <iostream>
#include <string>
#include <vector>

#include "normalise/artificial_dirt.h"
#include "saliency/spectral_residual.h"
#include "segmentation/ground_segmentation.h"
#include "synth/synthetic_scene.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::stages {
namespace {

// ---- the spec's constants for the paper-era reference (autopnp 53509dd7) ----------------
constexpr double kRatio = 0.25;
constexpr int kBlurPasses = 3;
constexpr int kDilations = 2;
constexpr int kErosions = 35;
constexpr double kMaxResponse = 1500.0;  // M
constexpr int kDotSize = 3;              // ellipse box and stroke thickness (px)
constexpr double kDirtThreshold = 0.15;  // T_d
constexpr double kLogOfZero = -88.0297;  // OpenCV 4.6's log(0), which the reference gets

// ---- independent re-computation ----------------------------------------------------------
int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * (n - 1) - i;
  return i;
}

// Separable 3-tap filter, BORDER_REFLECT_101 (OpenCV's default for blur and GaussianBlur).
cv::Mat filter3(const cv::Mat& src, const std::array<double, 3>& k) {
  cv::Mat dst(src.size(), CV_64F);
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x) {
      double s = 0.0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          s += k[dy + 1] * k[dx + 1] *
               src.at<double>(reflect101(y + dy, src.rows), reflect101(x + dx, src.cols));
      dst.at<double>(y, x) = s;
    }
  return dst;
}

// Steps 1-6: per channel, |Re| of the unscaled inverse DFT of exp(L - mean3(L)) e^{i Phi},
// channel mean, three [1/4 1/2 1/4] passes, back to full size.
cv::Mat raw_saliency(const cv::Mat& bgr) {
  const cv::Size small(static_cast<int>(bgr.cols * kRatio), static_cast<int>(bgr.rows * kRatio));
  cv::Mat small8;
  cv::resize(bgr, small8, small, 0, 0, cv::INTER_LINEAR);
  std::vector<cv::Mat> channels;
  cv::split(small8, channels);
  cv::Mat sum(small, CV_64F, cv::Scalar(0));
  for (const cv::Mat& c8 : channels) {
    cv::Mat c;
    c8.convertTo(c, CV_64F, 1.0 / 255.0);
    cv::Mat spectrum;
    cv::dft(c, spectrum, cv::DFT_COMPLEX_OUTPUT);
    cv::Mat log_amplitude(small, CV_64F), phase(small, CV_64F);
    for (int y = 0; y < small.height; ++y)
      for (int x = 0; x < small.width; ++x) {
        const cv::Vec2d f = spectrum.at<cv::Vec2d>(y, x);
        const std::complex<double> z(f[0], f[1]);
        log_amplitude.at<double>(y, x) = std::abs(z) > 0 ? std::log(std::abs(z)) : kLogOfZero;
        phase.at<double>(y, x) = std::arg(z);
      }
    const cv::Mat residual = log_amplitude - filter3(log_amplitude, {1.0 / 3, 1.0 / 3, 1.0 / 3});
    cv::Mat back_in(small, CV_64FC2);
    for (int y = 0; y < small.height; ++y)
      for (int x = 0; x < small.width; ++x) {
        const std::complex<double> z =
            std::polar(std::exp(residual.at<double>(y, x)), phase.at<double>(y, x));
        back_in.at<cv::Vec2d>(y, x) = cv::Vec2d(z.real(), z.imag());
      }
    cv::Mat back;
    cv::dft(back_in, back, cv::DFT_INVERSE | cv::DFT_COMPLEX_OUTPUT);
    for (int y = 0; y < small.height; ++y)
      for (int x = 0; x < small.width; ++x)
        sum.at<double>(y, x) += std::abs(back.at<cv::Vec2d>(y, x)[0]);
  }
  cv::Mat mean = sum / 3.0;
  for (int i = 0; i < kBlurPasses; ++i) mean = filter3(mean, {0.25, 0.5, 0.25});
  cv::Mat full;
  cv::resize(mean, full, bgr.size(), 0, 0, cv::INTER_LINEAR);
  return full;
}

// Step 7: the floor mask dilated 2x, eroded 35x (3x3, fixed counts); the border band is kept.
cv::Mat restriction_of(const cv::Mat& floor_mask) {
  const cv::Mat square = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::Mat m;
  cv::dilate(floor_mask, m, square, cv::Point(-1, -1), kDilations);
  cv::erode(m, m, square, cv::Point(-1, -1), kErosions);
  return m;
}

cv::Mat restricted(const cv::Mat& map, const cv::Mat& restriction) {
  cv::Mat out(map.size(), CV_64F, cv::Scalar(0));
  map.copyTo(out, restriction);
  return out;
}

struct ByHand {
  cv::Mat saliency;    // D, CV_64F
  cv::Mat normalised;  // D_s, CV_64F
};

// Section 4: four dots (3x3 ellipse box, 3 px stroke) at fixed positions, into image and mask.
ByHand reference_by_hand(const cv::Mat& bgr, const cv::Mat& floor_mask) {
  ByHand out;
  out.saliency = restricted(raw_saliency(bgr), restriction_of(floor_mask));
  cv::Mat with_dots = bgr.clone(), mask_with_dots = floor_mask.clone();
  const double fx[4] = {0.4375, 0.5625, 0.4375, 0.5625};
  const double fy[4] = {0.4167, 0.4167, 0.5833, 0.5833};
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f centre(static_cast<float>(std::lround(fx[i] * bgr.cols)),
                             static_cast<float>(std::lround(fy[i] * bgr.rows)));
    const cv::RotatedRect box(centre, cv::Size2f(kDotSize, kDotSize), 0.0f);
    const bool white = i == 0 || i == 3;
    cv::ellipse(with_dots, box, cv::Scalar::all(white ? 255 : 0), kDotSize);
    cv::ellipse(mask_with_dots, box, cv::Scalar(255), kDotSize);
  }
  const cv::Mat artificial = restricted(raw_saliency(with_dots), restriction_of(mask_with_dots));
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(artificial, &lo, &hi, nullptr, nullptr, mask_with_dots);
  out.normalised = (out.saliency - lo) * (std::min(1.0, hi / kMaxResponse) / (hi - lo));
  return out;
}

// ---- the stages with graphs/ipa2013.yaml's parameters ------------------------------------
YAML::Node node_params(const YAML::Node& graph, const std::string& name) {
  for (const YAML::Node& n : graph["nodes"])
    if (n["name"].as<std::string>() == name) return n["params"];
  ADD_FAILURE() << "graphs/ipa2013.yaml has no node " << name;
  return {};
}

struct Ipa2013Params {
  SpectralResidualParams saliency;
  ArtificialDirtParams normalise;
};

// Reads the two nodes of the shipped graph and checks they say what the spec says, so that the
// comparison below is of the graph as shipped.
Ipa2013Params ipa2013_params() {
  const YAML::Node graph =
      YAML::LoadFile(std::string(DIRTFLOW_SOURCE_DIR) + "/graphs/ipa2013.yaml");
  const YAML::Node s = node_params(graph, "saliency");
  const YAML::Node n = node_params(graph, "normalise");
  EXPECT_EQ(s["variant"].as<std::string>(), "reference");
  EXPECT_EQ(s["image_size_ratio"].as<double>(), kRatio);
  EXPECT_EQ(s["blur_iterations"].as<int>(), kBlurPasses);
  EXPECT_EQ(s["blur_sigma"].as<double>(), 0.0);
  EXPECT_EQ(s["log_epsilon"].as<double>(), 0.0);
  EXPECT_EQ(s["mask_dilate_iterations"].as<int>(), kDilations);
  EXPECT_EQ(s["mask_erode_iterations"].as<int>(), kErosions);
  EXPECT_EQ(s["mask_vertical_erode_iterations"].as<int>(), 0);
  EXPECT_FALSE(s["scale_mask_with_width"].as<bool>());
  EXPECT_FALSE(s["zero_border"].as<bool>());
  EXPECT_EQ(n["mode"].as<std::string>(), "reference");
  EXPECT_EQ(n["max_expected_response"].as<double>(), kMaxResponse);
  EXPECT_EQ(n["dot_radius_px"].as<double>(), kDotSize);
  EXPECT_FALSE(n["scale_dots_with_width"].as<bool>());
  EXPECT_EQ(n["dot_shape"].as<std::string>(), "ellipse");
  EXPECT_EQ(n["dot_placement"].as<std::string>(), "fixed_in_mask");

  Ipa2013Params p;
  p.saliency.variant = SaliencyVariant::kReference;
  p.saliency.image_size_ratio = kRatio;
  p.saliency.blur_iterations = kBlurPasses;
  p.saliency.blur_sigma = 0.0;
  p.saliency.log_epsilon = 0.0;
  p.saliency.mask_dilate_iterations = kDilations;
  p.saliency.mask_erode_iterations = kErosions;
  p.saliency.mask_vertical_erode_iterations = 0;
  p.saliency.scale_mask_with_width = false;
  p.saliency.zero_border = false;
  p.normalise.mode = NormalisationMode::kReference;
  p.normalise.max_expected_response = kMaxResponse;
  p.normalise.dot_radius_px = kDotSize;
  p.normalise.scale_dots_with_width = false;
  p.normalise.dot_shape = DotShape::kEllipse;
  p.normalise.dot_placement = DotPlacement::kFixedInMask;
  return p;
}

BirdseyeView birdseye_frame(FloorType floor, DirtGroup dirt, int index) {
  SynthParams sp;
  sp.floor = floor;
  sp.dirt = dirt;
  sp.frame_count = 60;
  const SyntheticScene scene(sp);
  SyntheticFrame frame;
  scene.render(index, frame);
  GroundSegmentationWorkspace seg_ws;
  const FloorSegmentation seg = segment_ground(frame.cloud, frame.world_from_camera,
                                               GroundSegmentationParams::reference(), seg_ws);
  EXPECT_TRUE(seg.found) << seg.reason;
  BirdseyeWorkspace warp_ws;
  BirdseyeView view =
      warp_to_birdseye(frame.cloud, seg.floor_mask, seg.plane, scene.intrinsics(),
                       frame.world_from_camera, BirdseyeWarpParams::reference(), warp_ws);
  EXPECT_TRUE(view.ok) << view.reason;
  return view;
}

struct ParityCase {
  FloorType floor;
  DirtGroup dirt;
  int frame;
};

class Ipa2013Parity : public ::testing::TestWithParam<ParityCase> {};

TEST_P(Ipa2013Parity, SaliencyAndNormalisationMatchTheSpecToOneInTenThousandOfThePeak) {
  const Ipa2013Params params = ipa2013_params();
  const BirdseyeView view = birdseye_frame(GetParam().floor, GetParam().dirt, GetParam().frame);
  ASSERT_EQ(view.image.size(), cv::Size(640, 480));

  NormaliseWorkspace ws;
  const cv::Mat d = compute_saliency(view.image, view.valid_mask, params.saliency, ws.saliency);
  NormaliseInfo info;
  const cv::Mat ds = normalise_saliency(view.image, view.valid_mask, d, params.saliency,
                                        params.normalise, ws, &info);
  ASSERT_TRUE(info.reason.empty()) << info.reason;

  const ByHand expected = reference_by_hand(view.image, view.valid_mask);
  cv::Mat d64, ds64;
  d.convertTo(d64, CV_64F);
  ds.convertTo(ds64, CV_64F);
  double d_peak = 0.0, ds_peak = 0.0;
  cv::minMaxLoc(expected.saliency, nullptr, &d_peak);
  cv::minMaxLoc(expected.normalised, nullptr, &ds_peak);
  ASSERT_GT(d_peak, 0.0);
  const double d_error = cv::norm(d64, expected.saliency, cv::NORM_INF) / d_peak;
  const double ds_error = cv::norm(ds64, expected.normalised, cv::NORM_INF) / ds_peak;
  EXPECT_LE(d_error, 1e-4);
  EXPECT_LE(ds_error, 1e-4);

  cv::Mat stage_mask, expected_mask, differ;
  cv::compare(ds64, kDirtThreshold, stage_mask, cv::CMP_GT);
  cv::compare(expected.normalised, kDirtThreshold, expected_mask, cv::CMP_GT);
  cv::compare(stage_mask, expected_mask, differ, cv::CMP_NE);
  EXPECT_EQ(cv::countNonZero(differ), 0)
      << "of " << cv::countNonZero(expected_mask) << " pixels above T_d";
  std::cout << to_string(GetParam().floor) << " frame " << GetParam().frame
            << ": max |D - D_spec| = " << d_error
            << " of the peak, max |D_s - D_s,spec| = " << ds_error << ", "
            << cv::countNonZero(expected_mask) << " pixels above T_d, peak D_s " << ds_peak << "\n";
}

INSTANTIATE_TEST_SUITE_P(BirdseyeFrames, Ipa2013Parity,
                         ::testing::Values(ParityCase{FloorType::kOffice, DirtGroup::kPaper2, 30},
                                           ParityCase{FloorType::kKitchen, DirtGroup::kFood, 40},
                                           ParityCase{FloorType::kCarpet, DirtGroup::kLeaves, 20},
                                           ParityCase{FloorType::kCorridor, DirtGroup::kStones,
                                                      35}),
                         [](const auto& info) { return to_string(info.param.floor); });

}  // namespace
}  // namespace dirtflow::stages

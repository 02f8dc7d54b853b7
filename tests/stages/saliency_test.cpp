// Tests of the spectral residual saliency stage (docs/algorithm.md section 3).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "saliency/spectral_residual.h"

namespace dirtflow::stages {
namespace {

using Complex = std::complex<double>;

int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * (n - 1) - i;
  return i;
}

// 3x3 separable filter with taps k (k[0] at offset -1) and BORDER_REFLECT_101, in double.
cv::Mat filter3x3(const cv::Mat& src, const double k[3]) {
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

// The reference arithmetic of section 3, written step by step in double precision.
// The Gaussian taps for sigma (3 taps, normalised); sigma 0 = OpenCV's fixed [1/4 1/2 1/4].
std::array<double, 3> gaussian_taps(double sigma) {
  if (sigma == 0.0) return {0.25, 0.5, 0.25};
  const double w = std::exp(-1.0 / (2 * sigma * sigma));
  return {w / (1 + 2 * w), 1 / (1 + 2 * w), w / (1 + 2 * w)};
}

cv::Mat reference_by_hand(const cv::Mat& bgr, double ratio, int blur_iterations, double eps,
                          double blur_sigma = 0.8) {
  std::vector<cv::Mat> channels;
  cv::split(bgr, channels);
  cv::Mat sum;
  for (const cv::Mat& c8 : channels) {
    // 1. Downscale (bilinear) and scale to [0, 1].
    cv::Mat small8;
    if (ratio == 1.0)
      small8 = c8.clone();
    else
      cv::resize(c8, small8, cv::Size(), ratio, ratio, cv::INTER_LINEAR);
    cv::Mat c;
    small8.convertTo(c, CV_64F, 1.0 / 255.0);
    // 2. DFT, amplitude and phase.
    cv::Mat spec;
    cv::dft(c, spec, cv::DFT_COMPLEX_OUTPUT);
    cv::Mat amp(c.size(), CV_64F), phase(c.size(), CV_64F), logamp(c.size(), CV_64F);
    for (int y = 0; y < c.rows; ++y)
      for (int x = 0; x < c.cols; ++x) {
        const cv::Vec2d f = spec.at<cv::Vec2d>(y, x);
        const Complex z(f[0], f[1]);
        amp.at<double>(y, x) = std::abs(z);
        phase.at<double>(y, x) = std::arg(z);
        // 3. Log amplitude with the guard.
        logamp.at<double>(y, x) = std::log(std::abs(z) + eps);
      }
    // 4. Spectral residual against the 3x3 mean.
    const double mean_taps[3] = {1.0 / 3, 1.0 / 3, 1.0 / 3};
    const cv::Mat residual = logamp - filter3x3(logamp, mean_taps);
    // 5. Inverse DFT of exp(R) e^{i Phi}, unscaled.
    cv::Mat back_in(c.size(), CV_64FC2);
    for (int y = 0; y < c.rows; ++y)
      for (int x = 0; x < c.cols; ++x) {
        const Complex z = std::polar(std::exp(residual.at<double>(y, x)), phase.at<double>(y, x));
        back_in.at<cv::Vec2d>(y, x) = cv::Vec2d(z.real(), z.imag());
      }
    cv::Mat back;
    cv::dft(back_in, back, cv::DFT_INVERSE | cv::DFT_COMPLEX_OUTPUT);
    // 6. |Re|, summed here, averaged below.
    cv::Mat re(c.size(), CV_64F);
    for (int y = 0; y < c.rows; ++y)
      for (int x = 0; x < c.cols; ++x) re.at<double>(y, x) = std::abs(back.at<cv::Vec2d>(y, x)[0]);
    if (sum.empty())
      sum = re;
    else
      sum += re;
  }
  cv::Mat mean = sum / 3.0;
  const std::array<double, 3> gauss = gaussian_taps(blur_sigma);
  for (int i = 0; i < blur_iterations; ++i) mean = filter3x3(mean, gauss.data());
  cv::Mat mean32, out;
  mean.convertTo(mean32, CV_32F);
  cv::resize(mean32, out, bgr.size(), 0, 0, cv::INTER_LINEAR);
  return out;
}

// The phase-only map by hand, in double, with complex transforms both ways: per channel the
// squared magnitude of the unscaled inverse DFT of F / |F| (1 where F = 0), summed over the
// channels; ratio 1, no blur.
cv::Mat phase_only_by_hand(const cv::Mat& bgr) {
  std::vector<cv::Mat> channels;
  cv::split(bgr, channels);
  cv::Mat sum(bgr.size(), CV_64F, cv::Scalar(0));
  for (const cv::Mat& c8 : channels) {
    cv::Mat c, spec, back;
    c8.convertTo(c, CV_64F, 1.0 / 255.0);
    cv::dft(c, spec, cv::DFT_COMPLEX_OUTPUT);
    for (int y = 0; y < spec.rows; ++y)
      for (int x = 0; x < spec.cols; ++x) {
        cv::Vec2d& f = spec.at<cv::Vec2d>(y, x);
        const double amp = std::hypot(f[0], f[1]);
        f = amp > 0 ? cv::Vec2d(f[0] / amp, f[1] / amp) : cv::Vec2d(1.0, 0.0);
      }
    cv::dft(spec, back, cv::DFT_INVERSE | cv::DFT_COMPLEX_OUTPUT);
    for (int y = 0; y < back.rows; ++y)
      for (int x = 0; x < back.cols; ++x) {
        const cv::Vec2d& d = back.at<cv::Vec2d>(y, x);
        sum.at<double>(y, x) += d[0] * d[0] + d[1] * d[1];
      }
  }
  return sum;
}

cv::Mat random_image(cv::Size size, int seed) {
  cv::Mat img(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

// A periodic floor: vertical stripes (period 20 px) crossed by tile grooves every 80 px.
cv::Mat periodic_floor(cv::Size size) {
  cv::Mat img(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double stripe = 20.0 * std::sin(2.0 * CV_PI * x / 20.0);
      const bool groove = (x % 80) < 2 || (y % 80) < 2;
      const double v = 150.0 + stripe - (groove ? 40.0 : 0.0);
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(v * 0.9), cv::saturate_cast<uchar>(v),
                    cv::saturate_cast<uchar>(v * 1.1));
    }
  return img;
}

TEST(SpectralResidualSaliency, ReferenceMatchesStepByStepArithmetic) {
  const cv::Mat img = random_image({32, 24}, 7);
  SpectralResidualParams params;  // reference variant
  params.restrict_to_mask = false;
  params.zero_border = false;
  SaliencyWorkspace ws;
  for (double ratio : {1.0, 0.5}) {
    params.image_size_ratio = ratio;
    cv::Mat raw;
    compute_raw_saliency(img, params, ws, raw);
    const cv::Mat expected = reference_by_hand(img, ratio, params.blur_iterations, 1e-9);
    ASSERT_EQ(raw.type(), CV_32F);
    ASSERT_EQ(raw.size(), img.size());
    double max_expected = 0.0;
    cv::minMaxLoc(expected, nullptr, &max_expected);
    ASSERT_GT(max_expected, 0.0);
    // Float DFTs against double: 1e-4 of the peak.
    EXPECT_LE(cv::norm(raw, expected, cv::NORM_INF), 1e-4 * max_expected) << "ratio " << ratio;
    // The full stage with restriction off is the raw map.
    const cv::Mat full = compute_saliency(img, cv::Mat(), params, ws);
    EXPECT_EQ(cv::norm(full, raw, cv::NORM_INF), 0.0);
  }
}

TEST(SpectralResidualSaliency, BlurSigmaZeroIsOpenCvsFixedThreeTapKernel) {
  // The reference passes sigma 0: OpenCV's fixed [1/4 1/2 1/4] (sigma 0.8493), not sigma 0.8's
  // [0.239 0.522 0.239].
  const cv::Mat taps = cv::getGaussianKernel(3, 0.0, CV_64F);
  EXPECT_DOUBLE_EQ(taps.at<double>(0), 0.25);
  EXPECT_DOUBLE_EQ(taps.at<double>(1), 0.5);
  EXPECT_DOUBLE_EQ(taps.at<double>(2), 0.25);
  const std::array<double, 3> sigma08 = gaussian_taps(0.8);
  EXPECT_NEAR(sigma08[1], 0.522, 1e-3);
  EXPECT_NEAR(gaussian_taps(1.0 / std::sqrt(2.0 * std::log(2.0)))[1], 0.5, 1e-12);

  const cv::Mat img = random_image({64, 48}, 3);
  SpectralResidualParams params;
  params.blur_sigma = 0.0;
  SaliencyWorkspace ws;
  cv::Mat raw;
  compute_raw_saliency(img, params, ws, raw);
  const cv::Mat fixed_taps = reference_by_hand(img, 0.25, 3, 1e-9, 0.0);
  const cv::Mat sigma_08 = reference_by_hand(img, 0.25, 3, 1e-9, 0.8);
  double peak = 0.0;
  cv::minMaxLoc(fixed_taps, nullptr, &peak);
  EXPECT_LE(cv::norm(raw, fixed_taps, cv::NORM_INF), 1e-4 * peak);
  // The two kernels differ by far more than the float error.
  EXPECT_GT(cv::norm(raw, sigma_08, cv::NORM_INF), 2e-3 * peak);
}

TEST(SpectralResidualSaliency, SmallImageSizeIsTruncatedLikeTheReference) {
  EXPECT_EQ(downscaled_size({640, 480}, 0.25), cv::Size(160, 120));
  // 642 * 0.25 = 160.5 and 483 * 0.25 = 120.75: truncated, not rounded to 161 x 121.
  EXPECT_EQ(downscaled_size({642, 483}, 0.25), cv::Size(160, 120));
  const cv::Mat img = random_image({642, 483}, 5);
  SpectralResidualParams params;
  SaliencyWorkspace ws;
  cv::Mat raw;
  compute_raw_saliency(img, params, ws, raw);
  EXPECT_EQ(ws.small_bgr.size(), cv::Size(160, 120));
  EXPECT_EQ(raw.size(), img.size());
}

TEST(SpectralResidualSaliency, KeptBorderBandHoldsItsSaliency) {
  const cv::Mat img = random_image({640, 480}, 11);
  SpectralResidualParams params;  // floor everywhere (empty mask)
  SaliencyWorkspace ws;
  cv::Mat raw;
  compute_raw_saliency(img, params, ws, raw);
  params.zero_border = false;  // the reference's behaviour
  const cv::Mat kept = compute_saliency(img, cv::Mat(), params, ws);
  params.zero_border = true;
  const cv::Mat zeroed = compute_saliency(img, cv::Mat(), params, ws);
  // (5, 5) lies in the W/20 x H/20 = 32 x 24 band.
  EXPECT_GT(raw.at<float>(5, 5), 0.0f);
  EXPECT_EQ(kept.at<float>(5, 5), raw.at<float>(5, 5));
  EXPECT_EQ(zeroed.at<float>(5, 5), 0.0f);
  EXPECT_EQ(kept.at<float>(23, 31), raw.at<float>(23, 31));
  EXPECT_EQ(zeroed.at<float>(23, 31), 0.0f);
  EXPECT_EQ(zeroed.at<float>(24, 32), raw.at<float>(24, 32));  // first pixel past the band
}

TEST(SpectralResidualSaliency, PaperEraErosionCountsAreNotScaledWithWidth) {
  // Floor = the left 600 columns of a 1280 px wide image. Dilated 2x and eroded 35x (3x3) with
  // fixed counts, the restriction ends at column 599 + 2 - 35 = 566; scaled by 1280/640 it would
  // end at 599 + 4 - 70 = 533.
  const cv::Size size(1280, 480);
  cv::Mat valid(size, CV_8U, cv::Scalar(0));
  valid(cv::Rect(0, 0, 600, 480)).setTo(255);
  SpectralResidualParams params;
  params.mask_dilate_iterations = 2;
  params.mask_erode_iterations = 35;
  params.mask_vertical_erode_iterations = 0;
  params.zero_border = false;
  params.scale_mask_with_width = false;
  SaliencyWorkspace ws;
  cv::Mat restriction;
  compute_restriction_mask(size, valid, params, ws, restriction);
  EXPECT_EQ(restriction.at<uchar>(240, 566), 255);
  EXPECT_EQ(restriction.at<uchar>(240, 567), 0);
  EXPECT_EQ(restriction.at<uchar>(0, 0), 255);  // the image edge does not erode
  params.scale_mask_with_width = true;
  compute_restriction_mask(size, valid, params, ws, restriction);
  EXPECT_EQ(restriction.at<uchar>(240, 533), 255);
  EXPECT_EQ(restriction.at<uchar>(240, 534), 0);
}

TEST(SpectralResidualSaliency, RawScaleIsUnscaledInverseDft) {
  // One pixel impulse: |F| = const, so R = 0 everywhere and exp(R) e^{i Phi} = F / |F|: the
  // inverse (unscaled) DFT is N * delta, N = pixel count. With no blur and ratio 1, the
  // reference map is N at the impulse and 0 elsewhere.
  cv::Mat img(cv::Size(16, 12), CV_8UC3, cv::Scalar::all(0));
  img.at<cv::Vec3b>(5, 7) = cv::Vec3b(255, 255, 255);
  SpectralResidualParams params;
  params.image_size_ratio = 1.0;
  params.blur_iterations = 0;
  params.log_epsilon = 0.0;  // no zero amplitude here
  SaliencyWorkspace ws;
  cv::Mat raw;
  compute_raw_saliency(img, params, ws, raw);
  cv::Mat expected(img.size(), CV_32F, cv::Scalar(0));
  expected.at<float>(5, 7) = 16.0f * 12.0f;
  EXPECT_LE(cv::norm(raw, expected, cv::NORM_INF), 1e-3);
  // paper: sum over three channels of |N delta|^2 = 3 N^2.
  params.variant = SaliencyVariant::kPaper;
  compute_raw_saliency(img, params, ws, raw);
  expected.at<float>(5, 7) = 3.0f * 192.0f * 192.0f;
  EXPECT_LE(cv::norm(raw, expected, cv::NORM_INF), 1.0);
}

class SaliencyBlob : public ::testing::TestWithParam<SaliencyVariant> {};

TEST_P(SaliencyBlob, MaximumIsAtTheBlob) {
  cv::Mat img = periodic_floor({640, 480});
  const cv::Point blob(402, 214);  // ~2 cm dark blob at 300 px/m
  cv::circle(img, blob, 3, cv::Scalar(40, 30, 20), cv::FILLED);
  SpectralResidualParams params;
  params.variant = GetParam();
  SaliencyWorkspace ws;
  const cv::Mat sal = compute_saliency(img, cv::Mat(), params, ws);
  double max_value = 0.0;
  cv::Point max_at;
  cv::minMaxLoc(sal, nullptr, &max_value, nullptr, &max_at);
  EXPECT_TRUE(std::isfinite(max_value));
  EXPECT_LE(cv::norm(max_at - blob), 6.0)
      << "max at " << max_at << " for " << to_string(GetParam());
}

INSTANTIATE_TEST_SUITE_P(AllVariants, SaliencyBlob,
                         ::testing::Values(SaliencyVariant::kReference, SaliencyVariant::kPaper,
                                           SaliencyVariant::kPhaseOnly),
                         [](const auto& info) { return to_string(info.param); });

TEST(SpectralResidualSaliency, RestrictionZeroesOutsideErodedMaskAndBorder) {
  const cv::Mat img = random_image({640, 480}, 3);
  cv::Mat valid(img.size(), CV_8U, cv::Scalar(0));
  valid(cv::Rect(cv::Point(100, 80), cv::Point(540, 400))).setTo(255);
  SpectralResidualParams params;
  SaliencyWorkspace ws;
  // Dilate 2 then erode 25 (3x3): x [100,540) -> [123,517); y [80,400) -> [103,377);
  // then erode 15 vertically: y -> [118,362).
  cv::Mat restriction;
  compute_restriction_mask(img.size(), valid, params, ws, restriction);
  cv::Mat expected(img.size(), CV_8U, cv::Scalar(0));
  expected(cv::Rect(cv::Point(123, 118), cv::Point(517, 362))).setTo(255);
  EXPECT_EQ(cv::norm(restriction, expected, cv::NORM_INF), 0.0);

  const cv::Mat sal = compute_saliency(img, valid, params, ws);
  cv::Mat outside_values;
  sal.copyTo(outside_values, expected == 0);
  EXPECT_EQ(cv::norm(outside_values, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(sal), 0.9 * cv::countNonZero(expected));

  // No mask: only the W/20, H/20 band (32 px, 24 px) is zeroed.
  compute_restriction_mask(img.size(), cv::Mat(), params, ws, restriction);
  expected.setTo(0);
  expected(cv::Rect(cv::Point(32, 24), cv::Point(608, 456))).setTo(255);
  EXPECT_EQ(cv::norm(restriction, expected, cv::NORM_INF), 0.0);

  // Iterations scale with width/640 (rounded half away from zero): at 320 px wide dilate 1,
  // erode 13 (12.5), vertical 8 (7.5).
  cv::Mat half_valid(cv::Size(320, 240), CV_8U, cv::Scalar(0));
  half_valid(cv::Rect(cv::Point(50, 40), cv::Point(270, 200))).setTo(255);
  compute_restriction_mask(half_valid.size(), half_valid, params, ws, restriction);
  cv::Mat half_expected(half_valid.size(), CV_8U, cv::Scalar(0));
  half_expected(
      cv::Rect(cv::Point(50 - 1 + 13, 40 - 1 + 13 + 8), cv::Point(270 + 1 - 13, 200 + 1 - 13 - 8)))
      .setTo(255);
  EXPECT_EQ(cv::norm(restriction, half_expected, cv::NORM_INF), 0.0);

  // Both switched off: the raw map.
  params.restrict_to_mask = false;
  params.zero_border = false;
  cv::Mat raw;
  compute_raw_saliency(img, params, ws, raw);
  EXPECT_EQ(cv::norm(compute_saliency(img, valid, params, ws), raw, cv::NORM_INF), 0.0);
}

TEST(SpectralResidualSaliency, ConstantImagesGiveFiniteOutput) {
  SaliencyWorkspace ws;
  for (SaliencyVariant v :
       {SaliencyVariant::kReference, SaliencyVariant::kPaper, SaliencyVariant::kPhaseOnly}) {
    SpectralResidualParams params;
    params.variant = v;
    for (int level : {0, 128}) {
      const cv::Mat img(cv::Size(64, 48), CV_8UC3, cv::Scalar::all(level));
      const cv::Mat sal = compute_saliency(img, cv::Mat(), params, ws);
      EXPECT_TRUE(cv::checkRange(sal)) << to_string(v) << " level " << level;
    }
  }
  // Without the guard (the reference) a black or uniform image has zero amplitudes: log 0 is
  // OpenCV's finite -88, so the map stays finite instead of -inf / NaN.
  SpectralResidualParams unguarded;
  unguarded.log_epsilon = 0.0;
  for (int level : {0, 128}) {
    const cv::Mat uniform(cv::Size(64, 48), CV_8UC3, cv::Scalar::all(level));
    cv::Mat raw;
    compute_raw_saliency(uniform, unguarded, ws, raw);
    EXPECT_TRUE(cv::checkRange(raw)) << "level " << level;
  }
}

TEST(SpectralResidualSaliency, VariantNamesRoundTrip) {
  for (SaliencyVariant v :
       {SaliencyVariant::kReference, SaliencyVariant::kPaper, SaliencyVariant::kPhaseOnly}) {
    const auto parsed = parse_saliency_variant(to_string(v));
    ASSERT_TRUE(parsed.has_value());
    EXPECT_EQ(*parsed, v);
  }
  EXPECT_EQ(to_string(SaliencyVariant::kPhaseOnly), "phase_only");
  EXPECT_FALSE(parse_saliency_variant("Reference").has_value());
  EXPECT_FALSE(parse_saliency_variant("").has_value());
}

TEST(SpectralResidualSaliency, ValidateNamesTheBadField) {
  EXPECT_EQ(SpectralResidualParams{}.validate(), "");
  SpectralResidualParams p;
  p.image_size_ratio = 0.0;
  EXPECT_NE(p.validate().find("image_size_ratio"), std::string::npos);
  p = {};
  p.blur_iterations = -1;
  EXPECT_NE(p.validate().find("blur_iterations"), std::string::npos);
  p = {};
  p.blur_sigma = -0.1;
  EXPECT_NE(p.validate().find("blur_sigma"), std::string::npos);
  p.blur_sigma = 0.0;  // OpenCV's fixed kernel: valid
  EXPECT_EQ(p.validate(), "");
  p = {};
  p.log_epsilon = -1.0;
  EXPECT_NE(p.validate().find("log_epsilon"), std::string::npos);
  p = {};
  p.mask_erode_iterations = -3;
  EXPECT_NE(p.validate().find("mask iteration"), std::string::npos);
  p = {};
  p.border_fraction = 0.5;
  EXPECT_NE(p.validate().find("border_fraction"), std::string::npos);
}

void expect_invalid(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SpectralResidualSaliency, BadInputThrowsWithReason) {
  SaliencyWorkspace ws;
  SpectralResidualParams params;
  const cv::Mat img = random_image({64, 48}, 1);
  expect_invalid([&] { compute_saliency(cv::Mat(), cv::Mat(), params, ws); }, "empty");
  expect_invalid([&] { compute_saliency(cv::Mat(48, 64, CV_8UC1), cv::Mat(), params, ws); },
                 "CV_8UC3");
  expect_invalid(
      [&] { compute_saliency(img, cv::Mat(40, 64, CV_8U, cv::Scalar(255)), params, ws); },
      "size mismatch");
  expect_invalid([&] { compute_saliency(img, cv::Mat(48, 64, CV_32F, cv::Scalar(1)), params, ws); },
                 "CV_8U");
  params.image_size_ratio = 2.0;
  expect_invalid([&] { compute_saliency(img, cv::Mat(), params, ws); }, "image_size_ratio");
  params.image_size_ratio = 0.001;
  expect_invalid([&] { compute_saliency(img, cv::Mat(), params, ws); }, "empty");
}

TEST(SpectralResidualSaliency, WorkspaceReuseGivesIdenticalResults) {
  SaliencyWorkspace ws;
  SpectralResidualParams params;
  const cv::Mat a = random_image({640, 480}, 11);
  const cv::Mat b = random_image({320, 240}, 12);
  const cv::Mat first = compute_saliency(a, cv::Mat(), params, ws);
  compute_saliency(b, cv::Mat(), params, ws);  // different size in between
  const cv::Mat again = compute_saliency(a, cv::Mat(), params, ws);
  EXPECT_EQ(cv::norm(first, again, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace dirtflow::stages

namespace dirtflow::stages {
namespace {

// Peak of the saliency at `at` over the median of the restricted floor.
double peak_over_median(const cv::Mat& sal, cv::Point at) {
  double peak = 0;
  cv::minMaxLoc(sal(cv::Rect(at.x - 8, at.y - 8, 17, 17)), nullptr, &peak);
  std::vector<float> values;
  for (int y = 0; y < sal.rows; ++y)
    for (int x = 0; x < sal.cols; ++x)
      if (sal.at<float>(y, x) > 0) values.push_back(sal.at<float>(y, x));
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return peak / values[values.size() / 2];
}

// A 4 cm dark item on a grey floor with strong pixel-scale noise (fine carpet texture, sensor
// noise in the sharp near field). Bilinear 1/4 downscaling samples 2x2 of every 4x4 pixels, so
// the noise aliases into small-image blobs; area averaging averages all 16 and the item stands
// out further. Both find it; area by a wider margin.
TEST(SpectralResidualSaliency, AreaDownscaleLetsDirtStandOutOfPixelNoise) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar::all(128));
  cv::RNG rng(7);  // pixel noise, sigma 45 grey levels
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      for (int c = 0; c < 3; ++c)
        img.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<uchar>(128 + rng.gaussian(45));
  const cv::Point item(330, 250);
  cv::circle(img, item, 6, cv::Scalar(50, 45, 40), cv::FILLED);

  EXPECT_EQ(parse_downscale_method("area"), DownscaleMethod::kArea);
  EXPECT_EQ(parse_downscale_method(to_string(DownscaleMethod::kBilinear)),
            DownscaleMethod::kBilinear);
  EXPECT_FALSE(parse_downscale_method("cubic").has_value());

  double ratio[2] = {0, 0};
  for (DownscaleMethod method : {DownscaleMethod::kBilinear, DownscaleMethod::kArea}) {
    SpectralResidualParams params;
    params.variant = SaliencyVariant::kPhaseOnly;
    params.downscale = method;
    SaliencyWorkspace ws;
    const cv::Mat sal = compute_saliency(img, cv::Mat(), params, ws);
    cv::Point at;
    cv::minMaxLoc(sal, nullptr, nullptr, nullptr, &at);
    EXPECT_LE(cv::norm(at - item), 8.0) << to_string(method) << " max at " << at;
    ratio[method == DownscaleMethod::kArea] = peak_over_median(sal, item);
  }
  std::cout << "peak / median: bilinear " << ratio[0] << ", area " << ratio[1] << "\n";
  EXPECT_GT(ratio[1], 1.5 * ratio[0]);
}

// A tiled floor whose tiles do not fit the view a whole number of times holds nothing salient:
// phase-only saliency whitens the lattice away. But the DFT sees the image as periodic, so at
// its left edge the lattice meets its right edge out of step (and the top its bottom): a broken
// lattice, salient wherever a groove hits the edge, and reaching inside the zeroed border band.
// Mirroring the small image before the DFT keeps the lattice whole at the edges.
TEST(SpectralResidualSaliency, EdgePaddingRemovesTheJumpBetweenOppositeEdges) {
  const int tile_px = 53;  // 640 / 53 and 480 / 53 are not whole
  const int groove_px = 4;
  cv::Mat img(480, 640, CV_8UC3);
  cv::RNG rng(3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const bool groove = x % tile_px < groove_px || y % tile_px < groove_px;
      for (int c = 0; c < 3; ++c)
        img.at<cv::Vec3b>(y, x)[c] =
            cv::saturate_cast<uchar>((groove ? 70 : 160) + rng.gaussian(4));
    }

  SpectralResidualParams params;
  params.variant = SaliencyVariant::kPhaseOnly;
  params.downscale = DownscaleMethod::kArea;
  const int band_x = static_cast<int>(640 * params.border_fraction);  // 32 px, zeroed
  const int band_y = static_cast<int>(480 * params.border_fraction);  // 24 px
  cv::Mat beside(480, 640, CV_8U, cv::Scalar(0));  // 24 px inside the band, all around
  beside(cv::Rect(band_x, band_y, 640 - 2 * band_x, 480 - 2 * band_y)).setTo(255);
  beside(cv::Rect(band_x + 24, band_y + 24, 640 - 2 * band_x - 48, 480 - 2 * band_y - 48)).setTo(0);
  cv::Mat middle(480, 640, CV_8U, cv::Scalar(0));
  middle(cv::Rect(160, 120, 320, 240)).setTo(255);

  double beside_over_middle[2] = {0, 0};
  for (double padding : {0.0, 0.1}) {
    params.edge_padding = padding;
    SaliencyWorkspace ws;
    const cv::Mat sal = compute_saliency(img, cv::Mat(), params, ws);
    double beside_peak = 0, middle_peak = 0;
    cv::minMaxLoc(sal, nullptr, &beside_peak, nullptr, nullptr, beside);
    cv::minMaxLoc(sal, nullptr, &middle_peak, nullptr, nullptr, middle);
    beside_over_middle[padding > 0] = beside_peak / middle_peak;
  }
  std::cout << "peak inside the band / peak in the middle: unpadded " << beside_over_middle[0]
            << ", padded " << beside_over_middle[1] << "\n";
  // Unpadded, the strongest saliency of the empty floor lies at the edge; padded, it does not.
  EXPECT_GT(beside_over_middle[0], 1.1);
  EXPECT_LT(beside_over_middle[1], 0.95);
}

TEST(SpectralResidualSaliency, EdgePaddingOutsideItsRangeIsNamed) {
  SpectralResidualParams params;
  params.edge_padding = 0.6;
  EXPECT_NE(params.validate().find("edge_padding"), std::string::npos);
  params.edge_padding = -0.1;
  EXPECT_NE(params.validate().find("edge_padding"), std::string::npos);
  params.edge_padding = 0.5;
  EXPECT_EQ(params.validate(), "");
}

// The phase-only variant runs on the packed real spectrum and a real-output inverse; it must
// give the complex pair's map for every parity of width and height (the packing differs), and
// for a single row or column. (A constant channel is no test: its spectrum off DC is rounding
// noise, whose phases either way are noise.)
TEST(SpectralResidualSaliency, PhaseOnlyOnThePackedSpectrumEqualsTheComplexTransform) {
  SpectralResidualParams params;
  params.variant = SaliencyVariant::kPhaseOnly;
  params.image_size_ratio = 1.0;
  params.blur_iterations = 0;
  SaliencyWorkspace ws;
  cv::Mat raw;
  int seed = 1;
  for (const cv::Size size : {cv::Size(17, 11), cv::Size(18, 12), cv::Size(17, 12),
                              cv::Size(18, 11), cv::Size(40, 1), cv::Size(1, 9)}) {
    SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height));
    const cv::Mat img = random_image(size, seed++);
    compute_raw_saliency(img, params, ws, raw);
    const cv::Mat expected = phase_only_by_hand(img);
    cv::Mat raw64;
    raw.convertTo(raw64, CV_64F);
    double peak = 0;
    cv::minMaxLoc(expected, nullptr, &peak);
    ASSERT_GT(peak, 0.0);
    EXPECT_LE(cv::norm(raw64, expected, cv::NORM_INF), 1e-4 * peak);
  }
}

// The grey channel: on a grey image the three colour channels are the grey one, so the
// phase-only map over B, G, R is exactly three times the map of the grey channel alone; an item
// that differs from the floor in hue but not in grey is seen by the colour channels only.
TEST(SpectralResidualSaliency, GreyChannelSeesGreyOnly) {
  EXPECT_EQ(parse_saliency_channels("grey"), SaliencyChannels::kGrey);
  EXPECT_EQ(parse_saliency_channels(to_string(SaliencyChannels::kBgr)), SaliencyChannels::kBgr);
  EXPECT_FALSE(parse_saliency_channels("gray").has_value());

  SpectralResidualParams params;
  params.variant = SaliencyVariant::kPhaseOnly;
  params.image_size_ratio = 1.0;
  params.blur_iterations = 0;
  SaliencyWorkspace ws;
  cv::Mat grey8(24, 32, CV_8U), grey_image, bgr_map, grey_map;
  cv::RNG(4).fill(grey8, cv::RNG::UNIFORM, 0, 256);
  cv::cvtColor(grey8, grey_image, cv::COLOR_GRAY2BGR);
  compute_raw_saliency(grey_image, params, ws, bgr_map);
  params.channels = SaliencyChannels::kGrey;
  compute_raw_saliency(grey_image, params, ws, grey_map);
  double peak = 0;
  cv::minMaxLoc(bgr_map, nullptr, &peak);
  EXPECT_LE(cv::norm(bgr_map, 3.0 * grey_map, cv::NORM_INF), 1e-4 * peak);

  // A floor of grey noise (128, sigma 8, the same in B, G and R) with a 6 px square shifted in
  // hue but not in grey (B +60, G -30, R +36: 0.114 B + 0.587 G + 0.299 R unchanged).
  cv::Mat noise(48, 64, CV_32F), noise8, floor;
  cv::RNG(6).fill(noise, cv::RNG::NORMAL, 128.0, 8.0);
  noise.convertTo(noise8, CV_8U);
  cv::cvtColor(noise8, floor, cv::COLOR_GRAY2BGR);
  const cv::Rect square(30, 20, 6, 6);
  cv::add(floor(square), cv::Scalar(60, 0, 36), floor(square));
  cv::subtract(floor(square), cv::Scalar(0, 30, 0), floor(square));
  cv::Mat grey_floor;
  cv::cvtColor(floor, grey_floor, cv::COLOR_BGR2GRAY);
  ASSERT_LE(cv::norm(grey_floor, noise8, cv::NORM_INF), 2.0);  // the square is not in the grey
  auto contrast = [&](const cv::Mat& map) {  // mean over the square / mean over the image
    return cv::mean(map(square))[0] / cv::mean(map)[0];
  };
  params.channels = SaliencyChannels::kBgr;
  compute_raw_saliency(floor, params, ws, bgr_map);
  params.channels = SaliencyChannels::kGrey;
  compute_raw_saliency(floor, params, ws, grey_map);
  EXPECT_GT(contrast(bgr_map), 5.0);
  EXPECT_LT(contrast(grey_map), 2.0);
}

}  // namespace
}  // namespace dirtflow::stages

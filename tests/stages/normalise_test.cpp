// Tests of the artificial-dirt normalisation stage (docs/algorithm.md section 4).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <functional>
#include <stdexcept>

#include "normalise/artificial_dirt.h"
#include "normalise_test_floor.h"

namespace dirtflow::stages {
namespace {

constexpr double kDirtThreshold = 0.15;  // T_d, the paper's evaluated choice
const cv::Size kSize(640, 480);
const cv::Point kBlob(400, 300);

cv::Mat with_blob(const cv::Mat& floor, bool dark) {
  cv::Mat img = floor.clone();
  // A ~3 cm item at 300 px/m.
  cv::circle(img, kBlob, 4, dark ? cv::Scalar(40, 50, 60) : cv::Scalar(230, 235, 240), cv::FILLED);
  return img;
}

struct Outcome {
  cv::Mat normalised;
  NormaliseInfo info;
};

Outcome run_chain(const cv::Mat& img, const cv::Mat& valid, SaliencyVariant variant,
                  NormalisationMode mode) {
  SpectralResidualParams sp;
  sp.variant = variant;
  ArtificialDirtParams ap;
  ap.mode = mode;
  NormaliseWorkspace ws;
  const cv::Mat d = compute_saliency(img, valid, sp, ws.saliency);
  Outcome r;
  r.normalised = normalise_saliency(img, valid, d, sp, ap, ws, &r.info);
  return r;
}

double max_of(const cv::Mat& m) {
  double hi = 0.0;
  cv::minMaxLoc(m, nullptr, &hi);
  return hi;
}

TEST(ArtificialDirtNormalisation, BoundedInBothModes) {
  const cv::Mat img = with_blob(testing::periodic_floor(kSize), true);
  for (SaliencyVariant v :
       {SaliencyVariant::kReference, SaliencyVariant::kPaper, SaliencyVariant::kPhaseOnly}) {
    for (NormalisationMode mode : {NormalisationMode::kReference, NormalisationMode::kPaper}) {
      const Outcome r = run_chain(img, cv::Mat(), v, mode);
      ASSERT_EQ(r.normalised.type(), CV_32F);
      ASSERT_EQ(r.normalised.size(), kSize);
      double lo = 0.0, hi = 0.0;
      cv::minMaxLoc(r.normalised, &lo, &hi);
      EXPECT_GE(lo, 0.0);
      EXPECT_TRUE(r.info.reason.empty()) << r.info.reason;
      if (mode == NormalisationMode::kReference) {
        // The border band zeroes D_a somewhere on the mask: min D_a = 0 and the divisor is
        // max(max D_a, M).
        EXPECT_EQ(r.info.min_artificial, 0.0);
        EXPECT_DOUBLE_EQ(r.info.divisor, std::max(r.info.max_artificial, default_max_response(v)));
      } else {
        EXPECT_LE(r.info.cap, 1.0);
        EXPECT_DOUBLE_EQ(r.info.cap,
                         std::min(r.info.max_artificial / default_max_response(v), 1.0));
        EXPECT_LE(hi, r.info.cap + 1e-6);
      }
    }
  }
}

TEST(ArtificialDirtNormalisation, ReferenceModeIsDOverMaxOfDotsAndMWhenMinIsZero) {
  // With min D_a = 0 (the zeroed border band), D_s = D / max(max D_a, M), unclamped.
  const cv::Mat img = testing::representative_floor(kSize);
  SpectralResidualParams sp;
  NormaliseWorkspace ws;
  cv::Mat d(kSize, CV_32F, cv::Scalar(0));
  d.at<float>(200, 300) = 750.0f;
  d.at<float>(201, 300) = 1.0e6f;  // far above any response: 10, not clamped
  ArtificialDirtParams ap;
  ap.max_expected_response = 1.0e5;  // larger than max D_a: the divisor is M
  NormaliseInfo info;
  const cv::Mat ds = normalise_saliency(img, cv::Mat(), d, sp, ap, ws, &info);
  EXPECT_DOUBLE_EQ(info.divisor, 1.0e5);
  EXPECT_NEAR(ds.at<float>(200, 300), 750.0 / 1.0e5, 1e-7);
  EXPECT_NEAR(ds.at<float>(201, 300), 10.0, 1e-5);
  EXPECT_EQ(ds.at<float>(0, 0), 0.0f);
  ap.max_expected_response = 1.0;  // smaller than max D_a: the divisor is max D_a
  normalise_saliency(img, cv::Mat(), d, sp, ap, ws, &info);
  EXPECT_DOUBLE_EQ(info.divisor, info.max_artificial);
}

TEST(ArtificialDirtNormalisation, PaperModeFollowsEquations15To17) {
  const cv::Mat img = testing::representative_floor(kSize);
  SpectralResidualParams sp;
  sp.variant = SaliencyVariant::kPaper;
  ArtificialDirtParams ap;
  ap.mode = NormalisationMode::kPaper;
  NormaliseWorkspace ws;
  const cv::Mat d = compute_saliency(img, cv::Mat(), sp, ws.saliency);
  NormaliseInfo info;
  const cv::Mat ds = normalise_saliency(img, cv::Mat(), d, sp, ap, ws, &info);
  const double r = std::min(info.max_artificial / default_max_response(sp.variant), 1.0);
  const double s = r / (info.max_artificial - info.min_artificial);
  EXPECT_DOUBLE_EQ(info.cap, r);
  EXPECT_DOUBLE_EQ(info.scale, s);
  const cv::Point p(320, 240);
  EXPECT_NEAR(ds.at<float>(p), std::min(s * (d.at<float>(p) - info.min_saliency), r), 1e-5);
}

// The separation the threshold relies on, for the variant/mode pairs where it holds with a
// fixed T_d = 0.15 on the synthetic floor (measured values in normalise/README.md).
struct Pair {
  SaliencyVariant variant;
  NormalisationMode mode;
};

class CleanVersusDirty : public ::testing::TestWithParam<Pair> {};

TEST_P(CleanVersusDirty, CleanFloorBelowThresholdDirtAbove) {
  const Pair p = GetParam();
  for (const cv::Mat& floor :
       {testing::representative_floor(kSize), testing::periodic_floor(kSize)}) {
    const Outcome clean = run_chain(floor, cv::Mat(), p.variant, p.mode);
    EXPECT_LT(max_of(clean.normalised), kDirtThreshold);
    for (bool dark : {true, false}) {
      const Outcome dirty = run_chain(with_blob(floor, dark), cv::Mat(), p.variant, p.mode);
      EXPECT_GT(dirty.normalised.at<float>(kBlob), kDirtThreshold) << (dark ? "dark" : "bright");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Separating, CleanVersusDirty,
    ::testing::Values(Pair{SaliencyVariant::kPaper, NormalisationMode::kPaper},
                      Pair{SaliencyVariant::kPhaseOnly, NormalisationMode::kPaper},
                      Pair{SaliencyVariant::kPhaseOnly, NormalisationMode::kReference}),
    [](const auto& info) {
      return to_string(info.param.variant) + "_" + to_string(info.param.mode);
    });

TEST(ArtificialDirtNormalisation, FaithfulReferenceChainNeedsAHigherThreshold) {
  // The reference chain (|Re| unsquared + D / max(D_a, M)) keeps the DC offset of the unscaled
  // inverse DFT: a clean floor reaches about half the dots' level, above T_d = 0.15. What
  // still holds: the dirt blob is clearly above everything on the clean floor.
  const cv::Mat floor = testing::periodic_floor(kSize);
  const Outcome clean =
      run_chain(floor, cv::Mat(), SaliencyVariant::kReference, NormalisationMode::kReference);
  const Outcome dirty = run_chain(with_blob(floor, true), cv::Mat(), SaliencyVariant::kReference,
                                  NormalisationMode::kReference);
  EXPECT_GT(max_of(clean.normalised), kDirtThreshold);  // documents the behaviour
  EXPECT_GT(dirty.normalised.at<float>(kBlob), 1.5 * max_of(clean.normalised));
}

TEST(ArtificialDirtNormalisation, Textureless) {
  // A perfectly constant floor (synthetic scenes): every non-DC bin is 0, so D is a constant
  // (phase_only: 0). Paper mode subtracts min D and gives 0 for every variant; the reference
  // chain does not: it subtracts min D_a (0, from the border band), so the constant stays, and
  // unclamped it is far above 1 on the whole floor (see README "Known limitation").
  const cv::Mat flat(kSize, CV_8UC3, cv::Scalar(120, 130, 140));
  for (SaliencyVariant v :
       {SaliencyVariant::kReference, SaliencyVariant::kPaper, SaliencyVariant::kPhaseOnly}) {
    const Outcome r = run_chain(flat, cv::Mat(), v, NormalisationMode::kPaper);
    EXPECT_EQ(max_of(r.normalised), 0.0) << to_string(v);
  }
  const Outcome pft =
      run_chain(flat, cv::Mat(), SaliencyVariant::kPhaseOnly, NormalisationMode::kReference);
  EXPECT_EQ(max_of(pft.normalised), 0.0);
  const Outcome ref =
      run_chain(flat, cv::Mat(), SaliencyVariant::kReference, NormalisationMode::kReference);
  EXPECT_GT(max_of(ref.normalised), 1.0);  // documents the limitation
}

TEST(ArtificialDirtNormalisation, DotsAtReferencePositionsWhiteUpperLeftLowerRight) {
  const Outcome r = run_chain(testing::representative_floor(kSize), cv::Mat(),
                              SaliencyVariant::kReference, NormalisationMode::kReference);
  const cv::Point expected[4] = {{280, 200}, {360, 200}, {280, 280}, {360, 280}};
  const bool white[4] = {true, false, false, true};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.info.dots[i].centre, expected[i]) << i;
    EXPECT_EQ(r.info.dots[i].white, white[i]) << i;
    EXPECT_FALSE(r.info.dots[i].moved) << i;
  }
  EXPECT_EQ(r.info.dot_radius, 3);
}

TEST(ArtificialDirtNormalisation, DotsMoveOntoValidFloor) {
  // Floor only in the left part: every default position (x = 280 or 360) is masked out.
  cv::Mat valid(kSize, CV_8U, cv::Scalar(0));
  valid(cv::Rect(0, 0, 250, 480)).setTo(255);
  const cv::Mat img = testing::representative_floor(kSize);
  const Outcome r =
      run_chain(img, valid, SaliencyVariant::kReference, NormalisationMode::kReference);
  ASSERT_TRUE(r.info.reason.empty()) << r.info.reason;
  SpectralResidualParams sp;
  SaliencyWorkspace sw;
  cv::Mat restriction;
  compute_restriction_mask(kSize, valid, sp, sw, restriction);
  const int rad = r.info.dot_radius;
  for (const ArtificialDot& d : r.info.dots) {
    EXPECT_TRUE(d.moved);
    // The whole dot lies on the restricted floor.
    const cv::Rect box(d.centre.x - rad, d.centre.y - rad, 2 * rad + 1, 2 * rad + 1);
    ASSERT_EQ(box & cv::Rect(cv::Point(0, 0), kSize), box);
    EXPECT_EQ(cv::countNonZero(restriction(box)), box.area()) << d.centre;
    EXPECT_NE(valid.at<uchar>(d.centre), 0);
    // Nearest such place: the dot's edge on the last restricted column, 250 - 1 + 2 - 25 = 226.
    EXPECT_EQ(d.centre.x, 226 - rad) << d.centre;
  }
  EXPECT_GT(r.info.max_artificial, 0.0);
}

TEST(ArtificialDirtNormalisation, NoFloorGivesZerosAndAReason) {
  const cv::Mat img = testing::representative_floor(kSize);
  const cv::Mat none(kSize, CV_8U, cv::Scalar(0));
  const Outcome r = run_chain(img, none, SaliencyVariant::kReference, NormalisationMode::kPaper);
  EXPECT_FALSE(r.info.reason.empty());
  EXPECT_EQ(cv::countNonZero(r.normalised), 0);
}

TEST(ArtificialDirtNormalisation, EnumsParseAndPrint) {
  for (NormalisationMode m :
       {NormalisationMode::kReference, NormalisationMode::kPaper, NormalisationMode::kLocal})
    EXPECT_EQ(parse_normalisation_mode(to_string(m)), m);
  for (DotShape s : {DotShape::kDisc, DotShape::kSquare})
    EXPECT_EQ(parse_dot_shape(to_string(s)), s);
  EXPECT_FALSE(parse_normalisation_mode("ref").has_value());
  EXPECT_FALSE(parse_dot_shape("circle").has_value());
}

void expect_invalid(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ArtificialDirtNormalisation, BadInputThrowsWithReason) {
  const cv::Mat img = testing::representative_floor({64, 48});
  const cv::Mat d(img.size(), CV_32F, cv::Scalar(0));
  SpectralResidualParams sp;
  ArtificialDirtParams ap;
  NormaliseWorkspace ws;
  expect_invalid([&] { normalise_saliency(cv::Mat(), cv::Mat(), d, sp, ap, ws); }, "empty");
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), cv::Mat(), sp, ap, ws); }, "empty");
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), cv::Mat(40, 64, CV_32F), sp, ap, ws); },
                 "size mismatch");
  expect_invalid([&] { normalise_saliency(img, cv::Mat(40, 64, CV_8U), d, sp, ap, ws); },
                 "size mismatch");
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), cv::Mat(48, 64, CV_8U), sp, ap, ws); },
                 "CV_32F");
  ap.dot_radius_px = 0.0;
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), d, sp, ap, ws); }, "dot_radius_px");
  ap = {};
  ap.max_expected_response = -1.0;
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), d, sp, ap, ws); },
                 "max_expected_response");
  ap = {};
  ap.dot_positions[2] = cv::Point2d(1.5, 0.5);
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), d, sp, ap, ws); }, "dot_positions");
  ap = {};
  ap.local_guard_px = ap.local_window_px;
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), d, sp, ap, ws); }, "local_guard_px");
  ap = {};
  ap.local_sigma_scale = 0.0;
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), d, sp, ap, ws); }, "local_sigma_scale");
  ap = {};
  sp.image_size_ratio = 0.0;
  expect_invalid([&] { normalise_saliency(img, cv::Mat(), d, sp, ap, ws); }, "image_size_ratio");
}

// ---- local mode: sigmas above the ring of floor around each pixel ----

// A saliency map made of a checkerboard mean +- amp: over the ring between an odd 81 and an odd
// 35 px square centred on any pixel the two colours are exactly balanced (2668 pixels each), so
// its mean is `mean` and its standard deviation exactly `amp`.
cv::Mat checkerboard_saliency(cv::Size size, float mean, float amp_left, float amp_right) {
  cv::Mat d(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const float amp = x < size.width / 2 ? amp_left : amp_right;
      d.at<float>(y, x) = mean + ((x + y) % 2 == 0 ? amp : -amp);
    }
  return d;
}

// The same peak, 2.0 above the mean, on a quiet half (sigma 0.2) and a busy half (sigma 1),
// through the local mode with statistics at `stats_ratio` of the size.
const cv::Point kQuietPeak(160, 240), kBusyPeak(480, 240);
cv::Mat two_peaks_normalised(double stats_ratio) {
  ArtificialDirtParams p;
  p.mode = NormalisationMode::kLocal;  // defaults: ring 81 / 35 px, 0.04 per sigma
  p.local_stats_ratio = stats_ratio;
  const cv::Mat restriction(kSize, CV_8U, cv::Scalar(255));
  cv::Mat d = checkerboard_saliency(kSize, 3.0f, 0.2f, 1.0f);
  d.at<float>(kQuietPeak) = 5.0f;
  d.at<float>(kBusyPeak) = 5.0f;
  NormaliseWorkspace ws;
  return normalise_locally(d, restriction, p, ws);
}

TEST(LocalNormalisation, OutputIsSigmasAboveTheRingTimesTheScale) {
  const cv::Mat ds = two_peaks_normalised(1.0);                   // exact: statistics at full size
  EXPECT_NEAR(ds.at<float>(kQuietPeak), 0.04 * 2.0 / 0.2, 1e-4);  // 10 sigma -> 0.4
  EXPECT_NEAR(ds.at<float>(kBusyPeak), 0.04 * 2.0 / 1.0, 1e-4);   // 2 sigma -> 0.08
  // Far from the peaks: a "+" pixel is 1 sigma above its ring, a "-" pixel below it (0).
  EXPECT_NEAR(ds.at<float>(100, 100), 0.04, 1e-4);  // (x + y) even: mean + amp
  EXPECT_NEAR(ds.at<float>(100, 101), 0.0, 1e-6);
  // A fixed T_d of 0.15 (3.75 sigma) keeps the quiet peak and drops the busy one.
  EXPECT_GT(ds.at<float>(kQuietPeak), kDirtThreshold);
  EXPECT_LT(ds.at<float>(kBusyPeak), kDirtThreshold);
}

// The default takes the statistics at 1/4 size: area averaging of D and of D^2 keeps the ring's
// mean and sigma (the checkerboard's 4x4 blocks average to the mean, their squares to
// mean^2 + amp^2), so the same peaks get (nearly) the same answer.
TEST(LocalNormalisation, QuarterSizeStatisticsGiveTheSameAnswer) {
  ArtificialDirtParams p;
  ASSERT_EQ(p.local_stats_ratio, 0.25);
  const cv::Mat ds = two_peaks_normalised(p.local_stats_ratio);
  EXPECT_NEAR(ds.at<float>(kQuietPeak), 0.4, 0.01);
  EXPECT_NEAR(ds.at<float>(kBusyPeak), 0.08, 0.002);
  EXPECT_NEAR(ds.at<float>(100, 100), 0.04, 0.002);
  p.local_stats_ratio = 0.0;
  EXPECT_NE(p.validate().find("local_stats_ratio"), std::string::npos);
}

TEST(LocalNormalisation, InvariantToTheRawScaleAndZeroOffFloor) {
  ArtificialDirtParams p;
  p.mode = NormalisationMode::kLocal;
  p.local_stats_ratio = 1.0;
  cv::Mat restriction(kSize, CV_8U, cv::Scalar(0));
  restriction(cv::Rect(100, 80, 440, 320)).setTo(255);
  cv::Mat d = checkerboard_saliency(kSize, 3.0f, 0.5f, 0.5f);
  d.at<float>(240, 320) = 6.0f;
  d.setTo(0.0f, restriction == 0);
  NormaliseWorkspace ws;
  const cv::Mat a = normalise_locally(d, restriction, p, ws).clone();
  const cv::Mat b = normalise_locally(d * 1500.0, restriction, p, ws);
  EXPECT_LT(cv::norm(a, b, cv::NORM_INF), 1e-5);
  double outside = 0;
  cv::minMaxLoc(a, nullptr, &outside, nullptr, nullptr, restriction == 0);
  EXPECT_EQ(outside, 0.0);
  EXPECT_NEAR(a.at<float>(240, 320), 0.04 * 3.0 / 0.5, 1e-4);  // 6 sigma
}

TEST(LocalNormalisation, FindsTheBlobWithoutDrawingDots) {
  const cv::Mat img = with_blob(testing::periodic_floor(kSize), true);
  SpectralResidualParams sp;
  sp.variant = SaliencyVariant::kPhaseOnly;
  ArtificialDirtParams ap;
  ap.mode = NormalisationMode::kLocal;
  NormaliseWorkspace ws;
  const cv::Mat d = compute_saliency(img, cv::Mat(), sp, ws.saliency);
  NormaliseInfo info;
  const cv::Mat ds = normalise_saliency(img, cv::Mat(), d, sp, ap, ws, &info);
  EXPECT_TRUE(info.reason.empty()) << info.reason;
  EXPECT_EQ(info.max_artificial, 0.0);  // no second saliency pass
  cv::Point at;
  double hi = 0;
  cv::minMaxLoc(ds, nullptr, &hi, nullptr, &at);
  EXPECT_LT(cv::norm(at - kBlob), 12.0) << at;  // within 4 cm (PFT peaks on the item's rim)
  EXPECT_GT(hi, kDirtThreshold);
}

TEST(LocalNormalisation, NoFloorGivesZerosAndAReason) {
  const cv::Mat img = testing::representative_floor(kSize);
  const cv::Mat none(kSize, CV_8U, cv::Scalar(0));
  const Outcome r = run_chain(img, none, SaliencyVariant::kPhaseOnly, NormalisationMode::kLocal);
  EXPECT_FALSE(r.info.reason.empty());
  EXPECT_EQ(cv::countNonZero(r.normalised), 0);
}

TEST(ArtificialDirtNormalisation, WorksWithAnotherSaliencyFunction) {
  // Plug a trivial raw saliency (grey deviation from 128) through normalise_saliency_with.
  const cv::Mat img(kSize, CV_8UC3, cv::Scalar::all(128));
  const RawSaliencyFunction raw = [](const cv::Mat& bgr, cv::Mat& out) {
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    grey.convertTo(out, CV_32F);
    out = cv::abs(out - 128.0);
  };
  cv::Mat d;
  raw(img, d);
  const cv::Mat restriction(kSize, CV_8U, cv::Scalar(255));
  NormaliseWorkspace ws;
  NormaliseInfo info;
  ArtificialDirtParams ap;
  normalise_saliency_with(img, cv::Mat(), d, restriction, raw, {}, 1000.0, ap, ws, &info);
  // White dots: |255 - 128| = 127; black: 128. Max over the image = 128.
  EXPECT_DOUBLE_EQ(info.max_artificial, 128.0);
  EXPECT_DOUBLE_EQ(info.divisor, 1000.0);
}

}  // namespace
}  // namespace dirtflow::stages

namespace dirtflow::stages {
namespace {

// A hand-made saliency: the grey level plus 5, so that the black dots give min D_a = 5 > 0.
void grey_plus_five(const cv::Mat& bgr, cv::Mat& out) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(out, CV_32F, 1.0, 5.0);
}

void keep_everything(const cv::Mat& mask, cv::Mat& restriction) {
  restriction.create(mask.size(), CV_8U);
  restriction.setTo(255);
}

TEST(ReferenceNormalisation, FormulaWithPositiveMinimumAndNoClamp) {
  // Grey 100 everywhere, so D = 105; with the dots D_a runs from 5 (black) to 260 (white).
  // D_s = (D - min D_a) * min(1, max D_a / M) / (max D_a - min D_a).
  const cv::Mat img(kSize, CV_8UC3, cv::Scalar::all(100));
  cv::Mat d;
  grey_plus_five(img, d);
  d.at<float>(10, 10) = 1000.0f;  // far above the dots: (1000 - 5) / 255, left above 1
  const cv::Mat restriction(kSize, CV_8U, cv::Scalar(255));
  ArtificialDirtParams ap;
  ap.mode = NormalisationMode::kReference;
  ap.dot_placement = DotPlacement::kFixedInMask;
  ap.dot_shape = DotShape::kEllipse;
  NormaliseWorkspace ws;
  NormaliseInfo info;
  for (double m : {130.0, 520.0}) {
    const cv::Mat ds = normalise_saliency_with(img, cv::Mat(), d, restriction, grey_plus_five,
                                               keep_everything, m, ap, ws, &info);
    ASSERT_TRUE(info.reason.empty()) << info.reason;
    EXPECT_DOUBLE_EQ(info.min_artificial, 5.0);
    EXPECT_DOUBLE_EQ(info.max_artificial, 260.0);
    const double factor = std::min(1.0, 260.0 / m);  // 1 for M = 130, 0.5 for M = 520
    EXPECT_NEAR(ds.at<float>(100, 100), (105.0 - 5.0) * factor / 255.0, 1e-6) << "M " << m;
    EXPECT_NEAR(ds.at<float>(10, 10), (1000.0 - 5.0) * factor / 255.0, 1e-5) << "M " << m;
  }
  EXPECT_GT(normalise_saliency_with(img, cv::Mat(), d, restriction, grey_plus_five, keep_everything,
                                    130.0, ap, ws, &info)
                .at<float>(10, 10),
            3.9f);  // 995 / 255 = 3.90: no clamp
}

TEST(ReferenceNormalisation, DotPixelCounts) {
  // The reference's ellipse stroke of size 3, 3 px thick, is 39 px (not a 29 px disc).
  const std::array<ArtificialDot, 4> dots = fixed_artificial_dirt(kSize, ArtificialDirtParams{});
  for (const auto& [shape, pixels] :
       {std::pair{DotShape::kEllipse, 39}, std::pair{DotShape::kDisc, 29},
        std::pair{DotShape::kSquare, 49}}) {
    cv::Mat mask(kSize, CV_8U, cv::Scalar(0));
    draw_artificial_dirt(mask, dots, 3, shape);
    EXPECT_EQ(cv::countNonZero(mask), 4 * pixels) << to_string(shape);
  }
  const cv::Point expected[4] = {{280, 200}, {360, 200}, {280, 280}, {360, 280}};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(dots[i].centre, expected[i]) << i;
}

TEST(ReferenceNormalisation, FixedDotsStayAndAreDrawnIntoTheMask) {
  // No floor under the default dot positions: fixed_in_mask neither moves the dots nor gives
  // up; the mask the restriction is recomputed from has the dots in it.
  cv::Mat valid(kSize, CV_8U, cv::Scalar(0));
  valid(cv::Rect(0, 0, 250, 480)).setTo(255);
  const cv::Mat img(kSize, CV_8UC3, cv::Scalar::all(100));
  cv::Mat d;
  grey_plus_five(img, d);
  cv::Mat seen_mask;
  const RestrictionFunction record = [&](const cv::Mat& mask, cv::Mat& restriction) {
    seen_mask = mask.clone();
    restriction = mask.clone();
  };
  ArtificialDirtParams ap;
  ap.mode = NormalisationMode::kReference;
  ap.dot_placement = DotPlacement::kFixedInMask;
  ap.dot_shape = DotShape::kEllipse;
  ap.scale_dots_with_width = false;
  NormaliseWorkspace ws;
  NormaliseInfo info;
  normalise_saliency_with(img, valid, d, valid, grey_plus_five, record, 1500.0, ap, ws, &info);
  ASSERT_TRUE(info.reason.empty()) << info.reason;
  const cv::Point expected[4] = {{280, 200}, {360, 200}, {280, 280}, {360, 280}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(info.dots[i].centre, expected[i]) << i;
    EXPECT_FALSE(info.dots[i].moved) << i;
    EXPECT_EQ(seen_mask.at<uchar>(expected[i] + cv::Point(1, 0)), 255) << i;  // on the stroke
  }
  EXPECT_EQ(cv::countNonZero(seen_mask), 250 * 480 + 4 * 39);
  // min/max over the mask with the dots: the black dots (5) and white dots (260) count.
  EXPECT_DOUBLE_EQ(info.min_artificial, 5.0);
  EXPECT_DOUBLE_EQ(info.max_artificial, 260.0);
  // fixed_in_mask without a restriction function is a usage error.
  EXPECT_THROW(normalise_saliency_with(img, valid, d, valid, grey_plus_five, {}, 1500.0, ap, ws),
               std::invalid_argument);
}

TEST(ReferenceNormalisation, PlacementNamesRoundTrip) {
  for (DotPlacement p : {DotPlacement::kMoveOntoFloor, DotPlacement::kFixedInMask})
    EXPECT_EQ(parse_dot_placement(to_string(p)), p);
  EXPECT_EQ(parse_dot_shape("ellipse"), DotShape::kEllipse);
  EXPECT_FALSE(parse_dot_placement("moved").has_value());
}

}  // namespace
}  // namespace dirtflow::stages

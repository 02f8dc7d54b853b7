#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "floor_scene_render.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::stages {
namespace {

using test::render_scene;
using test::RenderedScene;
using test::Scene;
using test::true_floor_plane;
using ::testing::HasSubstr;

// Checkerboard of 8 x 7 squares of 10 cm (7 x 6 inner corners) on the floor, 1.35 .. 2.15 m
// ahead of the IPA camera (1.26 m, 30 deg down), centred left-right.
constexpr double kSquare = 0.10;
constexpr double kBoardX0 = 1.35, kBoardY0 = -0.35;
constexpr int kBoardCols = 8, kBoardRows = 7;  // squares along world x and y

Scene board_scene(double noise) {
  Scene scene;
  scene.floor_texture =
      test::checkerboard_texture(kBoardX0, kBoardY0, kSquare, kBoardCols, kBoardRows);
  scene.noise_per_z2 = noise;
  scene.supersample = 4;
  return scene;
}

const RenderedScene& clean_board() {
  static const RenderedScene r = render_scene(board_scene(0.0));
  return r;
}

const RenderedScene& noisy_board() {
  static const RenderedScene r = render_scene(board_scene(0.0025));
  return r;
}

cv::Mat floor_mask_of(const RenderedScene& scene) {
  cv::Mat mask;
  cv::compare(scene.label, test::kFloor, mask, cv::CMP_EQ);
  return mask;
}

BirdseyeView warp(const RenderedScene& scene, const BirdseyeWarpParams& params,
                  std::optional<CameraIntrinsics> k = CameraIntrinsics{}) {
  BirdseyeWorkspace ws;
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  return warp_to_birdseye(scene.cloud, floor_mask_of(scene), true_floor_plane(pose), k, pose,
                          params, ws);
}

// Inner corners of the board as world points, in the board's row-major order.
Eigen::Vector3d board_corner(int i, int j) {
  return {kBoardX0 + (i + 1) * kSquare, kBoardY0 + (j + 1) * kSquare, 0.0};
}

TEST(BirdseyeWarp, PlaneFrameFollowsTheSpecConventions) {
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const BirdseyeView view = warp(clean_board(), {});
  ASSERT_TRUE(view.ok) << view.reason;
  const BirdseyeMapping& m = view.mapping;
  const Eigen::Matrix3d& r = m.plane_rotation;
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);  // not mirrored
  EXPECT_NEAR(r.col(0).y(), 0.0, 1e-12);     // x_P along image x: no camera-y component...
  EXPECT_GT(r.col(0).x(), 0.99);             // ...and pointing right
  EXPECT_LT((r.col(2) - true_floor_plane(pose).head<3>()).norm(), 1e-12);
  // t is on the floor.
  EXPECT_NEAR(true_floor_plane(pose).head<3>().dot(m.plane_origin) + true_floor_plane(pose)[3], 0.0,
              1e-12);
  EXPECT_EQ(m.size, cv::Size(640, 480));
  EXPECT_EQ(m.pixels_per_metre, 300.0);
  // In the bird's-eye image, world +x (away from the robot) is up and world +y (left) is left.
  const Eigen::Vector2d a = m.world_to_pixel({1.5, 0.0, 0.0});
  const Eigen::Vector2d far = m.world_to_pixel({1.6, 0.0, 0.0});
  const Eigen::Vector2d left = m.world_to_pixel({1.5, 0.1, 0.0});
  EXPECT_NEAR((far - a).x(), 0.0, 1e-9);
  EXPECT_NEAR((far - a).y(), -30.0, 1e-9);
  EXPECT_NEAR((left - a).x(), -30.0, 1e-9);
  EXPECT_NEAR((left - a).y(), 0.0, 1e-9);
}

TEST(BirdseyeWarp, CentresTheViewOverTheNearFloor) {
  // Floor within 3 m of the camera spans world x = 1.26 tan(35.5 deg) .. sqrt(9 - 1.26^2).
  const BirdseyeView view = warp(clean_board(), {});
  ASSERT_TRUE(view.ok) << view.reason;
  const Eigen::Vector3d centre = view.mapping.pixel_to_world(view.mapping.image_centre());
  const double near = 1.26 / std::tan((30.0 + std::atan(239.5 / 525.0) * 180 / test::kTestPi) *
                                      test::kTestPi / 180.0);
  const double far = std::sqrt(9.0 - 1.26 * 1.26);
  EXPECT_NEAR(centre.x(), 0.5 * (near + far), 0.01);
  EXPECT_NEAR(centre.y(), 0.0, 0.01);
  EXPECT_NEAR(centre.z(), 0.0, 1e-9);
}

TEST(BirdseyeWarp, CheckerboardSquaresHaveMetricSizeAndParallelEdges) {
  for (HomographyMethod method : {HomographyMethod::closed_form, HomographyMethod::fitted}) {
    SCOPED_TRACE(to_string(method));
    BirdseyeWarpParams params;
    params.method = method;
    const BirdseyeView view = warp(clean_board(), params);
    ASSERT_TRUE(view.ok) << view.reason;
    const cv::Mat grey = floor_grey(view);
    ASSERT_EQ(grey.type(), CV_8U);
    std::vector<cv::Point2f> corners;
    const cv::Size pattern(kBoardRows - 1, kBoardCols - 1);
    ASSERT_TRUE(cv::findChessboardCorners(grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH));
    cv::cornerSubPix(grey, corners, {5, 5}, {-1, -1},
                     {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.01});
    ASSERT_EQ(corners.size(), static_cast<std::size_t>(pattern.area()));
    // Match each detected corner to the nearest true corner (detection order is arbitrary).
    double worst_world = 0.0, worst_px = 0.0;
    for (const cv::Point2f& c : corners) {
      double best = 1e9;
      Eigen::Vector3d best_truth = Eigen::Vector3d::Zero();
      for (int i = 0; i < kBoardCols - 1; ++i)
        for (int j = 0; j < kBoardRows - 1; ++j) {
          const Eigen::Vector3d truth = board_corner(i, j);
          const double e = (view.mapping.world_to_pixel(truth) - Eigen::Vector2d(c.x, c.y)).norm();
          if (e < best) {
            best = e;
            best_truth = truth;
          }
        }
      worst_px = std::max(worst_px, best);
      const Eigen::Vector3d w = view.mapping.pixel_to_world({c.x, c.y});
      worst_world = std::max(worst_world, (w - best_truth).norm());
    }
    EXPECT_LT(worst_px, 1.0);       // px
    EXPECT_LT(worst_world, 0.003);  // m: a detected corner lies within 3 mm of the true one
    // Neighbouring corners are rho * 0.1 = 30 px apart along image axes. Single spacings carry
    // the corner detector's error (the far board is upsampled ~2x, so its edges are soft); their
    // mean is the scale of the view.
    double sum = 0.0;
    int pairs = 0;
    auto check_pair = [&](const cv::Point2f& a, const cv::Point2f& b) {
      const cv::Point2f d = b - a;
      const double length = std::hypot(d.x, d.y);
      EXPECT_NEAR(length, 30.0, 1.0);
      // Parallel to an image axis (the board is aligned with world x, y).
      EXPECT_LT(std::min(std::fabs(d.x), std::fabs(d.y)), 0.75);
      sum += length;
      ++pairs;
    };
    for (int r = 0; r < pattern.height; ++r)
      for (int c = 0; c + 1 < pattern.width; ++c)
        check_pair(corners[r * pattern.width + c], corners[r * pattern.width + c + 1]);
    for (int r = 0; r + 1 < pattern.height; ++r)
      for (int c = 0; c < pattern.width; ++c)
        check_pair(corners[r * pattern.width + c], corners[(r + 1) * pattern.width + c]);
    EXPECT_NEAR(sum / pairs, 30.0, 0.15);
    // Rows and columns of corners are straight and parallel: fit lines and compare directions.
    std::vector<double> angles;
    for (int r = 0; r < pattern.height; ++r) {
      const cv::Point2f d =
          corners[r * pattern.width + pattern.width - 1] - corners[r * pattern.width];
      angles.push_back(std::atan2(d.y, d.x));
    }
    for (double a : angles)  // deg, directions compared modulo 180 deg
      EXPECT_LT(
          std::fabs(std::remainder(a - angles.front(), test::kTestPi)) * 180.0 / test::kTestPi,
          0.5);
  }
}

TEST(BirdseyeWarp, PixelWorldRoundTripIsExact) {
  const BirdseyeView view = warp(clean_board(), {});
  ASSERT_TRUE(view.ok) << view.reason;
  const BirdseyeMapping& m = view.mapping;
  for (double bx : {0.0, 100.5, 320.0, 639.0})
    for (double by : {0.0, 240.0, 479.0}) {
      const Eigen::Vector3d w = m.pixel_to_world({bx, by});
      EXPECT_NEAR(w.z(), 0.0, 1e-9);  // on the floor
      const Eigen::Vector2d back = m.world_to_pixel(w);
      // < 1 mm: 0.3 px at 300 px/m; in fact exact up to rounding.
      EXPECT_LT((back - Eigen::Vector2d(bx, by)).norm() / m.pixels_per_metre, 1e-9);
    }
}

TEST(BirdseyeWarp, HomographyMatchesTheMappingGeometry) {
  // The warped position of a camera pixel equals the mapping's pixel of its floor point.
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const BirdseyeView view = warp(clean_board(), {});
  ASSERT_TRUE(view.ok) << view.reason;
  const RenderedScene& scene = clean_board();
  for (int v = 250; v < 480; v += 57)
    for (int u = 0; u < 640; u += 91) {
      const cv::Vec3d w = scene.world.at<cv::Vec3d>(v, u);
      const Eigen::Vector2d expected = view.mapping.world_to_pixel({w[0], w[1], w[2]});
      const cv::Vec3d h = view.homography * cv::Vec3d(u, v, 1.0);
      EXPECT_NEAR(h[0] / h[2], expected.x(), 1e-6);
      EXPECT_NEAR(h[1] / h[2], expected.y(), 1e-6);
    }
  (void)pose;
}

// Largest distance (px) between where two homographies send the valid bird's-eye pixels' sources.
double homography_disagreement(const BirdseyeView& a, const BirdseyeView& b) {
  const cv::Matx33d ha = a.homography, hb = b.homography;
  const cv::Matx33d inv_a = ha.inv();
  double worst = 0.0;
  for (int by = 0; by < a.valid_mask.rows; by += 8)
    for (int bx = 0; bx < a.valid_mask.cols; bx += 8) {
      if (!a.valid_mask.at<uchar>(by, bx)) continue;
      const cv::Vec3d c = inv_a * cv::Vec3d(bx, by, 1.0);
      const cv::Vec3d p = hb * c;
      worst = std::max(worst, std::hypot(p[0] / p[2] - bx, p[1] / p[2] - by));
    }
  return worst;
}

TEST(BirdseyeWarp, ClosedFormAndFittedAgree) {
  BirdseyeWarpParams closed, fitted, robust;
  fitted.method = HomographyMethod::fitted;
  robust.method = HomographyMethod::fitted_robust;
  const BirdseyeView c = warp(clean_board(), closed);
  const BirdseyeView f = warp(clean_board(), fitted);
  ASSERT_TRUE(c.ok && f.ok) << c.reason << f.reason;
  EXPECT_LT(homography_disagreement(c, f), 0.05);  // clean data: both exact
  // Same mapping either way.
  EXPECT_LT((c.mapping.view_centre - f.mapping.view_centre).norm(), 1e-12);
  EXPECT_EQ(
      cv::norm(c.valid_mask, f.valid_mask, cv::NORM_L1) / 255.0 < 0.001 * c.valid_mask.total(),
      true);

  // Noisy depth: the fit moves, but stays within about a pixel.
  const BirdseyeView cn = warp(noisy_board(), closed);
  const BirdseyeView fn = warp(noisy_board(), fitted);
  const BirdseyeView rn = warp(noisy_board(), robust);
  ASSERT_TRUE(cn.ok && fn.ok && rn.ok);
  EXPECT_LT(homography_disagreement(cn, fn), 1.5);
  EXPECT_LT(homography_disagreement(cn, rn), 3.0);  // RANSAC keeps fewer of 100 samples
}

TEST(BirdseyeWarp, EstimatesIntrinsicsWhenAbsent) {
  const auto k = estimate_intrinsics(noisy_board().cloud.points);
  ASSERT_TRUE(k.has_value());
  EXPECT_NEAR(k->fx, 525.0, 0.5);
  EXPECT_NEAR(k->fy, 525.0, 0.5);
  EXPECT_NEAR(k->cx, 319.5, 0.5);
  EXPECT_NEAR(k->cy, 239.5, 0.5);
  const BirdseyeView with = warp(clean_board(), {});
  const BirdseyeView without = warp(clean_board(), {}, std::nullopt);
  ASSERT_TRUE(without.ok) << without.reason;
  EXPECT_TRUE(without.intrinsics_estimated);
  EXPECT_FALSE(with.intrinsics_estimated);
  EXPECT_LT(homography_disagreement(with, without), 0.01);
}

TEST(BirdseyeWarp, ValidMaskIsOnlyFullyInsideFloor) {
  // A floor mask with a hole: the warped valid mask excludes the hole and its bilinear rim.
  const RenderedScene& scene = clean_board();
  cv::Mat mask = floor_mask_of(scene);
  cv::rectangle(mask, cv::Rect(300, 380, 40, 30), cv::Scalar(0), cv::FILLED);
  BirdseyeWorkspace ws;
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const BirdseyeView view =
      warp_to_birdseye(scene.cloud, mask, true_floor_plane(pose), CameraIntrinsics{}, pose, {}, ws);
  ASSERT_TRUE(view.ok) << view.reason;
  ASSERT_EQ(view.valid_mask.type(), CV_8U);
  ASSERT_EQ(view.image.type(), CV_8UC3);
  const cv::Matx33d inv = view.homography.inv();
  int checked = 0;
  for (int by = 0; by < view.valid_mask.rows; ++by)
    for (int bx = 0; bx < view.valid_mask.cols; ++bx) {
      const uchar m = view.valid_mask.at<uchar>(by, bx);
      ASSERT_TRUE(m == 0 || m == 255);
      if (!m) continue;
      const cv::Vec3d c = inv * cv::Vec3d(bx, by, 1.0);
      const double u = c[0] / c[2], v = c[1] / c[2];
      // All four bilinear neighbours are floor pixels of the input mask.
      const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
      for (int dv = 0; dv <= 1; ++dv)
        for (int du = 0; du <= 1; ++du) {
          const int uu = std::min(u0 + du, 639), vv = std::min(v0 + dv, 479);
          if ((du && u - u0 < 1e-3) || (dv && v - v0 < 1e-3)) continue;
          ASSERT_EQ(mask.at<uchar>(vv, uu), 255) << bx << "," << by;
        }
      ++checked;
    }
  EXPECT_GT(checked, 100000);
  // Non-floor source pixels were black before the warp: the image is black outside the mask.
  cv::Mat outside;
  view.image.copyTo(outside, ~view.valid_mask);
  cv::Mat grey;
  cv::cvtColor(outside, grey, cv::COLOR_BGR2GRAY);
  EXPECT_LE(cv::mean(grey, ~view.valid_mask)[0], 200.0);  // rims are interpolated, never brighter
}

TEST(BirdseyeWarp, OutputSizeAndBlankingBehindTheCamera) {
  BirdseyeWarpParams params;
  params.output_size = {900, 900};
  const BirdseyeView view = warp(clean_board(), params);
  ASSERT_TRUE(view.ok) << view.reason;
  EXPECT_EQ(view.image.size(), cv::Size(900, 900));
  EXPECT_EQ(view.valid_mask.size(), cv::Size(900, 900));
  // A large low-resolution view reaches behind the camera: nothing valid there.
  params.pixels_per_metre = 50.0;  // 18 m x 18 m
  const BirdseyeView wide = warp(clean_board(), params);
  ASSERT_TRUE(wide.ok) << wide.reason;
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  for (int by = 0; by < 900; by += 10)
    for (int bx = 0; bx < 900; bx += 10) {
      const Eigen::Vector3d pc = wide.mapping.pixel_to_camera({double(bx), double(by)});
      if (pc.z() < 0.0) {
        ASSERT_EQ(wide.valid_mask.at<uchar>(by, bx), 0);
        ASSERT_EQ(wide.image.at<cv::Vec3b>(by, bx), cv::Vec3b(0, 0, 0));
      }
    }
  (void)pose;
}

TEST(BirdseyeWarp, ReusesBuffersOnlyWhenFree) {
  BirdseyeWorkspace ws;
  const RenderedScene& scene = clean_board();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const cv::Mat mask = floor_mask_of(scene);
  BirdseyeView first =
      warp_to_birdseye(scene.cloud, mask, true_floor_plane(pose), CameraIntrinsics{}, pose, {}, ws);
  const uchar* first_data = first.image.data;
  BirdseyeView second =
      warp_to_birdseye(scene.cloud, mask, true_floor_plane(pose), CameraIntrinsics{}, pose, {}, ws);
  EXPECT_NE(second.image.data, first_data);  // `first` still holds its buffer
  first = BirdseyeView{};
  second = BirdseyeView{};
  const BirdseyeView third =
      warp_to_birdseye(scene.cloud, mask, true_floor_plane(pose), CameraIntrinsics{}, pose, {}, ws);
  EXPECT_EQ(third.image.data, ws.image.data);  // free again: reused
}

TEST(BirdseyeWarp, ReentrantWithOneWorkspacePerThread) {
  const RenderedScene& scene = noisy_board();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const cv::Mat mask = floor_mask_of(scene);
  const BirdseyeView expected = warp(scene, {});
  ASSERT_TRUE(expected.ok);
  std::vector<BirdseyeView> results(6);
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t)
    threads.emplace_back([&, t] {
      BirdseyeWorkspace own;
      for (int i = 0; i < 2; ++i)
        results[2 * t + i] = warp_to_birdseye(scene.cloud, mask, true_floor_plane(pose),
                                              CameraIntrinsics{}, pose, {}, own);
    });
  for (std::thread& t : threads) t.join();
  for (const BirdseyeView& r : results) {
    ASSERT_TRUE(r.ok) << r.reason;
    EXPECT_EQ(cv::norm(r.image, expected.image, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(r.valid_mask, expected.valid_mask, cv::NORM_INF), 0.0);
  }
}

TEST(BirdseyeWarp, BadInputGivesReasons) {
  const RenderedScene& scene = clean_board();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const Eigen::Vector4d plane = true_floor_plane(pose);
  const cv::Mat mask = floor_mask_of(scene);
  BirdseyeWorkspace ws;
  const CameraIntrinsics k;
  auto reason = [&](const OrganizedCloud& c, const cv::Mat& m, const Eigen::Vector4d& p,
                    const Pose& t, const BirdseyeWarpParams& params = {}) {
    const BirdseyeView v = warp_to_birdseye(c, m, p, k, t, params, ws);
    EXPECT_FALSE(v.ok);
    return v.reason;
  };
  EXPECT_THAT(reason({}, mask, plane, pose), HasSubstr("empty point cloud"));
  EXPECT_THAT(reason(scene.cloud, cv::Mat(), plane, pose), HasSubstr("floor mask"));
  EXPECT_THAT(reason(scene.cloud, cv::Mat(10, 10, CV_8U, cv::Scalar(255)), plane, pose),
              HasSubstr("differs from point cloud size"));
  // Too few floor pixels within max_distance.
  cv::Mat tiny = cv::Mat::zeros(480, 640, CV_8U);
  tiny(cv::Rect(300, 400, 5, 5)).setTo(255);
  EXPECT_THAT(reason(scene.cloud, tiny, plane, pose), HasSubstr("fewer than min_floor_pixels"));
  BirdseyeWarpParams near;
  near.max_distance = 0.5;  // the floor starts 1.55 m from the camera
  EXPECT_THAT(reason(scene.cloud, mask, plane, pose, near), HasSubstr("only 0 floor pixels"));
  // Plane parallel to the optical axis, degenerate planes.
  EXPECT_THAT(reason(scene.cloud, mask, {0, 1, 0, -1.26}, pose), HasSubstr("parallel"));
  EXPECT_THAT(reason(scene.cloud, mask, {0, 0, 0, 1}, pose), HasSubstr("degenerate floor plane"));
  EXPECT_THAT(reason(scene.cloud, mask, {0, 0.5, 0.866, 0}, pose),
              HasSubstr("degenerate floor plane"));
  Eigen::Vector4d nan_plane = plane;
  nan_plane[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(reason(scene.cloud, mask, nan_plane, pose), HasSubstr("degenerate floor plane"));
  Pose nan_pose = pose;
  nan_pose.translation().z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(reason(scene.cloud, mask, plane, nan_pose), HasSubstr("camera pose"));
  CameraIntrinsics wrong;
  wrong.width = 320;
  EXPECT_THAT(warp_to_birdseye(scene.cloud, mask, plane, wrong, pose, {}, ws).reason,
              HasSubstr("intrinsics size"));
  BirdseyeWarpParams bad;
  bad.output_size = {0, 100};
  EXPECT_THAT(reason(scene.cloud, mask, plane, pose, bad), HasSubstr("output_size"));
  // All-NaN cloud: neither floor pixels nor intrinsics.
  OrganizedCloud nan_cloud = scene.cloud;
  nan_cloud.points = cv::Mat(480, 640, CV_32FC3, cv::Scalar::all(std::nan("")));
  EXPECT_THAT(reason(nan_cloud, mask, plane, pose), HasSubstr("floor pixels"));
}

TEST(BirdseyeWarpParams, ValidateAndEnumStrings) {
  EXPECT_EQ(BirdseyeWarpParams{}.validate(), "");
  EXPECT_EQ(BirdseyeWarpParams::reference().method, HomographyMethod::fitted);
  BirdseyeWarpParams p;
  p.pixels_per_metre = 0;
  EXPECT_THAT(p.validate(), HasSubstr("pixels_per_metre"));
  p = {};
  p.fit_samples = 2;
  EXPECT_THAT(p.validate(), HasSubstr("fit_samples"));
  for (HomographyMethod m :
       {HomographyMethod::closed_form, HomographyMethod::fitted, HomographyMethod::fitted_robust})
    EXPECT_EQ(parse_homography_method(to_string(m)), m);
  EXPECT_FALSE(parse_homography_method("closed").has_value());
}

}  // namespace
}  // namespace dirtflow::stages

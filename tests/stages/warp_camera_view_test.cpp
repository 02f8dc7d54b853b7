// camera_view(): the 2012 "no warp" view, the camera image with a projective mapping.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "floor_scene_render.h"
#include "warp/camera_view.h"

namespace dirtflow::stages {
namespace {

using test::render_scene;
using test::RenderedScene;
using test::Scene;
using test::true_floor_plane;
using ::testing::HasSubstr;

Scene board_scene(double noise = 0.0) {
  Scene scene;
  scene.floor_texture = test::checkerboard_texture(1.35, -0.35, 0.10, 8, 7);
  scene.noise_per_z2 = noise;
  scene.supersample = 1;
  // A box on the floor, so the floor mask has a hole with an edge to erode.
  scene.boxes.push_back({{2.0, -0.2, 0.0}, {2.3, 0.2, 0.3}, {40, 120, 200}});
  return scene;
}

const RenderedScene& clean_scene() {
  static const RenderedScene r = render_scene(board_scene());
  return r;
}

cv::Mat floor_mask_of(const RenderedScene& scene) {
  cv::Mat mask;
  cv::compare(scene.label, test::kFloor, mask, cv::CMP_EQ);
  return mask;
}

BirdseyeView view_of(const RenderedScene& scene, const Pose& pose,
                     std::optional<CameraIntrinsics> k = CameraIntrinsics{},
                     const CameraViewParams& params = {}) {
  CameraViewWorkspace ws;
  return camera_view(scene.cloud, floor_mask_of(scene), true_floor_plane(pose), k, pose, params,
                     ws);
}

TEST(CameraView, PixelToWorldIsTheFloorPointSeenAtThePixel) {
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const RenderedScene& scene = clean_scene();
  const BirdseyeView view = view_of(scene, pose);
  ASSERT_TRUE(view.ok) << view.reason;
  EXPECT_TRUE(view.mapping.projective());
  EXPECT_FALSE(view.intrinsics_estimated);
  EXPECT_EQ(view.mapping.size, cv::Size(640, 480));
  EXPECT_DOUBLE_EQ(view.mapping.pixels_per_metre, 300.0);
  double worst = 0.0;
  int checked = 0;
  for (int v = 0; v < 480; v += 7)
    for (int u = 0; u < 640; u += 7) {
      if (scene.label.at<uchar>(v, u) != test::kFloor) continue;
      const cv::Vec3d truth = scene.world.at<cv::Vec3d>(v, u);
      const Eigen::Vector3d w = view.mapping.pixel_to_world({double(u), double(v)});
      worst = std::max(worst, (w - Eigen::Vector3d(truth[0], truth[1], truth[2])).norm());
      ++checked;
    }
  EXPECT_GT(checked, 2000);
  EXPECT_LT(worst, 1e-6);  // exact scene, exact intrinsics and plane: exact up to rounding
  // view.homography is the mapping's projective step.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(view.homography(r, c), view.mapping.image_to_birdseye(r, c));
}

TEST(CameraView, EstimatedIntrinsicsFromANoisyCloudAreWithinMillimetres) {
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  static const RenderedScene noisy = render_scene(board_scene(0.0025));
  const BirdseyeView view = view_of(noisy, pose, std::nullopt);
  ASSERT_TRUE(view.ok) << view.reason;
  EXPECT_TRUE(view.intrinsics_estimated);
  double worst = 0.0;
  for (int v = 200; v < 480; v += 9)
    for (int u = 0; u < 640; u += 9) {
      if (noisy.label.at<uchar>(v, u) != test::kFloor) continue;
      const cv::Vec3d truth = noisy.world.at<cv::Vec3d>(v, u);
      const Eigen::Vector3d w = view.mapping.pixel_to_world({double(u), double(v)});
      // Only near floor (< 4 m): there K errors of ~0.1 % stay below a few mm.
      if (std::hypot(truth[0], truth[1]) > 4.0) continue;
      worst = std::max(worst, (w - Eigen::Vector3d(truth[0], truth[1], truth[2])).norm());
    }
  EXPECT_LT(worst, 0.005);
}

TEST(CameraView, WorldToPixelRoundTrip) {
  const Pose pose = test::robot_camera_pose(1.26, 30.0, 3.0, -1.0, 40.0);
  const RenderedScene scene = [&] {
    Scene s = board_scene();
    s.pose = pose;
    return render_scene(s);
  }();
  const BirdseyeView view = view_of(scene, pose);
  ASSERT_TRUE(view.ok) << view.reason;
  const BirdseyeMapping& m = view.mapping;
  for (double u : {0.0, 100.5, 319.5, 639.0})
    for (double v : {10.0, 240.0, 479.0}) {
      const Eigen::Vector3d w = m.pixel_to_world({u, v});
      ASSERT_TRUE(w.allFinite());
      EXPECT_NEAR(w.z(), 0.0, 1e-9);
      const Eigen::Vector2d back = m.world_to_pixel(w);
      EXPECT_LT((back - Eigen::Vector2d(u, v)).norm(), 1e-6);
      // And the camera projection of that world point is the same pixel.
      const Eigen::Vector3d c = pose.inverse() * w;
      const CameraIntrinsics k;
      EXPECT_NEAR(k.fx * c.x() / c.z() + k.cx, u, 1e-6);
      EXPECT_NEAR(k.fy * c.y() / c.z() + k.cy, v, 1e-6);
    }
}

TEST(CameraView, BeyondTheHorizonIsNaNAndInvalid) {
  // Tilted only 10 deg down: the upper image rows look above the horizon.
  const Pose pose = test::robot_camera_pose(1.26, 10.0);
  Scene s = board_scene();
  s.pose = pose;
  s.max_range = 100.0;
  const RenderedScene scene = render_scene(s);
  const BirdseyeView view = view_of(scene, pose);
  ASSERT_TRUE(view.ok) << view.reason;
  const BirdseyeMapping& m = view.mapping;
  EXPECT_FALSE(m.pixel_to_world({320.0, 0.0}).allFinite());  // sky: 14.5 deg above the horizontal
  EXPECT_TRUE(m.pixel_to_world({320.0, 479.0}).allFinite());
  // A floor point behind the camera has no pixel.
  EXPECT_FALSE(m.world_to_pixel({-2.0, 0.0, 0.0}).allFinite());
  for (int u = 0; u < 640; u += 50) EXPECT_EQ(view.valid_mask.at<uchar>(0, u), 0);
}

TEST(CameraView, ImageIsTheColourWithNonFloorBlackAndValidIsTheErodedFloor) {
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const RenderedScene& scene = clean_scene();
  const cv::Mat floor = floor_mask_of(scene);
  const BirdseyeView view = view_of(scene, pose);
  ASSERT_TRUE(view.ok) << view.reason;
  ASSERT_EQ(view.image.type(), CV_8UC3);
  ASSERT_EQ(view.valid_mask.type(), CV_8U);
  cv::Mat expected_image = cv::Mat::zeros(480, 640, CV_8UC3);
  scene.cloud.colour.copyTo(expected_image, floor);
  EXPECT_EQ(cv::norm(view.image, expected_image, cv::NORM_INF), 0.0);
  cv::Mat eroded;
  cv::erode(floor, eroded, cv::Mat());
  EXPECT_EQ(cv::norm(view.valid_mask, eroded, cv::NORM_INF), 0.0);
  EXPECT_LT(cv::countNonZero(view.valid_mask), cv::countNonZero(floor));  // the box edge eroded

  CameraViewParams keep;
  keep.black_outside_floor = false;
  keep.valid_erode_px = 0;
  const BirdseyeView plain = view_of(scene, pose, CameraIntrinsics{}, keep);
  ASSERT_TRUE(plain.ok) << plain.reason;
  EXPECT_EQ(cv::norm(plain.image, scene.cloud.colour, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(plain.valid_mask, floor, cv::NORM_INF), 0.0);
}

TEST(CameraView, ReusesBuffersOnlyWhenFree) {
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const RenderedScene& scene = clean_scene();
  const cv::Mat mask = floor_mask_of(scene);
  CameraViewWorkspace ws;
  BirdseyeView first =
      camera_view(scene.cloud, mask, true_floor_plane(pose), CameraIntrinsics{}, pose, {}, ws);
  ASSERT_TRUE(first.ok);
  const cv::Mat held = first.image.clone();
  const BirdseyeView second =
      camera_view(scene.cloud, mask, true_floor_plane(pose), CameraIntrinsics{}, pose, {}, ws);
  ASSERT_TRUE(second.ok);
  EXPECT_NE(first.image.data, second.image.data);  // first still held: a new buffer
  EXPECT_EQ(cv::norm(first.image, held, cv::NORM_INF), 0.0);
}

TEST(CameraView, BadInputGivesReasons) {
  const RenderedScene& scene = clean_scene();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const Eigen::Vector4d plane = true_floor_plane(pose);
  const cv::Mat mask = floor_mask_of(scene);
  CameraViewWorkspace ws;
  const CameraIntrinsics k;
  auto reason = [&](const OrganizedCloud& c, const cv::Mat& m, const Eigen::Vector4d& p,
                    const Pose& t, const CameraViewParams& params = {}) {
    const BirdseyeView v = camera_view(c, m, p, k, t, params, ws);
    EXPECT_FALSE(v.ok);
    return v.reason;
  };
  EXPECT_THAT(reason({}, mask, plane, pose), HasSubstr("empty point cloud"));
  EXPECT_THAT(reason(scene.cloud, cv::Mat(), plane, pose), HasSubstr("floor mask"));
  EXPECT_THAT(reason(scene.cloud, cv::Mat(10, 10, CV_8U, cv::Scalar(255)), plane, pose),
              HasSubstr("differs from point cloud size"));
  cv::Mat tiny = cv::Mat::zeros(480, 640, CV_8U);
  tiny(cv::Rect(300, 400, 5, 5)).setTo(255);
  EXPECT_THAT(reason(scene.cloud, tiny, plane, pose), HasSubstr("fewer than min_floor_pixels"));
  EXPECT_THAT(reason(scene.cloud, mask, {0, 1, 0, -1.26}, pose), HasSubstr("parallel"));
  EXPECT_THAT(reason(scene.cloud, mask, {0, 0, 0, 1}, pose), HasSubstr("degenerate floor plane"));
  Pose nan_pose = pose;
  nan_pose.translation().z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(reason(scene.cloud, mask, plane, nan_pose), HasSubstr("camera pose"));
  CameraIntrinsics wrong;
  wrong.width = 320;
  EXPECT_THAT(camera_view(scene.cloud, mask, plane, wrong, pose, {}, ws).reason,
              HasSubstr("intrinsics size"));
  CameraViewParams bad;
  bad.valid_erode_px = -1;
  EXPECT_THAT(reason(scene.cloud, mask, plane, pose, bad), HasSubstr("valid_erode_px"));
  bad = {};
  bad.pixels_per_metre = 0.0;
  EXPECT_THAT(reason(scene.cloud, mask, plane, pose, bad), HasSubstr("pixels_per_metre"));
  // Eroding a thin floor strip away entirely.
  cv::Mat strip = cv::Mat::zeros(480, 640, CV_8U);
  strip.row(470).setTo(255);
  CameraViewParams few;
  few.min_floor_pixels = 10;
  EXPECT_THAT(reason(scene.cloud, strip, plane, pose, few), HasSubstr("no valid floor pixel"));
  OrganizedCloud nan_cloud = scene.cloud;
  nan_cloud.points = cv::Mat(480, 640, CV_32FC3, cv::Scalar::all(std::nan("")));
  EXPECT_THAT(camera_view(nan_cloud, mask, plane, std::nullopt, pose, {}, ws).reason,
              HasSubstr("floor pixels"));
}

TEST(CameraView, TheBirdseyeWarpsMappingStaysAffine) {
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  BirdseyeWorkspace ws;
  const BirdseyeView warped =
      warp_to_birdseye(clean_scene().cloud, floor_mask_of(clean_scene()), true_floor_plane(pose),
                       CameraIntrinsics{}, pose, {}, ws);
  ASSERT_TRUE(warped.ok) << warped.reason;
  EXPECT_FALSE(warped.mapping.projective());
}

}  // namespace
}  // namespace dirtflow::stages

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <thread>
#include <vector>

#include "floor_scene_render.h"
#include "segmentation/ground_segmentation.h"

namespace dirtflow::stages {
namespace {

using test::kBox;
using test::kFloor;
using test::plane_angle_deg;
using test::render_scene;
using test::RenderedScene;
using test::Scene;
using test::true_floor_plane;
using ::testing::HasSubstr;

// The IPA robot camera: 1.26 m above the floor, 30 deg down, two boxes standing on the floor.
Scene box_scene(double noise = 0.0025, double holes = 0.02) {
  Scene scene;
  scene.boxes.push_back({{1.4, -0.5, 0.0}, {1.7, -0.2, 0.4}, {40, 120, 200}});
  scene.boxes.push_back({{2.0, 0.3, 0.0}, {2.3, 0.6, 0.3}, {200, 60, 60}});
  scene.noise_per_z2 = noise;
  scene.hole_fraction = holes;
  scene.hole_discs = {{320, 400, 3}, {200, 350, 2}};
  scene.supersample = 1;
  return scene;
}

const RenderedScene& noisy_box_scene() {
  static const RenderedScene rendered = render_scene(box_scene());
  return rendered;
}

const RenderedScene& clean_box_scene() {
  static const RenderedScene rendered = render_scene(box_scene(0.0, 0.0));
  return rendered;
}

void expect_floor_plane(const FloorSegmentation& seg, const Pose& pose, double max_deg,
                        double max_offset) {
  ASSERT_TRUE(seg.found) << seg.reason;
  const Eigen::Vector4d truth = true_floor_plane(pose);
  EXPECT_NEAR(seg.plane.head<3>().norm(), 1.0, 1e-9);
  EXPECT_GE(seg.plane[2], 0.0);
  EXPECT_LT(plane_angle_deg(seg.plane, truth), max_deg);
  EXPECT_NEAR(seg.plane[3], truth[3], max_offset);
}

// Checks the mask against the rendered labels: box pixels more than 10 cm above the floor are
// out, valid floor pixels are in.
void expect_mask_matches_labels(const FloorSegmentation& seg, const RenderedScene& scene) {
  ASSERT_EQ(seg.floor_mask.type(), CV_8U);
  ASSERT_EQ(seg.floor_mask.size(), scene.cloud.points.size());
  int floor_valid = 0, floor_in = 0, box_high = 0, box_in = 0;
  for (int v = 0; v < scene.label.rows; ++v) {
    for (int u = 0; u < scene.label.cols; ++u) {
      const uchar m = seg.floor_mask.at<uchar>(v, u);
      ASSERT_TRUE(m == 0 || m == 255);
      const bool valid = std::isfinite(scene.cloud.points.at<cv::Vec3f>(v, u)[2]);
      if (scene.label.at<uchar>(v, u) == kFloor && valid) {
        ++floor_valid;
        floor_in += m == 255;
      }
      if (scene.label.at<uchar>(v, u) == kBox && scene.world.at<cv::Vec3d>(v, u)[2] > 0.10) {
        ++box_high;
        box_in += m == 255;
      }
    }
  }
  ASSERT_GT(box_high, 1000);
  EXPECT_EQ(box_in, 0);
  ASSERT_GT(floor_valid, 100000);
  EXPECT_GT(static_cast<double>(floor_in) / floor_valid, 0.995);
}

TEST(GroundSegmentation, FindsNoisyFloorWithBoxes) {
  const RenderedScene& scene = noisy_box_scene();
  GroundSegmentationWorkspace ws;
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const FloorSegmentation seg = segment_ground(scene.cloud, pose, {}, ws);
  expect_floor_plane(seg, pose, 1.0, 0.01);
  expect_mask_matches_labels(seg, scene);
  EXPECT_EQ(seg.attempts, 1);
  EXPECT_GT(seg.inliers, 100000);
  // Plane colour: floor pixels keep their colour, the rest is black.
  ASSERT_EQ(seg.plane_colour.type(), CV_8UC3);
  cv::Mat black_outside;
  seg.plane_colour.copyTo(black_outside, ~seg.floor_mask);
  EXPECT_EQ(cv::countNonZero(black_outside.reshape(1)), 0);
  cv::Mat expected;
  scene.cloud.colour.copyTo(expected, seg.floor_mask);
  EXPECT_EQ(cv::norm(expected, seg.plane_colour, cv::NORM_INF), 0.0);
}

TEST(GroundSegmentation, EverySubsampleModeFindsTheFloor) {
  const RenderedScene& scene = noisy_box_scene();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  for (bool reference : {true, false}) {
    for (FitSubsample mode : {FitSubsample::full, FitSubsample::stride, FitSubsample::voxel}) {
      SCOPED_TRACE(to_string(mode) + (reference ? " reference" : " default"));
      GroundSegmentationParams params =
          reference ? GroundSegmentationParams::reference() : GroundSegmentationParams{};
      params.fit_subsample = mode;
      GroundSegmentationWorkspace ws;
      const FloorSegmentation seg = segment_ground(scene.cloud, pose, params, ws);
      expect_floor_plane(seg, pose, 1.0, 0.01);
      expect_mask_matches_labels(seg, scene);
    }
  }
}

// The refits on every k-th valid point give the plane of the refits on all of them: on boxes and
// a wall at 2.2 m with strong depth noise (the scene where the tight-band refit matters), and
// the tight band still removes the wall-foot tilt.
TEST(GroundSegmentation, RefitSampleGivesThePlaneOfTheFullRefit) {
  Scene scene = box_scene(0.0025, 0.02);
  scene.walls.push_back({2.2});
  const RenderedScene rendered = render_scene(scene);
  const Pose& pose = scene.pose;
  const Eigen::Vector4d truth = true_floor_plane(pose);
  GroundSegmentationWorkspace ws;
  GroundSegmentationParams all_inliers;
  all_inliers.refit_sample_points = 0;
  const FloorSegmentation full = segment_ground(rendered.cloud, pose, all_inliers, ws);
  ASSERT_TRUE(full.found) << full.reason;
  for (int sample_points : {20000, 5000}) {
    SCOPED_TRACE(sample_points);
    GroundSegmentationParams sampled;
    sampled.refit_sample_points = sample_points;
    const FloorSegmentation seg = segment_ground(rendered.cloud, pose, sampled, ws);
    expect_floor_plane(seg, pose, 0.1, 0.002);
    EXPECT_LT(plane_angle_deg(seg.plane, full.plane), 0.03);
    EXPECT_NEAR(seg.plane[3], full.plane[3], 0.001);
    // Inliers and mask are still counted on the full cloud.
    EXPECT_NEAR(seg.inliers, full.inliers, 0.001 * full.inliers);

    GroundSegmentationParams sampled_wide_only = sampled;
    sampled_wide_only.refine_distance = 0.0;
    const FloorSegmentation tilted = segment_ground(rendered.cloud, pose, sampled_wide_only, ws);
    ASSERT_TRUE(tilted.found) << tilted.reason;
    EXPECT_GT(plane_angle_deg(tilted.plane, truth), 3 * plane_angle_deg(seg.plane, truth));
  }
}

TEST(GroundSegmentation, ClosesDepthHolesInsideTheFloorOnly) {
  const RenderedScene& scene = noisy_box_scene();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  GroundSegmentationWorkspace ws;
  GroundSegmentationParams reference;
  reference.close_holes_px = 0;
  const FloorSegmentation open = segment_ground(scene.cloud, pose, reference, ws);
  ASSERT_TRUE(open.found) << open.reason;
  EXPECT_EQ(open.floor_mask.at<uchar>(400, 320), 0);  // centre of a NaN disc of radius 3
  EXPECT_EQ(open.filled_holes, 0);
  const FloorSegmentation closed = segment_ground(scene.cloud, pose, {}, ws);
  ASSERT_TRUE(closed.found) << closed.reason;
  EXPECT_EQ(closed.floor_mask.at<uchar>(400, 320), 255);
  EXPECT_EQ(closed.floor_mask.at<uchar>(350, 200), 255);
  EXPECT_GT(closed.filled_holes, 1000);  // 2 % random holes on the floor
  // The previous result still holds its buffers: they were not overwritten.
  EXPECT_EQ(open.floor_mask.at<uchar>(400, 320), 0);
  // Every added pixel has no depth reading.
  cv::Mat added = closed.floor_mask & ~open.floor_mask;
  for (int v = 0; v < added.rows; ++v) {
    for (int u = 0; u < added.cols; ++u) {
      if (added.at<uchar>(v, u)) {
        ASSERT_FALSE(std::isfinite(scene.cloud.points.at<cv::Vec3f>(v, u)[2]));
      }
    }
  }
  expect_mask_matches_labels(closed, scene);
}

TEST(GroundSegmentation, RejectsLargestPlaneWhenItIsAWall) {
  Scene scene = box_scene(0.002, 0.01);
  scene.boxes.clear();
  scene.walls.push_back({1.6});
  const RenderedScene rendered = render_scene(scene);
  const Pose pose = scene.pose;
  GroundSegmentationWorkspace ws;
  const FloorSegmentation seg = segment_ground(rendered.cloud, pose, {}, ws);
  expect_floor_plane(seg, pose, 1.0, 0.01);
  EXPECT_EQ(seg.attempts, 2);
  // Wall pixels more than 10 cm above the floor are not floor.
  int wall_in = 0;
  for (int v = 0; v < rendered.label.rows; ++v)
    for (int u = 0; u < rendered.label.cols; ++u)
      if (rendered.label.at<uchar>(v, u) == test::kWall &&
          rendered.world.at<cv::Vec3d>(v, u)[2] > 0.10)
        wall_in += seg.floor_mask.at<uchar>(v, u) == 255;
  EXPECT_EQ(wall_in, 0);

  GroundSegmentationParams one_try;
  one_try.floor_search_iterations = 1;
  const FloorSegmentation failed = segment_ground(rendered.cloud, pose, one_try, ws);
  EXPECT_FALSE(failed.found);
  EXPECT_THAT(failed.reason, HasSubstr("from world down"));
  EXPECT_THAT(failed.reason, HasSubstr("attempt 1"));
}

TEST(GroundSegmentation, RejectsPlaneFarFromMappedFloorHeight) {
  // Localisation says the camera is 2 m up: the floor seen 1.26 m below it is at z_W = 0.74.
  const RenderedScene& scene = noisy_box_scene();
  const Pose wrong = test::robot_camera_pose(2.0, 30.0);
  GroundSegmentationWorkspace ws;
  const FloorSegmentation seg = segment_ground(scene.cloud, wrong, {}, ws);
  EXPECT_FALSE(seg.found);
  EXPECT_THAT(seg.reason, HasSubstr("world height"));
  EXPECT_THAT(seg.reason, HasSubstr("max_floor_height"));
  GroundSegmentationParams lenient;
  lenient.max_floor_height = 1.0;
  EXPECT_TRUE(segment_ground(scene.cloud, wrong, lenient, ws).found);
}

TEST(GroundSegmentation, PaperAngleLimitRejectsATiltedPlane) {
  // The floor seen with a pose that claims a 45 deg roll: the floor normal is 45 deg off
  // vertical in the world, accepted by the reference 60 deg test, rejected by the paper's 30.
  const RenderedScene& scene = clean_box_scene();
  Pose rolled = test::robot_camera_pose(1.26, 30.0);
  rolled.linear() =
      Eigen::AngleAxisd(test::kTestPi / 4, Eigen::Vector3d::UnitX()) * rolled.linear();
  GroundSegmentationWorkspace ws;
  GroundSegmentationParams params;
  params.max_floor_height = 5.0;
  EXPECT_TRUE(segment_ground(scene.cloud, rolled, params, ws).found);
  params.max_normal_angle_deg = 30.0;
  const FloorSegmentation seg = segment_ground(scene.cloud, rolled, params, ws);
  EXPECT_FALSE(seg.found);
  EXPECT_THAT(seg.reason, HasSubstr("max_normal_angle_deg"));
}

TEST(GroundSegmentation, BadInputGivesReasons) {
  GroundSegmentationWorkspace ws;
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();

  EXPECT_THAT(segment_ground({}, pose, {}, ws).reason, HasSubstr("empty point cloud"));

  OrganizedCloud all_nan;
  all_nan.points = cv::Mat(480, 640, CV_32FC3, cv::Scalar(nan, nan, nan));
  all_nan.colour = cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0));
  FloorSegmentation seg = segment_ground(all_nan, pose, {}, ws);
  EXPECT_FALSE(seg.found);
  EXPECT_THAT(seg.reason, HasSubstr("no valid (finite) points"));

  OrganizedCloud mismatch = clean_box_scene().cloud;
  mismatch.colour = cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0));
  seg = segment_ground(mismatch, pose, {}, ws);
  EXPECT_FALSE(seg.found);
  EXPECT_THAT(seg.reason, HasSubstr("differs from point cloud size"));

  OrganizedCloud wrong_type;
  wrong_type.points = cv::Mat(480, 640, CV_32FC1, cv::Scalar(1));
  wrong_type.colour = mismatch.colour;
  EXPECT_THAT(segment_ground(wrong_type, pose, {}, ws).reason, HasSubstr("CV_32FC3"));

  Pose nan_pose = pose;
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  seg = segment_ground(clean_box_scene().cloud, nan_pose, {}, ws);
  EXPECT_FALSE(seg.found);
  EXPECT_THAT(seg.reason, HasSubstr("camera pose"));

  GroundSegmentationParams bad;
  bad.inlier_distance = -1.0;
  EXPECT_THAT(segment_ground(clean_box_scene().cloud, pose, bad, ws).reason,
              HasSubstr("inlier_distance"));

  // Only a few valid points.
  OrganizedCloud sparse = all_nan;
  for (int i = 0; i < 50; ++i) sparse.points.at<cv::Vec3f>(200, i) = cv::Vec3f(0.01f * i, 1, 2);
  EXPECT_THAT(segment_ground(sparse, pose, {}, ws).reason, HasSubstr("only 50 valid points"));
}

TEST(FixedFloorPlane, AgreesWithRansacOnCleanScene) {
  const RenderedScene& scene = clean_box_scene();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  const FloorSegmentation fixed = fixed_floor_plane(scene.cloud, pose, {});
  ASSERT_TRUE(fixed.found) << fixed.reason;
  const Eigen::Vector4d truth = true_floor_plane(pose);
  EXPECT_LT((fixed.plane - truth).cwiseAbs().maxCoeff(), 1e-12);
  GroundSegmentationWorkspace ws;
  const FloorSegmentation ransac = segment_ground(scene.cloud, pose, {}, ws);
  ASSERT_TRUE(ransac.found) << ransac.reason;
  EXPECT_LT(plane_angle_deg(fixed.plane, ransac.plane), 0.1);
  EXPECT_NEAR(fixed.plane[3], ransac.plane[3], 0.002);
  cv::Mat differ;
  cv::compare(fixed.floor_mask, ransac.floor_mask, differ, cv::CMP_NE);
  EXPECT_LT(cv::countNonZero(differ), 0.001 * differ.total());
  expect_mask_matches_labels(fixed, scene);
}

TEST(FixedFloorPlane, BadGeometryGivesReasons) {
  const RenderedScene& scene = clean_box_scene();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  FixedPlaneParams above;
  above.floor_height = 2.0;
  EXPECT_THAT(fixed_floor_plane(scene.cloud, pose, above).reason, HasSubstr("not above the floor"));
  EXPECT_THAT(fixed_floor_plane(scene.cloud, test::robot_camera_pose(1.26, -30.0), {}).reason,
              HasSubstr("looks away from the floor"));
  EXPECT_THAT(fixed_floor_plane(scene.cloud, test::robot_camera_pose(1.26, 0.0), {}).reason,
              HasSubstr("parallel to the optical axis"));
  Pose nan_pose = pose;
  nan_pose.linear()(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(fixed_floor_plane(scene.cloud, nan_pose, {}).reason, HasSubstr("camera pose"));
  EXPECT_THAT(fixed_floor_plane({}, pose, {}).reason, HasSubstr("empty point cloud"));
}

TEST(GroundSegmentation, ReentrantWithOneWorkspacePerThread) {
  const RenderedScene& scene = noisy_box_scene();
  const Pose pose = test::robot_camera_pose(1.26, 30.0);
  GroundSegmentationWorkspace ws;
  const FloorSegmentation expected = segment_ground(scene.cloud, pose, {}, ws);
  ASSERT_TRUE(expected.found);
  std::vector<FloorSegmentation> results(6);
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t)
    threads.emplace_back([&, t] {
      GroundSegmentationWorkspace own;
      for (int i = 0; i < 2; ++i) results[2 * t + i] = segment_ground(scene.cloud, pose, {}, own);
    });
  for (std::thread& t : threads) t.join();
  for (const FloorSegmentation& r : results) {
    ASSERT_TRUE(r.found) << r.reason;
    EXPECT_EQ(r.plane, expected.plane);  // RANSAC is seeded: identical answers
    EXPECT_EQ(cv::norm(r.floor_mask, expected.floor_mask, cv::NORM_INF), 0.0);
  }
  // Two results of the same thread do not share buffers.
  EXPECT_NE(results[0].floor_mask.data, results[1].floor_mask.data);
}

TEST(GroundSegmentationParams, ValidateAndEnumStrings) {
  EXPECT_EQ(GroundSegmentationParams{}.validate(), "");
  EXPECT_EQ(GroundSegmentationParams::reference().validate(), "");
  EXPECT_EQ(GroundSegmentationParams::reference().fit_subsample, FitSubsample::full);
  EXPECT_EQ(FixedPlaneParams{}.validate(), "");
  GroundSegmentationParams p;
  p.max_normal_angle_deg = 120;
  EXPECT_THAT(p.validate(), HasSubstr("max_normal_angle_deg"));
  p = {};
  p.ransac_iterations = 0;
  EXPECT_THAT(p.validate(), HasSubstr("ransac_iterations"));
  p = {};
  p.close_holes_px = -1;
  EXPECT_THAT(p.validate(), HasSubstr("close_holes_px"));
  p = {};
  p.refit_sample_points = 50;
  EXPECT_THAT(p.validate(), HasSubstr("refit_sample_points"));
  for (FitSubsample mode : {FitSubsample::full, FitSubsample::stride, FitSubsample::voxel})
    EXPECT_EQ(parse_fit_subsample(to_string(mode)), mode);
  EXPECT_FALSE(parse_fit_subsample("voxels").has_value());
}

}  // namespace
}  // namespace dirtflow::stages

// Tests of the synthetic scene renderer: geometry against the analytic floor, ground-truth
// labels against what the frames show, determinism, the sensor model, bad input.
#include "synth/contact_sheet.h"
#include "synth/synthetic_scene.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

using namespace dirtflow;
using namespace dirtflow::stages;

namespace {

const SyntheticScene& default_scene() {
  static const SyntheticScene scene{SynthParams{}};
  return scene;
}

SynthParams coarse_params() {
  SynthParams p;
  p.texture_resolution_m = 0.004;
  return p;
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  return true;
}

bool same_frame(const SyntheticFrame& a, const SyntheticFrame& b) {
  return a.index == b.index && a.timestamp == b.timestamp &&
         a.world_from_camera.matrix() == b.world_from_camera.matrix() &&
         same_bytes(a.cloud.colour, b.cloud.colour) && same_bytes(a.cloud.points, b.cloud.points) &&
         same_bytes(a.depth, b.depth) && same_bytes(a.surface, b.surface) &&
         same_bytes(a.dirt_id, b.dirt_id);
}

}  // namespace

TEST(SynthParams, EnumsRoundTrip) {
  for (FloorType f : kAllFloorTypes) EXPECT_EQ(parse_floor_type(to_string(f)), f);
  for (DirtGroup g : kAllDirtGroups) EXPECT_EQ(parse_dirt_group(to_string(g)), g);
  EXPECT_EQ(to_string(FloorType::kLinoleum), "linoleum");
  EXPECT_EQ(to_string(DirtGroup::kStreetdirt), "streetdirt");
  EXPECT_FALSE(parse_floor_type("Carpet"));
  EXPECT_FALSE(parse_floor_type(""));
  EXPECT_FALSE(parse_dirt_group("paper4"));
  EXPECT_EQ(SynthParams{}.scene_name(), "carpet-paper1");
}

TEST(SynthParams, DefaultsAreValidAndBadValuesNamed) {
  EXPECT_EQ(SynthParams{}.validate(), "");
  struct Case {
    void (*set)(SynthParams&);
    const char* field;
  };
  const Case cases[] = {
      {[](SynthParams& p) { p.fx = -1; }, "fx"},
      {[](SynthParams& p) { p.fy = std::nan(""); }, "fy"},
      {[](SynthParams& p) { p.frame_count = 0; }, "frame_count"},
      {[](SynthParams& p) { p.camera_tilt_deg = 90; }, "camera_tilt_deg"},
      {[](SynthParams& p) { p.max_items = 3; }, "max_items"},
      {[](SynthParams& p) { p.timestamp_jitter = 0.5; }, "timestamp_jitter"},
      {[](SynthParams& p) { p.texture_resolution_m = 0.0001; }, "texture_resolution_m"},
      {[](SynthParams& p) { p.dirty_area_far_m = 9.0; }, "dirty_area_far_m"},
      {[](SynthParams& p) { p.max_range_m = 20; }, "max_range_m"},
      {[](SynthParams& p) { p.random_dropout = 1.5; }, "random_dropout"},
  };
  for (const Case& c : cases) {
    SynthParams p;
    c.set(p);
    const std::string err = p.validate();
    EXPECT_NE(err.find(c.field), std::string::npos) << err;
    EXPECT_THROW({ SyntheticScene s(p); }, std::invalid_argument) << c.field;
  }
}

TEST(SyntheticScene, MetadataAndFrameBuffers) {
  const SyntheticScene& s = default_scene();
  EXPECT_EQ(s.frame_count(), 150);
  EXPECT_EQ(s.floor_name(), "carpet");
  EXPECT_EQ(s.dirt_group(), "paper1");
  EXPECT_EQ(s.scene_name(), "carpet-paper1");
  const CameraIntrinsics in = s.intrinsics();
  EXPECT_EQ(in.width, 640);
  EXPECT_EQ(in.height, 480);
  EXPECT_EQ(in.fx, 525.0);
  EXPECT_EQ(in.cx, 319.5);
  const GridSpec g = s.grid();
  EXPECT_FALSE(g.empty());
  EXPECT_DOUBLE_EQ(g.cell, 0.05);
  for (const DirtLabel& l : s.labels()) EXPECT_TRUE(g.cell_of(l.centre.head<2>()).has_value());

  SyntheticFrame f;
  s.render(3, f);
  EXPECT_EQ(f.index, 3);
  EXPECT_EQ(f.cloud.points.type(), CV_32FC3);
  EXPECT_EQ(f.cloud.colour.type(), CV_8UC3);
  EXPECT_EQ(f.depth.type(), CV_16U);
  EXPECT_EQ(f.cloud.points.size(), cv::Size(640, 480));
  EXPECT_EQ(f.depth.size(), f.cloud.colour.size());
  EXPECT_TRUE(is_valid_pose(f.world_from_camera));
  // the camera: 1.26 m above the floor, optical axis 30 deg below the horizon
  EXPECT_NEAR(f.world_from_camera.translation().z(), 1.26, 1e-9);
  const Eigen::Vector3d axis = f.world_from_camera.linear().col(2);
  EXPECT_NEAR(std::asin(-axis.z()) * 180 / CV_PI, 30.0, 1e-9);
  // cloud = depth / 5000 back-projected; NaN exactly where depth is 0
  int valid = 0;
  for (int v = 0; v < 480; v += 7)
    for (int u = 0; u < 640; u += 5) {
      const auto d = f.depth.at<unsigned short>(v, u);
      const cv::Vec3f p = f.cloud.points.at<cv::Vec3f>(v, u);
      if (d == 0) {
        EXPECT_TRUE(std::isnan(p[0]) && std::isnan(p[1]) && std::isnan(p[2]));
        continue;
      }
      ++valid;
      EXPECT_FLOAT_EQ(p[2], static_cast<float>(d / 5000.0));
      EXPECT_NEAR(p[0], (u - 319.5) / 525.0 * p[2], 1e-5);
      EXPECT_NEAR(p[1], (v - 239.5) / 525.0 * p[2], 1e-5);
    }
  EXPECT_GT(valid, 4000);
  EXPECT_THROW(s.render(150, f), std::out_of_range);
  EXPECT_THROW(s.render(-1, f), std::out_of_range);
  EXPECT_THROW(s.pose(150), std::out_of_range);
}

TEST(SyntheticScene, FloorPixelsBackProjectToWorldZeroWithinTheNoise) {
  const SyntheticScene& s = default_scene();
  const SynthParams& p = s.params();
  SyntheticFrame f;
  SynthWorkspace ws;
  for (int k : {0, 40, 75, 120}) {
    s.render(k, f, ws);
    const Eigen::Matrix3d R = f.world_from_camera.linear();
    const Eigen::Vector3d o = f.world_from_camera.translation();
    int floor = 0, checked = 0;
    double sum = 0;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        if (f.surface.at<unsigned char>(v, u) != kSurfaceFloor) continue;
        ++floor;
        const cv::Vec3f pc = f.cloud.points.at<cv::Vec3f>(v, u);
        if (std::isnan(pc[2])) continue;
        const Eigen::Vector3d pw = R * Eigen::Vector3d(pc[0], pc[1], pc[2]) + o;
        // error along the ray: |dz| <= z^2 (3.45 sigma_inv + q / 2) (+ 16-bit rounding),
        // projected on world z by the ray's vertical component
        const double z = pc[2];
        const double dz =
            1.1 * z * z * (3.45 * p.depth_noise_coeff + 0.5 * p.depth_quantisation) + 1.5e-4;
        const double dwz =
            std::abs((R * Eigen::Vector3d((u - p.cx) / p.fx, (v - p.cy) / p.fy, 1.0)).z());
        ASSERT_LE(std::abs(pw.z()), dz * dwz + 1e-6)
            << "frame " << k << " pixel " << u << "," << v << " z " << z;
        sum += pw.z();
        ++checked;
      }
    EXPECT_GT(floor, 640 * 480 / 2) << "frame " << k;
    EXPECT_GT(checked, floor * 8 / 10) << "frame " << k;
    EXPECT_NEAR(sum / checked, 0.0, 0.003) << "frame " << k;
  }
}

TEST(SyntheticScene, EveryLabelIsOnFloorAndFullyVisibleInSomeFrame) {
  const SyntheticScene& s = default_scene();
  const CameraIntrinsics in = s.intrinsics();
  const DirtLabels& labels = s.labels();
  ASSERT_GE(labels.size(), 6u);
  ASSERT_LE(labels.size(), 10u);
  std::vector<bool> full(labels.size(), false), seen(labels.size(), false);
  SyntheticFrame f;
  SynthWorkspace ws;
  for (int k = 0; k < s.frame_count(); k += 3) {
    s.render(k, f, ws);
    const Pose cw = f.world_from_camera.inverse();
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u)
        if (const int id = f.dirt_id.at<unsigned char>(v, u); id > 0) {
          ASSERT_LE(id, static_cast<int>(labels.size()));
          EXPECT_EQ(f.surface.at<unsigned char>(v, u), kSurfaceFloor);
          seen[id - 1] = true;
        }
    for (size_t i = 0; i < labels.size(); ++i) {
      bool all = true;
      auto c4 = labels[i].corners();
      std::vector<Eigen::Vector3d> pts(c4.begin(), c4.end());
      pts.push_back(labels[i].centre);
      for (const auto& q : pts) {
        const Eigen::Vector3d pc = cw * q;
        const double u = in.fx * pc.x() / pc.z() + in.cx, v = in.fy * pc.y() / pc.z() + in.cy;
        if (pc.z() <= 0 || u < 0 || v < 0 || u > 639 || v > 479 ||
            f.surface.at<unsigned char>(cvRound(v), cvRound(u)) != kSurfaceFloor) {
          all = false;
          break;
        }
        // the pixel's true depth is the label point's depth: nothing in front of it
        EXPECT_NEAR(f.true_depth.at<float>(cvRound(v), cvRound(u)), pc.z(), 0.02 * pc.z());
      }
      if (all) full[i] = true;
    }
  }
  for (size_t i = 0; i < labels.size(); ++i) {
    EXPECT_TRUE(full[i]) << labels[i].text << " never fully visible";
    EXPECT_TRUE(seen[i]) << labels[i].text << " never shows in dirt_id";
    EXPECT_EQ(labels[i].centre.z(), 0.0);
  }
}

TEST(SyntheticScene, SameSeedGivesByteIdenticalFramesAloneInSequenceAndAcrossThreads) {
  SynthParams p = coarse_params();
  p.floor = FloorType::kKitchen;
  p.dirt = DirtGroup::kOffice;
  p.seed = 42;
  const SyntheticScene a(p), b(p);
  EXPECT_EQ(a.labels(), b.labels());
  EXPECT_EQ(a.grid(), b.grid());
  EXPECT_TRUE(same_bytes(a.floor_texture(), b.floor_texture()));
  SyntheticFrame alone, seq, other;
  b.render(37, alone);
  SynthWorkspace ws;
  for (int k = 30; k <= 37; ++k) a.render(k, seq, ws);  // reused buffers and workspace
  EXPECT_TRUE(same_frame(alone, seq));
  SyntheticFrame t1, t2;
  std::thread th1([&] { a.render(37, t1); });
  std::thread th2([&] { a.render(37, t2); });
  th1.join();
  th2.join();
  EXPECT_TRUE(same_frame(alone, t1));
  EXPECT_TRUE(same_frame(alone, t2));
  a.render(36, other);
  EXPECT_FALSE(same_bytes(alone.cloud.colour, other.cloud.colour));
  p.seed = 43;
  const SyntheticScene c(p);
  EXPECT_FALSE(c.labels() == a.labels());
}

TEST(SyntheticScene, AllGroupsPlaceSixToTenItemsTwentyCentimetresApart) {
  for (DirtGroup g : kAllDirtGroups) {
    SynthParams p;
    p.texture_resolution_m = 0.008;  // placement only: keep the texture small
    p.dirt = g;
    p.floor = kAllFloorTypes[static_cast<int>(g) % 5];
    const SyntheticScene s(p);
    const DirtLabels& labels = s.labels();
    if (g == DirtGroup::kClean) {
      EXPECT_TRUE(labels.empty());
      continue;
    }
    EXPECT_GE(labels.size(), 6u) << to_string(g);
    EXPECT_LE(labels.size(), 10u) << to_string(g);
    for (size_t i = 0; i < labels.size(); ++i) {
      const DirtLabel& l = labels[i];
      EXPECT_EQ(l.group, to_string(g));
      EXPECT_FALSE(l.text.empty());
      const double w = 2 * (l.width_end - l.centre).norm(),
                   h = 2 * (l.height_end - l.centre).norm();
      EXPECT_GE(std::max(w, h), 0.003 - 1e-9) << l.text;
      EXPECT_LE(std::max(w, h), 0.06 + 1e-9) << l.text;
      EXPECT_NEAR((l.width_end - l.centre).dot(l.height_end - l.centre), 0.0, 1e-12);
      EXPECT_GE(l.centre.x(), p.dirty_area_near_m);
      EXPECT_LE(l.centre.x(), p.dirty_area_far_m);
      EXPECT_LE(std::abs(l.centre.y()), p.dirty_area_half_width_m);
      for (size_t j = 0; j < i; ++j) {
        // footprints at least 20 cm apart: centre distance minus both half diagonals
        const double ri = std::hypot(w, h) / 2;
        const DirtLabel& m = labels[j];
        const double rj = (m.corners()[0] - m.centre).norm();
        EXPECT_GE((l.centre - m.centre).norm() - ri - rj, 0.2 - 1e-9) << l.text << " / " << m.text;
      }
    }
  }
}

TEST(SyntheticScene, CleanSceneHasNoLabelsAndNoDirtPixels) {
  SynthParams p = coarse_params();
  p.dirt = DirtGroup::kClean;
  const SyntheticScene s(p);
  EXPECT_TRUE(s.labels().empty());
  EXPECT_EQ(s.dirt_group(), "clean");
  SyntheticFrame f;
  for (int k : {0, 50, 100}) {
    s.render(k, f);
    EXPECT_EQ(cv::countNonZero(f.dirt_id), 0);
  }
}

TEST(SyntheticScene, ClutterPixelsAreNotAtWorldZero) {
  const SyntheticScene& s = default_scene();
  SyntheticFrame f;
  SynthWorkspace ws;
  long clutter = 0, high = 0, object_pixels = 0;
  for (int k = 0; k < s.frame_count(); k += 10) {
    s.render(k, f, ws);
    const Pose t = f.world_from_camera;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const int kind = f.surface.at<unsigned char>(v, u);
        if (kind != kSurfaceWall && kind != kSurfaceBox && kind != kSurfaceLeg) continue;
        if (kind != kSurfaceWall) ++object_pixels;
        const cv::Vec3f pc = f.cloud.points.at<cv::Vec3f>(v, u);
        if (std::isnan(pc[2])) continue;
        ++clutter;
        if ((t * Eigen::Vector3d(pc[0], pc[1], pc[2])).z() > 0.03) ++high;
      }
  }
  EXPECT_GT(object_pixels, 2000) << "boxes / chair never in view";
  ASSERT_GT(clutter, 10000);
  // only the bottom 3 cm of walls, boxes and legs touch the floor plane
  EXPECT_GT(static_cast<double>(high) / clutter, 0.95);
}

TEST(SyntheticScene, TrajectoryGoesForwardTurnsAndComesBack) {
  const SyntheticScene& s = default_scene();
  double prev = -1, max_x = -1, max_yaw = 0;
  for (int k = 0; k < s.frame_count(); ++k) {
    const double t = s.timestamp(k);
    EXPECT_GT(t, prev);
    prev = t;
    const Pose pose = s.pose(k);
    EXPECT_TRUE(is_valid_pose(pose));
    max_x = std::max(max_x, pose.translation().x());
    const Eigen::Vector3d fwd = pose.linear().col(2);
    max_yaw = std::max(max_yaw, std::abs(std::atan2(fwd.y(), fwd.x())));
  }
  EXPECT_NEAR((s.timestamp(149) - s.timestamp(0)) / 149, 1 / 15.0, 0.01 / 15.0 * 3);
  EXPECT_GT(max_x, 1.0);
  EXPECT_LT(s.pose(149).translation().x(), 0.5 * max_x);
  EXPECT_NEAR(max_yaw * 180 / CV_PI, 25.0, 1.0);
}

TEST(SyntheticScene, DepthNoiseGrowsWithDistanceAndDropoutsFollowTheirKnobs) {
  SynthParams p = coarse_params();
  p.dirt = DirtGroup::kClean;
  p.depth_quantisation = 0;
  p.random_dropout = 0;
  p.edge_dropout = 0;
  p.dark_dropout = 0;
  p.specular_dropout = 0;
  p.projector_baseline_m = 0;
  p.max_range_m = 12;
  p.walls = false;
  p.boxes = p.chairs = 0;
  const SyntheticScene s(p);
  SyntheticFrame f;
  s.render(10, f);
  // no dropouts: every pixel that hits something within range has a reading
  const cv::Mat in_range = (f.true_depth > 0) & (f.true_depth <= p.max_range_m);
  EXPECT_GT(cv::countNonZero(in_range), 640 * 470);
  EXPECT_EQ(cv::countNonZero(f.depth), cv::countNonZero(in_range));
  // relative error / z grows linearly with z (sigma_z = 1.5e-3 z^2)
  double near2 = 0, far2 = 0;
  int nn = 0, nf = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const float zt = f.true_depth.at<float>(v, u);
      const double e = f.cloud.points.at<cv::Vec3f>(v, u)[2] - zt;
      if (zt > 1.3 && zt < 1.6) {
        near2 += e * e;
        ++nn;
      }
      if (zt > 3.5 && zt < 4.5) {
        far2 += e * e;
        ++nf;
      }
    }
  const double sn = std::sqrt(near2 / nn), sf = std::sqrt(far2 / nf);
  EXPECT_NEAR(sn, 1.5e-3 * 1.45 * 1.45, 0.25 * 1.5e-3 * 1.45 * 1.45);
  EXPECT_GT(sf / sn, 4.0);
  // with the default range and dropouts, far floor and some pixels go missing
  SynthParams q = coarse_params();
  q.random_dropout = 0.05;
  const SyntheticScene s2(q);
  s2.render(10, f);
  const double missing = 1.0 - static_cast<double>(cv::countNonZero(f.depth)) / (640 * 480);
  EXPECT_GT(missing, 0.05);
  EXPECT_LT(missing, 0.5);
}

TEST(SyntheticScene, ImageFloorTextureAndBadImagePath) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "dirtflow_synth_test";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "checker.png").string();
  cv::Mat img(64, 64, CV_8UC3);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c)
      img.at<cv::Vec3b>(r, c) =
          ((r / 32 + c / 32) % 2) ? cv::Vec3b(200, 200, 200) : cv::Vec3b(40, 40, 40);
  ASSERT_TRUE(cv::imwrite(file, img));
  SynthParams p = coarse_params();
  p.floor_image_path = file;
  p.floor_image_tile_m = 0.4;  // 20 cm squares
  const SyntheticScene s(p);
  const cv::Mat& t = s.floor_texture();
  // texel rows = world x: squares of 0.2 m / 4 mm = 50 texels; dark and bright alternate
  const double res = s.floor_texture_resolution();
  const int a = static_cast<int>(0.1 / res), b = static_cast<int>(0.3 / res);
  const cv::Vec3b dark = t.at<cv::Vec3b>(a, a), bright = t.at<cv::Vec3b>(a, b);
  EXPECT_GT(bright[1], dark[1] + 60);
  p.floor_image_path = (dir / "missing.png").string();
  try {
    SyntheticScene bad(p);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(SyntheticScene, ImageFlipsMirrorRepeatsAndKeepTheRestOfTheScene) {
  // An image whose left half is dark and right half bright: a repeat mirrored about y has its
  // bright half on the left, so the column pattern of the floor tells which repeats flipped.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "dirtflow_synth_flips_test";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "halves.png").string();
  cv::Mat img(64, 64, CV_8UC3, cv::Scalar(40, 40, 40));
  img(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar(200, 200, 200));
  ASSERT_TRUE(cv::imwrite(file, img));
  SynthParams p = coarse_params();
  p.floor_image_path = file;
  p.floor_image_tile_m = 0.4;
  const SyntheticScene plain(p);
  p.floor_image_flips = true;
  const SyntheticScene flipped(p), again(p);
  const double res = plain.floor_texture_resolution();
  const int tile = static_cast<int>(std::lround(0.4 / res));
  // The image's width runs along world x, the texture's rows. Sample the left quarter of every
  // repeat along x: dark unless that repeat is mirrored about the image's vertical axis.
  int plain_bright = 0, flipped_bright = 0, repeats = 0;
  for (int r = tile / 4; r < plain.floor_texture().rows; r += tile, ++repeats) {
    plain_bright += plain.floor_texture().at<cv::Vec3b>(r, tile / 2)[1] > 120;
    flipped_bright += flipped.floor_texture().at<cv::Vec3b>(r, tile / 2)[1] > 120;
  }
  ASSERT_GE(repeats, 8);
  EXPECT_EQ(plain_bright, 0);
  EXPECT_GT(flipped_bright, 0);        // some repeats mirrored ...
  EXPECT_LT(flipped_bright, repeats);  // ... not all
  // Seeded by the scene: the same scene twice is the same floor; the items do not move.
  EXPECT_EQ(cv::norm(flipped.floor_texture(), again.floor_texture(), cv::NORM_INF), 0.0);
  ASSERT_EQ(plain.labels().size(), flipped.labels().size());
  for (size_t i = 0; i < plain.labels().size(); ++i)
    EXPECT_EQ(plain.labels()[i].centre, flipped.labels()[i].centre);
  std::filesystem::remove_all(dir);
}

TEST(ContactSheet, TilesFloorsWithCaptions) {
  SynthParams p = coarse_params();
  p.texture_resolution_m = 0.006;
  ContactSheetOptions o;
  o.frames_per_floor = 2;
  o.thumb_width = 160;
  const cv::Mat sheet = render_contact_sheet(p, o);
  EXPECT_EQ(sheet.type(), CV_8UC3);
  EXPECT_EQ(sheet.cols, 3 * 160);
  EXPECT_EQ(sheet.rows, 5 * (120 + 18));
  o.frames_per_floor = 0;
  EXPECT_THROW(render_contact_sheet(p, o), std::invalid_argument);
  o.frames_per_floor = 2;
  o.groups = {DirtGroup::kFood};
  EXPECT_THROW(render_contact_sheet(p, o), std::invalid_argument);
  // a person's look: DIRTFLOW_SYNTH_CONTACT_SHEET=/tmp/sheet.png writes the full-size sheet
  if (const char* out = std::getenv("DIRTFLOW_SYNTH_CONTACT_SHEET")) {
    ContactSheetOptions full;
    full.outline_labels = std::getenv("DIRTFLOW_SYNTH_OUTLINE") != nullptr;
    EXPECT_TRUE(cv::imwrite(out, render_contact_sheet(SynthParams{}, full)));
  }
}

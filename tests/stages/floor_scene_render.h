// Test helper shared by the segmentation and warp tests: ray-casts an organised RGB-D cloud of
// a floor (world z = 0, optionally textured) with axis-aligned boxes and vertical walls, seen by
// a pinhole camera, with Gaussian depth noise and NaN holes. Every pixel also gets its true
// label and world point, so tests can compare against exact answers.
#pragma once

#include <dirtflow/rgbd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

namespace dirtflow::test {

constexpr double kTestPi = 3.14159265358979323846;

/// Camera at world (x, y, height) looking along world +x rotated by yaw, tilted down by tilt.
/// Optical frame: x right, y down, z forward.
inline Pose robot_camera_pose(double height, double tilt_deg, double x = 0.0, double y = 0.0,
                              double yaw_deg = 0.0) {
  const double tilt = tilt_deg * kTestPi / 180.0;
  const Eigen::Vector3d z_c(std::cos(tilt), 0.0, -std::sin(tilt));  // forward, down by tilt
  const Eigen::Vector3d x_c(0.0, -1.0, 0.0);                        // right = world -y
  const Eigen::Vector3d y_c = z_c.cross(x_c);
  Eigen::Matrix3d r;
  r.col(0) = x_c;
  r.col(1) = y_c;
  r.col(2) = z_c;
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw_deg * kTestPi / 180.0, Eigen::Vector3d::UnitZ()) * r;
  pose.translation() = Eigen::Vector3d(x, y, height);
  return pose;
}

enum Label : uchar { kNone = 0, kFloor = 1, kBox = 2, kWall = 3 };

struct SceneBox {
  Eigen::Vector3d min, max;  // world, axis-aligned
  cv::Vec3b colour{40, 120, 200};
};

struct SceneWall {
  double x = 2.0;  // vertical wall at world x = const, facing the camera
  cv::Vec3b colour{180, 180, 170};
};

struct Scene {
  CameraIntrinsics intrinsics;
  Pose pose = robot_camera_pose(1.26, 30.0);
  std::vector<SceneBox> boxes;
  std::vector<SceneWall> walls;
  /// Floor colour at world (x, y); default plain grey.
  std::function<cv::Vec3b(double, double)> floor_texture = [](double, double) {
    return cv::Vec3b(128, 128, 128);
  };
  int supersample = 3;                // floor texture samples per pixel and axis
  double noise_per_z2 = 0.0;          // depth noise sigma = noise_per_z2 * z^2 (m)
  double hole_fraction = 0.0;         // random NaN pixels
  std::vector<cv::Vec3i> hole_discs;  // (u, v, radius px) NaN discs
  double max_range = 8.0;             // no reading beyond this depth (m)
  unsigned seed = 7;
};

struct RenderedScene {
  OrganizedCloud cloud;
  cv::Mat label;  // CV_8U Label
  cv::Mat world;  // CV_64FC3 true world point (NaN where nothing is hit)
};

/// A finite checkerboard of `cols` x `rows` squares of edge `square` (m) with its corner at
/// world (x0, y0) on a light-grey floor; the board's first square is black.
inline std::function<cv::Vec3b(double, double)> checkerboard_texture(double x0, double y0,
                                                                     double square, int cols,
                                                                     int rows) {
  return [=](double x, double y) {
    const double i = (x - x0) / square, j = (y - y0) / square;
    if (i < 0 || j < 0 || i >= cols || j >= rows) return cv::Vec3b(200, 200, 200);
    const int parity = (static_cast<int>(std::floor(i)) + static_cast<int>(std::floor(j))) & 1;
    return parity ? cv::Vec3b(235, 235, 235) : cv::Vec3b(20, 20, 20);
  };
}

inline RenderedScene render_scene(const Scene& scene) {
  const CameraIntrinsics& k = scene.intrinsics;
  RenderedScene out;
  out.cloud.points.create(k.height, k.width, CV_32FC3);
  out.cloud.colour.create(k.height, k.width, CV_8UC3);
  out.label.create(k.height, k.width, CV_8U);
  out.world.create(k.height, k.width, CV_64FC3);
  const Eigen::Matrix3d r = scene.pose.linear();
  const Eigen::Vector3d o = scene.pose.translation();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::mt19937 rng(scene.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  // Nearest hit along camera ray d (d.z = 1): depth s, label, colour.
  auto cast = [&](const Eigen::Vector3d& d, double& s_best, Label& label, cv::Vec3b& colour) {
    const Eigen::Vector3d w = r * d;
    s_best = std::numeric_limits<double>::infinity();
    label = kNone;
    if (w.z() < -1e-12) {
      const double s = -o.z() / w.z();
      if (s > 0 && s < s_best) {
        s_best = s;
        label = kFloor;
      }
    }
    for (const SceneWall& wall : scene.walls) {
      if (std::fabs(w.x()) < 1e-12) continue;
      const double s = (wall.x - o.x()) / w.x();
      if (s > 0 && s < s_best) {
        s_best = s;
        label = kWall;
        colour = wall.colour;
      }
    }
    for (const SceneBox& box : scene.boxes) {
      double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (std::fabs(w[a]) < 1e-12) {
          hit = o[a] >= box.min[a] && o[a] <= box.max[a];
          continue;
        }
        double ta = (box.min[a] - o[a]) / w[a], tb = (box.max[a] - o[a]) / w[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (hit && t0 > 0 && t0 < s_best) {
        s_best = t0;
        label = kBox;
        colour = box.colour;
      }
    }
  };

  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      double s;
      Label label;
      cv::Vec3b colour(0, 0, 0);
      cast(d, s, label, colour);
      if (label == kFloor) {
        // Supersampled texture: anti-aliased edges for corner detection.
        cv::Vec3d sum(0, 0, 0);
        const int n = std::max(1, scene.supersample);
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) {
            const double du = (i + 0.5) / n - 0.5, dv = (j + 0.5) / n - 0.5;
            const Eigen::Vector3d ds((u + du - k.cx) / k.fx, (v + dv - k.cy) / k.fy, 1.0);
            const Eigen::Vector3d w = r * ds;
            const double t = -o.z() / w.z();
            const Eigen::Vector3d p = o + t * w;
            const cv::Vec3b c = scene.floor_texture(p.x(), p.y());
            sum += cv::Vec3d(c[0], c[1], c[2]);
          }
        }
        sum /= static_cast<double>(n * n);
        colour = cv::Vec3b(cv::saturate_cast<uchar>(sum[0]), cv::saturate_cast<uchar>(sum[1]),
                           cv::saturate_cast<uchar>(sum[2]));
      }
      out.cloud.colour.at<cv::Vec3b>(v, u) = colour;
      out.label.at<uchar>(v, u) = label;
      if (label == kNone || s > scene.max_range) {
        out.cloud.points.at<cv::Vec3f>(v, u) = cv::Vec3f(nan, nan, nan);
        out.world.at<cv::Vec3d>(v, u) = cv::Vec3d(NAN, NAN, NAN);
        continue;
      }
      const Eigen::Vector3d pw = o + s * (r * d);
      out.world.at<cv::Vec3d>(v, u) = cv::Vec3d(pw.x(), pw.y(), pw.z());
      const double z = s + scene.noise_per_z2 * s * s * gauss(rng);
      const Eigen::Vector3d pc = z * d;
      const bool hole = scene.hole_fraction > 0.0 && uniform(rng) < scene.hole_fraction;
      out.cloud.points.at<cv::Vec3f>(v, u) =
          hole ? cv::Vec3f(nan, nan, nan)
               : cv::Vec3f(static_cast<float>(pc.x()), static_cast<float>(pc.y()),
                           static_cast<float>(pc.z()));
    }
  }
  for (const cv::Vec3i& disc : scene.hole_discs)
    cv::circle(out.cloud.points, cv::Point(disc[0], disc[1]), disc[2], cv::Scalar(nan, nan, nan),
               cv::FILLED);
  return out;
}

/// The true floor plane (world z = 0) in the camera frame, normal away from the camera.
inline Eigen::Vector4d true_floor_plane(const Pose& pose) {
  const Eigen::Vector3d n = pose.linear().transpose() * Eigen::Vector3d(0, 0, -1);
  return Eigen::Vector4d(n.x(), n.y(), n.z(), -pose.translation().z());
}

inline double plane_angle_deg(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const double c = std::clamp(a.head<3>().normalized().dot(b.head<3>().normalized()), -1.0, 1.0);
  return std::acos(c) * 180.0 / kTestPi;
}

}  // namespace dirtflow::test

#include "warp/birdseye_warp.h"

#include "common/buffer_reuse.h"
#include "warp/view_inputs.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace dirtflow::stages {

namespace {

// Bird's-eye pixels whose floor point is closer than this to the camera's z = 0 plane are
// blanked: there the inverse homography's w changes sign and warpPerspective would fetch a
// mirrored camera pixel from behind the camera.
constexpr double kMinForwardDepth = 0.05;  // m

using warp_detail::check_view_inputs;
using warp_detail::size_text;
std::string fmt(double value, int precision = 3) { return warp_detail::fixed(value, precision); }

cv::Matx33d to_matx(const Eigen::Matrix3d& m) {
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m(r, c);
  return out;
}

bool finite(const cv::Matx33d& m) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(m.val[i])) return false;
  return true;
}

}  // namespace

std::optional<HomographyMethod> parse_homography_method(std::string_view text) {
  if (text == "closed_form") return HomographyMethod::closed_form;
  if (text == "fitted") return HomographyMethod::fitted;
  if (text == "fitted_robust") return HomographyMethod::fitted_robust;
  return std::nullopt;
}

std::string to_string(HomographyMethod value) {
  switch (value) {
    case HomographyMethod::closed_form:
      return "closed_form";
    case HomographyMethod::fitted:
      return "fitted";
    case HomographyMethod::fitted_robust:
      return "fitted_robust";
  }
  return "unknown";
}

std::string BirdseyeWarpParams::validate() const {
  if (!(pixels_per_metre > 0.0 && pixels_per_metre <= 10000.0))
    return "pixels_per_metre must be in (0, 10000] px/m, got " + fmt(pixels_per_metre);
  if (!(max_distance > 0.0 && std::isfinite(max_distance)))
    return "max_distance must be > 0 m, got " + fmt(max_distance);
  const bool zero = output_size.width == 0 && output_size.height == 0;
  const bool positive = output_size.width > 0 && output_size.height > 0 &&
                        output_size.width <= 16384 && output_size.height <= 16384;
  if (!zero && !positive)
    return "output_size must be 0x0 (input size) or both sides in [1, 16384] px, got " +
           size_text(output_size);
  if (min_floor_pixels < 4)
    return "min_floor_pixels must be >= 4, got " + std::to_string(min_floor_pixels);
  if (fit_samples < 4) return "fit_samples must be >= 4, got " + std::to_string(fit_samples);
  if (!(ransac_reprojection_px > 0.0))
    return "ransac_reprojection_px must be > 0 px, got " + fmt(ransac_reprojection_px);
  return {};
}

std::optional<PlaneFrame> plane_frame(const Eigen::Vector4d& plane) {
  if (!plane.allFinite()) return std::nullopt;
  const double norm = plane.head<3>().norm();
  if (norm < 1e-12) return std::nullopt;
  Eigen::Vector3d n = plane.head<3>() / norm;
  double d = plane[3] / norm;
  if (n.z() < 0.0) {  // keep the stage convention: normal away from the camera
    n = -n;
    d = -d;
  }
  if (std::fabs(d) < 1e-6) return std::nullopt;  // the camera centre lies on the plane
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - n.x() * n;
  if (x.norm() < 1e-6) return std::nullopt;  // normal along camera x
  x.normalize();
  const Eigen::Vector3d y = n.cross(x).normalized();
  PlaneFrame frame;
  frame.rotation.col(0) = x;
  frame.rotation.col(1) = y;
  frame.rotation.col(2) = n;
  frame.origin = -d * n;
  return frame;
}

cv::Matx33d closed_form_homography(const BirdseyeMapping& mapping,
                                   const cv::Matx33d& camera_matrix) {
  // Plane point (X, Y, 0) -> camera pixel: K [r1 r2 t] (X, Y, 1).
  Eigen::Matrix3d k;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k(r, c) = camera_matrix(r, c);
  Eigen::Matrix3d g;
  g.col(0) = mapping.plane_rotation.col(0);
  g.col(1) = mapping.plane_rotation.col(1);
  g.col(2) = mapping.plane_origin;
  g = k * g;
  // Plane point -> bird's-eye pixel: P_B = rho (p - m) + centre.
  const double rho = mapping.pixels_per_metre;
  const Eigen::Vector2d offset = mapping.image_centre() - rho * mapping.view_centre;
  Eigen::Matrix3d a;
  a << rho, 0, offset.x(), 0, rho, offset.y(), 0, 0, 1;
  Eigen::Matrix3d h = a * g.inverse();
  if (std::fabs(h(2, 2)) > 1e-15) h /= h(2, 2);
  return to_matx(h);
}

std::optional<CameraIntrinsics> estimate_intrinsics(const cv::Mat& points, int stride) {
  if (points.empty() || points.type() != CV_32FC3) return std::nullopt;
  stride = std::max(1, stride);
  // Two independent 1-D regressions: u = fx * (x/z) + cx, v = fy * (y/z) + cy.
  double n = 0, sa = 0, saa = 0, su = 0, sau = 0, sb = 0, sbb = 0, sv = 0, sbv = 0;
  for (int v = 0; v < points.rows; v += stride) {
    const cv::Vec3f* p = points.ptr<cv::Vec3f>(v);
    for (int u = 0; u < points.cols; u += stride) {
      const cv::Vec3f& q = p[u];
      if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && q[2] > 0))
        continue;
      const double a = q[0] / q[2], b = q[1] / q[2];
      n += 1;
      sa += a;
      saa += a * a;
      su += u;
      sau += a * u;
      sb += b;
      sbb += b * b;
      sv += v;
      sbv += b * v;
    }
  }
  if (n < 100) return std::nullopt;
  const double den_a = n * saa - sa * sa, den_b = n * sbb - sb * sb;
  if (!(den_a > 1e-9 * n * n) || !(den_b > 1e-9 * n * n)) return std::nullopt;
  CameraIntrinsics k;
  k.width = points.cols;
  k.height = points.rows;
  k.fx = (n * sau - sa * su) / den_a;
  k.cx = (su - k.fx * sa) / n;
  k.fy = (n * sbv - sb * sv) / den_b;
  k.cy = (sv - k.fy * sb) / n;
  if (!k.valid()) return std::nullopt;
  return k;
}

BirdseyeView warp_to_birdseye(const OrganizedCloud& cloud, const cv::Mat& floor_mask,
                              const Eigen::Vector4d& plane,
                              const std::optional<CameraIntrinsics>& intrinsics,
                              const Pose& world_from_camera, const BirdseyeWarpParams& params,
                              BirdseyeWorkspace& ws) {
  BirdseyeView view;
  auto fail = [&view](std::string reason) {
    view.ok = false;
    view.reason = std::move(reason);
    return view;
  };
  if (std::string error = params.validate(); !error.empty())
    return fail("invalid parameters: " + error);
  if (std::string problem = check_view_inputs(cloud, floor_mask, intrinsics, world_from_camera);
      !problem.empty())
    return fail(problem);
  const cv::Size in_size = cloud.points.size();

  const auto frame = plane_frame(plane);
  if (!frame)
    return fail(
        "degenerate floor plane (zero normal, camera on the plane, or normal "
        "along camera x)");
  const Eigen::Vector3d normal = frame->rotation.col(2);
  if (normal.z() < 1e-3) return fail("floor plane is parallel to the optical axis");

  BirdseyeMapping& mapping = view.mapping;
  mapping.plane_rotation = frame->rotation;
  mapping.plane_origin = frame->origin;
  mapping.pixels_per_metre = params.pixels_per_metre;
  mapping.size = params.output_size.width > 0 ? params.output_size : in_size;
  mapping.world_from_camera = world_from_camera;

  // Floor pixels within max_distance and their plane-coordinate bounding box.
  const Eigen::Vector3d x_p = frame->rotation.col(0), y_p = frame->rotation.col(1);
  const Eigen::Vector3d t = frame->origin;
  const float max_d2 = static_cast<float>(params.max_distance * params.max_distance);
  ws.near_pixels.clear();
  double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
  for (int v = 0; v < in_size.height; ++v) {
    const cv::Vec3f* p = cloud.points.ptr<cv::Vec3f>(v);
    const uchar* m = floor_mask.ptr<uchar>(v);
    for (int u = 0; u < in_size.width; ++u) {
      if (!m[u]) continue;
      const cv::Vec3f& q = p[u];
      const float d2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
      if (!(d2 <= max_d2)) continue;  // also rejects NaN (hole pixels closed into the mask)
      const Eigen::Vector3d rel(q[0] - t.x(), q[1] - t.y(), q[2] - t.z());
      const double px = x_p.dot(rel), py = y_p.dot(rel);
      min_x = std::min(min_x, px);
      max_x = std::max(max_x, px);
      min_y = std::min(min_y, py);
      max_y = std::max(max_y, py);
      ws.near_pixels.push_back(v * in_size.width + u);
    }
  }
  view.floor_pixels = static_cast<int>(ws.near_pixels.size());
  if (view.floor_pixels < params.min_floor_pixels)
    return fail("only " + std::to_string(view.floor_pixels) + " floor pixels within " +
                fmt(params.max_distance, 2) + " m of the camera, fewer than min_floor_pixels = " +
                std::to_string(params.min_floor_pixels));
  mapping.view_centre = Eigen::Vector2d(0.5 * (min_x + max_x), 0.5 * (min_y + max_y));

  // The homography.
  if (params.method == HomographyMethod::closed_form) {
    std::optional<CameraIntrinsics> k = intrinsics;
    if (!k) {
      k = estimate_intrinsics(cloud.points);
      if (!k) return fail("no intrinsics given and none could be estimated from the cloud");
      view.intrinsics_estimated = true;
    }
    view.homography = closed_form_homography(mapping, k->matrix());
  } else {
    const int n = view.floor_pixels;
    const int samples = std::min(params.fit_samples, n);
    ws.camera_samples.clear();
    ws.birdseye_samples.clear();
    for (int i = 0; i < samples; ++i) {
      // Evenly spaced in the (row-major) list of near floor pixels.
      const int idx = ws.near_pixels[static_cast<std::size_t>(
          (static_cast<long long>(2 * i + 1) * n) / (2LL * samples))];
      const int u = idx % in_size.width, v = idx / in_size.width;
      const cv::Vec3f& q = cloud.points.at<cv::Vec3f>(v, u);
      const Eigen::Vector2d b = mapping.camera_to_pixel(Eigen::Vector3d(q[0], q[1], q[2]));
      ws.camera_samples.emplace_back(static_cast<float>(u), static_cast<float>(v));
      ws.birdseye_samples.emplace_back(static_cast<float>(b.x()), static_cast<float>(b.y()));
    }
    const int method = params.method == HomographyMethod::fitted_robust ? cv::RANSAC : 0;
    const cv::Mat h = cv::findHomography(ws.camera_samples, ws.birdseye_samples, method,
                                         params.ransac_reprojection_px);
    if (h.empty() || h.type() != CV_64F) return fail("homography fit failed (degenerate samples)");
    view.homography = cv::Matx33d(h);
  }
  if (!finite(view.homography) || std::fabs(cv::determinant(view.homography)) < 1e-12)
    return fail("degenerate homography");

  // Warp colour and mask.
  const cv::Mat* source = &cloud.colour;
  if (params.black_outside_floor) {
    ws.masked_colour.create(in_size, CV_8UC3);
    ws.masked_colour.setTo(cv::Scalar::all(0));
    cloud.colour.copyTo(ws.masked_colour, floor_mask);
    source = &ws.masked_colour;
  }
  const cv::Size out_size = mapping.size;
  reuse_or_create(ws.image, out_size, CV_8UC3);
  reuse_or_create(ws.valid_mask, out_size, CV_8U);
  cv::warpPerspective(*source, ws.image, view.homography, out_size, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar::all(0));
  cv::warpPerspective(floor_mask, ws.warped_mask, view.homography, out_size, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar::all(0));
  // Bilinear values below 255 mix in non-floor: only pixels fully inside the floor are valid.
  cv::compare(ws.warped_mask, 255, ws.valid_mask, cv::CMP_EQ);

  // Blank what lies behind (or at) the camera: depth along the optical axis of the floor point
  // of bird's-eye pixel (bx, by) is affine in (bx, by).
  const Eigen::Vector3d r_z = mapping.plane_rotation.row(2).transpose();
  const double rho = mapping.pixels_per_metre;
  const Eigen::Vector2d c0 = mapping.image_centre();
  const double gx = r_z.x() / rho, gy = r_z.y() / rho;
  const double z0 = r_z.x() * (mapping.view_centre.x() - c0.x() / rho) +
                    r_z.y() * (mapping.view_centre.y() - c0.y() / rho) + mapping.plane_origin.z();
  auto depth_at = [&](double bx, double by) { return z0 + gx * bx + gy * by; };
  const double w = out_size.width - 1, hgt = out_size.height - 1;
  if (std::min({depth_at(0, 0), depth_at(w, 0), depth_at(0, hgt), depth_at(w, hgt)}) <
      kMinForwardDepth) {
    for (int by = 0; by < out_size.height; ++by) {
      uchar* m = ws.valid_mask.ptr<uchar>(by);
      cv::Vec3b* img = ws.image.ptr<cv::Vec3b>(by);
      for (int bx = 0; bx < out_size.width; ++bx) {
        if (depth_at(bx, by) < kMinForwardDepth) {
          m[bx] = 0;
          img[bx] = cv::Vec3b(0, 0, 0);
        }
      }
    }
  }
  if (cv::countNonZero(ws.valid_mask) == 0)
    return fail("no floor pixel lies inside the " + size_text(out_size) + " bird's-eye view");

  view.image = ws.image;
  view.valid_mask = ws.valid_mask;
  view.ok = true;
  return view;
}

cv::Mat floor_grey(const BirdseyeView& view) {
  cv::Mat grey;
  if (view.image.empty()) return grey;
  cv::cvtColor(view.image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

}  // namespace dirtflow::stages

#include "warp/camera_view.h"

#include "common/buffer_reuse.h"
#include "warp/view_inputs.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace dirtflow::stages {

namespace {

// Camera pixels whose homogeneous w (floor depth ~ 1/w) is at most this, relative to the
// largest w in the image, are treated as at or beyond the horizon (not valid).
constexpr double kMinRelativeW = 1e-6;

using warp_detail::check_view_inputs;
using warp_detail::size_text;
std::string fmt(double value, int precision = 3) { return warp_detail::fixed(value, precision); }

}  // namespace

std::string CameraViewParams::validate() const {
  if (!(pixels_per_metre > 0.0 && pixels_per_metre <= 10000.0))
    return "pixels_per_metre must be in (0, 10000] px/m, got " + fmt(pixels_per_metre);
  if (!(max_distance > 0.0 && std::isfinite(max_distance)))
    return "max_distance must be > 0 m, got " + fmt(max_distance);
  if (min_floor_pixels < 1)
    return "min_floor_pixels must be >= 1, got " + std::to_string(min_floor_pixels);
  if (valid_erode_px < 0 || valid_erode_px > 100)
    return "valid_erode_px must be in [0, 100] px, got " + std::to_string(valid_erode_px);
  return {};
}

BirdseyeView camera_view(const OrganizedCloud& cloud, const cv::Mat& floor_mask,
                         const Eigen::Vector4d& plane,
                         const std::optional<CameraIntrinsics>& intrinsics,
                         const Pose& world_from_camera, const CameraViewParams& params,
                         CameraViewWorkspace& ws) {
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
  const cv::Size size = cloud.points.size();

  const auto frame = plane_frame(plane);
  if (!frame)
    return fail(
        "degenerate floor plane (zero normal, camera on the plane, or normal "
        "along camera x)");
  if (frame->rotation.col(2).z() < 1e-3) return fail("floor plane is parallel to the optical axis");

  BirdseyeMapping& mapping = view.mapping;
  mapping.plane_rotation = frame->rotation;
  mapping.plane_origin = frame->origin;
  mapping.pixels_per_metre = params.pixels_per_metre;
  mapping.size = size;
  mapping.world_from_camera = world_from_camera;

  // Centre the plane frame like the bird's-eye warp: middle of the plane-coordinate bounding
  // box of the floor pixels within max_distance.
  const Eigen::Vector3d x_p = frame->rotation.col(0), y_p = frame->rotation.col(1);
  const Eigen::Vector3d t = frame->origin;
  const float max_d2 = static_cast<float>(params.max_distance * params.max_distance);
  double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
  int near = 0;
  for (int v = 0; v < size.height; ++v) {
    const cv::Vec3f* p = cloud.points.ptr<cv::Vec3f>(v);
    const uchar* m = floor_mask.ptr<uchar>(v);
    for (int u = 0; u < size.width; ++u) {
      if (!m[u]) continue;
      const cv::Vec3f& q = p[u];
      const float d2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
      if (!(d2 <= max_d2)) continue;  // also rejects NaN
      const Eigen::Vector3d rel(q[0] - t.x(), q[1] - t.y(), q[2] - t.z());
      const double px = x_p.dot(rel), py = y_p.dot(rel);
      min_x = std::min(min_x, px);
      max_x = std::max(max_x, px);
      min_y = std::min(min_y, py);
      max_y = std::max(max_y, py);
      ++near;
    }
  }
  view.floor_pixels = near;
  if (near < params.min_floor_pixels)
    return fail("only " + std::to_string(near) + " floor pixels within " +
                fmt(params.max_distance, 2) + " m of the camera, fewer than min_floor_pixels = " +
                std::to_string(params.min_floor_pixels));
  mapping.view_centre = Eigen::Vector2d(0.5 * (min_x + max_x), 0.5 * (min_y + max_y));

  std::optional<CameraIntrinsics> k = intrinsics;
  if (!k) {
    k = estimate_intrinsics(cloud.points);
    if (!k) return fail("no intrinsics given and none could be estimated from the cloud");
    view.intrinsics_estimated = true;
  }
  const cv::Matx33d h = closed_form_homography(mapping, k->matrix());
  Eigen::Matrix3d he;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) he(r, c) = h(r, c);
  if (!he.allFinite() || std::fabs(he.determinant()) < 1e-12) return fail("degenerate homography");
  // Scale so that w > 0 where the camera sees the floor (w is proportional to 1 / depth of
  // the floor point): check it at the image of the floor point below the view centre.
  {
    const Eigen::Vector3d c =
        frame->rotation * Eigen::Vector3d(mapping.view_centre.x(), mapping.view_centre.y(), 0.0) +
        frame->origin;
    if (!(c.z() > 0.0)) return fail("the floor near the camera lies behind it");
    const Eigen::Vector3d uv1(k->fx * c.x() / c.z() + k->cx, k->fy * c.y() / c.z() + k->cy, 1.0);
    if ((he * uv1).z() < 0.0) he = -he;
  }
  mapping.image_to_birdseye = he;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) view.homography(r, c) = he(r, c);

  // Image: the colour, non-floor black.
  reuse_or_create(ws.image, size, CV_8UC3);
  if (params.black_outside_floor) {
    ws.image.setTo(cv::Scalar::all(0));
    cloud.colour.copyTo(ws.image, floor_mask);
  } else {
    cloud.colour.copyTo(ws.image);
  }
  // Valid: the floor mask (0/255), eroded, and only where the pixel's ray meets the floor in
  // front of the camera (w > 0; a noisy plane can put far floor pixels beyond its horizon).
  reuse_or_create(ws.valid_mask, size, CV_8U);
  cv::compare(floor_mask, 0, ws.valid_mask, cv::CMP_NE);
  if (params.valid_erode_px > 0)
    cv::erode(ws.valid_mask, ws.valid_mask, cv::Mat(), cv::Point(-1, -1), params.valid_erode_px);
  const double w00 = he(2, 2), wu = he(2, 0), wv = he(2, 1);
  const double wmax = std::max({w00, w00 + wu * (size.width - 1), w00 + wv * (size.height - 1),
                                w00 + wu * (size.width - 1) + wv * (size.height - 1)});
  const double wmin_ok = kMinRelativeW * std::max(wmax, 0.0);
  auto w_at = [&](int u, int v) { return w00 + wu * u + wv * v; };
  if (std::min({w_at(0, 0), w_at(size.width - 1, 0), w_at(0, size.height - 1),
                w_at(size.width - 1, size.height - 1)}) <= wmin_ok) {
    for (int v = 0; v < size.height; ++v) {
      uchar* m = ws.valid_mask.ptr<uchar>(v);
      for (int u = 0; u < size.width; ++u)
        if (w_at(u, v) <= wmin_ok) m[u] = 0;
    }
  }
  if (cv::countNonZero(ws.valid_mask) == 0)
    return fail("no valid floor pixel left after eroding the floor mask by " +
                std::to_string(params.valid_erode_px) + " px");

  view.image = ws.image;
  view.valid_mask = ws.valid_mask;
  view.ok = true;
  return view;
}

}  // namespace dirtflow::stages

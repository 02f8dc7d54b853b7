#include "synth/synthetic_scene.h"

#include "synth/synth_internal.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dirtflow::stages {
namespace synth_detail {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCeiling = 2.7;  // m
constexpr int kMipLevels = 6;     // 2 mm .. 64 mm texels

inline std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Fast per-pixel generator (splitmix64 stream); deterministic given its seed.
struct PixelRng {
  std::uint64_t state;
  std::uint64_t next() { return splitmix(state += 0x9E3779B97F4A7C15ull); }
};
// Approximately N(0, 1) from four bytes (Irwin-Hall); range +-3.45.
inline float gauss4(std::uint32_t bytes) {
  const int sum = static_cast<int>(bytes & 0xFF) + static_cast<int>((bytes >> 8) & 0xFF) +
                  static_cast<int>((bytes >> 16) & 0xFF) + static_cast<int>(bytes >> 24);
  return (static_cast<float>(sum) - 510.0f) * (1.0f / 147.8f);
}

inline double std_normal(std::mt19937_64& rng) {  // Box-Muller, portable across standard libraries
  const double u1 = std::max(1e-300, uniform(rng, 0, 1)), u2 = uniform(rng, 0, 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * CV_PI * u2);
}

struct Box {
  Eigen::Vector3d centre;  // world (m)
  Eigen::Vector3d half;    // half sizes along its own x, y, z (m)
  double c = 1, s = 0;     // cos, sin of its yaw
  cv::Vec3f albedo;
  SurfaceKind kind = kSurfaceBox;
  bool taped = false;  // a tape strip along its top
};
struct Cylinder {
  double x, y, r, h;
  cv::Vec3f albedo;
};
struct Light {
  Eigen::Vector3d pos;
  double intensity;
};

struct SceneData {
  SynthParams p;
  CameraIntrinsics intr;
  FloorMaterial material;
  std::uint64_t scene_seed = 0;
  // room
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  // texture pyramid
  std::vector<cv::Mat> tex;  // CV_8UC3 per level
  cv::Mat ids;               // CV_8U, level 0 (construction only)
  cv::Mat floor_bgr;         // level 0 without the id channel, for floor_texture()
  cv::Point2d origin;
  double res = 0.002;
  cv::Mat wall_noise;  // CV_32F 256x256 tile
  // objects
  std::vector<Box> boxes;
  std::vector<Cylinder> legs;
  std::vector<Light> lights;
  DirtLabels labels;
  GridSpec grid;
  // per pixel, from the fixed mount (the robot stays level)
  cv::Mat lod;        // CV_32F mip level
  cv::Mat floor_ray;  // CV_32FC3 floor hit (forward, left) from below the camera (m), optical z; z
                      // = 0: none
  cv::Mat vignette;   // CV_32F gain
  double auto_gain = 1.0;
  // trajectory
  double duration = 1.0, drive = 0.0;

  double period() const { return 1.0 / p.frame_rate_hz; }

  struct FrameRandom {
    double timestamp, gain;
    std::uint64_t pixel_seed;
  };
  FrameRandom frame_random(int k) const {
    std::mt19937_64 g(splitmix(scene_seed ^ splitmix(static_cast<std::uint64_t>(k) + 1)));
    FrameRandom f;
    f.timestamp = p.start_time_s + k * period() + p.timestamp_jitter * period() * uniform(g, -1, 1);
    f.gain = std::clamp(1.0 + p.exposure_jitter * std_normal(g), 0.5, 1.5);
    f.pixel_seed = g();
    return f;
  }

  // Robot pose (x, yaw) at time t since the start: forward with weaving, turn in place
  // left and right, backward to 15 % of the drive distance.
  void robot_at(double t, double& x, double& yaw) const {
    const double ta = 0.45 * duration, tb = 0.15 * duration, tc = duration - ta - tb;
    const double amp = p.turn_amplitude_deg * CV_PI / 180.0, weave = amp / 3.0;
    auto ease = [](double s) { return s - std::sin(2 * CV_PI * s) / (2 * CV_PI); };
    t = std::clamp(t, 0.0, duration);
    if (t <= ta) {
      const double s = t / ta;
      x = drive * ease(s);
      yaw = weave * std::sin(2 * CV_PI * s);
    } else if (t <= ta + tb) {
      const double s = (t - ta) / tb;
      x = drive;
      yaw = amp * std::sin(2 * CV_PI * s);
    } else {
      const double s = (t - ta - tb) / tc;
      x = drive * (1.0 - 0.85 * ease(s));
      yaw = -weave * std::sin(2 * CV_PI * s);
    }
  }

  Pose pose_at_time(double timestamp) const {
    double x, yaw;
    robot_at(timestamp - p.start_time_s, x, yaw);
    const double th = p.camera_tilt_deg * CV_PI / 180.0;
    Eigen::Matrix3d mount;  // columns: camera x (right), y (down), z (forward) in the robot frame
    mount.col(0) = Eigen::Vector3d(0, -1, 0);
    mount.col(1) = Eigen::Vector3d(-std::sin(th), 0, -std::cos(th));
    mount.col(2) = Eigen::Vector3d(std::cos(th), 0, -std::sin(th));
    const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Pose pose = Pose::Identity();
    pose.linear() = rz * mount;
    pose.translation() =
        Eigen::Vector3d(x, 0, 0) + rz * Eigen::Vector3d(p.camera_forward_m, 0, p.camera_height_m);
    return pose;
  }
  Pose pose(int k) const { return pose_at_time(frame_random(k).timestamp); }

  // Segment o -> o + d (t in (0, 1)) blocked by clutter? Cylinders are tested as boxes.
  bool blocked(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    auto slab = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& h, double cs, double sn) {
      const Eigen::Vector3d q = o - c;
      const double ol[3] = {cs * q.x() + sn * q.y(), -sn * q.x() + cs * q.y(), q.z()};
      const double dl[3] = {cs * d.x() + sn * d.y(), -sn * d.x() + cs * d.y(), d.z()};
      double t0 = 1e-6, t1 = 1.0 - 1e-6;
      for (int i = 0; i < 3; ++i) {
        if (std::abs(dl[i]) < 1e-12) {
          if (std::abs(ol[i]) > h[i]) return false;
          continue;
        }
        double a = (-h[i] - ol[i]) / dl[i], b = (h[i] - ol[i]) / dl[i];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
        if (t0 > t1) return false;
      }
      return true;
    };
    for (const Box& b : boxes)
      if (slab(b.centre, b.half, b.c, b.s)) return true;
    for (const Cylinder& c : legs)
      if (slab({c.x, c.y, c.h / 2}, {c.r, c.r, c.h / 2}, 1, 0)) return true;
    return false;
  }
};

}  // namespace synth_detail

using synth_detail::Box;
using synth_detail::Cylinder;
using synth_detail::gauss4;
using synth_detail::kCeiling;
using synth_detail::kInf;
using synth_detail::kMipLevels;
using synth_detail::SceneData;
using synth_detail::uniform;
using synth_detail::uniform_int;

namespace {

// Clutter footprints as circles (x, y, r) for spacing tests.
struct Disc {
  double x, y, r;
};

void place_clutter(SceneData& s, std::mt19937_64& rng, std::vector<Disc>& discs) {
  const SynthParams& p = s.p;
  auto fits = [&](double x, double y, double r) {
    if (x - r < s.xmin + 0.05 || x + r > s.xmax - 0.05 || y - r < s.ymin + 0.05 ||
        y + r > s.ymax - 0.05)
      return false;
    // keep out of the dirty area (+25 cm) and the robot's path (+-0.45 m, behind the far edge)
    const double dx =
        std::max({p.dirty_area_near_m - 0.25 - x, 0.0, x - p.dirty_area_far_m - 0.25});
    const double dy = std::max(0.0, std::abs(y) - p.dirty_area_half_width_m - 0.25);
    if (std::hypot(dx, dy) < r) return false;
    if (x + r > -0.6 && x - r < s.drive + p.camera_forward_m + 0.6 && std::abs(y) - r < 0.45)
      return false;
    for (const Disc& d : discs)
      if (std::hypot(d.x - x, d.y - y) < d.r + r + 0.1) return false;
    return true;
  };
  auto sample_xy = [&](double r, double& x, double& y) {
    // beside the dirty area, or beyond its far edge, where the camera sweeps
    if (uniform(rng, 0, 1) < 0.65) {
      x = uniform(rng, 0.6, std::min(p.dirty_area_far_m + 0.8, s.xmax - r - 0.05));
      const double lo = p.dirty_area_half_width_m + 0.25 + r;
      const double side = uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
      y = side * uniform(rng, lo, std::max(lo, std::min(lo + 0.8, s.ymax - r - 0.05)));
    } else {
      x = uniform(rng, p.dirty_area_far_m + 0.25 + r,
                  std::max(p.dirty_area_far_m + 0.25 + r, s.xmax - r - 0.05));
      y = uniform(rng, -1.2, 1.2);
    }
  };
  static const cv::Vec3f kBoxColours[] = {{0.36f, 0.52f, 0.66f},
                                          {0.30f, 0.45f, 0.58f},
                                          {0.80f, 0.80f, 0.78f},
                                          {0.25f, 0.25f, 0.27f},
                                          {0.55f, 0.35f, 0.20f}};
  for (int i = 0; i < p.boxes; ++i) {
    for (int attempt = 0; attempt < 300; ++attempt) {
      const double hx = uniform(rng, 0.12, 0.25), hy = uniform(rng, 0.10, 0.22),
                   hz = uniform(rng, 0.10, 0.25);
      const double r = std::hypot(hx, hy);
      double x, y;
      sample_xy(r, x, y);
      if (!fits(x, y, r)) continue;
      Box b;
      b.centre = {x, y, hz};
      b.half = {hx, hy, hz};
      const double yaw = uniform(rng, -0.5, 0.5);
      b.c = std::cos(yaw);
      b.s = std::sin(yaw);
      const int colour = uniform_int(rng, 0, 4);
      b.albedo = kBoxColours[colour];
      b.taped = colour < 2;
      s.boxes.push_back(b);
      discs.push_back({x, y, r});
      break;
    }
  }
  for (int i = 0; i < p.chairs; ++i) {
    for (int attempt = 0; attempt < 300; ++attempt) {
      const double r = 0.32;
      double x, y;
      sample_xy(r, x, y);
      if (!fits(x, y, r)) continue;
      const double yaw = uniform(rng, 0, 2 * CV_PI), c = std::cos(yaw), sn = std::sin(yaw);
      const double leg_r = uniform(rng, 0.011, 0.017), seat = uniform(rng, 0.43, 0.47);
      const cv::Vec3f metal = uniform(rng, 0, 1) < 0.5 ? cv::Vec3f(0.08f, 0.08f, 0.09f)
                                                       : cv::Vec3f(0.55f, 0.55f, 0.57f);
      for (int k = 0; k < 4; ++k) {
        const double lx = (k & 1 ? 0.19 : -0.19), ly = (k & 2 ? 0.19 : -0.19);
        s.legs.push_back({x + c * lx - sn * ly, y + sn * lx + c * ly, leg_r, seat - 0.02, metal});
      }
      Box seat_box;
      seat_box.centre = {x, y, seat};
      seat_box.half = {0.22, 0.22, 0.02};
      seat_box.c = c;
      seat_box.s = sn;
      seat_box.albedo =
          uniform(rng, 0, 1) < 0.5 ? cv::Vec3f(0.35f, 0.22f, 0.15f) : cv::Vec3f(0.2f, 0.2f, 0.22f);
      s.boxes.push_back(seat_box);
      Box back = seat_box;  // backrest on the chair's -x side
      back.centre = {x - c * 0.2, y - sn * 0.2, seat + 0.22};
      back.half = {0.015, 0.21, 0.18};
      s.boxes.push_back(back);
      discs.push_back({x, y, r});
      break;
    }
  }
}

// World floor point -> pixel with depth, for frame pose T_WC.
bool project(const Pose& cam_from_world, const CameraIntrinsics& in, const Eigen::Vector3d& pw,
             double& u, double& v, double& z) {
  const Eigen::Vector3d pc = cam_from_world * pw;
  z = pc.z();
  if (z <= 1e-6) return false;
  u = in.fx * pc.x() / z + in.cx;
  v = in.fy * pc.y() / z + in.cy;
  return true;
}

void place_dirt(SceneData& s, std::mt19937_64& rng, const std::vector<Disc>& clutter,
                std::vector<synth_detail::ItemShape>& shapes,
                std::vector<std::pair<cv::Point2d, double>>& where) {
  const SynthParams& p = s.p;
  if (p.dirt == DirtGroup::kClean) return;
  const int n = uniform_int(rng, p.min_items, p.max_items);
  // frames used for the visibility test (subsampled)
  const int step = std::max(1, p.frame_count / 60);
  std::vector<Pose> cams;
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < p.frame_count; k += step) {
    const Pose t = s.pose(k);
    cams.push_back(t.inverse());
    centres.push_back(t.translation());
  }
  const double margin = 4.0;  // px from the image border
  auto fully_visible = [&](const std::array<Eigen::Vector3d, 5>& pts) {
    for (size_t f = 0; f < cams.size(); ++f) {
      bool ok = true;
      for (const auto& q : pts) {
        double u, v, z;
        if (!project(cams[f], s.intr, q, u, v, z) || u < margin || v < margin ||
            u > s.intr.width - 1 - margin || v > s.intr.height - 1 - margin || z < p.min_range_m ||
            z > p.max_range_m * 0.97 || s.blocked(centres[f], q - centres[f])) {
          ok = false;
          break;
        }
      }
      if (ok) return true;
    }
    return false;
  };
  std::vector<Disc> placed;
  for (int i = 0; i < n; ++i) {
    synth_detail::ItemShape shape = synth_detail::make_item(p.dirt, rng);
    const double r = std::hypot(shape.half_extent.x, shape.half_extent.y);
    for (int attempt = 0; attempt < 400; ++attempt) {
      const double x = uniform(rng, p.dirty_area_near_m + r, p.dirty_area_far_m - r);
      const double y = uniform(rng, -p.dirty_area_half_width_m + r, p.dirty_area_half_width_m - r);
      bool ok = true;
      for (const Disc& d : placed)
        if (std::hypot(d.x - x, d.y - y) < d.r + r + p.min_item_spacing_m) ok = false;
      for (const Disc& d : clutter)
        if (std::hypot(d.x - x, d.y - y) < d.r + r + 0.05) ok = false;
      if (!ok) continue;
      const double yaw = uniform(rng, -CV_PI, CV_PI);
      DirtLabel label;
      label.centre = {x, y, 0};
      label.width_end =
          label.centre + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0) * shape.half_extent.x;
      label.height_end =
          label.centre + Eigen::Vector3d(-std::sin(yaw), std::cos(yaw), 0) * shape.half_extent.y;
      const auto corners = label.corners();
      if (!fully_visible({corners[0], corners[1], corners[2], corners[3], label.centre})) continue;
      label.text = shape.name;
      label.group = to_string(p.dirt);
      s.labels.push_back(label);
      placed.push_back({x, y, r});
      where.emplace_back(cv::Point2d(x, y), yaw);
      shapes.push_back(std::move(shape));
      break;
    }
  }
}

// Illumination baked into the floor: ceiling lights (cos / r^2), window gradient, clutter
// shadows per light (projected hulls, blurred), ambient occlusion near walls and clutter.
cv::Mat irradiance(const SceneData& s, cv::Size tex_size, std::mt19937_64& rng) {
  const double cell = std::max(s.res, 0.008);
  const double scale = s.res / cell;
  const cv::Size size(std::max(2, static_cast<int>(std::ceil(tex_size.width * scale))),
                      std::max(2, static_cast<int>(std::ceil(tex_size.height * scale))));
  auto to_cell = [&](double x, double y) {
    return cv::Point2f(static_cast<float>((x - s.origin.x) / cell - 0.5),
                       static_cast<float>((y - s.origin.y) / cell - 0.5));
  };
  const double window = uniform(rng, -0.15, 0.15);
  cv::Mat e(size, CV_32F, cv::Scalar(0.25));  // ambient
  cv::Mat shadow(size, CV_32F);
  for (const auto& light : s.lights) {
    shadow.setTo(0);
    auto hull_of = [&](const std::vector<Eigen::Vector3d>& verts) {
      std::vector<cv::Point2f> proj;
      for (const auto& v : verts) {
        const double k = light.pos.z() / std::max(1e-3, light.pos.z() - v.z());
        const Eigen::Vector3d q = light.pos + (v - light.pos) * std::min(k, 50.0);
        proj.push_back(to_cell(q.x(), q.y()));
      }
      std::vector<cv::Point2f> hull;
      cv::convexHull(proj, hull);
      std::vector<cv::Point> ih;
      for (const auto& h : hull) ih.emplace_back(cvRound(h.x * 16), cvRound(h.y * 16));
      cv::fillConvexPoly(shadow, ih, 1.0, cv::LINE_AA, 4);
    };
    for (const Box& b : s.boxes) {
      std::vector<Eigen::Vector3d> v;
      for (int k = 0; k < 8; ++k) {
        const double lx = (k & 1 ? 1 : -1) * b.half.x(), ly = (k & 2 ? 1 : -1) * b.half.y(),
                     lz = (k & 4 ? 1 : -1) * b.half.z();
        v.emplace_back(b.centre.x() + b.c * lx - b.s * ly, b.centre.y() + b.s * lx + b.c * ly,
                       b.centre.z() + lz);
      }
      hull_of(v);
    }
    for (const Cylinder& c : s.legs) {
      std::vector<Eigen::Vector3d> v;
      for (int k = 0; k < 8; ++k) {
        const double a = k * CV_PI / 4;
        v.emplace_back(c.x + c.r * std::cos(a), c.y + c.r * std::sin(a), 0.0);
        v.emplace_back(c.x + c.r * std::cos(a), c.y + c.r * std::sin(a), c.h);
      }
      hull_of(v);
    }
    cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), std::max(1.0, 0.025 / cell));
    for (int r = 0; r < size.height; ++r) {
      float* ep = e.ptr<float>(r);
      const float* sp = shadow.ptr<float>(r);
      const double y = s.origin.y + (r + 0.5) * cell;
      for (int c = 0; c < size.width; ++c) {
        const double x = s.origin.x + (c + 0.5) * cell;
        const Eigen::Vector3d d = light.pos - Eigen::Vector3d(x, y, 0);
        const double rr = d.norm();
        const double irr = light.intensity * light.pos.z() / (rr * rr * rr);
        ep[c] += static_cast<float>(irr * (1.0 - s.p.shadow_strength * std::min(1.0f, sp[c])));
      }
    }
  }
  // ambient occlusion: walls and clutter footprints
  cv::Mat ao(size, CV_32F, cv::Scalar(0));
  for (const Box& b : s.boxes) {
    if (b.centre.z() - b.half.z() > 0.05) continue;  // seat / backrest float above the floor
    std::vector<cv::Point> pts;
    for (int k = 0; k < 4; ++k) {
      const double lx = (k == 1 || k == 2 ? 1 : -1) * b.half.x(),
                   ly = (k >= 2 ? 1 : -1) * b.half.y();
      const cv::Point2f q =
          to_cell(b.centre.x() + b.c * lx - b.s * ly, b.centre.y() + b.s * lx + b.c * ly);
      pts.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
    }
    cv::fillConvexPoly(ao, pts, 1.0, cv::LINE_AA, 4);
  }
  for (const Cylinder& c : s.legs) {
    const cv::Point2f q = to_cell(c.x, c.y);
    cv::circle(ao, cv::Point(cvRound(q.x * 16), cvRound(q.y * 16)), cvRound(c.r / cell * 16), 1.0,
               cv::FILLED, cv::LINE_AA, 4);
  }
  cv::GaussianBlur(ao, ao, cv::Size(0, 0), std::max(1.0, 0.04 / cell));
  double mean_e = 0;
  int count = 0;
  for (int r = 0; r < size.height; ++r) {
    float* ep = e.ptr<float>(r);
    const float* ap = ao.ptr<float>(r);
    const double y = s.origin.y + (r + 0.5) * cell;
    for (int c = 0; c < size.width; ++c) {
      const double x = s.origin.x + (c + 0.5) * cell;
      const double wall =
          s.p.walls ? std::min({x - s.xmin, s.xmax - x, y - s.ymin, s.ymax - y}) : 1e3;
      double f = (1.0 + window * y / std::max(1.0, s.ymax)) * (1.0 - 0.45 * std::min(1.0f, ap[c]));
      f *= 1.0 - 0.3 * std::exp(-std::max(0.0, wall) / 0.12);
      ep[c] = static_cast<float>(ep[c] * f);
      if (x > s.p.dirty_area_near_m && x < s.p.dirty_area_far_m &&
          std::abs(y) < s.p.dirty_area_half_width_m) {
        mean_e += ep[c];
        ++count;
      }
    }
  }
  e *= 1.0 / std::max(1e-6, count ? mean_e / count : 1.0);
  cv::Mat full;
  cv::resize(e, full, tex_size, 0, 0, cv::INTER_LINEAR);
  return full;
}

inline float reflect_coord(float x, int n) {
  if (x >= 0.0f && x <= n - 1) return x;
  const float period = 2.0f * n;
  float m = std::fmod(x, period);
  if (m < 0) m += period;
  if (m > n - 0.5f) m = period - 1.0f - m;
  return std::clamp(m, 0.0f, static_cast<float>(n - 1));
}

// Bilinear BGR sample of a BGRA texture (A = dirt id) at texel coordinates (x, y); returns
// the id of the nearest texel. Colour and id share a 32-bit texel: one cache line.
inline __attribute__((always_inline)) unsigned char sample(const cv::Mat& t, float x, float y,
                                                           float out[3]) {
  x = reflect_coord(x, t.cols);
  y = reflect_coord(y, t.rows);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, t.cols - 1), y1 = std::min(y0 + 1, t.rows - 1);
  const float fx = x - x0, fy = y - y0;
  const cv::Vec4b* r0 = t.ptr<cv::Vec4b>(y0);
  const cv::Vec4b* r1 = t.ptr<cv::Vec4b>(y1);
  const cv::Vec4b a = r0[x0], b = r0[x1], c = r1[x0], d = r1[x1];
  const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  for (int k = 0; k < 3; ++k) out[k] = w00 * a[k] + w01 * b[k] + w10 * c[k] + w11 * d[k];
  return fy < 0.5f ? (fx < 0.5f ? a[3] : b[3]) : (fx < 0.5f ? c[3] : d[3]);
}

}  // namespace

SyntheticScene::SyntheticScene(const SynthParams& params) : data_(std::make_unique<SceneData>()) {
  if (const std::string err = params.validate(); !err.empty()) throw std::invalid_argument(err);
  SceneData& s = *data_;
  s.p = params;
  const SynthParams& p = s.p;
  s.intr = CameraIntrinsics{p.width, p.height, p.fx, p.fy, p.cx, p.cy};
  s.material = synth_detail::floor_material(p.floor);
  s.scene_seed = synth_detail::splitmix(
      p.seed * 0x2545F4914F6CDD1Dull +
      static_cast<std::uint64_t>(static_cast<int>(p.floor) * 16 + static_cast<int>(p.dirt)));
  std::mt19937_64 rng(s.scene_seed);
  s.xmin = -p.room_back_m;
  s.xmax = p.room_front_m;
  s.ymin = -p.room_half_width_m;
  s.ymax = p.room_half_width_m;
  s.duration = std::max(1, p.frame_count - 1) * s.period();
  s.drive = std::min(p.speed_mps * 0.45 * s.duration, p.max_drive_distance_m);
  // lights: a 1.8 m grid on the ceiling over the room
  for (double x = s.xmin + 0.9; x < s.xmax; x += 1.8)
    for (double y : {-1.2, 1.2})
      s.lights.push_back({{x + uniform(rng, -0.2, 0.2), y + uniform(rng, -0.2, 0.2), kCeiling},
                          uniform(rng, 2.2, 3.0)});

  std::vector<Disc> clutter;
  place_clutter(s, rng, clutter);

  // floor texture
  s.res = p.texture_resolution_m;
  s.origin = {s.xmin, s.ymin};
  const int align = 1 << (kMipLevels - 1);
  auto aligned = [&](double metres) {
    const int n = static_cast<int>(std::ceil(metres / s.res - 1e-9));
    return (n + align - 1) / align * align;
  };
  const cv::Size tex_size(aligned(s.xmax - s.xmin), aligned(s.ymax - s.ymin));
  cv::Mat albedo =
      p.floor_image_path.empty()
          ? synth_detail::make_floor_albedo(p.floor, tex_size, s.res, rng)
          : synth_detail::load_image_albedo(
                p.floor_image_path, p.floor_image_tile_m, tex_size, s.res,
                p.floor_image_flips ? std::optional<std::uint64_t>(p.seed) : std::nullopt);
  s.ids = cv::Mat::zeros(tex_size, CV_8U);
  {
    const cv::Scalar m = cv::mean(albedo);
    const double lum = 0.114 * m[0] + 0.587 * m[1] + 0.299 * m[2];
    s.auto_gain = std::clamp(0.5 / std::max(lum, 1e-3), 1.0, 1.7);  // the camera's auto exposure
  }
  std::vector<synth_detail::ItemShape> shapes;
  std::vector<std::pair<cv::Point2d, double>> where;
  place_dirt(s, rng, clutter, shapes, where);
  for (size_t i = 0; i < shapes.size(); ++i)
    synth_detail::paint_item(shapes[i], where[i].first, where[i].second, s.origin, s.res,
                             static_cast<unsigned char>(i + 1), albedo, s.ids, rng);
  const cv::Mat e = irradiance(s, tex_size, rng);
  cv::Mat lit(tex_size, CV_8UC3);
  for (int r = 0; r < tex_size.height; ++r) {
    const auto* a = albedo.ptr<cv::Vec3f>(r);
    const float* ep = e.ptr<float>(r);
    auto* o = lit.ptr<cv::Vec3b>(r);
    for (int c = 0; c < tex_size.width; ++c) {
      const float k = 255.0f * ep[c];
      o[c] = cv::Vec3b(cv::saturate_cast<unsigned char>(a[c][0] * k),
                       cv::saturate_cast<unsigned char>(a[c][1] * k),
                       cv::saturate_cast<unsigned char>(a[c][2] * k));
    }
  }
  albedo.release();
  // Stored transposed (row = world x, col = world y): the camera's image rows run across the
  // robot's heading, so consecutive pixels of a row then read neighbouring texels in memory
  // instead of one texture row (and one page) each.
  // The dirt id rides in the alpha channel; coarser levels keep the largest id of their 2x2
  // block, so a pixel whose footprint covers dirt reports it.
  cv::Mat bgr, ids = s.ids;
  cv::transpose(lit, bgr);
  cv::transpose(s.ids, ids);
  lit.release();
  for (int l = 0; l < kMipLevels; ++l) {
    if (l > 0) {
      cv::Mat nb, ni(ids.rows / 2, ids.cols / 2, CV_8U);
      cv::resize(bgr, nb, cv::Size(bgr.cols / 2, bgr.rows / 2), 0, 0, cv::INTER_AREA);
      for (int r = 0; r < ni.rows; ++r) {
        const unsigned char* a = ids.ptr<unsigned char>(2 * r);
        const unsigned char* b = ids.ptr<unsigned char>(2 * r + 1);
        unsigned char* o = ni.ptr<unsigned char>(r);
        for (int c = 0; c < ni.cols; ++c)
          o[c] = std::max({a[2 * c], a[2 * c + 1], b[2 * c], b[2 * c + 1]});
      }
      bgr = nb;
      ids = ni;
    }
    cv::Mat bgra;
    const cv::Mat planes[2] = {bgr, ids};
    const int from_to[] = {0, 0, 1, 1, 2, 2, 3, 3};
    bgra.create(bgr.size(), CV_8UC4);
    cv::mixChannels(planes, 2, &bgra, 1, from_to, 4);
    s.tex.push_back(bgra);
  }
  cv::cvtColor(s.tex[0], s.floor_bgr, cv::COLOR_BGRA2BGR);
  s.ids.release();
  {
    cv::RNG wr(rng());
    cv::Mat coarse(16, 16, CV_32F);
    wr.fill(coarse, cv::RNG::NORMAL, 0.0, 1.0);
    cv::resize(coarse, s.wall_noise, cv::Size(256, 256), 0, 0, cv::INTER_CUBIC);
  }

  // grid: 5 cm cells over the room
  s.grid.origin = Eigen::Vector2d(s.xmin, s.ymin);
  s.grid.cell = 0.05;
  s.grid.cols = static_cast<int>(std::ceil((s.xmax - s.xmin) / s.grid.cell - 1e-9));
  s.grid.rows = static_cast<int>(std::ceil((s.ymax - s.ymin) / s.grid.cell - 1e-9));

  // per-pixel mip level and vignetting (the robot stays level: both depend on the pixel only)
  s.lod.create(p.height, p.width, CV_32F);
  s.floor_ray.create(p.height, p.width, CV_32FC3);
  s.vignette.create(p.height, p.width, CV_32F);
  const double th = p.camera_tilt_deg * CV_PI / 180.0, h = p.camera_height_m;
  auto floor_hit = [&](double u, double v, Eigen::Vector2d& q) {
    const double xn = (u - p.cx) / p.fx, yn = (v - p.cy) / p.fy;
    // robot frame: forward f, left l, up; camera x = -l, y = -(sin f + cos up), z = cos f - sin up
    const double df = -std::sin(th) * yn + std::cos(th), dl = -xn,
                 du = -std::cos(th) * yn - std::sin(th);
    if (du >= -1e-9) return false;
    const double t = h / -du;
    q = {t * df, t * dl};
    return true;
  };
  const double corner2 = std::pow(std::max(p.cx, p.width - 1 - p.cx) / p.fx, 2) +
                         std::pow(std::max(p.cy, p.height - 1 - p.cy) / p.fy, 2);
  for (int v = 0; v < p.height; ++v) {
    float* lp = s.lod.ptr<float>(v);
    cv::Vec3f* fp = s.floor_ray.ptr<cv::Vec3f>(v);
    float* vp = s.vignette.ptr<float>(v);
    for (int u = 0; u < p.width; ++u) {
      Eigen::Vector2d a, b, c;
      float level = kMipLevels - 1;
      if (floor_hit(u, v, a) && floor_hit(u + 1, v, b) && floor_hit(u, v + 1, c)) {
        const double fp = std::max((b - a).norm(), (c - a).norm()) * 0.7;
        level = static_cast<float>(
            std::clamp(std::log2(std::max(fp / s.res, 1e-6)), 0.0, kMipLevels - 1.001));
      }
      lp[u] = level;
      Eigen::Vector2d q;
      // the optical depth of a floor hit: the ray (xn, yn, 1) scaled by t = h / -du
      fp[u] =
          floor_hit(u, v, q)
              ? cv::Vec3f(static_cast<float>(q.x()), static_cast<float>(q.y()),
                          static_cast<float>(h / (std::cos(th) * (v - p.cy) / p.fy + std::sin(th))))
              : cv::Vec3f(0, 0, 0);
      const double r2 = (std::pow((u - p.cx) / p.fx, 2) + std::pow((v - p.cy) / p.fy, 2)) / corner2;
      vp[u] = static_cast<float>(p.exposure * s.auto_gain * (1.0 - p.vignetting * r2));
    }
  }
}

SyntheticScene::~SyntheticScene() = default;
SyntheticScene::SyntheticScene(SyntheticScene&&) noexcept = default;
SyntheticScene& SyntheticScene::operator=(SyntheticScene&&) noexcept = default;

const SynthParams& SyntheticScene::params() const { return data_->p; }
int SyntheticScene::frame_count() const { return data_->p.frame_count; }
CameraIntrinsics SyntheticScene::intrinsics() const { return data_->intr; }
const DirtLabels& SyntheticScene::labels() const { return data_->labels; }
GridSpec SyntheticScene::grid() const { return data_->grid; }
std::string SyntheticScene::floor_name() const { return to_string(data_->p.floor); }
std::string SyntheticScene::dirt_group() const { return to_string(data_->p.dirt); }
std::string SyntheticScene::scene_name() const { return data_->p.scene_name(); }
const cv::Mat& SyntheticScene::floor_texture() const { return data_->floor_bgr; }
cv::Point2d SyntheticScene::floor_texture_origin() const { return data_->origin; }
double SyntheticScene::floor_texture_resolution() const { return data_->res; }

static void check_index(int index, int count) {
  if (index < 0 || index >= count)
    throw std::out_of_range("synth: frame index " + std::to_string(index) + " is outside 0 .. " +
                            std::to_string(count - 1));
}

Pose SyntheticScene::pose(int index) const {
  check_index(index, frame_count());
  return data_->pose(index);
}
double SyntheticScene::timestamp(int index) const {
  check_index(index, frame_count());
  return data_->frame_random(index).timestamp;
}

void SyntheticScene::render(int index, SyntheticFrame& out) const {
  SynthWorkspace ws;
  render(index, out, ws);
}

void SyntheticScene::render(int index, SyntheticFrame& out, SynthWorkspace& ws) const {
  check_index(index, frame_count());
  const SceneData& s = *data_;
  const SynthParams& p = s.p;
  const int W = p.width, H = p.height;
  const auto fr = s.frame_random(index);
  out.index = index;
  out.timestamp = fr.timestamp;
  out.world_from_camera = s.pose_at_time(fr.timestamp);
  out.cloud.points.create(H, W, CV_32FC3);
  out.cloud.colour.create(H, W, CV_8UC3);
  out.depth.create(H, W, CV_16U);
  out.surface.create(H, W, CV_8U);
  out.dirt_id.create(H, W, CV_8U);
  out.true_depth.create(H, W, CV_32F);
  ws.colour_linear.create(H, W, CV_8UC3);
  ws.depth_drop.create(H, W, CV_8U);  // per-pixel "drop this depth reading" flags from shading
  const int sw = W / 4 + 2, sh = H / 4 + 2;
  ws.specular.create(sh, sw, CV_32F);

  const Eigen::Matrix3d R = out.world_from_camera.linear();
  const Eigen::Vector3d o = out.world_from_camera.translation();
  const Eigen::Vector3d du = R.col(0) / p.fx;
  auto row_base = [&](int v) -> Eigen::Vector3d {
    return R * Eigen::Vector3d(-p.cx / p.fx, (v - p.cy) / p.fy, 1.0);
  };

  // ---- pass 1: ray cast the room (floor + walls) ----
  ws.object.create(H, W, CV_16U);
  // The robot stays level, so a floor hit is the camera's ground point plus a per-pixel offset
  // (precomputed) turned by the heading; inside the (convex) room nothing else can be nearer
  // than the floor except clutter, which pass 1b tests.
  ws.floor_xy.create(H, W, CV_32FC2);
  const double head = std::hypot(R(0, 2), R(1, 2));
  const float ch = static_cast<float>(R(0, 2) / head), sh_ = static_cast<float>(R(1, 2) / head);
  const float ox = static_cast<float>(o.x()), oy = static_cast<float>(o.y());
  const float rx0 = static_cast<float>(s.xmin), rx1 = static_cast<float>(s.xmax),
              ry0 = static_cast<float>(s.ymin), ry1 = static_cast<float>(s.ymax);
  for (int v = 0; v < H; ++v) {
    float* zp = out.true_depth.ptr<float>(v);
    unsigned char* kp = out.surface.ptr<unsigned char>(v);
    const cv::Vec3f* fr = s.floor_ray.ptr<cv::Vec3f>(v);
    cv::Vec2f* xy = ws.floor_xy.ptr<cv::Vec2f>(v);
    Eigen::Vector3d d = row_base(v);
    for (int u = 0; u < W; ++u, d += du) {
      if (fr[u][2] > 0) {
        const float wx = ox + ch * fr[u][0] - sh_ * fr[u][1],
                    wy = oy + sh_ * fr[u][0] + ch * fr[u][1];
        xy[u] = cv::Vec2f(wx, wy);
        if (!p.walls || (wx > rx0 && wx < rx1 && wy > ry0 && wy < ry1)) {
          zp[u] = fr[u][2];
          kp[u] = kSurfaceFloor;
          continue;
        }
      }
      double t = kInf;
      unsigned char kind = kSurfaceNone;
      if (d.z() < 0) {
        t = -o.z() / d.z();
        kind = kSurfaceFloor;
      }
      if (p.walls) {
        const double tx =
            d.x() > 0 ? (s.xmax - o.x()) / d.x() : (d.x() < 0 ? (s.xmin - o.x()) / d.x() : kInf);
        const double ty =
            d.y() > 0 ? (s.ymax - o.y()) / d.y() : (d.y() < 0 ? (s.ymin - o.y()) / d.y() : kInf);
        const double tz = d.z() > 0 ? (synth_detail::kCeiling - o.z()) / d.z() : kInf;
        const double tw = std::min({tx, ty, tz});
        if (tw < t) {
          t = tw;
          kind = kSurfaceWall;
        }
      }
      zp[u] = std::isfinite(t) && t > 0 ? static_cast<float>(t) : 0.0f;
      kp[u] = zp[u] > 0 ? kind : static_cast<unsigned char>(kSurfaceNone);
    }
  }
  // ---- pass 1b: clutter, inside each object's screen bounding box ----
  const Pose cw = out.world_from_camera.inverse();
  auto screen_box = [&](const std::vector<Eigen::Vector3d>& verts, cv::Rect& box) {
    double u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
    int behind = 0;
    for (const auto& q : verts) {
      const Eigen::Vector3d c = cw * q;
      if (c.z() < 0.02) {
        ++behind;
        continue;
      }
      const double u = p.fx * c.x() / c.z() + p.cx, vv = p.fy * c.y() / c.z() + p.cy;
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, vv);
      v1 = std::max(v1, vv);
    }
    if (behind == static_cast<int>(verts.size())) return false;
    if (behind > 0) {
      box = cv::Rect(0, 0, W, H);
      return true;
    }
    box = cv::Rect(cv::Point(static_cast<int>(std::max(-1.0, std::floor(u0) - 1)),
                             static_cast<int>(std::max(-1.0, std::floor(v0) - 1))),
                   cv::Point(static_cast<int>(std::min(W + 1.0, std::ceil(u1) + 2)),
                             static_cast<int>(std::min(H + 1.0, std::ceil(v1) + 2)))) &
          cv::Rect(0, 0, W, H);
    return !box.empty();
  };
  for (size_t i = 0; i < s.boxes.size(); ++i) {
    const Box& b = s.boxes[i];
    std::vector<Eigen::Vector3d> verts;
    for (int k = 0; k < 8; ++k) {
      const double lx = (k & 1 ? 1 : -1) * b.half.x(), ly = (k & 2 ? 1 : -1) * b.half.y(),
                   lz = (k & 4 ? 1 : -1) * b.half.z();
      verts.emplace_back(b.centre.x() + b.c * lx - b.s * ly, b.centre.y() + b.s * lx + b.c * ly,
                         b.centre.z() + lz);
    }
    cv::Rect box;
    if (!screen_box(verts, box)) continue;
    const Eigen::Vector3d q = o - b.centre;
    const double ol[3] = {b.c * q.x() + b.s * q.y(), -b.s * q.x() + b.c * q.y(), q.z()};
    for (int v = box.y; v < box.y + box.height; ++v) {
      float* zp = out.true_depth.ptr<float>(v);
      unsigned char* kp = out.surface.ptr<unsigned char>(v);
      unsigned short* op = ws.object.ptr<unsigned short>(v);
      Eigen::Vector3d d = row_base(v) + du * box.x;
      for (int u = box.x; u < box.x + box.width; ++u, d += du) {
        const double dl[3] = {b.c * d.x() + b.s * d.y(), -b.s * d.x() + b.c * d.y(), d.z()};
        double t0 = 1e-6, t1 = kInf;
        int face = -1;
        bool hit = true;
        for (int a = 0; a < 3 && hit; ++a) {
          if (std::abs(dl[a]) < 1e-12) {
            hit = std::abs(ol[a]) <= b.half[a];
            continue;
          }
          const double inv = 1.0 / dl[a];
          double ta = (-b.half[a] - ol[a]) * inv, tb = (b.half[a] - ol[a]) * inv;
          int f = 2 * a + (dl[a] > 0 ? 0 : 1);  // entry face: -a side when moving +a
          if (ta > tb) std::swap(ta, tb);
          if (ta > t0) {
            t0 = ta;
            face = f;
          }
          t1 = std::min(t1, tb);
          if (t0 > t1) hit = false;
        }
        if (!hit || face < 0) continue;
        if (zp[u] > 0 && t0 >= zp[u]) continue;
        zp[u] = static_cast<float>(t0);
        kp[u] = static_cast<unsigned char>(b.kind);
        op[u] = static_cast<unsigned short>(i * 8 + face);
      }
    }
  }
  for (size_t i = 0; i < s.legs.size(); ++i) {
    const Cylinder& c = s.legs[i];
    std::vector<Eigen::Vector3d> verts;
    for (int k = 0; k < 8; ++k)
      verts.emplace_back(c.x + (k & 1 ? c.r : -c.r), c.y + (k & 2 ? c.r : -c.r), k & 4 ? c.h : 0.0);
    cv::Rect box;
    if (!screen_box(verts, box)) continue;
    const double ox = o.x() - c.x, oy = o.y() - c.y;
    for (int v = box.y; v < box.y + box.height; ++v) {
      float* zp = out.true_depth.ptr<float>(v);
      unsigned char* kp = out.surface.ptr<unsigned char>(v);
      unsigned short* op = ws.object.ptr<unsigned short>(v);
      Eigen::Vector3d d = row_base(v) + du * box.x;
      for (int u = box.x; u < box.x + box.width; ++u, d += du) {
        double t = kInf;
        int face = 0;
        const double a = d.x() * d.x() + d.y() * d.y(), bb = 2 * (ox * d.x() + oy * d.y()),
                     cc = ox * ox + oy * oy - c.r * c.r;
        const double disc = bb * bb - 4 * a * cc;
        if (a > 1e-12 && disc >= 0) {
          const double ts = (-bb - std::sqrt(disc)) / (2 * a);
          const double z = o.z() + ts * d.z();
          if (ts > 1e-6 && z >= 0 && z <= c.h) t = ts;
        }
        if (d.z() < 0) {
          const double tc = (c.h - o.z()) / d.z();
          const double x = ox + tc * d.x(), y = oy + tc * d.y();
          if (tc > 1e-6 && tc < t && x * x + y * y <= c.r * c.r) {
            t = tc;
            face = 1;
          }
        }
        if (!std::isfinite(t) || (zp[u] > 0 && t >= zp[u])) continue;
        zp[u] = static_cast<float>(t);
        kp[u] = kSurfaceLeg;
        op[u] = static_cast<unsigned short>(i * 8 + face);
      }
    }
  }

  // ---- specular highlights on the floor at quarter resolution ----
  const double gloss =
      s.material.gloss * p.specular_strength * (p.floor_image_path.empty() ? 1.0 : 0.5);
  const int shin_sq = static_cast<int>(std::lround(std::log2(s.material.shininess)));
  for (int j = 0; j < sh; ++j) {
    float* sp = ws.specular.ptr<float>(j);
    for (int i = 0; i < sw; ++i) {
      sp[i] = 0.0f;
      if (gloss <= 0) continue;
      const Eigen::Vector3d d =
          R * Eigen::Vector3d((4 * i - p.cx) / p.fx, (4 * j - p.cy) / p.fy, 1.0);
      if (d.z() >= 0) continue;
      const Eigen::Vector3d hit = o + d * (-o.z() / d.z());
      const Eigen::Vector3d view = (o - hit).normalized();
      double acc = 0;
      for (const auto& l : s.lights) {
        const Eigen::Vector3d half = ((l.pos - hit).normalized() + view).normalized();
        double c = std::max(0.0, half.z());
        for (int k = 0; k < shin_sq; ++k) c *= c;
        acc += l.intensity * 0.12 * c;
      }
      sp[i] = static_cast<float>(gloss * acc);
    }
  }

  // ---- pass 2: shading, colour noise ----
  synth_detail::PixelRng prng{fr.pixel_seed};
  const Eigen::Vector3d key = Eigen::Vector3d(0.35, 0.25, 1.0).normalized();
  const float gain = static_cast<float>(fr.gain);
  const float read2 = static_cast<float>(p.colour_noise * p.colour_noise),
              shot = static_cast<float>(p.shot_noise);
  const cv::Mat& base = s.tex[0];
  const double inv_res = 1.0 / s.res;
  // noise std dev by intensity: sqrt(read^2 + shot * I), tabulated once per frame
  std::array<float, 512> sigma_of;
  for (int i = 0; i < 512; ++i) sigma_of[i] = std::sqrt(read2 + shot * static_cast<float>(i));
  for (int v = 0; v < H; ++v) {
    const float* zp = out.true_depth.ptr<float>(v);
    const unsigned char* kp = out.surface.ptr<unsigned char>(v);
    const unsigned short* op = ws.object.ptr<unsigned short>(v);
    const float* lp = s.lod.ptr<float>(v);
    const float* vg = s.vignette.ptr<float>(v);
    unsigned char* col = ws.colour_linear.ptr<unsigned char>(v);
    unsigned char* idp = out.dirt_id.ptr<unsigned char>(v);
    unsigned char* drop = ws.depth_drop.ptr<unsigned char>(v);
    const float sy = v * 0.25f;
    const int sj = std::min(static_cast<int>(sy), sh - 2);
    const float fy = sy - sj;
    Eigen::Vector3d d = row_base(v);
    for (int u = 0; u < W; ++u, d += du) {
      float c[3] = {0, 0, 0};
      float spec = 0.0f;
      unsigned char id = 0;
      const unsigned char kind = kp[u];
      if (kind == kSurfaceFloor) {
        // trilinear only between levels; near a level, that level alone (half the lookups)
        float level = lp[u];
        int l0 = static_cast<int>(level);
        float fl = level - l0;
        if (fl < 0.2f)
          fl = 0.0f;
        else if (fl > 0.8f && l0 + 1 < kMipLevels) {
          ++l0;
          fl = 0.0f;
        }
        const cv::Vec2f wxy = ws.floor_xy.ptr<cv::Vec2f>(v)[u];
        const float tx = (wxy[0] - static_cast<float>(s.origin.x)) * static_cast<float>(inv_res),
                    ty = (wxy[1] - static_cast<float>(s.origin.y)) * static_cast<float>(inv_res);
        const float k0 = 1.0f / static_cast<float>(1 << l0);
        id = sample(s.tex[l0], ty * k0 - 0.5f, tx * k0 - 0.5f, c);  // transposed texture
        if (fl > 0.0f && l0 + 1 < static_cast<int>(s.tex.size())) {
          float c1[3];
          sample(s.tex[l0 + 1], ty * k0 * 0.5f - 0.5f, tx * k0 * 0.5f - 0.5f, c1);
          for (int k = 0; k < 3; ++k) c[k] += fl * (c1[k] - c[k]);
        }
        if (tx < 0 || ty < 0 || tx >= base.rows || ty >= base.cols)
          id = 0;  // mirrored outside the room
        const float sx = u * 0.25f;
        const int si = std::min(static_cast<int>(sx), sw - 2);
        const float fx = sx - si;
        const float* s0 = ws.specular.ptr<float>(sj);
        const float* s1 = ws.specular.ptr<float>(sj + 1);
        spec = (1 - fy) * ((1 - fx) * s0[si] + fx * s0[si + 1]) +
               fy * ((1 - fx) * s1[si] + fx * s1[si + 1]);
        const float dark = 0.114f * c[0] + 0.587f * c[1] + 0.299f * c[2];
        for (int k = 0; k < 3; ++k) c[k] += 255.0f * spec;
        drop[u] = (dark < 22.0f ? 1 : 0) | (spec > 0.45f ? 2 : 0);
      } else if (kind == kSurfaceWall) {
        const Eigen::Vector3d hit = o + d * static_cast<double>(zp[u]);
        const double along = std::abs(hit.x() - s.xmax) < 1e-3 || std::abs(hit.x() - s.xmin) < 1e-3
                                 ? hit.y()
                                 : hit.x();
        const int nx = static_cast<int>(std::floor(along * 64.0)) & 255,
                  ny = static_cast<int>(std::floor(hit.z() * 64.0)) & 255;
        const float n = 1.0f + 0.03f * s.wall_noise.ptr<float>(ny)[nx];
        const double wall_shade = (std::abs(hit.y() - s.ymin) < 1e-3   ? 0.8
                                   : std::abs(hit.y() - s.ymax) < 1e-3 ? 0.9
                                                                       : 1.0) *
                                  (0.62 + 0.25 * hit.z() / synth_detail::kCeiling);
        const bool skirting = hit.z() < 0.07;
        const float a[3] = {skirting ? 0.24f : 0.76f, skirting ? 0.24f : 0.80f,
                            skirting ? 0.26f : 0.82f};
        for (int k = 0; k < 3; ++k) c[k] = 255.0f * a[k] * n * static_cast<float>(wall_shade);
        drop[u] = 0;
      } else if (kind == kSurfaceBox) {
        const Eigen::Vector3d hit = o + d * static_cast<double>(zp[u]);
        const Box& b = s.boxes[op[u] / 8];
        const int face = op[u] % 8;  // 0/1: -x/+x, 2/3: -y/+y, 4/5: bottom/top
        const int axis = face / 2;
        const double sign = face % 2 == 0 ? -1.0 : 1.0;
        const Eigen::Vector3d nl = axis == 0   ? Eigen::Vector3d(b.c, b.s, 0)
                                   : axis == 1 ? Eigen::Vector3d(-b.s, b.c, 0)
                                               : Eigen::Vector3d(0, 0, 1);
        const Eigen::Vector3d n = nl * sign;
        const float shade = static_cast<float>(0.45 + 0.6 * std::max(0.0, n.dot(key)));
        cv::Vec3f a = b.albedo;
        if (b.taped && face == 5) {
          const Eigen::Vector3d q = hit - b.centre;
          if (std::abs(-b.s * q.x() + b.c * q.y()) < 0.025) a = cv::Vec3f(0.45f, 0.62f, 0.72f);
        }
        for (int k = 0; k < 3; ++k) c[k] = 255.0f * a[k] * shade;
        drop[u] = 0;
      } else if (kind == kSurfaceLeg) {
        const Eigen::Vector3d hit = o + d * static_cast<double>(zp[u]);
        const Cylinder& cy = s.legs[op[u] / 8];
        const bool cap = op[u] % 8 == 1;
        Eigen::Vector3d n = cap ? Eigen::Vector3d(0, 0, 1)
                                : Eigen::Vector3d(hit.x() - cy.x, hit.y() - cy.y, 0).normalized();
        const double diffuse = std::max(0.0, n.dot(key));
        const Eigen::Vector3d view = -d.normalized();
        const double shine = std::pow(std::max(0.0, (key + view).normalized().dot(n)), 24.0);
        for (int k = 0; k < 3; ++k)
          c[k] = static_cast<float>(255.0 * (cy.albedo[k] * (0.4 + 0.6 * diffuse) + 0.5 * shine));
        drop[u] = 0;
      } else {
        drop[u] = 0;
      }
      idp[u] = id;
      const float k = gain * vg[u];  // exposure x auto exposure x vignetting x per-frame jitter
      // sensor noise: a luminance part and a blue-red chroma part (demosaicing correlates the
      // channels), std dev from read and shot noise
      const std::uint64_t r1 = prng.next();
      const float y = 0.114f * c[0] + 0.587f * c[1] + 0.299f * c[2];
      const float sigma = sigma_of[std::clamp(static_cast<int>(y * k), 0, 511)];
      const float nl = sigma * gauss4(static_cast<std::uint32_t>(r1)),
                  nc = 0.6f * sigma * gauss4(static_cast<std::uint32_t>(r1 >> 32));
      col[3 * u + 0] = cv::saturate_cast<unsigned char>(c[0] * k + nl + nc);
      col[3 * u + 1] = cv::saturate_cast<unsigned char>(c[1] * k + nl);
      col[3 * u + 2] = cv::saturate_cast<unsigned char>(c[2] * k + nl - nc);
      // depth dropouts decided from shading: dark texels, bright specular spots
      if (drop[u]) {
        const float uni = static_cast<float>(prng.next() >> 40) * 0x1.0p-24f;
        drop[u] =
            ((drop[u] & 1) && uni < p.dark_dropout) || ((drop[u] & 2) && uni < p.specular_dropout)
                ? 1
                : 0;
      }
    }
  }
  if (p.blur_sigma > 0) {
    const int ks = p.blur_sigma <= 0.8 ? 3 : 2 * static_cast<int>(std::ceil(3 * p.blur_sigma)) + 1;
    cv::GaussianBlur(ws.colour_linear, out.cloud.colour, cv::Size(ks, ks), p.blur_sigma,
                     p.blur_sigma, cv::BORDER_REFLECT);
  } else {
    ws.colour_linear.copyTo(out.cloud.colour);
  }

  // ---- pass 3: depth sensor ----
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double fb = p.fx * p.projector_baseline_m;
  const float thr = static_cast<float>(p.edge_threshold);
  const std::uint32_t edge_p = static_cast<std::uint32_t>(p.edge_dropout * 65536.0);
  const std::uint32_t rand_p = static_cast<std::uint32_t>(p.random_dropout * 65536.0);
  std::vector<unsigned char> shadow(W);
  std::vector<float> xn(W);
  for (int u = 0; u < W; ++u) xn[u] = static_cast<float>((u - p.cx) / p.fx);
  const float noise_coeff = static_cast<float>(p.depth_noise_coeff),
              quant = static_cast<float>(p.depth_quantisation);
  const float inv_quant = quant > 0 ? 1.0f / quant : 0.0f,
              inv_scale = static_cast<float>(1.0 / kTumDepthScale);
  for (int v = 0; v < H; ++v) {
    const float* zp = out.true_depth.ptr<float>(v);
    const float* zu = out.true_depth.ptr<float>(std::max(0, v - 1));
    const float* zd = out.true_depth.ptr<float>(std::min(H - 1, v + 1));
    const unsigned char* drop = ws.depth_drop.ptr<unsigned char>(v);
    unsigned short* dp = out.depth.ptr<unsigned short>(v);
    cv::Vec3f* pp = out.cloud.points.ptr<cv::Vec3f>(v);
    // projector shadow: pixel u is unlit if a nearer surface to its right covers its projector
    // column
    std::fill(shadow.begin(), shadow.end(), 0);
    if (fb > 0) {
      double min_col = kInf;
      for (int u = W - 1; u >= 0; --u) {
        if (zp[u] <= 0) continue;
        const double col = u - fb / zp[u];
        if (col > min_col + 0.5) shadow[u] = 1;
        min_col = std::min(min_col, col);
      }
    }
    const float yv = static_cast<float>((v - p.cy) / p.fy);
    for (int u = 0; u < W; ++u) {
      const std::uint64_t r = prng.next();
      const float z = zp[u];
      bool valid = z > 0 && z >= p.min_range_m && z <= p.max_range_m && !shadow[u] && !drop[u];
      if (valid) {
        const float zl = zp[std::max(0, u - 1)], zr = zp[std::min(W - 1, u + 1)];
        const float lim = thr * z;
        const bool edge = std::abs(zl - z) > lim || std::abs(zr - z) > lim ||
                          std::abs(zu[u] - z) > lim || std::abs(zd[u] - z) > lim;
        if (edge && ((r >> 32) & 0xFFFF) < edge_p) valid = false;
        if (((r >> 48) & 0xFFFF) < rand_p) valid = false;
      }
      if (!valid) {
        dp[u] = 0;
        pp[u] = cv::Vec3f(nan, nan, nan);
        continue;
      }
      // Kinect: noise and quantisation live in disparity, i.e. inverse depth
      float inv = 1.0f / z + noise_coeff * gauss4(static_cast<std::uint32_t>(r));
      if (quant > 0) inv = static_cast<float>(cvRound(inv * inv_quant)) * quant;
      const float zn = inv > 1e-4f ? 1.0f / inv : 13.0f;
      const unsigned short raw = static_cast<unsigned short>(
          std::clamp(cvRound(zn * static_cast<float>(kTumDepthScale)), 1, 65535));
      dp[u] = raw;
      const float zq = static_cast<float>(raw) * inv_scale;
      pp[u] = cv::Vec3f(xn[u] * zq, yv * zq, zq);
    }
  }
}

}  // namespace dirtflow::stages

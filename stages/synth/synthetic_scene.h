// Stage `synth`: the built-in synthetic RGB-D scene renderer.
//
// What it does: renders, on the fly and without disk, the RGB-D stream of a Kinect on a
// cleaning robot driving over a dirty office floor, with exact ground truth. One
// SyntheticScene = one "bag" of the IPA dirt database: a floor type, a dirt group with 6-10
// items at least 20 cm apart, 3-D clutter (boxes, chair legs, the room's walls), a robot
// trajectory (forward into the dirty area with weaving, turn in place left and right, back
// out) and a photometric and Kinect-like depth sensor model.
//
// Construction (once per scene, ~0.3-1 s for the default 2 mm texel) precomputes the floor
// texture with the dirt painted in, the illumination and clutter shadows baked in, and a mip
// pyramid. render() is then a per-pixel ray cast (floor/walls as a room box, boxes,
// cylinders), a bilinear texture lookup, view-dependent specular, vignetting, colour noise,
// blur, and the depth model: range limits, projector shadows, edge / dark / specular /
// random dropouts, noise in inverse depth (sigma_z = 1.5e-3 z^2) and disparity quantisation
// (delta_z = 2.85e-3 z^2) after Khoshelham & Elberink, Sensors 2012.
//
// Inputs:  SynthParams (synth_params.h), a frame index.
// Outputs: SyntheticFrame per index: organised cloud (CV_32FC3 + CV_8UC3 BGR), TUM depth
//          (CV_16U, z * 5000, 0 = none), T_WC, timestamp, and per-pixel ground truth
//          (surface kind, dirt item id). Per scene: DirtLabels (IPA rotated rectangles in
//          world, z = 0), a GridSpec covering the room's floor, floor/dirt names.
// Frames: world z up, floor z = 0, the robot starts at the origin facing +x; camera optical
//         (x right, y down, z forward).
// Determinism: scene content comes from std::mt19937_64(seed); frame k from
//          std::mt19937_64(mix(seed, k)), so frame k is byte-identical rendered alone, in
//          sequence, on any thread, in any run.
// Thread safety: a constructed SyntheticScene is immutable; render() is const and reentrant
//          (pass one SynthWorkspace per thread).
//
// Parameters: see SynthParams (every field has its unit and default).
//
// YAML example of the source node:
//   source:
//     plugin: synthetic_scene
//     params: {floor: carpet, dirt: paper2, seed: 7, frame_count: 150, frame_rate_hz: 15}
#pragma once

#include <dirtflow/rgbd.h>

#include "common/dirt_label.h"
#include "common/grid_spec.h"
#include "synth/synth_params.h"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace dirtflow::stages {

/// TUM RGB-D depth scale: depth value v means v / 5000 metres.
inline constexpr double kTumDepthScale = 5000.0;

/// What a pixel's ray hit (SyntheticFrame::surface).
enum SurfaceKind : unsigned char {
  kSurfaceNone = 0,   ///< nothing (outside the room with walls off)
  kSurfaceFloor = 1,  ///< the floor (possibly with dirt on it)
  kSurfaceWall = 2,   ///< a room wall
  kSurfaceBox = 3,    ///< a box, or a chair seat
  kSurfaceLeg = 4,    ///< a chair leg
};

struct SyntheticFrame {
  int index = -1;                             ///< frame index in the scene
  double timestamp = 0.0;                     ///< seconds
  Pose world_from_camera = Pose::Identity();  ///< T_WC
  OrganizedCloud cloud;  ///< depth back-projected (NaN = no reading), colour BGR
  cv::Mat depth;         ///< CV_16U, TUM: z * 5000, 0 = no reading
  cv::Mat surface;       ///< CV_8U SurfaceKind per pixel (true geometry, before dropouts)
  cv::Mat dirt_id;       ///< CV_8U: 0 = no dirt, k = labels()[k - 1] (floor texel under the pixel)
  cv::Mat true_depth;    ///< CV_32F noise-free optical depth z (m), 0 = no hit
};

/// Per-thread scratch buffers of render(); reuse one per thread to avoid re-allocation.
struct SynthWorkspace {
  cv::Mat colour_linear;  ///< CV_8UC3 colour before blur
  cv::Mat specular;       ///< CV_32F quarter-resolution specular intensity on the floor
  cv::Mat depth_drop;     ///< CV_8U 1 where shading drops the depth reading (dark / shiny spot)
  cv::Mat object;         ///< CV_16U clutter index * 8 + face of each pixel's hit
  cv::Mat floor_xy;       ///< CV_32FC2 world x, y of each pixel's floor hit (m)
};

namespace synth_detail {
struct SceneData;  // defined in synthetic_scene.cpp
}

class SyntheticScene {
 public:
  /// Builds the scene. Throws std::invalid_argument with a clear reason for bad params or
  /// an unreadable floor image.
  explicit SyntheticScene(const SynthParams& params);
  ~SyntheticScene();
  SyntheticScene(SyntheticScene&&) noexcept;
  SyntheticScene& operator=(SyntheticScene&&) noexcept;
  SyntheticScene(const SyntheticScene&) = delete;
  SyntheticScene& operator=(const SyntheticScene&) = delete;

  const SynthParams& params() const;
  int frame_count() const;
  CameraIntrinsics intrinsics() const;
  double depth_scale() const { return kTumDepthScale; }

  /// Renders frame `index` (0 <= index < frame_count(), else std::out_of_range) into `out`,
  /// reusing its buffers when their size and type already match. Thread-safe.
  void render(int index, SyntheticFrame& out, SynthWorkspace& workspace) const;
  /// Same, with a temporary workspace (allocates; prefer the overload above in loops).
  void render(int index, SyntheticFrame& out) const;

  /// Camera pose and timestamp of frame `index` without rendering (cheap).
  Pose pose(int index) const;
  double timestamp(int index) const;

  /// Ground truth: every item's world footprint (z = 0), IPA rotated rectangle.
  const DirtLabels& labels() const;
  /// 5 cm grid covering the room's floor (the textured area).
  GridSpec grid() const;
  std::string floor_name() const;  ///< "carpet", ...
  std::string dirt_group() const;  ///< "paper1", ..., "clean"
  std::string scene_name() const;  ///< "<floor>-<dirt>"

  /// The floor texture (CV_8UC3 BGR, albedo x baked illumination, dirt painted in), stored
  /// transposed for cache-friendly rendering: texel (row r, col c) covers world
  /// x = origin.x + (r + 0.5) * res, y = origin.y + (c + 0.5) * res.
  const cv::Mat& floor_texture() const;
  cv::Point2d floor_texture_origin() const;  ///< world x, y of texel (0, 0)'s corner (m)
  double floor_texture_resolution() const;   ///< m per texel

 private:
  std::unique_ptr<synth_detail::SceneData> data_;
};

}  // namespace dirtflow::stages

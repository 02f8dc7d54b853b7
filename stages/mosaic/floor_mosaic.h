// Floor mosaic: accumulates the bird's-eye colour images of a run into one world-aligned colour
// image of the floor, the background of the dirt map picture (map_picture.h).
//
// Mosaic pixel (u, v) has its centre at world (origin.x + (u + 0.5) / rho_m,
// origin.y + (v + 0.5) / rho_m): columns grow with world x, rows with world y (the GridSpec
// orientation; the picture flips it to north-up). Each add() warps the bird's-eye image into
// the mosaic with one affine map (world xy -> floor plane -> bird's-eye px is affine), only
// over the view's bounding box, and keeps pixels whose bilinearly warped valid mask is fully
// valid (interpolated edge values are not floor).
//
// Inputs per frame: bird's-eye colour image (CV_8UC3 BGR), its valid mask (CV_8UC1, nonzero =
// floor; empty = all valid), the frame's BirdseyeMapping (with T_WC).
// Output: image() CV_8UC3 (black where never seen), coverage() CV_8UC1 (255 = seen).
//
// Parameters (FloorMosaicParams):
//   pixels_per_metre 100     mosaic resolution (px/m; 100 = 1 cm per pixel)
//   blend            latest  latest: newest frame wins; average: mean of every frame's pixel
//   extent           empty   fixed world extent (GridSpec; its cell is ignored), or empty to grow
//   grow_margin_m    1.0     margin added when growing (m)
//   max_extent_m     40      refuse to grow beyond this per axis (m); 40 m = 4000 px at 1 cm
//
// Stateful: call add() serially. Growth re-allocates and copies (keeps content).
//
// YAML example:
//   - name: mosaic
//     plugin: floor_mosaic
//     params: {pixels_per_metre: 100, blend: latest}
#pragma once

#include "common/birdseye_mapping.h"
#include "common/grid_spec.h"

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>

namespace dirtflow::stages {

enum class MosaicBlend { latest, average };
std::optional<MosaicBlend> parse_mosaic_blend(std::string_view s);
std::string to_string(MosaicBlend b);

struct FloorMosaicParams {
  double pixels_per_metre = 100.0;          ///< mosaic resolution (px/m)
  MosaicBlend blend = MosaicBlend::latest;  ///< how frames combine
  GridSpec extent;                          ///< fixed extent (origin, cols*cell x rows*cell m)
  bool grow_to_fit = true;                  ///< grow to cover each frame's view
  double grow_margin_m = 1.0;               ///< margin added when growing (m)
  double max_extent_m = 40.0;               ///< largest extent per axis (m)

  std::string validate() const;
};

class FloorMosaic {
 public:
  /// Throws std::invalid_argument if params.validate() fails.
  explicit FloorMosaic(const FloorMosaicParams& params = {});

  /// Adds one frame; returns an empty string on success, else why the frame was ignored.
  std::string add(const cv::Mat& birdseye_bgr, const cv::Mat& valid_mask,
                  const BirdseyeMapping& mapping);

  /// Grows the mosaic (if grow_to_fit) to cover the world box; false if beyond max_extent_m.
  bool include(double min_x, double min_y, double max_x, double max_y);

  /// CV_8UC3 BGR mosaic (average blend: the mean; black where never seen).
  cv::Mat image() const;
  /// CV_8UC1, 255 where at least one frame contributed.
  const cv::Mat& coverage() const { return coverage_; }
  /// World x, y of the mosaic's corner (pixel (0, 0)'s outer corner), metres.
  const Eigen::Vector2d& origin() const { return origin_; }
  double pixels_per_metre() const { return params_.pixels_per_metre; }
  cv::Size size() const { return coverage_.size(); }
  bool empty() const { return coverage_.empty(); }

 private:
  void reallocate(const Eigen::Vector2d& origin, cv::Size size, int shift_u, int shift_v);

  FloorMosaicParams params_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  cv::Mat latest_;    ///< CV_8UC3 (latest blend)
  cv::Mat sum_;       ///< CV_32FC3 (average blend)
  cv::Mat count_;     ///< CV_32FC1 (average blend)
  cv::Mat coverage_;  ///< CV_8UC1
  // Scratch, reused across frames.
  cv::Mat warped_, warped_mask_, valid_u8_;
};

}  // namespace dirtflow::stages

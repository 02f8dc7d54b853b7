// Internal pieces of the synthetic scene renderer (not part of the stage API).
#pragma once

#include "synth/synth_params.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace dirtflow::stages::synth_detail {

/// Surface properties of a floor kind.
struct FloorMaterial {
  double gloss = 0.0;       ///< specular reflectance (0 = matte)
  double shininess = 64.0;  ///< Phong exponent (power of two)
};

FloorMaterial floor_material(FloorType floor);

/// Procedural albedo, CV_32FC3 BGR in [0, 1]; texel (c, r) covers world
/// origin + res * (c + 0.5, r + 0.5) (col = world x, row = world y).
cv::Mat make_floor_albedo(FloorType floor, cv::Size size, double res, std::mt19937_64& rng);

/// Albedo from an image file tiled with the image's width = tile_m metres; with `flip_seed`,
/// each repeat mirrored at random (x, y, both or not). Throws std::invalid_argument if the file
/// cannot be read.
cv::Mat load_image_albedo(const std::string& path, double tile_m, cv::Size size, double res,
                          std::optional<std::uint64_t> flip_seed = std::nullopt);

/// One drawing primitive of a dirt item, in the item's frame (metres).
struct Primitive {
  std::vector<cv::Point2d> points;
  bool filled = true;         ///< filled polygon, else an open polyline
  double thickness_m = 0.0;   ///< polyline width (m)
  cv::Vec3f colour{0, 0, 0};  ///< albedo, BGR in [0, 1]
  float opacity = 1.0f;       ///< coverage (-)
  float grain = 0.08f;        ///< multiplicative per-texel colour noise (std dev)
  bool raised = false;        ///< 3-D item: paints a soft contact shadow around it
};

struct ItemShape {
  std::string name;
  std::vector<Primitive> primitives;
  cv::Point2d half_extent;  ///< half size of the axis-aligned bounding box, item frame (m)
};

/// A random item of the group (the shape is centred on its bounding box, 3 mm .. 6 cm).
ItemShape make_item(DirtGroup group, std::mt19937_64& rng);

/// Paints the item at world (centre, yaw) into albedo (CV_32FC3) and ids (CV_8U, id where
/// the item covers a texel by more than 30 %).
void paint_item(const ItemShape& item, cv::Point2d centre, double yaw, cv::Point2d origin,
                double res, unsigned char id, cv::Mat& albedo, cv::Mat& ids, std::mt19937_64& rng);

/// Uniform double in [lo, hi).
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}
inline int uniform_int(std::mt19937_64& rng, int lo, int hi) {  // inclusive
  return lo + static_cast<int>(rng() % static_cast<std::uint64_t>(hi - lo + 1));
}

}  // namespace dirtflow::stages::synth_detail

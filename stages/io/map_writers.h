// Dirt map outputs (docs/formats.md section 6).
//
// write_map_server: ROS map_server format, loadable by map_server / RViz / nav stacks:
//   <base>.pgm (P5, 8-bit: 0 = dirty, 254 = clean, 205 = never observed) and <base>.yaml
//   (image, resolution, origin [x, y, yaw], negate 0, occupied_thresh, free_thresh,
//   mode trinary). map_server's first PGM row is the TOP of the map (highest world y),
//   so grid row rows-1 is written first; origin is the world x, y of the lower-left
//   corner (GridSpec::origin), yaw 0.
// write_map_text / read_map_text: the 2012 tool's .map text grid, one line per grid row
//   (row 0 = lowest world y first, as GridSpec rows), every value followed by a TAB.
// map_text_names: <scene>-gt.map, <scene>-dt<T_d>-pv.map, <scene>-dt<T_d>-no.map.
//
// Parameters (MapServerParams): occupied_thresh 0.65, free_thresh 0.196 (map_server's
// defaults; with trinary mode 0 -> occupied, 254 -> free, 205 -> unknown).
//
// YAML example (the sink plugin):
//   - name: map_out
//     plugin: map_writer
//     params: {out: results/carpet-food, occupied_thresh: 0.65, free_thresh: 0.196}
#pragma once

#include "common/grid_spec.h"

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>

namespace dirtflow::stages {

struct MapServerParams {
  double occupied_thresh = 0.65;  ///< map_server: p(occupied) above this = occupied (1)
  double free_thresh = 0.196;     ///< map_server: p(occupied) below this = free (1)
  std::string validate() const;   ///< empty when valid
};

inline constexpr uint8_t kMapDirty = 0;
inline constexpr uint8_t kMapClean = 254;
inline constexpr uint8_t kMapUnobserved = 205;

/// The PGM image (rows x cols, CV_8UC1, top row = highest world y) of a map.
/// dirty, observed: CV_8UC1 grid.rows x grid.cols, non-zero = true.
cv::Mat map_server_image(const GridSpec& grid, const cv::Mat& dirty, const cv::Mat& observed);

/// Writes <base>.pgm and <base>.yaml atomically. Throws std::invalid_argument on bad
/// arguments, OutputError on I/O failure.
void write_map_server(const std::filesystem::path& base, const GridSpec& grid, const cv::Mat& dirty,
                      const cv::Mat& observed, const MapServerParams& params = {});

/// Writes a single-channel grid (8U, 16U, 32S: integers; 32F, 64F: shortest round trip).
void write_map_text(const std::filesystem::path& path, const cv::Mat& grid);
/// Reads a .map text grid as CV_64FC1. Throws InputError on ragged or bad rows.
cv::Mat read_map_text(const std::filesystem::path& path);

struct MapTextNames {
  std::string ground_truth, detections, observations;
};
/// File names for a scene and dirt threshold T_d (written like the 2012 tool: "0.15").
MapTextNames map_text_names(const std::string& scene, double dirt_threshold);
/// The same with T_d already written out, or a placeholder for it ("<T_d>").
MapTextNames map_text_names(const std::string& scene, const std::string& dirt_threshold);

}  // namespace dirtflow::stages

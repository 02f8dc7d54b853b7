// The dirt map picture: a PNG-ready BGR image that shows at a glance what was found and what
// was missed. Layers, bottom to top:
//   floor mosaic (floor_mosaic.h), dark grey where no floor was ever seen;
//   cells never observed: blended towards grey;
//   dirty cells: filled translucent red and outlined in red;
//   ground-truth labels (common/dirt_label.h): green rotated rectangles;
//   a footer with a legend and a scale bar.
// With north_up (default) world +y points up in the picture (like RViz / map_server);
// otherwise picture rows follow the grid rows (row 0 at the top).
//
// Options (MapPictureOptions): pixels_per_metre (100 px/m), north_up (true), legend (true),
// unobserved_blend (0.6, share of grey in never-observed cells), dirty_alpha (0.45).
#pragma once

#include "common/dirt_label.h"
#include "common/grid_spec.h"
#include "dirt_map/dirt_map.h"
#include "mosaic/floor_mosaic.h"

#include <opencv2/core.hpp>

namespace dirtflow::stages {

struct MapPictureOptions {
  double pixels_per_metre = 100.0;              ///< picture resolution (px/m)
  bool north_up = true;                         ///< world +y up (flip rows)
  bool legend = true;                           ///< footer with legend and scale bar
  double unobserved_blend = 0.6;                ///< grey share in never-observed cells ([0, 1])
  double dirty_alpha = 0.45;                    ///< red share in dirty cells ([0, 1])
  cv::Scalar dirty_colour{0, 0, 255};           ///< BGR
  cv::Scalar label_colour{0, 200, 0};           ///< BGR
  cv::Scalar unobserved_colour{128, 128, 128};  ///< BGR
  cv::Scalar background{60, 60, 60};            ///< BGR, where the mosaic has nothing
  int footer_px = 56;                           ///< legend band height (px)
};

/// The grids the picture needs (from a DirtMap or read back from files).
struct MapLayers {
  GridSpec grid;
  cv::Mat observations;  ///< CV_32S rows x cols (0 = never observed)
  cv::Mat dirty;         ///< CV_8U rows x cols (nonzero = dirty)
};

/// Map pixel (u, v) of the picture's map area (before the optional flip) for world (x, y).
cv::Point2d picture_pixel(const GridSpec& grid, double pixels_per_metre, double x, double y);

/// Throws std::invalid_argument on inconsistent layers (sizes, types, empty grid) or options.
/// `mosaic` may be null (no floor image).
cv::Mat render_map_picture(const FloorMosaic* mosaic, const MapLayers& layers,
                           const DirtLabels& labels, const MapPictureOptions& options = {});
cv::Mat render_map_picture(const FloorMosaic& mosaic, const DirtMap& map, const DirtLabels& labels,
                           const MapPictureOptions& options = {});

}  // namespace dirtflow::stages

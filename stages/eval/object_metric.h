// Object-level evaluation (docs/algorithm.md section 7, last paragraph): did the dirt
// map find each labelled item, and how many dirty regions are about nothing?
//
// Given the dirty cells of a map (dirty_cells() at the map's T_c), its observation counts and
// the labels rasterised into the same grid:
//   - an item is *seen* when an observed cell lies within +-tolerance cells of its footprint;
//     only seen items count (a never-observed item is listed, not counted, as the cell metric
//     skips never-observed cells); an item whose footprint misses the grid entirely is listed
//     as outside the grid;
//   - a seen item is *found* when a dirty cell lies within +-tolerance cells (Chebyshev) of a
//     cell of its footprint;
//   - a *false alarm* is a connected (8-neighbour) region of dirty cells none of whose cells
//     lies within +-tolerance of any item footprint;
//   - false alarms are reported per m^2 of observed floor (observed cells x cell^2).
//
// Inputs: dirty CV_8U (nonzero = dirty), observations (any single-channel numeric, > 0 =
//   observed), the labels, the grid (for the rasterisation and the cell area), the raster
//   mode (as the map's footprint: filled, or the 2012 tool's cross).
// Parameters: tolerance_cells (cells, >= 0; 2 = 10 cm at 5 cm cells).
#pragma once

#include "common/dirt_label.h"
#include "common/grid_spec.h"
#include "io/labels.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace dirtflow::stages {

enum class ItemStatus { found, missed, not_observed, outside_grid };
std::string to_string(ItemStatus s);  ///< "found", "missed", "not_observed", "outside_grid"

struct ItemResult {
  std::string name;                                  ///< the label's text
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< world x, y (m)
  ItemStatus status = ItemStatus::missed;
};

struct ObjectCounts {
  int items = 0;           ///< seen items (observed within the tolerance)
  int found = 0;           ///< seen items with a dirty cell within the tolerance
  int not_observed = 0;    ///< items never observed (not in `items`)
  int outside_grid = 0;    ///< items whose footprint misses the grid (not in `items`)
  int dirty_regions = 0;   ///< connected dirty regions
  int false_alarms = 0;    ///< dirty regions touching no item
  double observed_m2 = 0;  ///< observed floor (m^2)

  double found_fraction() const { return items == 0 ? 1.0 : double(found) / items; }
  double false_alarms_per_m2() const { return observed_m2 > 0 ? false_alarms / observed_m2 : 0.0; }
  ObjectCounts& operator+=(const ObjectCounts& o);
};

struct ObjectResult {
  ObjectCounts counts;
  std::vector<ItemResult> items;  ///< one per label, in label order
};

struct ObjectMetricParams {
  int tolerance_cells = 2;  ///< cells (>= 0)
  std::string validate() const;
};

/// Throws std::invalid_argument on empty or mismatched grids, a grid of another size than
/// `grid`, non-finite labels or invalid params.
ObjectResult object_metric(const cv::Mat& dirty, const cv::Mat& observations,
                           const DirtLabels& labels, const GridSpec& grid,
                           LabelRaster raster = LabelRaster::filled,
                           const ObjectMetricParams& params = {});

}  // namespace dirtflow::stages

// Ground-truth labels: the IPA label file (docs/formats.md section 3) and their
// rasterisation into an evaluation grid.
//
// read_labels: every <taggedRectangle .../> of every <image> block, read leniently
//   (attributes in any order, any spacing, single or double quotes, XML entities in
//   `text` decoded, unknown attributes ignored). A rectangle without all nine numbers
//   (center_/width_/height_ x, y, z) is an InputError "file:line: ...".
// write_labels: valid XML in the same layout, numbers written with round-trip
//   precision, text escaped; read_labels(write_labels(x)) == x (group is not stored).
// rasterise_labels: CV_32SC1 grid (GridSpec rows x cols, row = world y index), each
//   cell counting the labels whose footprint touches it; mode filled (default) or
//   ipa_cross (the 2012 tool's "+" of the two axes).
// grid_covering: the grid for a scene without scene.yaml (every observed floor point
//   plus the labels, with a margin).
//
// YAML example (evaluation node using the ground truth):
//   - name: evaluate
//     plugin: evaluation
//     params: {labels: data/carpet-food.xml, label_raster: filled, cell: 0.05}
#pragma once

#include "common/dirt_label.h"
#include "common/grid_spec.h"

#include <opencv2/core.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dirtflow::stages {

/// Reads an IPA label file. Throws InputError.
DirtLabels read_labels(const std::filesystem::path& path);
/// Parses label-file text; `path` only names the source in error messages.
DirtLabels parse_labels(std::string_view text, const std::filesystem::path& path);
/// Writes an IPA label file atomically (one <image> block).
void write_labels(const std::filesystem::path& path, const DirtLabels& labels,
                  const std::string& image_name = "labeling image");
/// The text write_labels writes.
std::string format_labels(const DirtLabels& labels,
                          const std::string& image_name = "labeling image");

enum class LabelRaster {
  filled,     ///< every cell the rotated rectangle overlaps (plus the centre's cell)
  ipa_cross,  ///< the 2012 tool: the "+" of the two axes through the centre
};
std::optional<LabelRaster> parse_label_raster(std::string_view s);  ///< "filled", "ipa_cross"
std::string to_string(LabelRaster r);

/// Ground-truth grid (CV_32SC1, grid.rows x grid.cols). Throws std::invalid_argument
/// for an empty grid, a non-finite label or a label with a corner more than 1e15 cells from
/// the grid's origin. A label larger than the grid costs no more than the grid.
cv::Mat rasterise_labels(const DirtLabels& labels, const GridSpec& grid,
                         LabelRaster mode = LabelRaster::filled);

/// Smallest grid of `cell` (m) cells, aligned to multiples of `cell`, that covers
/// every point and every label corner, grown by `margin` (m) on each side. Non-finite
/// points are ignored. Throws std::invalid_argument when there is nothing to cover.
GridSpec grid_covering(const std::vector<Eigen::Vector2d>& points, const DirtLabels& labels,
                       double cell = 0.05, double margin = 0.0);

}  // namespace dirtflow::stages

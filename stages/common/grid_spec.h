// A square-cell grid over the world floor (x, y), shared by the dirt map, the
// map writers and evaluation. Cell (col, row) = (0, 0) has its corner at
// `origin`; col grows with world x, row with world y.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <optional>

namespace dirtflow::stages {

struct GridSpec {
  Eigen::Vector2d origin =
      Eigen::Vector2d::Zero();  ///< world x, y of the corner of cell (0, 0) (m)
  int cols = 0;                 ///< cells along world x
  int rows = 0;                 ///< cells along world y
  double cell = 0.05;           ///< cell edge (m)

  bool empty() const { return cols <= 0 || rows <= 0; }
  bool contains(int col, int row) const { return col >= 0 && row >= 0 && col < cols && row < rows; }

  /// Cell holding world point (x, y), or nullopt when outside the grid.
  std::optional<Eigen::Vector2i> cell_of(const Eigen::Vector2d& xy) const {
    const int col = static_cast<int>(std::floor((xy.x() - origin.x()) / cell));
    const int row = static_cast<int>(std::floor((xy.y() - origin.y()) / cell));
    if (!contains(col, row)) return std::nullopt;
    return Eigen::Vector2i(col, row);
  }
  /// World x, y of the centre of a cell.
  Eigen::Vector2d centre_of(int col, int row) const {
    return origin + cell * Eigen::Vector2d(col + 0.5, row + 0.5);
  }
  bool operator==(const GridSpec& o) const {
    return origin == o.origin && cols == o.cols && rows == o.rows && cell == o.cell;
  }
};

}  // namespace dirtflow::stages

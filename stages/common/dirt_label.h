// Ground truth: one dirt item on the floor as the IPA label files describe it
// (docs/formats.md section 3): a rotated rectangle in world coordinates
// given by its centre, the end of its width half-axis and the end of its height
// half-axis. Written by label readers and the synthetic scene source, read by
// evaluation and the map picture.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace dirtflow::stages {

struct DirtLabel {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();      ///< world (m)
  Eigen::Vector3d width_end = Eigen::Vector3d::Zero();   ///< centre + width half-axis (m)
  Eigen::Vector3d height_end = Eigen::Vector3d::Zero();  ///< centre + height half-axis (m)
  std::string text;                                      ///< item name, may contain spaces
  std::string group;  ///< dirt group when known ("paper1", "food", ...), else empty

  /// Corners: centre +- (width_end - centre) +- (height_end - centre), in order
  /// around the rectangle.
  std::array<Eigen::Vector3d, 4> corners() const {
    const Eigen::Vector3d w = width_end - centre, h = height_end - centre;
    return {centre - w - h, centre + w - h, centre + w + h, centre - w + h};
  }
  bool operator==(const DirtLabel& o) const {
    return centre == o.centre && width_end == o.width_end && height_end == o.height_end &&
           text == o.text && group == o.group;
  }
};

using DirtLabels = std::vector<DirtLabel>;

}  // namespace dirtflow::stages

// One dirt detection of one frame, in world coordinates. Produced from the
// bird's-eye blobs (threshold stage) through the BirdseyeMapping, consumed by
// the dirt map, the JSON Lines detection writer and evaluation.
#pragma once

#include <Eigen/Core>

#include <array>
#include <limits>
#include <vector>

namespace dirtflow::stages {

struct WorldDetection {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< world (m)
  std::array<Eigen::Vector3d, 4> corners{};          ///< rotated rectangle corners, world (m)
  double area_m2 = 0.0;                              ///< blob area on the floor (m^2)
  double score = 0.0;       ///< peak normalised saliency inside the blob, [0, 1]
  double mean_score = 0.0;  ///< mean normalised saliency inside the blob, [0, 1]
  /// L*a*b* difference of the blob's most different pixels to the floor around it
  /// (dirt_threshold's describe_colour); NaN when not described.
  Eigen::Vector3f colour_difference =
      Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
};

using WorldDetections = std::vector<WorldDetection>;

}  // namespace dirtflow::stages

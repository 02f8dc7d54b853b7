// The geometry that ties a bird's-eye image to the floor and the world.
//
// Written by the warp stage, read by everything downstream that needs to know
// where a bird's-eye pixel lies (the dirt map, the detection writer, evaluation).
//
// Frames (see shared/spec/algorithm.md):
//   camera C: optical, x right, y down, z forward (m)
//   plane  P: x_P, y_P span the floor, z_P = floor normal pointing away from the camera
//             p_C = R * p_P + t
//   bird's-eye B (px): P_B = rho * (p_P.xy - m_P) + (W/2, H/2)
//   world  W: p_W = T_WC * p_C
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace dirtflow::stages {

struct BirdseyeMapping {
  Eigen::Matrix3d plane_rotation = Eigen::Matrix3d::Identity();  ///< R: columns x_P, y_P, z_P in C
  Eigen::Vector3d plane_origin = Eigen::Vector3d::Zero();  ///< t: a point on the floor, in C (m)
  Eigen::Vector2d view_centre = Eigen::Vector2d::Zero();   ///< m_P: plane xy at the image centre (m)
  double pixels_per_metre = 300.0;                         ///< rho (px/m)
  cv::Size size{640, 480};                                 ///< bird's-eye image size (px)
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();  ///< T_WC

  double metres_per_pixel() const { return 1.0 / pixels_per_metre; }

  Eigen::Vector2d image_centre() const { return {size.width / 2.0, size.height / 2.0}; }

  /// Plane coordinates (m) -> bird's-eye pixel.
  Eigen::Vector2d plane_to_pixel(const Eigen::Vector2d& p) const {
    return pixels_per_metre * (p - view_centre) + image_centre();
  }
  /// Bird's-eye pixel -> plane coordinates (m).
  Eigen::Vector2d pixel_to_plane(const Eigen::Vector2d& px) const {
    return (px - image_centre()) / pixels_per_metre + view_centre;
  }
  /// Bird's-eye pixel -> point on the floor in the camera frame (m).
  Eigen::Vector3d pixel_to_camera(const Eigen::Vector2d& px) const {
    const Eigen::Vector2d p = pixel_to_plane(px);
    return plane_rotation * Eigen::Vector3d(p.x(), p.y(), 0.0) + plane_origin;
  }
  /// Bird's-eye pixel -> point on the floor in the world frame (m).
  Eigen::Vector3d pixel_to_world(const Eigen::Vector2d& px) const {
    return world_from_camera * pixel_to_camera(px);
  }
  /// Camera-frame point -> bird's-eye pixel of its orthogonal projection onto the floor.
  Eigen::Vector2d camera_to_pixel(const Eigen::Vector3d& pc) const {
    const Eigen::Vector3d p = plane_rotation.transpose() * (pc - plane_origin);
    return plane_to_pixel(p.head<2>());
  }
  /// World point -> bird's-eye pixel of its orthogonal projection onto the floor.
  Eigen::Vector2d world_to_pixel(const Eigen::Vector3d& pw) const {
    return camera_to_pixel(world_from_camera.inverse() * pw);
  }
};

}  // namespace dirtflow::stages

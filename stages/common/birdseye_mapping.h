// The geometry that ties a bird's-eye image to the floor and the world.
//
// Written by the warp stage, read by everything downstream that needs to know
// where a bird's-eye pixel lies (the dirt map, the detection writer, evaluation).
//
// Frames (see docs/algorithm.md):
//   camera C: optical, x right, y down, z forward (m)
//   plane  P: x_P, y_P span the floor, z_P = floor normal pointing away from the camera
//             p_C = R * p_P + t
//   bird's-eye B (px): P_B = rho * (p_P.xy - m_P) + (W/2, H/2)
//   world  W: p_W = T_WC * p_C
//
// Optional projective step (the 2012 "no warp" system, warp stage camera_view()): the view's
// image is not the affine bird's-eye frame B but e.g. the camera image I, related to B by a
// homography: P_B ~ image_to_birdseye * (P_I, 1). pixel_to_plane / plane_to_pixel (and so every
// function built on them) apply it and its inverse. It defaults to the identity, which keeps
// the affine mapping bit for bit (the multiply is skipped). Scale image_to_birdseye so that
// w = (image_to_birdseye * (P_I, 1)).z > 0 for image pixels that see the floor: pixels with
// w <= 0 (at or beyond the horizon) map to NaN, and so do floor points behind the camera.
// In a projective view pixels_per_metre / metres_per_pixel() describe B, not the image.
#pragma once

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <limits>
#include <opencv2/core.hpp>

namespace dirtflow::stages {

struct BirdseyeMapping {
  Eigen::Matrix3d plane_rotation = Eigen::Matrix3d::Identity();  ///< R: columns x_P, y_P, z_P in C
  Eigen::Vector3d plane_origin = Eigen::Vector3d::Zero();  ///< t: a point on the floor, in C (m)
  Eigen::Vector2d view_centre = Eigen::Vector2d::Zero();  ///< m_P: plane xy at the image centre (m)
  double pixels_per_metre = 300.0;                        ///< rho (px/m)
  cv::Size size{640, 480};                                ///< bird's-eye image size (px)
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();  ///< T_WC
  /// Homography: this view's image pixel -> pixel of the affine bird's-eye frame B above.
  /// Identity (the default) = the image is B itself (the bird's-eye warp).
  Eigen::Matrix3d image_to_birdseye = Eigen::Matrix3d::Identity();

  /// True when image_to_birdseye is not exactly the identity.
  bool projective() const { return image_to_birdseye != Eigen::Matrix3d::Identity(); }

  double metres_per_pixel() const { return 1.0 / pixels_per_metre; }

  Eigen::Vector2d image_centre() const { return {size.width / 2.0, size.height / 2.0}; }

  /// Plane coordinates (m) -> pixel of this view (NaN behind the camera when projective).
  Eigen::Vector2d plane_to_pixel(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d b = pixels_per_metre * (p - view_centre) + image_centre();
    if (!projective()) return b;
    const Eigen::Vector3d q = image_to_birdseye.inverse() * b.homogeneous();
    if (!(q.z() > 0.0)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    return q.hnormalized();
  }
  /// Pixel of this view -> plane coordinates (m) (NaN at or beyond the horizon when projective).
  Eigen::Vector2d pixel_to_plane(const Eigen::Vector2d& px) const {
    Eigen::Vector2d b = px;
    if (projective()) {
      const Eigen::Vector3d q = image_to_birdseye * px.homogeneous();
      if (!(q.z() > 0.0))
        return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
      b = q.hnormalized();
    }
    return (b - image_centre()) / pixels_per_metre + view_centre;
  }
  /// Pixel -> point on the floor in the camera frame (m).
  Eigen::Vector3d pixel_to_camera(const Eigen::Vector2d& px) const {
    const Eigen::Vector2d p = pixel_to_plane(px);
    return plane_rotation * Eigen::Vector3d(p.x(), p.y(), 0.0) + plane_origin;
  }
  /// Pixel -> point on the floor in the world frame (m).
  Eigen::Vector3d pixel_to_world(const Eigen::Vector2d& px) const {
    return world_from_camera * pixel_to_camera(px);
  }
  /// Camera-frame point -> pixel of its orthogonal projection onto the floor.
  Eigen::Vector2d camera_to_pixel(const Eigen::Vector3d& pc) const {
    const Eigen::Vector3d p = plane_rotation.transpose() * (pc - plane_origin);
    return plane_to_pixel(p.head<2>());
  }
  /// World point -> pixel of its orthogonal projection onto the floor.
  Eigen::Vector2d world_to_pixel(const Eigen::Vector3d& pw) const {
    return camera_to_pixel(world_from_camera.inverse() * pw);
  }
};

}  // namespace dirtflow::stages

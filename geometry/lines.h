// Image lines, projecting planes and 3-D lines (paper section 4).
//
// A 3-D landmark line (eqs. 9, 17) is a point and a unit direction. Its image
// is an image line l = (a, b, c), a u + b v + c = 0 (eqs. 10, 16), stored with
// a^2 + b^2 = 1 so that l . (u, v, 1) is a signed distance in pixels. The
// line and the optical centre span the projecting plane, whose unit normal N
// in the camera frame (eqs. 12, 18) satisfies N . (R d_w) = 0 and
// N . (R p_w + t) = 0 for every point p_w and direction d_w of the 3-D line
// in frame w: the constraint every line solver of the paper stacks.
#ifndef ACTIVECAL_GEOMETRY_LINES_H_
#define ACTIVECAL_GEOMETRY_LINES_H_

#include <optional>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "geometry/rigid3.h"

namespace activecal {

// A 3-D line through `point` along the unit vector `direction` (eqs. 9, 17).
struct Line3d {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();

  // The line through two distinct points; nullopt when they coincide.
  static std::optional<Line3d> Through(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  // The same line in another frame: (a_from_b * line_b).
  Line3d Transformed(const Rigid3d& a_from_b) const;
  double DistanceTo(const Eigen::Vector3d& p) const;
};

// An image line a u + b v + c = 0 with a^2 + b^2 = 1 (eqs. 10, 16).
struct ImageLine {
  Eigen::Vector3d coeffs = Eigen::Vector3d(1.0, 0.0, 0.0);

  // The line through two distinct pixels; nullopt when they coincide.
  static std::optional<ImageLine> Through(const Eigen::Vector2d& a, const Eigen::Vector2d& b);
  // From any homogeneous 3-vector with (a, b) != 0; nullopt otherwise.
  static std::optional<ImageLine> FromHomogeneous(const Eigen::Vector3d& l);
  // Signed distance of a pixel to the line, in pixels.
  double SignedDistance(const Eigen::Vector2d& uv) const {
    return coeffs.x() * uv.x() + coeffs.y() * uv.y() + coeffs.z();
  }
};

// Unit normal, in the camera frame, of the plane through the optical centre
// and two image points of a line (eqs. 12, 18). The pixels are undistorted
// first, so this is exact for a distorted camera too. nullopt when the two
// rays coincide or a pixel cannot be undistorted.
std::optional<Eigen::Vector3d> ProjectingPlaneNormal(const Camera& camera, const Eigen::Vector2d& uv1,
                                                     const Eigen::Vector2d& uv2);
// The same from an image line of an undistorted camera: N ~ K^T l.
Eigen::Vector3d ProjectingPlaneNormal(const Camera& camera, const ImageLine& line);

// Unit normal, in the camera frame, of the plane through the optical centre
// and a 3-D line given in the camera frame; nullopt when the line passes
// through the centre (it images to a point).
std::optional<Eigen::Vector3d> ProjectingPlaneNormal(const Line3d& line_camera);

// The image of a 3-D line given in frame w, seen by a camera at camera_from_w
// (pinhole part of the camera: a distorted camera images straight lines as
// curves, and this is the tangent image at zero distortion). nullopt when the
// line passes through the optical centre.
std::optional<ImageLine> ProjectLine(const Camera& camera, const Rigid3d& camera_from_w,
                                     const Line3d& line_w);

}  // namespace activecal

#endif  // ACTIVECAL_GEOMETRY_LINES_H_

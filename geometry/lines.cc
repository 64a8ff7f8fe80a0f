#include "geometry/lines.h"

#include <Eigen/Geometry>

namespace activecal {

std::optional<Line3d> Line3d::Through(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double n = d.norm();
  if (!(n > 1e-12 * std::max(1.0, a.norm()))) return std::nullopt;
  Line3d line;
  line.point = a;
  line.direction = d / n;
  return line;
}

Line3d Line3d::Transformed(const Rigid3d& a_from_b) const {
  Line3d out;
  out.point = a_from_b * point;
  out.direction = a_from_b.rotation * direction;
  return out;
}

double Line3d::DistanceTo(const Eigen::Vector3d& p) const {
  return (p - point).cross(direction).norm();
}

std::optional<ImageLine> ImageLine::FromHomogeneous(const Eigen::Vector3d& l) {
  const double n = l.head<2>().norm();
  if (!(n > 1e-300) || !l.allFinite()) return std::nullopt;
  ImageLine line;
  line.coeffs = l / n;
  return line;
}

std::optional<ImageLine> ImageLine::Through(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  if (!((a - b).norm() > 1e-12)) return std::nullopt;
  return FromHomogeneous(Eigen::Vector3d(a.x(), a.y(), 1.0).cross(Eigen::Vector3d(b.x(), b.y(), 1.0)));
}

std::optional<Eigen::Vector3d> ProjectingPlaneNormal(const Camera& camera, const Eigen::Vector2d& uv1,
                                                     const Eigen::Vector2d& uv2) {
  const auto r1 = Unproject(camera, uv1);
  const auto r2 = Unproject(camera, uv2);
  if (!r1 || !r2) return std::nullopt;
  const Eigen::Vector3d n = r1->cross(*r2);
  const double norm = n.norm();
  if (!(norm > 1e-14)) return std::nullopt;
  return Eigen::Vector3d(n / norm);
}

Eigen::Vector3d ProjectingPlaneNormal(const Camera& camera, const ImageLine& line) {
  // Pixels p = K x_n lie on l when l^T K x_n = 0, so N ~ K^T l (eq. 12).
  return (CalibrationMatrix(camera).transpose() * line.coeffs).normalized();
}

std::optional<Eigen::Vector3d> ProjectingPlaneNormal(const Line3d& line_camera) {
  const Eigen::Vector3d n = line_camera.point.cross(line_camera.direction);
  const double norm = n.norm();
  if (!(norm > 1e-14)) return std::nullopt;
  return Eigen::Vector3d(n / norm);
}

std::optional<ImageLine> ProjectLine(const Camera& camera, const Rigid3d& camera_from_w,
                                     const Line3d& line_w) {
  const auto n = ProjectingPlaneNormal(line_w.Transformed(camera_from_w));
  if (!n) return std::nullopt;
  // N^T x_n = 0 with x_n = K^-1 p gives l = K^-T N.
  return ImageLine::FromHomogeneous(CalibrationMatrix(camera).transpose().inverse() * *n);
}

}  // namespace activecal

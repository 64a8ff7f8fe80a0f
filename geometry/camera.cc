#include "geometry/camera.h"

#include <cmath>

#include <Eigen/LU>
#include <opencv2/core.hpp>

namespace activecal {

std::optional<Eigen::Vector2d> PixelToNormalized(const Camera& camera, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d target((uv.x() - camera.cx) / camera.fx(),
                               (uv.y() - camera.cy) / camera.fy());
  const bool distorted =
      camera.distortion[0] != 0.0 || camera.distortion[1] != 0.0 || camera.distortion[2] != 0.0 ||
      camera.distortion[3] != 0.0 || camera.distortion[4] != 0.0;
  if (!distorted) return target;
  // Newton on distort(x) = target from x = target, with the model's own
  // Jacobian (camera.h's polynomial differentiated; central differences
  // cost five evaluations an iteration, and every closed form undistorts
  // every point of every view): quadratic near the solution.
  const double k1 = camera.distortion[0], k2 = camera.distortion[1], p1 = camera.distortion[2],
               p2 = camera.distortion[3], k3 = camera.distortion[4];
  Eigen::Vector2d x = target;
  for (int iteration = 0; iteration < 50; ++iteration) {
    double xd, yd;
    camera.Distort(x.x(), x.y(), &xd, &yd);
    const Eigen::Vector2d r(xd - target.x(), yd - target.y());
    if (r.norm() < 1e-15) return x;
    const double xn = x.x(), yn = x.y(), r2 = xn * xn + yn * yn;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double d_radial = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // d radial / d r^2
    Eigen::Matrix2d j;
    j(0, 0) = radial + 2.0 * xn * xn * d_radial + 2.0 * p1 * yn + 6.0 * p2 * xn;
    j(0, 1) = 2.0 * xn * yn * d_radial + 2.0 * p1 * xn + 2.0 * p2 * yn;
    j(1, 0) = j(0, 1);
    j(1, 1) = radial + 2.0 * yn * yn * d_radial + 6.0 * p1 * yn + 2.0 * p2 * xn;
    if (std::abs(j.determinant()) < 1e-12) return std::nullopt;
    x -= j.inverse() * r;
    if (!x.allFinite()) return std::nullopt;
  }
  double xd, yd;
  camera.Distort(x.x(), x.y(), &xd, &yd);
  if (Eigen::Vector2d(xd - target.x(), yd - target.y()).norm() < 1e-12) return x;
  return std::nullopt;
}

std::optional<Eigen::Vector3d> Unproject(const Camera& camera, const Eigen::Vector2d& uv) {
  const auto xn = PixelToNormalized(camera, uv);
  if (!xn) return std::nullopt;
  return Eigen::Vector3d(xn->x(), xn->y(), 1.0);
}

Eigen::Matrix3d CalibrationMatrix(const Camera& camera) {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = camera.fx();
  k(1, 1) = camera.fy();
  k(0, 2) = camera.cx;
  k(1, 2) = camera.cy;
  return k;
}

cv::Matx33d ToOpenCvCameraMatrix(const Camera& camera) {
  return cv::Matx33d(camera.fx(), 0.0, camera.cx, 0.0, camera.fy(), camera.cy, 0.0, 0.0, 1.0);
}

std::vector<double> ToOpenCvDistortion(const Camera& camera) {
  return {camera.distortion[0], camera.distortion[1], camera.distortion[2], camera.distortion[3],
          camera.distortion[4]};
}

std::optional<Camera> FromOpenCv(const cv::Matx33d& k, const std::vector<double>& distortion,
                                 double pixel_pitch_x, double pixel_pitch_y, int width,
                                 int height) {
  if (!(k(0, 0) > 0.0) || !(k(1, 1) > 0.0) || k(0, 1) != 0.0 || k(1, 0) != 0.0 ||
      k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0 || !(pixel_pitch_x > 0.0) ||
      !(pixel_pitch_y > 0.0)) {
    return std::nullopt;
  }
  // NaN or infinite entries would pass the comparisons above unnoticed.
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(k.val[i])) return std::nullopt;
  }
  for (const double d : distortion) {
    if (!std::isfinite(d)) return std::nullopt;
  }
  if (!std::isfinite(pixel_pitch_x) || !std::isfinite(pixel_pitch_y)) return std::nullopt;
  if (!distortion.empty() && distortion.size() < 4) return std::nullopt;
  for (size_t i = 5; i < distortion.size(); ++i) {
    if (distortion[i] != 0.0) return std::nullopt;
  }
  Camera c;
  c.pixel_pitch_x = pixel_pitch_x;
  c.pixel_pitch_y = pixel_pitch_y;
  c.focal_length = k(1, 1) * pixel_pitch_y;                  // fy = f / dy
  c.scale_x = k(0, 0) * pixel_pitch_x / c.focal_length;      // fx = S f / dx
  c.cx = k(0, 2);
  c.cy = k(1, 2);
  for (size_t i = 0; i < distortion.size() && i < 5; ++i) c.distortion[i] = distortion[i];
  c.width = width;
  c.height = height;
  return c;
}

}  // namespace activecal

// Line residual of the joint refinement: the signed distances (px) of the
// observed segment's two image points to the image of the landmark's 3-D
// line (paper eqs. 9-10, 16-17), through the full camera model including
// distortion, whitened by the pixel sigma.
//
// Formulation. A distorted camera images a straight 3-D line as a curve, so
// "the image line through the projections of the segment's two landmark
// points" is exact only without distortion. Instead, for each observed pixel
// this cost takes the foot point X(s) on the 3-D line nearest to the pixel's
// back-projected ray (found on the values only, no derivatives) and returns
// the signed distance of the pixel to the tangent of the projected curve at
// X(s): the point-to-curve distance to second order. Treating s as a constant
// is exact to first order (envelope argument: the distance is stationary in s
// at the foot point), so the Jacobian is the point-to-curve one. Without
// distortion the tangent is the projected line itself and the residual equals
// the classical point-to-line distance.
#ifndef ACTIVECAL_ESTIMATION_REFINE_COSTS_LINE_REPROJECTION_COST_H_
#define ACTIVECAL_ESTIMATION_REFINE_COSTS_LINE_REPROJECTION_COST_H_

#include <cmath>

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "estimation/refine/chain.h"

namespace activecal {

class LineReprojectionCost {
 public:
  static constexpr int kNumResiduals = 2;
  // A foot point closer to the camera plane than this (m) counts as behind.
  static constexpr double kMinDepthM = 1e-6;

  // a, b: two distinct landmark-frame points of the 3-D line; uv1, uv2: any
  // two observed image points on its image.
  LineReprojectionCost(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector2d& uv1, const Eigen::Vector2d& uv2, double sigma_px)
      : a_(a), b_(b), inv_sigma_(1.0 / sigma_px) {
    observed_[0] = uv1;
    observed_[1] = uv2;
  }

  template <typename T>
  bool Residuals(const T* intrinsics, const ViewGeometry& view,
                 const Eigen::Matrix<T, 4, 4>& camera_from_landmark, T* residuals) const {
    const CameraT<T> camera = CameraFromBlock(intrinsics, view);
    // Values only: the camera and the line in the camera frame.
    Camera camera_d;
    camera_d.focal_length = ScalarPart(camera.focal_length);
    camera_d.scale_x = ScalarPart(camera.scale_x);
    camera_d.cx = ScalarPart(camera.cx);
    camera_d.cy = ScalarPart(camera.cy);
    for (int i = 0; i < 5; ++i) camera_d.distortion[i] = ScalarPart(camera.distortion[i]);
    camera_d.pixel_pitch_x = view.pixel_pitch_x;
    camera_d.pixel_pitch_y = view.pixel_pitch_y;
    Eigen::Matrix4d m;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) m(i, j) = ScalarPart(camera_from_landmark(i, j));
    const Eigen::Vector3d a_c = m.topLeftCorner<3, 3>() * a_ + m.topRightCorner<3, 1>();
    const Eigen::Vector3d d_c = m.topLeftCorner<3, 3>() * (b_ - a_);

    for (int k = 0; k < 2; ++k) {
      double s = FootParameter(camera_d, a_c, d_c, observed_[k]);
      // Far from the solution (a poor seed) the foot on the infinite line
      // can fall behind the camera although the landmark's segment is in
      // front: then the nearest point of the segment itself stands in, so
      // that the seed evaluates. Near the solution the foot lies on the
      // imaged part of the line and this never triggers.
      if (!(a_c.z() + s * d_c.z() > kMinDepthM)) s = s < 0.5 ? 0.0 : 1.0;
      // A step of 1e-3 of the segment: the chord of the projected curve over
      // it is the tangent to ~1e-6 relative, far below pixel noise.
      const double h = 1e-3;
      Eigen::Matrix<T, 2, 1> p0, pm, pp;
      if (!camera.Project(TransformPoint(camera_from_landmark, PointAt(s)), &p0) ||
          !camera.Project(TransformPoint(camera_from_landmark, PointAt(s - h)), &pm) ||
          !camera.Project(TransformPoint(camera_from_landmark, PointAt(s + h)), &pp)) {
        return false;
      }
      const Eigen::Matrix<T, 2, 1> t = pp - pm;
      const T norm = t.norm();
      if (!(norm > T(0.0))) return false;
      const Eigen::Matrix<T, 2, 1> n(-t.y() / norm, t.x() / norm);
      residuals[k] = n.dot(observed_[k].cast<T>() - p0) * T(inv_sigma_);
    }
    return true;
  }

  static ceres::CostFunction* Create(const ViewGeometry& view, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b, const Eigen::Vector2d& uv1,
                                     const Eigen::Vector2d& uv2, double sigma_px) {
    return ChainedCost<LineReprojectionCost>::Create(
        view, LineReprojectionCost(a, b, uv1, uv2, sigma_px), kNumResiduals);
  }

 private:
  Eigen::Vector3d PointAt(double s) const { return a_ + s * (b_ - a_); }

  // The parameter s of the point a + s d nearest to the ray through uv (the
  // common perpendicular of two skew lines); the segment's middle when the
  // ray is parallel to the line or the pixel cannot be undistorted.
  static double FootParameter(const Camera& camera, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& d, const Eigen::Vector2d& uv) {
    const auto ray = Unproject(camera, uv);
    if (!ray) return 0.5;
    const Eigen::Vector3d& r = *ray;
    const double dd = d.dot(d), dr = d.dot(r), rr = r.dot(r);
    const double da = d.dot(a), ra = r.dot(a);
    const double denom = dd * rr - dr * dr;
    if (!(std::abs(denom) > 1e-15 * dd * rr)) return 0.5;
    const double s = (dr * ra - rr * da) / denom;
    return std::isfinite(s) ? s : 0.5;
  }

  Eigen::Vector3d a_, b_;
  Eigen::Vector2d observed_[2];
  double inv_sigma_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COSTS_LINE_REPROJECTION_COST_H_

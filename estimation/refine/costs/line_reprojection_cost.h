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
#include "estimation/refine/costs/point_reprojection_cost.h"
#include "estimation/refine/costs/view_cost.h"

namespace activecal {

class LineReprojectionCost {
 public:
  static constexpr int kNumResiduals = 2;
  static constexpr int kResiduals = kNumResiduals;  // ViewCost's fixed size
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

  int num_residuals() const { return kNumResiduals; }

  // The residuals and their derivatives by hand: with p0, p-, p+ the pixels
  // of X(s), X(s - h), X(s + h), t = p+ - p-, n = R90 t / |t| and e the
  // observed pixel minus p0, r = n . e / sigma and
  //   dr = (g . (dp+ - dp-) - n . dp0) / sigma,  g = (I - t t^T / |t|^2) R90^T e / |t|,
  // each dp from ProjectWithDerivatives (point_reprojection_cost.h); s is
  // held constant as in Residuals.
  bool Evaluate(const double* intrinsics, const ViewGeometry& view, const Matrix34d& c, double* residuals,
                double* d_chain, double* d_intrinsics) const {
    const Camera camera = Camera::FromParameters(intrinsics, view.pixel_pitch_x, view.pixel_pitch_y);
    const Eigen::Vector3d a_c = c.leftCols<3>() * a_ + c.col(3);
    const Eigen::Vector3d d_c = c.leftCols<3>() * (b_ - a_);
    const bool derive = d_chain != nullptr || d_intrinsics != nullptr;
    for (int k = 0; k < 2; ++k) {
      const double s = FootOrEnd(camera, a_c, d_c, observed_[k]);
      constexpr double h = kTangentStep;
      Eigen::Vector2d p[3];
      double dc[3][24], dk[3][2 * kIntrinsicsSize];
      const double params[3] = {s, s - h, s + h};
      for (int q = 0; q < 3; ++q) {
        if (!ProjectWithDerivatives(intrinsics, view, c, PointAt(params[q]), &p[q], d_chain ? dc[q] : nullptr,
                                    d_intrinsics ? dk[q] : nullptr)) {
          return false;
        }
      }
      const Eigen::Vector2d t = p[2] - p[1];
      const double norm = t.norm();
      if (!(norm > 0.0)) return false;
      const Eigen::Vector2d that = t / norm;
      const Eigen::Vector2d n(-that.y(), that.x());
      const Eigen::Vector2d e = observed_[k] - p[0];
      residuals[k] = n.dot(e) * inv_sigma_;
      if (!derive) continue;
      const Eigen::Vector2d w(e.y(), -e.x());
      const Eigen::Vector2d g = (w - that * that.dot(w)) / norm;
      if (d_chain != nullptr) {
        for (int col = 0; col < 12; ++col) {
          const double dt_x = dc[2][col] - dc[1][col], dt_y = dc[2][12 + col] - dc[1][12 + col];
          d_chain[12 * k + col] =
              (g.x() * dt_x + g.y() * dt_y - n.x() * dc[0][col] - n.y() * dc[0][12 + col]) * inv_sigma_;
        }
      }
      if (d_intrinsics != nullptr) {
        constexpr int w9 = kIntrinsicsSize;
        for (int col = 0; col < w9; ++col) {
          const double dt_x = dk[2][col] - dk[1][col], dt_y = dk[2][w9 + col] - dk[1][w9 + col];
          d_intrinsics[w9 * k + col] =
              (g.x() * dt_x + g.y() * dt_y - n.x() * dk[0][col] - n.y() * dk[0][w9 + col]) * inv_sigma_;
        }
      }
    }
    return true;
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
      const double s = FootOrEnd(camera_d, a_c, d_c, observed_[k]);
      const double h = kTangentStep;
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

  // One feature's own residual block (a view's segments share one:
  // ViewCost<LineReprojectionCost>::Create with all of them).
  static ceres::CostFunction* Create(const ViewGeometry& view, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b, const Eigen::Vector2d& uv1,
                                     const Eigen::Vector2d& uv2, double sigma_px) {
    return ViewCost<LineReprojectionCost>::Create(view, {LineReprojectionCost(a, b, uv1, uv2, sigma_px)});
  }

 private:
  // A step of 1e-3 of the segment: the chord of the projected curve over it
  // is the tangent to ~1e-6 relative, far below pixel noise.
  static constexpr double kTangentStep = 1e-3;

  Eigen::Vector3d PointAt(double s) const { return a_ + s * (b_ - a_); }

  // The foot parameter of the observed pixel uv (values only). Far from the
  // solution (a poor seed) the foot on the infinite line can fall behind the
  // camera although the landmark's segment is in front: then the nearest
  // point of the segment itself stands in, so that the seed evaluates. Near
  // the solution the foot lies on the imaged part of the line and this never
  // triggers.
  static double FootOrEnd(const Camera& camera, const Eigen::Vector3d& a_c, const Eigen::Vector3d& d_c,
                          const Eigen::Vector2d& uv) {
    const double s = FootParameter(camera, a_c, d_c, uv);
    if (!(a_c.z() + s * d_c.z() > kMinDepthM)) return s < 0.5 ? 0.0 : 1.0;
    return s;
  }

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

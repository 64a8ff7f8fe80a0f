// Point reprojection residual of the joint refinement: the observed pixel of
// a landmark point minus its projection through the full camera model (paper
// eqs. 1-5) along the chain of eqs. 6-8 (estimation/refine/chain.h), divided
// by the pixel sigma so that its unit is sigmas.
//
// Derivatives by hand (the most numerous residual: every chessboard corner):
// with p = R P + t the point in the camera frame, (x, y) = (p_x, p_y) / p_z,
// r2 = x^2 + y^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3 and (x_d, y_d) the
// distorted coordinates of geometry/camera.h,
//   d x_d / d x = radial + 2 x^2 radial' + 2 p1 y + 6 p2 x,
//   d x_d / d y = d y_d / d x = 2 x y radial' + 2 p1 x + 2 p2 y,
//   d y_d / d y = radial + 2 y^2 radial' + 6 p1 y + 2 p2 x,
// radial' = k1 + 2 k2 r2 + 3 k3 r2^2; d(x, y) / dp = [1/z 0 -x/z; 0 1/z -y/z];
// dp / d(R(a, b)) = P_b e_a, dp / dt_a = e_a; and u = cx + (S f / dx) x_d,
// v = cy + (f / dy) y_d in the intrinsics. Checked against numeric
// derivatives by ceres::GradientChecker (tests/estimation/refine/costs_test.cc).
#ifndef ACTIVECAL_ESTIMATION_REFINE_COSTS_POINT_REPROJECTION_COST_H_
#define ACTIVECAL_ESTIMATION_REFINE_COSTS_POINT_REPROJECTION_COST_H_

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "estimation/refine/chain.h"
#include "estimation/refine/costs/view_cost.h"

namespace activecal {

// The pixel of landmark point P through camera_from_landmark c and the
// intrinsics k (geometry/camera.h), and, where asked for, its derivatives
// d uv / d c (2 x 12, row-major; c's entries row by row) and d uv / d k
// (2 x 9, row-major). False (nothing written) at or behind the depth limit.
inline bool ProjectWithDerivatives(const double* k, const ViewGeometry& view, const Matrix34d& c,
                                   const Eigen::Vector3d& point, Eigen::Vector2d* uv, double* d_chain,
                                   double* d_intrinsics) {
  // Camera::Project's depth limit.
  constexpr double kMinDepth = 1e-12;
  const Eigen::Vector3d p = c.leftCols<3>() * point + c.col(3);
  if (!(p.z() > kMinDepth)) return false;
  const double iz = 1.0 / p.z();
  const double x = p.x() * iz, y = p.y() * iz;
  const double f = k[kFocalLength], s = k[kScaleX];
  const double k1 = k[kK1], k2 = k[kK2], p1 = k[kP1], p2 = k[kP2], k3 = k[kK3];
  const double fx = s * f / view.pixel_pitch_x, fy = f / view.pixel_pitch_y;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  *uv = Eigen::Vector2d(k[kCx] + fx * xd, k[kCy] + fy * yd);
  if (d_chain != nullptr) {
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
    const double dxd_dx = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    const double cross = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double dyd_dy = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
    // d uv / d(x, y), then d uv / dp, then d uv / dc (dp_a / dc(a, b) = (P, 1)_b).
    const double a00 = fx * dxd_dx, a01 = fx * cross, a10 = fy * cross, a11 = fy * dyd_dy;
    const double dp[2][3] = {{a00 * iz, a01 * iz, -(a00 * x + a01 * y) * iz},
                             {a10 * iz, a11 * iz, -(a10 * x + a11 * y) * iz}};
    const double ph[4] = {point.x(), point.y(), point.z(), 1.0};
    for (int i = 0; i < 2; ++i)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 4; ++b) d_chain[12 * i + 4 * a + b] = dp[i][a] * ph[b];
  }
  if (d_intrinsics != nullptr) {
    double* du = d_intrinsics;
    double* dv = d_intrinsics + kIntrinsicsSize;
    const double r4 = r2 * r2;
    du[kFocalLength] = s / view.pixel_pitch_x * xd;
    du[kScaleX] = f / view.pixel_pitch_x * xd;
    du[kCx] = 1.0;
    du[kCy] = 0.0;
    du[kK1] = fx * x * r2;
    du[kK2] = fx * x * r4;
    du[kP1] = fx * 2.0 * x * y;
    du[kP2] = fx * (r2 + 2.0 * x * x);
    du[kK3] = fx * x * r4 * r2;
    dv[kFocalLength] = yd / view.pixel_pitch_y;
    dv[kScaleX] = 0.0;
    dv[kCx] = 0.0;
    dv[kCy] = 1.0;
    dv[kK1] = fy * y * r2;
    dv[kK2] = fy * y * r4;
    dv[kP1] = fy * (r2 + 2.0 * y * y);
    dv[kP2] = fy * 2.0 * x * y;
    dv[kK3] = fy * y * r4 * r2;
  }
  return true;
}

class PointReprojectionCost {
 public:
  static constexpr int kNumResiduals = 2;
  static constexpr int kResiduals = kNumResiduals;  // ViewCost's fixed size

  PointReprojectionCost(const Eigen::Vector3d& point_landmark, const Eigen::Vector2d& observed_uv,
                        double sigma_px)
      : point_(point_landmark), observed_(observed_uv), inv_sigma_(1.0 / sigma_px) {}

  int num_residuals() const { return kNumResiduals; }

  // The residual on any scalar (the autodiff reference, ChainedCost).
  template <typename T>
  bool Residuals(const T* intrinsics, const ViewGeometry& view,
                 const Eigen::Matrix<T, 4, 4>& camera_from_landmark, T* residuals) const {
    const Eigen::Matrix<T, 3, 1> p = TransformPoint(camera_from_landmark, point_);
    Eigen::Matrix<T, 2, 1> uv;
    // Behind the camera: the step is rejected (seeds are checked beforehand).
    if (!CameraFromBlock(intrinsics, view).Project(p, &uv)) return false;
    residuals[0] = (uv.x() - T(observed_.x())) * T(inv_sigma_);
    residuals[1] = (uv.y() - T(observed_.y())) * T(inv_sigma_);
    return true;
  }

  // The residual and its derivatives by hand (the header's formulas).
  bool Evaluate(const double* k, const ViewGeometry& view, const Matrix34d& c, double* residuals,
                double* d_chain, double* d_intrinsics) const {
    Eigen::Vector2d uv;
    if (!ProjectWithDerivatives(k, view, c, point_, &uv, d_chain, d_intrinsics)) return false;
    residuals[0] = (uv.x() - observed_.x()) * inv_sigma_;
    residuals[1] = (uv.y() - observed_.y()) * inv_sigma_;
    if (d_chain != nullptr) {
      for (int i = 0; i < 24; ++i) d_chain[i] *= inv_sigma_;
    }
    if (d_intrinsics != nullptr) {
      for (int i = 0; i < 2 * kIntrinsicsSize; ++i) d_intrinsics[i] *= inv_sigma_;
    }
    return true;
  }

  // One feature's own residual block (a view's points share one:
  // ViewCost<PointReprojectionCost>::Create with all of them).
  static ceres::CostFunction* Create(const ViewGeometry& view, const Eigen::Vector3d& point_landmark,
                                     const Eigen::Vector2d& observed_uv, double sigma_px) {
    return ViewCost<PointReprojectionCost>::Create(view, {PointReprojectionCost(point_landmark, observed_uv, sigma_px)});
  }

 private:
  Eigen::Vector3d point_;
  Eigen::Vector2d observed_;
  double inv_sigma_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COSTS_POINT_REPROJECTION_COST_H_

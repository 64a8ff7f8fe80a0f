// Conic residual of the joint refinement: the Sampson distance (px) of every
// edge point of an imaged circle or sphere to the conic the current estimate
// predicts (paper section 5, eqs. 27-29), whitened by the pixel sigma.
//
// The conic is the pinhole image of the circle (or the sphere's occluding
// contour), so each observed (distorted) edge pixel is first undistorted with
// the current intrinsics, inside the cost, by fixed-point iteration; the
// iteration converges to the exact undistorted point and, being on Jets,
// carries the implicit derivatives too. In normalised coordinates m = (x, y, 1)
// the conic is
//   circle: Q_n = A^T diag(1, 1, -r^2) A,  A = adj(H), H = [e1 e2 c]   (eq. 28)
//   sphere: Q_n = (|c|^2 - r^2) I - c c^T
// (c, e1, e2 in the camera frame; adj keeps the sign fixed since
// det(H)^2 > 0), and the Sampson distance in pixels is
//   m^T Q_n m / (2 |(g_x / fx, g_y / fy)|),  g = Q_n m,
// i.e. the first-order distance to the pixel conic K^-T Q_n K^-1.
//
// Derivatives: by Jets of camera_from_landmark and the intrinsics
// (FeatureDerivativesByJets, estimation/refine/chain.h), inside the view's
// residual block (estimation/refine/costs/view_cost.h); one feature is one
// conic with all its edge points.
#ifndef ACTIVECAL_ESTIMATION_REFINE_COSTS_CONIC_SAMPSON_COST_H_
#define ACTIVECAL_ESTIMATION_REFINE_COSTS_CONIC_SAMPSON_COST_H_

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/cost_function.h>

#include "estimation/refine/chain.h"
#include "estimation/refine/costs/view_cost.h"

namespace activecal {

class ConicSampsonCost {
 public:
  // A circle: centre, unit normal and radius in the landmark frame.
  static ConicSampsonCost Circle(const Eigen::Vector3d& center, const Eigen::Vector3d& normal,
                                 double radius, std::vector<Eigen::Vector2d> edge,
                                 double sigma_px) {
    ConicSampsonCost c;
    c.is_sphere_ = false;
    c.center_ = center;
    const Eigen::Vector3d n = normal.normalized();
    // Any orthonormal basis of the circle's plane.
    const Eigen::Vector3d helper =
        std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    c.e1_ = n.cross(helper).normalized();
    c.e2_ = n.cross(c.e1_);
    c.radius_ = radius;
    c.edge_ = std::move(edge);
    c.inv_sigma_ = 1.0 / sigma_px;
    return c;
  }
  static ConicSampsonCost Sphere(const Eigen::Vector3d& center, double radius,
                                 std::vector<Eigen::Vector2d> edge, double sigma_px) {
    ConicSampsonCost c;
    c.is_sphere_ = true;
    c.center_ = center;
    c.radius_ = radius;
    c.edge_ = std::move(edge);
    c.inv_sigma_ = 1.0 / sigma_px;
    return c;
  }

  static constexpr int kResiduals = Eigen::Dynamic;  // one per edge point
  int num_residuals() const { return static_cast<int>(edge_.size()); }

  bool Evaluate(const double* intrinsics, const ViewGeometry& view, const Matrix34d& camera_from_landmark,
                double* residuals, double* d_chain, double* d_intrinsics) const {
    return FeatureDerivativesByJets(*this, intrinsics, view, camera_from_landmark, num_residuals(), residuals,
                                    d_chain, d_intrinsics);
  }

  template <typename T>
  bool Residuals(const T* intrinsics, const ViewGeometry& view,
                 const Eigen::Matrix<T, 4, 4>& camera_from_landmark, T* residuals) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    using Mat3 = Eigen::Matrix<T, 3, 3>;
    const CameraT<T> camera = CameraFromBlock(intrinsics, view);
    const Vec3 c = TransformPoint(camera_from_landmark, center_);
    if (!(c.z() > T(0.0))) return false;
    Mat3 q;
    if (is_sphere_) {
      q = (c.squaredNorm() - T(radius_ * radius_)) * Mat3::Identity() - c * c.transpose();
    } else {
      const Mat3 r = camera_from_landmark.template topLeftCorner<3, 3>();
      const Vec3 h1 = r * e1_.cast<T>(), h2 = r * e2_.cast<T>();
      Mat3 a;
      a.row(0) = h2.cross(c).transpose();
      a.row(1) = c.cross(h1).transpose();
      a.row(2) = h1.cross(h2).transpose();
      Eigen::Matrix<T, 3, 1> diag(T(1.0), T(1.0), T(-radius_ * radius_));
      q = a.transpose() * diag.asDiagonal() * a;
    }
    const T fx = camera.fx(), fy = camera.fy();
    for (size_t i = 0; i < edge_.size(); ++i) {
      // Distorted normalised coordinates, then undistort by fixed point.
      const T xd = (T(edge_[i].x()) - camera.cx) / fx;
      const T yd = (T(edge_[i].y()) - camera.cy) / fy;
      T x = xd, y = yd;
      for (int it = 0; it < kUndistortIterations; ++it) {
        T dxd, dyd;
        camera.Distort(x, y, &dxd, &dyd);
        x = x - (dxd - xd);
        y = y - (dyd - yd);
      }
      const Vec3 m(x, y, T(1.0));
      const Vec3 g = q * m;
      const T algebraic = m.dot(g);
      const T gx = g.x() / fx, gy = g.y() / fy;
      const T grad = T(2.0) * sqrt(gx * gx + gy * gy);
      if (!(grad > T(0.0))) return false;
      residuals[i] = algebraic / grad * T(inv_sigma_);
    }
    return true;
  }

  // One conic's own residual block (a view's conics share one:
  // ViewCost<ConicSampsonCost>::Create with all of them).
  static ceres::CostFunction* Create(const ViewGeometry& view, const ConicSampsonCost& feature) {
    return ViewCost<ConicSampsonCost>::Create(view, {feature});
  }

 private:
  // Fixed-point undistortion x <- x - (distort(x) - x_d): a contraction for
  // the moderate distortion of real lenses; 20 steps reach 1e-15 for
  // |k1 r^2| ~ 0.1.
  static constexpr int kUndistortIterations = 20;
  ConicSampsonCost() = default;
  bool is_sphere_ = false;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d e1_ = Eigen::Vector3d::UnitX(), e2_ = Eigen::Vector3d::UnitY();
  double radius_ = 0.0;
  std::vector<Eigen::Vector2d> edge_;
  double inv_sigma_ = 1.0;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COSTS_CONIC_SAMPSON_COST_H_

// Distance of one edge point to the image of a circle of known radius, as a
// Ceres cost (paper section 5, eqs. 27-29): the first-order geometric
// (Sampson) distance of the pixel to the image conic
//   Q = K^-T C K^-1,  C = (n.c)^2 I - (n.c)(n c^T + c n^T) + (|c|^2 - r^2) n n^T
// of the circle (centre c, unit normal n) moved into the observing camera
// (geometry/conic.h, CircleConeMatrix). Parameters: the centre (3) and the
// unit normal (3, on ceres::SphereManifold<3>) in a reference frame; the
// camera_from_reference pose, the pinhole (fx, fy, cx, cy) and the radius
// are constants. Edge points are undistorted pixels of that pinhole.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_EDGE_COST_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_EDGE_COST_H_

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Core>

#include "geometry/conic.h"
#include "geometry/rigid3.h"

namespace activecal {

class CircleEdgeCost {
 public:
  CircleEdgeCost(const Eigen::Vector2d& edge_px, const Eigen::Vector4d& pinhole,
                 const Rigid3d& camera_from_reference, double radius, double sigma_px)
      : edge_(edge_px),
        pinhole_(pinhole),
        rotation_(camera_from_reference.RotationMatrix()),
        translation_(camera_from_reference.translation),
        radius_(radius),
        inv_sigma_(1.0 / sigma_px) {}

  template <typename T>
  bool operator()(const T* const center, const T* const normal, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> c_ref(center);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> n_ref(normal);
    const Eigen::Matrix<T, 3, 1> c = rotation_.cast<T>() * c_ref + translation_.cast<T>();
    const Eigen::Matrix<T, 3, 1> n = rotation_.cast<T>() * n_ref;
    const Eigen::Matrix<T, 3, 3> q =
        ConeToImageConic<T>(CircleConeMatrix<T>(c, n, T(radius_)), T(pinhole_[0]),
                            T(pinhole_[1]), T(pinhole_[2]), T(pinhole_[3]));
    residual[0] = SampsonDistanceOfMatrix<T>(q, T(edge_.x()), T(edge_.y())) * inv_sigma_;
    return true;
  }

  // pinhole: (fx, fy, cx, cy); sigma_px whitens the residual.
  static ceres::CostFunction* Create(const Eigen::Vector2d& edge_px,
                                     const Eigen::Vector4d& pinhole,
                                     const Rigid3d& camera_from_reference, double radius,
                                     double sigma_px) {
    return new ceres::AutoDiffCostFunction<CircleEdgeCost, 1, 3, 3>(
        new CircleEdgeCost(edge_px, pinhole, camera_from_reference, radius, sigma_px));
  }

 private:
  Eigen::Vector2d edge_;
  Eigen::Vector4d pinhole_;
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d translation_;
  double radius_;
  double inv_sigma_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_EDGE_COST_H_

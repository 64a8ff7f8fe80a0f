// Point reprojection residual of the joint refinement: the observed pixel of
// a landmark point minus its projection through the full camera model (paper
// eqs. 1-5) along the chain of eqs. 6-8 (estimation/refine/chain.h), divided
// by the pixel sigma so that its unit is sigmas.
#ifndef ACTIVECAL_ESTIMATION_REFINE_COSTS_POINT_REPROJECTION_COST_H_
#define ACTIVECAL_ESTIMATION_REFINE_COSTS_POINT_REPROJECTION_COST_H_

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "estimation/refine/chain.h"

namespace activecal {

class PointReprojectionCost {
 public:
  static constexpr int kNumResiduals = 2;

  PointReprojectionCost(const Eigen::Vector3d& point_landmark, const Eigen::Vector2d& observed_uv,
                        double sigma_px)
      : point_(point_landmark), observed_(observed_uv), inv_sigma_(1.0 / sigma_px) {}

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

  // The cost over the blocks of ChainedCost (bundle_chain.h).
  static ceres::CostFunction* Create(const ViewGeometry& view, const Eigen::Vector3d& point_landmark,
                                     const Eigen::Vector2d& observed_uv, double sigma_px) {
    return ChainedCost<PointReprojectionCost>::Create(
        view, PointReprojectionCost(point_landmark, observed_uv, sigma_px), kNumResiduals);
  }

 private:
  Eigen::Vector3d point_;
  Eigen::Vector2d observed_;
  double inv_sigma_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COSTS_POINT_REPROJECTION_COST_H_

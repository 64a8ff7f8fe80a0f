// Odometry prior on a planar station's base pose (x, y, theta): the pose
// minus the odometry reading, whitened by the odometry sigmas, the heading
// difference wrapped into (-pi, pi].
#ifndef ACTIVECAL_ESTIMATION_REFINE_COSTS_ODOMETRY_PRIOR_COST_H_
#define ACTIVECAL_ESTIMATION_REFINE_COSTS_ODOMETRY_PRIOR_COST_H_

#include <cmath>

#include <ceres/autodiff_cost_function.h>

#include "estimation/refine/chain.h"
#include "geometry/rigid3.h"

namespace activecal {

class OdometryPriorCost {
 public:
  OdometryPriorCost(const Pose2d& odometry, double sigma_xy_m, double sigma_theta_rad)
      : odometry_(odometry), inv_sigma_xy_(1.0 / sigma_xy_m), inv_sigma_theta_(1.0 / sigma_theta_rad) {}

  template <typename T>
  bool operator()(const T* station, T* residuals) const {
    using std::atan2;
    using std::cos;
    using std::sin;
    residuals[0] = (station[0] - T(odometry_.x)) * T(inv_sigma_xy_);
    residuals[1] = (station[1] - T(odometry_.y)) * T(inv_sigma_xy_);
    // atan2(sin, cos) wraps smoothly (no branch on the value).
    const T d = station[2] - T(odometry_.theta);
    residuals[2] = atan2(sin(d), cos(d)) * T(inv_sigma_theta_);
    return true;
  }

  static ceres::CostFunction* Create(const Pose2d& odometry, double sigma_xy_m,
                                     double sigma_theta_rad) {
    return new ceres::AutoDiffCostFunction<OdometryPriorCost, 3, kPlanarStationSize>(
        new OdometryPriorCost(odometry, sigma_xy_m, sigma_theta_rad));
  }

 private:
  Pose2d odometry_;
  double inv_sigma_xy_;
  double inv_sigma_theta_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COSTS_ODOMETRY_PRIOR_COST_H_

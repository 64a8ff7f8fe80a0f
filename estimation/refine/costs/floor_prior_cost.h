// Floor prior on a spatial station's base pose (a full SE(3) base held near
// the floor): a mobile base on a level
// floor has its origin at the floor's height and its z axis vertical, up to
// the floor's unevenness and the suspension's give. Three residuals, each
// whitened by its sigma:
//   (t_z - floor_height) / sigma_height,
//   (R e_z)_x / sigma_tilt, (R e_z)_y / sigma_tilt,
// where R e_z is the base's z axis in the world (zero horizontal components
// when level; for small tilts they are the roll and pitch angles in radians).
// x, y and the heading stay free: the prior says nothing about them.
#ifndef ACTIVECAL_ESTIMATION_REFINE_COSTS_FLOOR_PRIOR_COST_H_
#define ACTIVECAL_ESTIMATION_REFINE_COSTS_FLOOR_PRIOR_COST_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include "estimation/refine/chain.h"

namespace activecal {

class FloorPriorCost {
 public:
  FloorPriorCost(double floor_height_m, double sigma_height_m, double sigma_tilt_rad)
      : floor_height_(floor_height_m), inv_sigma_height_(1.0 / sigma_height_m), inv_sigma_tilt_(1.0 / sigma_tilt_rad) {}

  // station: a pose block (w, x, y, z quaternion, then translation).
  template <typename T>
  bool operator()(const T* station, T* residuals) const {
    T r[9];
    ceres::QuaternionToRotation(station, r);  // row-major, normalising
    residuals[0] = (station[6] - T(floor_height_)) * T(inv_sigma_height_);
    residuals[1] = r[2] * T(inv_sigma_tilt_);  // R(0, 2)
    residuals[2] = r[5] * T(inv_sigma_tilt_);  // R(1, 2)
    return true;
  }

  static ceres::CostFunction* Create(double floor_height_m, double sigma_height_m, double sigma_tilt_rad) {
    return new ceres::AutoDiffCostFunction<FloorPriorCost, 3, kPoseBlockSize>(
        new FloorPriorCost(floor_height_m, sigma_height_m, sigma_tilt_rad));
  }

 private:
  double floor_height_;
  double inv_sigma_height_;
  double inv_sigma_tilt_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COSTS_FLOOR_PRIOR_COST_H_

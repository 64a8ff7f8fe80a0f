// How well the robot's motion determines the hand-eye translation, before
// any noise: the classic hand-eye condition (Tsai and Lenz 1989; Park and
// Martin 1994: AX = XB needs rotations about two non-parallel axes, and
// the translation's error grows as 1 / sin of the rotation) applied to the
// frame chain of Jin, Park and Lee, world_from_camera = world_from_base *
// base_from_hand * hand_from_camera (eq. 4's chain).
//
// At one station, a change dt of hand_from_camera's translation moves view
// i's camera by R_i dt (R_i: base_from_hand's rotation); the station's
// world_from_base absorbs the part common to all views (all of it for a
// spatial base, the horizontal part for a planar one). What is left is
// the information about dt:
//   G = sum_s sum_i |R_i dt - mean|^2 = dt^T (sum_s n_s (I - Rbar_s^T P Rbar_s)) dt,
// Rbar_s the mean rotation of station s, P the part the base absorbs
// (identity, or the horizontal projector). Per view and for a spatial base,
// 2 G / n is the mean squared chord |R_i u - R_j u|^2 = 4 sin^2(theta_ij / 2)
// |a_ij x u|^2 over pairs of views: the translation direction u is seen
// through an "effective rotation" phi(u) = 2 asin(sqrt(2 G(u) / n) / 2).
// Small rotations, or rotations about one axis only (u along it), leave
// phi small there: the hand-eye translation along u rests on the images'
// depth and the intrinsics alone, and any error in them moves it.
//
// The rotations come from the robot (base_from_hand of every view, by
// forward kinematics for joint datasets), so this holds whatever the
// images say. For eye-to-hand datasets (base_from_hand stored as the
// hand's inverse, datasets/FORMAT.md) the same holds for base_from_camera,
// along the base's axes.
#ifndef ACTIVECAL_ESTIMATION_REFINE_MOTION_STRENGTH_H_
#define ACTIVECAL_ESTIMATION_REFINE_MOTION_STRENGTH_H_

#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"

namespace activecal {

struct MotionStrength {
  bool computed = false;  // false: no station with two views (a planar base: with one)
  int pairs = 0;          // pairs of views at the same station (statistics of the first 2000 views of each)
  // Relative rotation angles between views of one station (rad).
  double max_relative_rad = 0.0;
  double median_relative_rad = 0.0;
  // phi(u) of the header along G's eigenvectors, weakest first (rad), and
  // those directions (columns; in the hand frame, the base's for
  // eye-to-hand).
  Eigen::Vector3d effective_rad = Eigen::Vector3d::Zero();
  Eigen::Matrix3d directions = Eigen::Matrix3d::Identity();
};

// `rotations_by_station[s]`: base_from_hand rotation of every view of
// station s. `planar_base`: the base absorbs only horizontal offsets.
MotionStrength AnalyzeMotionStrength(const std::vector<std::vector<Eigen::Matrix3d>>& rotations_by_station,
                                     bool planar_base);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_MOTION_STRENGTH_H_

// The hand-eye transform in closed form from relative motions, AX = XB
// (Park and Martin, "Robot Sensor Calibration: Solving AX = XB on the
// Euclidean Group", 1994), pooled over every pair of views taken at one
// station (the base stands still, so only the arm moved):
//
//   A = hand_j_from_hand_i     = base_from_hand_j^-1 base_from_hand_i  (forward kinematics)
//   B = camera_j_from_camera_i = world_from_camera_j^-1 world_from_camera_i (the views' poses)
//   X = hand_from_camera,  A X = X B.
//
// Rotation: R_A = R_X R_B R_X^T, so the rotation vectors satisfy
// alpha = R_X beta; R_X is the orthogonal Procrustes solution over all pairs
// (SVD of M = sum alpha beta^T). Translation: (R_A - I) t_X = R_X t_B - t_A,
// stacked over the pairs, least squares.
//
// Degenerate motion is named, not hidden: when the relative rotations are
// too small, or all share one axis, the rotation about that axis (and the
// translation along it) cannot be determined; that part keeps the nominal
// value and the solution says so.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_HAND_EYE_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_HAND_EYE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct MotionPair {
  Rigid3d hand_motion;    // A = hand_j_from_hand_i
  Rigid3d camera_motion;  // B = camera_j_from_camera_i
};

struct HandEyeOptions {
  // Pairs whose hand rotates less than this (rad) carry no rotation
  // information worth the camera poses' noise: left out of the rotation.
  double min_pair_rotation_rad = 0.02;
  // The rotation axes of the pairs must spread over at least this angle
  // (rad) in two directions for the rotation to be determined about every
  // axis (the second singular value of the axis scatter, relative).
  double min_axis_spread = 0.05;
  Status Validate() const;
};

struct HandEyeSolution {
  Rigid3d hand_from_camera;
  bool rotation_determined = false;     // about every axis
  bool translation_determined = false;  // along every axis
  int pairs_used = 0;                   // pairs with enough rotation
  // Why part of it kept the nominal value (empty when everything is
  // determined), in words a user can act on.
  std::string degenerate;
  // Consistency: RMS over the pairs of the rotation residual angle (rad)
  // and of the translation residual (m) at the solution.
  double rotation_rms_rad = 0.0;
  double translation_rms_m = 0.0;
};

// Fails only for invalid options or no usable pair at all; a degenerate but
// usable set of motions gives a solution with `degenerate` filled in.
StatusOr<HandEyeSolution> SolveHandEye(const std::vector<MotionPair>& pairs, const Rigid3d& nominal,
                                       const HandEyeOptions& options = {});

// The same from LOCATED POINTS instead of full camera poses: every view's
// camera-frame position p_ik of landmark point k (from its own pose, or a
// round object's centre), with the arm's base_from_hand_i; at one station
// all views see point k at one unknown base position b_k:
//
//   base_from_hand_i (X p_ik) = b_k,    X = hand_from_camera,
//
// linear in (R_X, t_X, every b_k). The b_k are eliminated (a Schur
// complement per station and point), leaving 12 unknowns; R_X is then
// projected onto SO(3) and t_X re-solved with it. Far from a small landmark
// a view's own pose is poor in its rotation (weak perspective) but good in
// where the landmark's points are, across the line of sight: each point's
// component along its ray is given the weight `depth_weight` (0..1) against
// 1 across it. Needs no station pose, so it works where AX = XB on poses
// fails for lack of perspective.
struct LocatedPointView {
  int station = 0;
  Rigid3d base_from_hand;
  std::vector<int> point_ids;                 // landmark point (or object) ids
  std::vector<Eigen::Vector3d> camera_points;  // p_ik, camera frame
};
struct LocatedHandEyeOptions {
  double depth_weight = 0.01;
  // The 9 x 9 rotation block's smallest singular value (of the column-scaled
  // system) below this fraction of its largest: the rotation is not
  // determined, the nominal one is kept.
  double rank_tolerance = 1e-9;
  Status Validate() const;
};
StatusOr<HandEyeSolution> SolveHandEyeFromLocatedPoints(const std::vector<LocatedPointView>& views,
                                                        const Rigid3d& nominal,
                                                        const LocatedHandEyeOptions& options = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_HAND_EYE_H_

// A station's base pose in closed form from ALL its postures at once.
//
// Beyond the paper: far from a small landmark one view cannot separate the
// focal length from the distance, and its pose is metres off; but every
// posture's camera_from_base = inverse(base_from_hand(q) * hand_from_camera)
// is known through the arm (eqs. 6-8), so the station's views form one
// generalized camera whose centres are up to the arm's reach apart. Each
// feature constrains the one unknown base_from_landmark (R, t) linearly,
// with p_c = R_cb (R P + t) + t_cb the feature's landmark point P in camera c:
//   a point seen along the ray r = (x, y, 1):  (x e3 - e1)^T p_c = 0 and
//                                              (y e3 - e2)^T p_c = 0,
//   a line's end point P in the plane n through the camera centre and the
//   image line:                                 n^T p_c = 0,
//   a round object's centre located in the camera frame (eqs. 27-29):
//                                              p_c = c_c, and for a circle
//   its normal:                                 R_cb R n = n_c.
// These are homogeneous in (R, t, 1), so the rotation comes from the
// homogeneous least-squares solution (its scale is free), projected onto
// SO(3) (planar landmarks: its two in-plane columns, the third their cross
// product); then, with R fixed, t from the same equations, inhomogeneous.
// A planar base (x, y, theta on the floor) has 3 unknowns: with
// c = cos theta, s = sin theta the base point of a world point X is
// (c X1 + s X2 + e, -s X1 + c X2 + g, X3), linear in (c, s, e, g), so the
// same two steps give theta, then (e, g) and x, y.
// Rows are weighted by 1 / depth (one re-solve at the first solution's
// depths), which turns the algebraic residuals into image-plane ones.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_STATION_POSE_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_STATION_POSE_H_

#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "geometry/status.h"
#include "kinematics/frame_chain.h"

namespace activecal {

// The features of one station's views, in the cameras' frames.
struct StationFeatures {
  std::vector<Rigid3d> camera_from_base;  // per view
  struct Ray {
    int view = 0;
    Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();  // (x/z, y/z, 1), undistorted
    Eigen::Vector3d landmark_point = Eigen::Vector3d::Zero();
  };
  struct PlanePoint {
    int view = 0;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, of the plane through the centre
    Eigen::Vector3d landmark_point = Eigen::Vector3d::Zero();
  };
  struct Located {
    int view = 0;
    Eigen::Vector3d camera_point = Eigen::Vector3d::Zero();
    Eigen::Vector3d landmark_point = Eigen::Vector3d::Zero();
    bool has_normal = false;  // a circle's normal, both frames, unit
    Eigen::Vector3d camera_normal = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d landmark_normal = Eigen::Vector3d::UnitZ();
  };
  std::vector<Ray> rays;
  std::vector<PlanePoint> plane_points;
  std::vector<Located> located;
};

struct StationPoseOptions {
  // Singular values below this fraction of the largest count as zero (the
  // features do not determine the pose).
  double rank_tolerance = 1e-10;
  // Re-solve once with rows weighted by 1 / depth.
  bool depth_weighting = true;
  // Rows well enough conditioned (smallest singular value ratio 1e-2 or
  // more) are solved through their Gram matrix A^T A: the QR's answer to
  // 1e-12 or better (eps x cond^2), at a fifth of its time; the QR decides
  // the others (rank deficiency, near-degenerate geometry). false: always
  // the QR.
  bool gram_when_well_conditioned = true;
  Status Validate() const;
};

struct StationPoseSolution {
  Rigid3d world_from_base;
  int num_rows = 0;
  // Whether the rotation's homogeneous least squares was solved through the
  // Gram matrix (StationPoseOptions::gram_when_well_conditioned), not the QR.
  bool by_gram = false;
};

// world_from_base of the station; planar bases stay on the floor. Fails when
// the features do not determine it or put the landmark behind the cameras.
StatusOr<StationPoseSolution> SolveStationPose(const StationFeatures& features, const Rigid3d& world_from_landmark,
                                               BaseType base, const StationPoseOptions& options = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_STATION_POSE_H_

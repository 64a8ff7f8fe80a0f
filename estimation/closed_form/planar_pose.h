// A view's pose from points of a planar landmark with known intrinsics, in
// closed form: Infinitesimal Plane-based Pose Estimation (IPPE; Collins and
// Bartoli, "Infinitesimal Plane-Based Pose Estimation", IJCV 109(3), 2014,
// Algorithm 1), the method of OpenCV's SOLVEPNP_IPPE, without its per-call
// matrix allocations: the closed form's one-dimensional searches solve every
// view's pose again at each trial camera, and OpenCV's call was 40 % of the
// bundled corridor's run.
//
// With the landmark's points moved into their plane (z = 0, centred) and the
// homography H from that plane to the normalised image points (the
// normalised DLT, planar_intrinsics.h), the rotation solves
//   J = B^-1-free part of the Jacobian of H at the plane's origin,
//   v = H (0, 0) (the origin's image), R_v the rotation taking z to (v, 1),
//   A = B^-1 J with B = [I | -v] R_v[:, 0:2], gamma = sigma_max(A),
//   R = R_v [[A / gamma, +-b], [c^T, ...]]   (two solutions, mirror images),
// and each rotation's translation is the linear least squares of the
// points' projection equations q_i (r3^T X_i + t_z) = r12^T X_i + t_xy.
// Both solutions are returned, the lower reprojection error first: with few
// points or a far landmark the second can be the right one.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_PLANAR_POSE_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_PLANAR_POSE_H_

#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct PlanarPoseSolution {
  Rigid3d camera_from_landmark;
  // RMS of the normalised image residuals (x/z, y/z units, not pixels).
  double rms = 0.0;
};

// `landmark`: >= 4 coplanar points (no three collinear) in the landmark's
// frame; `normalized`: their images as (x/z, y/z), undistorted. Fails, saying
// why, when the points are not coplanar (relative to their spread: the
// smallest scatter eigenvalue above 1e-10 of the largest), too few, collinear,
// or give no finite pose.
StatusOr<std::vector<PlanarPoseSolution>> SolvePlanarPose(const std::vector<Eigen::Vector3d>& landmark,
                                                          const std::vector<Eigen::Vector2d>& normalized);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_PLANAR_POSE_H_

// Intrinsics from several views of a planar landmark in closed form (Zhang,
// "A Flexible New Technique for Camera Calibration", IEEE PAMI 2000, sec.
// 3.1): every view's homography H = K [r1 r2 t] (landmark plane z = 0 to
// pixels) gives two linear constraints on B = K^-T K^-1,
//   h1^T B h2 = 0,   h1^T B h1 = h2^T B h2,
// so that the views' homographies together give K. Zero skew. Solved in
// coordinates normalised by the nominal camera (K = K_nominal K'), which
// keeps the system well conditioned.
//
// Two forms, picked by what the data determine: all four of fx, fy, cx, cy
// (B has 5 unknowns up to scale: >= 3 views in general position), or fx, fy
// with the nominal principal point (2 unknowns: >= 2 views). Views that are
// nearly fronto-parallel, or far from a small landmark (weak perspective:
// h31, h32 -> 0), determine neither; the solver says so instead of
// returning noise.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_PLANAR_INTRINSICS_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_PLANAR_INTRINSICS_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "geometry/status.h"

namespace activecal {

// One view: points of the landmark plane (its own 2-D coordinates) and their
// undistorted pixels.
struct PlanarView {
  std::vector<Eigen::Vector2d> plane;
  std::vector<Eigen::Vector2d> uv;
};

// The homography plane -> pixels by the normalised DLT (Hartley), >= 4
// points no three collinear; H(2, 2) scaled to 1 where possible.
StatusOr<Eigen::Matrix3d> PlaneHomography(const PlanarView& view);

struct PlanarIntrinsicsOptions {
  // The system's second-smallest singular value must exceed this fraction of
  // its largest for the four-parameter form (the smallest belongs to the
  // solution), and the two-parameter form's condition number stay below
  // 1 / this.
  double min_relative_singular_value = 1e-3;
  // Estimates outside [1/this, this] x nominal focal are refused as implausible.
  double max_focal_ratio = 3.0;
  Status Validate() const;
};

struct PlanarIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // px
  bool principal_point_estimated = false;
  int views_used = 0;
  std::string form;  // "fx, fy, cx, cy" or "fx, fy (nominal principal point)"
};

// Fails, saying why, when the views determine neither form.
StatusOr<PlanarIntrinsics> PlanarIntrinsicsFromViews(const std::vector<PlanarView>& views, const Camera& nominal,
                                                     const PlanarIntrinsicsOptions& options = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_PLANAR_INTRINSICS_H_

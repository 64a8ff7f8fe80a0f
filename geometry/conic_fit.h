// Fitting an image conic (paper section 5, eqs. 27-29) to edge points.
//
// Two closed forms, both on Hartley-normalised points (centroid at the
// origin, mean distance sqrt(2)) and denormalised after, Q = T^T Q' T:
//
//  * FitConicAlgebraic: the algebraic least squares of Zhang's tutorial
//    (Z. Zhang, "Parameter estimation techniques: a tutorial with application
//    to conic fitting", Image and Vision Computing 15, 1997, section 3):
//    minimise sum_i (p^T x_i)^2 over the 6 coefficients p of eq. (27)
//    subject to |p| = 1; p is the right singular vector of the design matrix
//    [u^2 uv v^2 u v 1] with the smallest singular value. It fits any conic;
//    a result that is not an ellipse is reported as such.
//
//  * FitEllipseDirect: the ellipse-specific direct fit of Fitzgibbon, Pilu
//    and Fisher ("Direct least square fitting of ellipses", PAMI 21, 1999),
//    minimising the same algebraic error subject to 4AC - B^2 = 1, in the
//    numerically stable form of Halir and Flusser ("Numerically stable direct
//    least squares fitting of ellipses", WSCG 1998): the design matrix is
//    split into its quadratic and linear parts, the linear coefficients are
//    eliminated, and the 3x3 reduced eigenproblem M a1 = lambda a1 keeps the
//    one eigenvector with 4 a0 a2 - a1^2 > 0.
//
// The geometric refinement (orthogonal distances, Ceres) lives in
// estimation/closed_form/conic_refine.h: geometry/ links no Ceres.
#ifndef ACTIVECAL_GEOMETRY_CONIC_FIT_H_
#define ACTIVECAL_GEOMETRY_CONIC_FIT_H_

#include <vector>

#include <Eigen/Core>

#include "geometry/conic.h"
#include "geometry/status.h"

namespace activecal {

struct ConicFitOptions {
  // Points are collinear when the smaller principal spread of the
  // (normalised) points is below this fraction of the larger one.
  double collinear_tolerance = 1e-9;
  // The points do not determine a conic (too few distinct points, or on a
  // degenerate configuration) when the second smallest singular value of the
  // normalised design matrix is below this fraction of the largest.
  double rank_tolerance = 1e-12;
  Status Validate() const {
    if (!(collinear_tolerance >= 0.0 && rank_tolerance >= 0.0)) {
      return Status::Error("collinear_tolerance and rank_tolerance must be >= 0");
    }
    return Status::Ok();
  }
};

struct ConicFitSummary {
  Conic conic;             // normalised (see conic.h)
  EllipseParams ellipse;   // the same curve as centre, axes, angle
  int num_points = 0;
  double rms_sampson_px = 0.0;  // RMS first-order geometric distance of the points
};

// Minimum number of points: a conic has 5 degrees of freedom.
constexpr int kMinConicPoints = 5;

// Zhang's algebraic least squares, |p| = 1. Fails (with a Status) on fewer
// than 5 points, non-finite coordinates, collinear points, points that do not
// determine a conic, or a best-fitting conic that is not a real ellipse.
StatusOr<ConicFitSummary> FitConicAlgebraic(const std::vector<Eigen::Vector2d>& points,
                                            const ConicFitOptions& options = {});

// Fitzgibbon's direct ellipse fit (Halir-Flusser form). Fails on the same
// inputs as FitConicAlgebraic and when the reduced eigenproblem yields no
// eigenvector satisfying the ellipse constraint (numerically degenerate data).
StatusOr<ConicFitSummary> FitEllipseDirect(const std::vector<Eigen::Vector2d>& points,
                                           const ConicFitOptions& options = {});

// RMS Sampson distance of the points to a conic (pixels).
double RmsSampsonDistance(const Conic& conic, const std::vector<Eigen::Vector2d>& points);

}  // namespace activecal

#endif  // ACTIVECAL_GEOMETRY_CONIC_FIT_H_

// Geometric refinement of an ellipse fitted to edge points (paper section 5,
// eqs. 27-29): minimises the sum of squared orthogonal point-to-ellipse
// distances with Ceres, over the ellipse (centre, semi-axes, angle) and one
// latent foot-point angle per edge point (estimation/closed_form/ellipse_point_cost.h).
// The latent angles are eliminated by the Schur complement (DENSE_SCHUR with
// the angles first), so each iteration costs a 5x5 solve.
//
// Gauge: a circle (a = b) leaves the angle free; Levenberg-Marquardt's
// damping keeps the step finite and the result is canonicalised (a >= b,
// angle in (-pi/2, pi/2]) afterwards, so nothing is fixed by hand.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_CONIC_REFINE_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_CONIC_REFINE_H_

#include <array>
#include <memory>
#include <vector>

#include <ceres/problem.h>
#include <Eigen/Core>

#include "geometry/conic.h"
#include "geometry/conic_fit.h"
#include "geometry/status.h"

namespace activecal {

struct ConicRefineOptions {
  double sigma_px = 1.0;          // edge point standard deviation: residuals are whitened by it
  double huber_sigmas = 0.0;      // > 0: Huber loss at this many sigmas (outlying edge points)
  int max_iterations = 100;       // Levenberg-Marquardt iterations
  double function_tolerance = 1e-14;
  double gradient_tolerance = 1e-16;
  double parameter_tolerance = 1e-14;
  double min_semi_axis_px = 1e-6;  // lower bound on a, b
  ConicFitOptions fit;            // for the closed-form start of FitEllipseGeometric
  Status Validate() const {
    if (!(sigma_px > 0.0 && huber_sigmas >= 0.0 && max_iterations > 0 && min_semi_axis_px > 0.0)) {
      return Status::Error("sigma_px and min_semi_axis_px must be > 0, huber_sigmas >= 0, max_iterations > 0");
    }
    return fit.Validate();
  }
};

struct ConicRefineSummary {
  EllipseParams ellipse;   // canonical: a >= b, angle in (-pi/2, pi/2]
  Conic conic;             // the same, normalised
  double initial_rms_px = 0.0;  // RMS orthogonal distance of the start
  double final_rms_px = 0.0;    // and of the result
  int iterations = 0;
  bool converged = false;  // Ceres reported CONVERGENCE (not just an iteration limit)
};

// The problem: parameter blocks owned here, residual blocks in `problem`.
struct EllipseRefineProblem {
  std::array<double, 5> ellipse{};  // cx, cy, a, b, angle
  std::vector<double> phi;          // one latent angle per edge point
  std::vector<Eigen::Vector2d> points;
  ceres::Problem problem;
};

// Builds the problem from a starting ellipse; each latent angle starts at
// the point's eccentric anomaly in the starting ellipse's frame.
StatusOr<std::unique_ptr<EllipseRefineProblem>> BuildEllipseRefineProblem(
    const std::vector<Eigen::Vector2d>& points, const EllipseParams& initial,
    const ConicRefineOptions& options = {});

// Solves a built problem.
StatusOr<ConicRefineSummary> SolveEllipseRefineProblem(EllipseRefineProblem* problem,
                                                       const ConicRefineOptions& options = {});

// Build + Solve from a given start.
StatusOr<ConicRefineSummary> RefineEllipse(const std::vector<Eigen::Vector2d>& points,
                                           const EllipseParams& initial,
                                           const ConicRefineOptions& options = {});

// The full geometric fit: RefineEllipse from FitEllipseDirect (Halir-Flusser)
// and, when it is an ellipse, from FitConicAlgebraic too, keeping the lower
// RMS orthogonal distance (short noisy arcs have local minima). Fails with the
// closed form's status on degenerate input.
StatusOr<ConicRefineSummary> FitEllipseGeometric(const std::vector<Eigen::Vector2d>& points,
                                                 const ConicRefineOptions& options = {});

// RMS exact orthogonal distance of the points to an ellipse (pixels).
double RmsGeometricDistance(const Conic& ellipse, const std::vector<Eigen::Vector2d>& points);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_CONIC_REFINE_H_

// The Levenberg-Marquardt settings of the closed forms' two local fits (an
// ellipse to its edge points, conic_refine.h; a circle of known radius to
// its views, circle_refine.h): serial, silent, with the caller's limits.
// Each fit then picks its own linear solver.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_LOCAL_FIT_SOLVER_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_LOCAL_FIT_SOLVER_H_

#include <ceres/solver.h>

namespace activecal {

// FitOptions has max_iterations and the three tolerances.
template <typename FitOptions>
ceres::Solver::Options LocalFitSolverOptions(const FitOptions& options) {
  ceres::Solver::Options solver;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  return solver;
}

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_LOCAL_FIT_SOLVER_H_

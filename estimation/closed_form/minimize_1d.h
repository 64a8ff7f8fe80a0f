// A derivative-free minimum of a function of one variable on an interval,
// for the closed form's searches of f and of the image centre along the
// postures (chain_closed_form.cc, step 5): Brent's method (R. P. Brent,
// "Algorithms for Minimization without Derivatives", 1973, ch. 5), golden
// section steps made superlinear by parabolic interpolation through the
// three best points.
//
// Why not the plain golden section it replaces: each evaluation there solves
// every view's pose, the hand-eye and the stations again, and the chain's
// RMS over f is smooth near its minimum, so the parabola reaches the golden
// section's 25-evaluation precision in about half the evaluations.
//
// A value that is not finite (the chain could not be solved there) is worse
// than any finite one and never enters a parabola.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_MINIMIZE_1D_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_MINIMIZE_1D_H_

#include <functional>

#include "geometry/status.h"

namespace activecal {

struct Minimize1DOptions {
  // The search stops once the minimum is bracketed to within about
  // 4 x tolerance (same units as x), or after max_evaluations.
  double tolerance = 1e-5;
  int max_evaluations = 25;

  Status Validate() const;
};

struct Minimize1DSummary {
  double x = 0.0;      // the best point evaluated
  double value = 0.0;  // its value (+inf where none was finite)
  int evaluations = 0;
  bool converged = false;  // bracketed to the tolerance (not stopped by the count)
};

// The minimum of f over [lo, hi], starting at start (clamped into it; the
// current estimate, so that a search from a good start ends early). f is
// called only inside [lo, hi]; NaN counts as +inf.
Minimize1DSummary Minimize1D(const std::function<double(double)>& f, double lo, double hi, double start,
                             const Minimize1DOptions& options);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_MINIMIZE_1D_H_

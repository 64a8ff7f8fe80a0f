#include "estimation/closed_form/minimize_1d.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glog/logging.h>

namespace activecal {

Status Minimize1DOptions::Validate() const {
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return Status::Error("tolerance must be finite and > 0");
  if (max_evaluations < 1) return Status::Error("max_evaluations must be >= 1");
  return Status::Ok();
}

Minimize1DSummary Minimize1D(const std::function<double(double)>& f, double lo, double hi, double start,
                             const Minimize1DOptions& options) {
  CHECK(options.Validate().ok()) << options.Validate().message();
  CHECK(lo <= hi) << "empty interval [" << lo << ", " << hi << "]";
  constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt 5) / 2
  const double inf = std::numeric_limits<double>::infinity();
  Minimize1DSummary out;
  const auto eval = [&](double x) {
    ++out.evaluations;
    const double v = f(x);
    return std::isnan(v) ? inf : v;
  };
  // x: the best point so far; w: the second best; v: the previous w.
  double x = std::clamp(start, lo, hi);
  double fx = eval(x);
  double w = x, v = x, fw = fx, fv = fx;
  double d = 0.0;  // this step
  double e = 0.0;  // the step before the last: a parabola must beat half of it
  const double tol = options.tolerance;
  while (out.evaluations < options.max_evaluations) {
    const double m = 0.5 * (lo + hi);
    if (std::abs(x - m) <= 2.0 * tol - 0.5 * (hi - lo)) {
      out.converged = true;
      break;
    }
    bool golden = true;
    if (std::abs(e) > tol && std::isfinite(fx) && std::isfinite(fw) && std::isfinite(fv)) {
      // The vertex of the parabola through (x, fx), (w, fw), (v, fv), as x + p / q.
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      const double before = e;
      e = d;
      // Accepted when inside the bracket and shorter than half the step
      // before last (else the parabola is not converging).
      if (std::abs(p) < std::abs(0.5 * q * before) && p > q * (lo - x) && p < q * (hi - x)) {
        d = p / q;
        const double u = x + d;
        if (u - lo < 2.0 * tol || hi - u < 2.0 * tol) d = m > x ? tol : -tol;
        golden = false;
      }
    }
    if (golden) {
      e = x >= m ? lo - x : hi - x;
      d = kGolden * e;
    }
    const double u = std::clamp(std::abs(d) >= tol ? x + d : x + (d > 0.0 ? tol : -tol), lo, hi);
    const double fu = eval(u);
    if (fu <= fx) {
      (u >= x ? lo : hi) = x;
      v = w;
      fv = fw;
      w = x;
      fw = fx;
      x = u;
      fx = fu;
    } else {
      (u < x ? lo : hi) = u;
      if (fu <= fw || w == x) {
        v = w;
        fv = fw;
        w = u;
        fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u;
        fv = fu;
      }
    }
  }
  out.x = x;
  out.value = fx;
  return out;
}

}  // namespace activecal

#include "estimation/refine/chi_square.h"

#include <cmath>

namespace activecal {

double ChiSquareQuantile(int dof, double confidence) {
  // The normal quantile by bisection on erfc.
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < confidence ? lo : hi) = mid;
  }
  const double z = 0.5 * (lo + hi), k = dof, a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

}  // namespace activecal

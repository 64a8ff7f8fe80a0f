// The chi-square distribution's upper quantile, for the likelihood-ratio
// tests of the lens model (calibration.h) and of other minima
// (global_search.h). Boost.Math has it exactly, but it is no dependency of
// this project; the approximation below is within 1 % where we use it.
#ifndef ACTIVECAL_ESTIMATION_REFINE_CHI_SQUARE_H_
#define ACTIVECAL_ESTIMATION_REFINE_CHI_SQUARE_H_

namespace activecal {

// The quantile with `dof` degrees of freedom at `confidence`, by the
// Wilson-Hilferty cube-root normal approximation (1 degree of freedom at
// 99.9 %: 10.9 against 10.83; 3 at 99 %: 11.35 against 11.34).
double ChiSquareQuantile(int dof, double confidence);

// The smallest a-posteriori variance factor a likelihood-ratio test divides
// by, (1e-3)^2 (a thousandth of the sigmas assumed): on exact data (residuals
// at 1e-12 px) the measured factor is rounding noise, and a rounding error's
// cost difference would be a huge ratio (a lens model "called for", minima
// a rounding error apart counted as distinct or lower).
constexpr double kMinVarianceFactor = 1e-6;

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_CHI_SQUARE_H_

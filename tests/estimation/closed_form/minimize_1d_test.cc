#include "estimation/closed_form/minimize_1d.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace activecal {
namespace {

// Bracketing to the tolerance: the point found is within a few tolerances.
constexpr double kTolerance = 1e-5;
constexpr double kFound = 4 * kTolerance;

struct Counted {
  std::function<double(double)> f;
  double lo, hi;
  std::vector<double> at;
  double operator()(double x) {
    at.push_back(x);
    return f(x);
  }
};

Minimize1DSummary Search(Counted* c, double start, int max_evaluations = 60) {
  Minimize1DOptions o;
  o.tolerance = kTolerance;
  o.max_evaluations = max_evaluations;
  return Minimize1D([c](double x) { return (*c)(x); }, c->lo, c->hi, start, o);
}

TEST(Minimize1D, SmoothMinimumInFewEvaluations) {
  // An RMS-like profile: sqrt of a quadratic plus a floor, minimum at 0.137.
  Counted c{[](double x) { return std::sqrt(0.3 + 4.0 * (x - 0.137) * (x - 0.137) + std::pow(x - 0.137, 4)); },
            -0.405, 0.405, {}};
  const auto s = Search(&c, 0.0);
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(s.x, 0.137, kFound);
  // The golden section needs 25 evaluations for a bracket of 1.3e-5 of this
  // interval; the parabola needs far fewer on a smooth profile.
  EXPECT_LE(s.evaluations, 14);
  for (double x : c.at) {
    EXPECT_GE(x, c.lo);
    EXPECT_LE(x, c.hi);
  }
}

TEST(Minimize1D, KinkedAndBoundaryMinima) {
  // No parabola fits |x - c|: the golden steps still find it.
  Counted kink{[](double x) { return std::abs(x - 3.2); }, -15.0, 15.0, {}};
  const auto k = Search(&kink, 0.0);
  EXPECT_TRUE(k.converged);
  EXPECT_NEAR(k.x, 3.2, kFound);
  // Decreasing over the whole interval: the minimum is its end.
  Counted edge{[](double x) { return -x; }, -1.0, 1.0, {}};
  const auto e = Search(&edge, 0.0);
  EXPECT_NEAR(e.x, 1.0, kFound);
  EXPECT_LE(*std::max_element(edge.at.begin(), edge.at.end()), 1.0);
}

TEST(Minimize1D, UnsolvablePointsAreWorseThanAny) {
  const double inf = std::numeric_limits<double>::infinity();
  // Not solvable left of -0.2 (+inf) nor at exactly 0.5 (NaN).
  Counted c{[inf](double x) {
              if (x < -0.2) return inf;
              if (x == 0.5) return std::numeric_limits<double>::quiet_NaN();
              return (x - 0.31) * (x - 0.31);
            },
            -1.0, 1.0, {}};
  const auto s = Search(&c, -0.9);  // the start is unsolvable
  EXPECT_NEAR(s.x, 0.31, kFound);
  EXPECT_TRUE(std::isfinite(s.value));
  // Nothing solvable anywhere: +inf, no crash.
  Counted none{[inf](double) { return inf; }, -1.0, 1.0, {}};
  const auto n = Search(&none, 0.0, 20);
  EXPECT_EQ(n.value, inf);
  EXPECT_EQ(n.evaluations, static_cast<int>(none.at.size()));
}

TEST(Minimize1D, StopsAtTheEvaluationCount) {
  Counted c{[](double x) { return std::abs(x - 0.3); }, -1.0, 1.0, {}};
  const auto s = Search(&c, 0.0, 7);
  EXPECT_EQ(s.evaluations, 7);
  EXPECT_EQ(c.at.size(), 7u);
  EXPECT_FALSE(s.converged);
  // The best of the evaluated points is returned.
  double best = 1e300;
  for (double x : c.at) best = std::min(best, std::abs(x - 0.3));
  EXPECT_EQ(s.value, best);
}

TEST(Minimize1D, OptionsAreChecked) {
  Minimize1DOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.tolerance = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o.tolerance = 1e-5;
  o.max_evaluations = 0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace activecal

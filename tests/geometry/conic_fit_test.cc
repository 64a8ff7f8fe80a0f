// Closed-form conic fits (geometry/conic_fit.h): exact data over 1,000
// seeded ellipses, then degenerate inputs, each returning its status.
#include "geometry/conic_fit.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace activecal {
namespace {

// Exact edge points: fitted conics equal the true one to this (largest
// difference of unit-norm coefficients).
constexpr double kExactConicTolerance = 1e-9;
constexpr int kExactScenes = 1000;

std::vector<Eigen::Vector2d> EllipsePoints(const EllipseParams& e, int n, double start,
                                           double span, std::mt19937* rng = nullptr) {
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  std::vector<Eigen::Vector2d> points;
  const double ca = std::cos(e.angle), sa = std::sin(e.angle);
  for (int i = 0; i < n; ++i) {
    const double t = rng ? jitter(*rng) : (n == 1 ? 0.0 : double(i) / (n - 1));
    const double phi = start + span * t;
    const double x = e.a * std::cos(phi), y = e.b * std::sin(phi);
    points.emplace_back(e.center.x() + ca * x - sa * y, e.center.y() + sa * x + ca * y);
  }
  return points;
}

EllipseParams RandomEllipse(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  EllipseParams e;
  e.center = Eigen::Vector2d(100.0 + 440.0 * u(*rng), 100.0 + 280.0 * u(*rng));
  e.a = 20.0 + 280.0 * u(*rng);
  e.b = e.a * (0.1 + 0.9 * u(*rng));
  e.angle = M_PI * (2.0 * u(*rng) - 1.0);
  return e;
}

TEST(ConicFit, ExactDataOverThousandScenes) {
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_algebraic = 0.0, worst_direct = 0.0;
  for (int scene = 0; scene < kExactScenes; ++scene) {
    const EllipseParams truth = RandomEllipse(&rng);
    const double span = (M_PI / 2) + (1.5 * M_PI) * u(rng);  // 90 to 360 degrees of arc
    const int n = 5 + static_cast<int>(95 * u(rng));
    const auto points = EllipsePoints(truth, n, 2 * M_PI * u(rng), span, &rng);
    const Conic truth_conic = Conic::FromEllipse(truth);
    const auto algebraic = FitConicAlgebraic(points);
    const auto direct = FitEllipseDirect(points);
    ASSERT_TRUE(algebraic.ok()) << scene << ": " << algebraic.message();
    ASSERT_TRUE(direct.ok()) << scene << ": " << direct.message();
    worst_algebraic = std::max(worst_algebraic, ConicDistance(algebraic->conic, truth_conic));
    worst_direct = std::max(worst_direct, ConicDistance(direct->conic, truth_conic));
    ASSERT_LT(ConicDistance(algebraic->conic, truth_conic), kExactConicTolerance) << scene;
    ASSERT_LT(ConicDistance(direct->conic, truth_conic), kExactConicTolerance) << scene;
  }
  std::printf("worst coefficient error over %d exact scenes: algebraic %.3g, direct %.3g\n",
              kExactScenes, worst_algebraic, worst_direct);
}

TEST(ConicFit, NearCircularPartialArc) {
  EllipseParams circle;
  circle.center = Eigen::Vector2d(320.0, 240.0);
  circle.a = circle.b = 80.0;
  for (const double span_deg : {360.0, 90.0, 30.0}) {
    const auto points = EllipsePoints(circle, 40, 0.3, span_deg * M_PI / 180.0);
    for (const auto& fit : {FitConicAlgebraic(points), FitEllipseDirect(points)}) {
      ASSERT_TRUE(fit.ok()) << fit.message();
      EXPECT_LT(ConicDistance(fit->conic, Conic::FromEllipse(circle)), kExactConicTolerance)
          << span_deg;
      EXPECT_NEAR(fit->ellipse.a, 80.0, 1e-6);
      EXPECT_NEAR(fit->ellipse.b, 80.0, 1e-6);
      EXPECT_LT(fit->rms_sampson_px, 1e-9);
    }
  }
}

TEST(ConicFit, FivePointsInterpolate) {
  EllipseParams e;
  e.center = Eigen::Vector2d(10.0, -5.0);
  e.a = 30.0;
  e.b = 12.0;
  e.angle = 0.4;
  const auto points = EllipsePoints(e, 5, 0.1, 5.0);
  const auto algebraic = FitConicAlgebraic(points);
  const auto direct = FitEllipseDirect(points);
  ASSERT_TRUE(algebraic.ok()) << algebraic.message();
  ASSERT_TRUE(direct.ok()) << direct.message();
  EXPECT_LT(ConicDistance(algebraic->conic, Conic::FromEllipse(e)), kExactConicTolerance);
  EXPECT_LT(ConicDistance(direct->conic, Conic::FromEllipse(e)), kExactConicTolerance);
}

TEST(ConicFit, FewerThanFivePoints) {
  EllipseParams e;
  const auto points = EllipsePoints(e, 4, 0.0, 4.0);
  for (const auto& fit : {FitConicAlgebraic(points), FitEllipseDirect(points)}) {
    ASSERT_FALSE(fit.ok());
    EXPECT_NE(fit.message().find("at least 5"), std::string::npos) << fit.message();
  }
}

TEST(ConicFit, CollinearPoints) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 20; ++i) points.emplace_back(3.0 + 2.0 * i, 7.0 - 0.5 * i);
  for (const auto& fit : {FitConicAlgebraic(points), FitEllipseDirect(points)}) {
    ASSERT_FALSE(fit.ok());
    EXPECT_NE(fit.message().find("collinear"), std::string::npos) << fit.message();
  }
}

TEST(ConicFit, TooFewDistinctPoints) {
  // Six points, only four of them distinct: no unique conic.
  const std::vector<Eigen::Vector2d> points = {{0, 0}, {1, 0}, {0, 1}, {2, 3}, {1, 0}, {2, 3}};
  for (const auto& fit : {FitConicAlgebraic(points), FitEllipseDirect(points)}) {
    ASSERT_FALSE(fit.ok());
    EXPECT_NE(fit.message().find("do not determine"), std::string::npos) << fit.message();
  }
}

TEST(ConicFit, HyperbolaIsNotAnEllipse) {
  // Points on x y = 100: the algebraic fit finds the hyperbola and says so.
  std::vector<Eigen::Vector2d> points;
  for (int i = 1; i <= 12; ++i) points.emplace_back(5.0 * i, 100.0 / (5.0 * i));
  const auto algebraic = FitConicAlgebraic(points);
  ASSERT_FALSE(algebraic.ok());
  EXPECT_NE(algebraic.message().find("not a real ellipse"), std::string::npos)
      << algebraic.message();
  // The ellipse-specific fit always returns an ellipse, far from the points.
  const auto direct = FitEllipseDirect(points);
  if (direct.ok()) {
    EXPECT_GT(direct->rms_sampson_px, 0.1);
  }
}

TEST(ConicFit, NonFinitePoint) {
  EllipseParams e;
  auto points = EllipsePoints(e, 10, 0.0, 6.0);
  points[3].x() = std::nan("");
  for (const auto& fit : {FitConicAlgebraic(points), FitEllipseDirect(points)}) {
    ASSERT_FALSE(fit.ok());
    EXPECT_NE(fit.message().find("not finite"), std::string::npos) << fit.message();
  }
}

}  // namespace
}  // namespace activecal

// Geometric ellipse refinement (estimation/closed_form/conic_refine.h): the cost's
// derivatives, exact data over 1,000 seeded scenes from a perturbed start,
// orthogonal residuals no larger than the closed forms' under noise, and
// degenerate inputs.
#include "estimation/closed_form/conic_refine.h"

#include <cmath>
#include <random>
#include <vector>

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "estimation/closed_form/ellipse_point_cost.h"

namespace activecal {
namespace {

constexpr double kExactConicTolerance = 1e-9;  // unit-norm coefficients
constexpr double kGradientTolerance = 1e-9;    // relative, ceres::GradientChecker
constexpr int kExactScenes = 1000;

std::vector<Eigen::Vector2d> EllipsePoints(const EllipseParams& e, int n, double start,
                                           double span, std::mt19937* rng,
                                           double noise_px = 0.0) {
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px > 0.0 ? noise_px : 1.0);
  std::vector<Eigen::Vector2d> points;
  const double ca = std::cos(e.angle), sa = std::sin(e.angle);
  for (int i = 0; i < n; ++i) {
    const double phi = start + span * jitter(*rng);
    const double x = e.a * std::cos(phi), y = e.b * std::sin(phi);
    Eigen::Vector2d p(e.center.x() + ca * x - sa * y, e.center.y() + sa * x + ca * y);
    if (noise_px > 0.0) p += Eigen::Vector2d(noise(*rng), noise(*rng));
    points.push_back(p);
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

TEST(EllipsePointCost, GradientChecker) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::unique_ptr<ceres::CostFunction> cost(EllipsePointCost::Create(
        Eigen::Vector2d(300.0 + 100.0 * u(rng), 200.0 + 100.0 * u(rng)), 0.7));
    double ellipse[5] = {320.0 + 10.0 * u(rng), 240.0 + 10.0 * u(rng), 80.0 + 20.0 * u(rng),
                         40.0 + 10.0 * u(rng), u(rng)};
    double phi = 3.0 * u(rng);
    std::vector<const double*> parameters = {ellipse, &phi};
    ceres::NumericDiffOptions numeric;
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    ceres::GradientChecker checker(cost.get(), no_manifolds, numeric);
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(parameters.data(), kGradientTolerance, &results))
        << results.error_log;
  }
}

TEST(EllipseRefine, ExactDataFromPerturbedStartOverThousandScenes) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  int not_converged = 0;
  for (int scene = 0; scene < kExactScenes; ++scene) {
    const EllipseParams truth = RandomEllipse(&rng);
    const double span = M_PI * (1.25 + 0.75 * u(rng));  // 90 to 360 degrees
    const auto points = EllipsePoints(truth, 20 + static_cast<int>(30 * (1 + u(rng))),
                                      M_PI * u(rng), span, &rng);
    EllipseParams start = truth;
    start.center += Eigen::Vector2d(u(rng), u(rng));
    start.a *= 1.0 + 0.02 * u(rng);
    start.b *= 1.0 + 0.02 * u(rng);
    start.angle += 0.02 * u(rng);
    const auto refined = RefineEllipse(points, start);
    ASSERT_TRUE(refined.ok()) << scene << ": " << refined.message();
    const double err = ConicDistance(refined->conic, Conic::FromEllipse(truth));
    worst = std::max(worst, err);
    EXPECT_LT(err, kExactConicTolerance) << scene;
    EXPECT_LT(refined->final_rms_px, 1e-7) << scene;
    if (!refined->converged) ++not_converged;
  }
  std::printf("geometric refinement over %d exact scenes: worst coefficient error %.3g, %d not "
              "converged within the iteration limit\n",
              kExactScenes, worst, not_converged);
}

TEST(EllipseRefine, NoLargerOrthogonalErrorThanClosedForms) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int scene = 0; scene < 50; ++scene) {
    const EllipseParams truth = RandomEllipse(&rng);
    const auto points = EllipsePoints(truth, 60, M_PI * u(rng), M_PI * (1.0 + 0.5 * u(rng)),
                                      &rng, 1.0);
    const auto direct = FitEllipseDirect(points);
    const auto algebraic = FitConicAlgebraic(points);
    const auto geometric = FitEllipseGeometric(points);
    ASSERT_TRUE(direct.ok() && geometric.ok()) << scene;
    EXPECT_LE(geometric->final_rms_px, RmsGeometricDistance(direct->conic, points) + 1e-9);
    if (algebraic.ok()) {
      EXPECT_LE(geometric->final_rms_px, RmsGeometricDistance(algebraic->conic, points) + 1e-9);
    }
    EXPECT_GE(geometric->ellipse.a, geometric->ellipse.b);
  }
}

TEST(EllipseRefine, NearCircle) {
  std::mt19937 rng(2);
  EllipseParams circle;
  circle.center = Eigen::Vector2d(300.0, 200.0);
  circle.a = circle.b = 50.0;
  const auto points = EllipsePoints(circle, 40, 0.0, M_PI / 2, &rng);
  EllipseParams start = circle;
  start.a = 52.0;
  start.b = 49.0;
  start.angle = 0.3;
  const auto refined = RefineEllipse(points, start);
  ASSERT_TRUE(refined.ok()) << refined.message();
  EXPECT_LT(ConicDistance(refined->conic, Conic::FromEllipse(circle)), kExactConicTolerance);
}

TEST(EllipseRefine, DegenerateInputsReturnStatuses) {
  std::mt19937 rng(1);
  EllipseParams e;
  e.a = 10.0;
  e.b = 5.0;
  const auto four = EllipsePoints(e, 4, 0.0, 6.0, &rng);
  const auto r4 = RefineEllipse(four, e);
  ASSERT_FALSE(r4.ok());
  EXPECT_NE(r4.message().find("at least 5"), std::string::npos) << r4.message();
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 2.0 * i);
  const auto rl = FitEllipseGeometric(line);
  ASSERT_FALSE(rl.ok());
  EXPECT_NE(rl.message().find("collinear"), std::string::npos) << rl.message();
  EllipseParams bad = e;
  bad.b = 0.0;
  const auto rb = RefineEllipse(EllipsePoints(e, 10, 0.0, 6.0, &rng), bad);
  ASSERT_FALSE(rb.ok());
  EXPECT_NE(rb.message().find("not a real ellipse"), std::string::npos) << rb.message();
}

}  // namespace
}  // namespace activecal

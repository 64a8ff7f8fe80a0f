#include "estimation/closed_form/conic_refine.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <ceres/loss_function.h>
#include <ceres/ordered_groups.h>
#include <ceres/solver.h>

#include "estimation/closed_form/ellipse_point_cost.h"
#include "estimation/closed_form/local_fit_solver.h"

namespace activecal {
namespace {

EllipseParams Canonical(const std::array<double, 5>& e) {
  EllipseParams out;
  out.center = Eigen::Vector2d(e[0], e[1]);
  out.a = std::abs(e[2]);
  out.b = std::abs(e[3]);
  out.angle = e[4];
  if (out.b > out.a) {
    std::swap(out.a, out.b);
    out.angle += M_PI / 2;
  }
  out.angle = std::remainder(out.angle, M_PI);  // (-pi/2, pi/2]
  if (out.angle <= -M_PI / 2) out.angle += M_PI;
  return out;
}

}  // namespace

double RmsGeometricDistance(const Conic& ellipse, const std::vector<Eigen::Vector2d>& points) {
  if (points.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& p : points) {
    const auto d = ellipse.GeometricDistance(p);
    if (!d) return std::numeric_limits<double>::infinity();
    sum += *d * *d;
  }
  return std::sqrt(sum / points.size());
}

StatusOr<std::unique_ptr<EllipseRefineProblem>> BuildEllipseRefineProblem(
    const std::vector<Eigen::Vector2d>& points, const EllipseParams& initial,
    const ConicRefineOptions& options) {
  CHECK(options.Validate().ok()) << "invalid ConicRefineOptions: " << options.Validate().message();
  if (static_cast<int>(points.size()) < kMinConicPoints) {
    std::ostringstream os;
    os << "geometric ellipse fit: " << points.size() << " points; at least " << kMinConicPoints
       << " are needed";
    return Status::Error(os.str());
  }
  if (!(initial.a > 0.0) || !(initial.b > 0.0) || !initial.center.allFinite() ||
      !std::isfinite(initial.angle) || !std::isfinite(initial.a) || !std::isfinite(initial.b)) {
    return Status::Error("geometric ellipse fit: the starting ellipse is not a real ellipse");
  }
  auto p = std::make_unique<EllipseRefineProblem>();
  p->points = points;
  p->ellipse = {initial.center.x(), initial.center.y(), initial.a, initial.b, initial.angle};
  p->phi.resize(points.size());
  const double ca = std::cos(initial.angle), sa = std::sin(initial.angle);
  ceres::LossFunction* loss = nullptr;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) return Status::Error("geometric ellipse fit: a point is not finite");
    const Eigen::Vector2d d = points[i] - initial.center;
    p->phi[i] = std::atan2((-sa * d.x() + ca * d.y()) / initial.b,
                           (ca * d.x() + sa * d.y()) / initial.a);
    if (options.huber_sigmas > 0.0) loss = new ceres::HuberLoss(options.huber_sigmas);
    p->problem.AddResidualBlock(EllipsePointCost::Create(points[i], options.sigma_px), loss,
                                p->ellipse.data(), &p->phi[i]);
  }
  p->problem.SetParameterLowerBound(p->ellipse.data(), 2, options.min_semi_axis_px);
  p->problem.SetParameterLowerBound(p->ellipse.data(), 3, options.min_semi_axis_px);
  return p;
}

StatusOr<ConicRefineSummary> SolveEllipseRefineProblem(EllipseRefineProblem* p,
                                                       const ConicRefineOptions& options) {
  CHECK(p != nullptr);
  CHECK(options.Validate().ok()) << "invalid ConicRefineOptions: " << options.Validate().message();
  ConicRefineSummary summary;
  {
    EllipseParams start;
    start.center = Eigen::Vector2d(p->ellipse[0], p->ellipse[1]);
    start.a = p->ellipse[2];
    start.b = p->ellipse[3];
    start.angle = p->ellipse[4];
    summary.initial_rms_px = RmsGeometricDistance(Conic::FromEllipse(start), p->points);
  }
  ceres::Solver::Options solver = LocalFitSolverOptions(options);
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double& phi : p->phi) ordering->AddElementToGroup(&phi, 0);  // eliminated first
  ordering->AddElementToGroup(p->ellipse.data(), 1);
  solver.linear_solver_ordering = ordering;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver, &p->problem, &ceres_summary);
  if (!ceres_summary.IsSolutionUsable()) {
    return Status::Error("geometric ellipse fit: Ceres failed: " + ceres_summary.message);
  }
  summary.ellipse = Canonical(p->ellipse);
  summary.conic = Conic::FromEllipse(summary.ellipse);
  summary.final_rms_px = RmsGeometricDistance(summary.conic, p->points);
  summary.iterations = static_cast<int>(ceres_summary.iterations.size());
  summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  if (!std::isfinite(summary.final_rms_px)) {
    return Status::Error("geometric ellipse fit: the result is not a real ellipse");
  }
  return summary;
}

StatusOr<ConicRefineSummary> RefineEllipse(const std::vector<Eigen::Vector2d>& points,
                                           const EllipseParams& initial,
                                           const ConicRefineOptions& options) {
  auto problem = BuildEllipseRefineProblem(points, initial, options);
  if (!problem.ok()) return problem.status();
  return SolveEllipseRefineProblem(problem->get(), options);
}

StatusOr<ConicRefineSummary> FitEllipseGeometric(const std::vector<Eigen::Vector2d>& points,
                                                 const ConicRefineOptions& options) {
  const auto direct = FitEllipseDirect(points, options.fit);
  if (!direct.ok()) return direct.status();
  auto best = RefineEllipse(points, direct->ellipse, options);
  // The orthogonal-distance cost has local minima on short noisy arcs; the
  // algebraic fit, when it is an ellipse, is a second start and the better
  // refinement is kept.
  const auto algebraic = FitConicAlgebraic(points, options.fit);
  if (algebraic.ok()) {
    auto other = RefineEllipse(points, algebraic->ellipse, options);
    if (other.ok() && (!best.ok() || other->final_rms_px < best->final_rms_px)) {
      best = std::move(other);
    }
  }
  return best;
}

}  // namespace activecal

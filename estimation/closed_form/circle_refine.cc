#include "estimation/closed_form/circle_refine.h"

#include <cmath>
#include <sstream>

#include <ceres/loss_function.h>
#include <ceres/solver.h>
#include <ceres/sphere_manifold.h>

#include "estimation/closed_form/circle_edge_cost.h"
#include "estimation/closed_form/local_fit_solver.h"
#include "geometry/conic.h"

namespace activecal {
namespace {

double RmsResidualPx(ceres::Problem* problem, double sigma_px) {
  double cost = 0.0;
  ceres::Problem::EvaluateOptions eval;
  problem->Evaluate(eval, &cost, nullptr, nullptr, nullptr);
  const int n = problem->NumResiduals();
  return n > 0 ? sigma_px * std::sqrt(2.0 * cost / n) : 0.0;
}

}  // namespace

StatusOr<std::unique_ptr<CircleRefineProblem>> BuildCircleRefineProblem(
    const std::vector<CircleView>& views, const Circle3d& initial,
    const CircleRefineOptions& options) {
  CHECK(options.Validate().ok()) << "invalid CircleRefineOptions: " << options.Validate().message();
  const char* who = "circle refinement";
  if (!(initial.radius > 0.0)) return Status::Error(std::string(who) + ": radius must be positive");
  if (!initial.center.allFinite() || !(initial.normal.norm() > 0.0)) {
    return Status::Error(std::string(who) + ": the starting circle is not finite");
  }
  size_t num_edges = 0;
  for (const auto& v : views) num_edges += v.edge.size();
  if (num_edges < 5) {
    std::ostringstream os;
    os << who << ": " << num_edges << " edge points; at least 5 are needed";
    return Status::Error(os.str());
  }
  auto p = std::make_unique<CircleRefineProblem>();
  p->radius = initial.radius;
  Eigen::Map<Eigen::Vector3d>(p->center.data()) = initial.center;
  Eigen::Map<Eigen::Vector3d>(p->normal.data()) = initial.normal.normalized();
  for (size_t k = 0; k < views.size(); ++k) {
    const CircleView& v = views[k];
    const Eigen::Vector4d pinhole(v.K(0, 0), v.K(1, 1), v.K(0, 2), v.K(1, 2));
    // The circle's plane must not pass through this camera (edge-on view).
    const Eigen::Vector3d c = v.camera_from_reference * initial.center;
    const Eigen::Vector3d n = v.camera_from_reference.rotation * initial.normal.normalized();
    if (std::abs(n.dot(c)) < 1e-9 * c.norm()) {
      std::ostringstream os;
      os << who << ": view " << k << " sees the starting circle edge-on";
      return Status::Error(os.str());
    }
    for (const auto& e : v.edge) {
      if (!e.allFinite()) return Status::Error(std::string(who) + ": an edge point is not finite");
      ceres::LossFunction* loss =
          options.huber_sigmas > 0.0 ? new ceres::HuberLoss(options.huber_sigmas) : nullptr;
      p->problem.AddResidualBlock(CircleEdgeCost::Create(e, pinhole, v.camera_from_reference,
                                                         initial.radius, options.sigma_px),
                                  loss, p->center.data(), p->normal.data());
    }
  }
  p->problem.SetManifold(p->normal.data(), new ceres::SphereManifold<3>());
  return p;
}

StatusOr<CircleRefineSummary> SolveCircleRefineProblem(CircleRefineProblem* p,
                                                       const CircleRefineOptions& options) {
  CHECK(p != nullptr);
  CHECK(options.Validate().ok()) << "invalid CircleRefineOptions: " << options.Validate().message();
  CircleRefineSummary summary;
  summary.initial_rms_px = RmsResidualPx(&p->problem, options.sigma_px);
  ceres::Solver::Options solver = LocalFitSolverOptions(options);
  solver.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver, &p->problem, &ceres_summary);
  if (!ceres_summary.IsSolutionUsable()) {
    return Status::Error("circle refinement: Ceres failed: " + ceres_summary.message);
  }
  summary.circle.center = Eigen::Map<const Eigen::Vector3d>(p->center.data());
  summary.circle.normal = Eigen::Map<const Eigen::Vector3d>(p->normal.data()).normalized();
  summary.circle.radius = p->radius;
  summary.final_rms_px = RmsResidualPx(&p->problem, options.sigma_px);
  summary.iterations = static_cast<int>(ceres_summary.iterations.size());
  summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  return summary;
}

StatusOr<CircleRefineSummary> RefineCircle(const std::vector<CircleView>& views,
                                           const Circle3d& initial,
                                           const CircleRefineOptions& options) {
  auto problem = BuildCircleRefineProblem(views, initial, options);
  if (!problem.ok()) return problem.status();
  return SolveCircleRefineProblem(problem->get(), options);
}

}  // namespace activecal

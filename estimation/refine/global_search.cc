#include "estimation/refine/global_search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "estimation/dataset/threads.h"
#include "estimation/refine/chi_square.h"
#include "estimation/refine/covariance.h"
#include "estimation/refine/problem.h"

namespace activecal {

Status GlobalSearchOptions::Validate() const {
  for (double s : steps_sigma)
    if (!(s > 0.0) || !std::isfinite(s)) return Status::Error("search steps_sigma must be positive and finite");
  if (!(distinct_sigmas > 0.0)) return Status::Error("search distinct_sigmas must be > 0");
  if (!(ambiguity_confidence > 0.5) || !(ambiguity_confidence < 1.0))
    return Status::Error("search ambiguity_confidence must be in (0.5, 1)");
  return Status::Ok();
}

std::string GlobalSearchSummary::Describe() const {
  if (!ran) return "not run (" + skipped + ")";
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%d one-station starts along the stations' weakest axes, %d full refinements, %.3g s",
                starts, full_solves, seconds);
  std::string out = buf;
  if (improved) out += "; " + improvement;
  if (ambiguities.empty()) {
    out += improved ? "; no other minimum as low" : ": no other minimum as low as the answer's";
  } else {
    out += "; " + std::to_string(ambiguities.size()) + " other minim" + (ambiguities.size() == 1 ? "um" : "a") +
           " the data cannot tell from it (ambiguous)";
  }
  return out;
}

namespace {

constexpr double kDeg = 180.0 / M_PI;
constexpr double kMinVarianceFactor = 1e-6;

// The station's shift from a to b in its covariance's axes: planar
// (x, y, theta), spatial (rotation vector log(R_b R_a^T), translation), as
// the pose manifold's tangent (a left perturbation).
Eigen::VectorXd StationShift(const Rigid3d& a, const Rigid3d& b, bool planar) {
  if (planar) {
    const Pose2d pa = Rigid3ToPlanar(a), pb = Rigid3ToPlanar(b);
    return Eigen::Vector3d(pb.x - pa.x, pb.y - pa.y, std::remainder(pb.theta - pa.theta, 2 * M_PI));
  }
  Eigen::VectorXd d(6);
  const Eigen::AngleAxisd r(Eigen::Matrix3d(b.RotationMatrix() * a.RotationMatrix().transpose()));
  d.head<3>() = r.angle() * r.axis();
  d.tail<3>() = b.translation - a.translation;
  return d;
}

Rigid3d StepStation(const Rigid3d& a, const Eigen::VectorXd& delta, bool planar) {
  if (planar) {
    Pose2d p = Rigid3ToPlanar(a);
    p.x += delta[0];
    p.y += delta[1];
    p.theta += delta[2];
    return PlanarToRigid3(p);
  }
  const Rigid3d step = Rigid3d::FromAngleAxis(delta.head<3>(), Eigen::Vector3d::Zero());
  Rigid3d out = a;
  out.rotation = (step.rotation * a.rotation).normalized();
  out.translation = a.translation + delta.tail<3>();
  return out;
}

// sqrt(d^T C^-1 d), C positive semi-definite: the pseudo-inverse through
// its eigenvalues (an axis of zero variance: infinitely far when moved).
double Mahalanobis(const Eigen::MatrixXd& c, const Eigen::VectorXd& d) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
  const Eigen::VectorXd z = eig.eigenvectors().transpose() * d;
  const double largest = std::max(eig.eigenvalues().maxCoeff(), 0.0);
  double sum = 0.0;
  for (int i = 0; i < z.size(); ++i) {
    const double l = eig.eigenvalues()[i];
    if (l > 1e-12 * largest && l > 0.0) {
      sum += z[i] * z[i] / l;
    } else if (std::abs(z[i]) > 1e-9) {
      return std::numeric_limits<double>::infinity();
    }
  }
  return std::sqrt(sum);
}

// The station's views alone, as station 0.
Dataset OneStation(const Dataset& dataset, int k) {
  Dataset s;
  s.name = dataset.name;
  s.camera = dataset.camera;
  s.landmark = dataset.landmark;
  s.robot = dataset.robot;
  s.stations = {dataset.stations[k]};
  for (const Observation& o : dataset.observations) {
    if (o.station != k) continue;
    s.observations.push_back(o);
    s.observations.back().station = 0;
  }
  return s;
}

// One solve from `seed`, without covariance unless asked.
StatusOr<RefineSummary> SolveFrom(const Dataset& dataset, const CalibrationEstimate& seed,
                                  const RefineOptions& options, bool covariance) {
  auto problem = BuildProblem(dataset, seed, options);
  if (!problem.ok()) return problem.status();
  SolveControl control;
  control.compute_covariance = covariance;
  RefineSummary s = Solve(problem->get(), control);
  if (s.interrupted) return Status::Error("interrupted");
  return s;
}

struct Minimum {
  int station = 0;
  CalibrationEstimate estimate;
  double cost = 0.0;
  size_t outliers = 0;
};

std::string StationText(const Rigid3d& p, bool planar) {
  char buf[160];
  if (planar) {
    const Pose2d q = Rigid3ToPlanar(p);
    std::snprintf(buf, sizeof(buf), "(%.4g m, %.4g m, %.4g deg)", q.x, q.y, q.theta * kDeg);
  } else {
    std::snprintf(buf, sizeof(buf), "(%.4g, %.4g, %.4g) m", p.translation.x(), p.translation.y(), p.translation.z());
  }
  return buf;
}

}  // namespace

StatusOr<GlobalSearchSummary> SearchOtherMinima(const Dataset& dataset, const RefineOptions& options,
                                                const GlobalSearchOptions& search, RefineResult* result) {
  GlobalSearchSummary out;
  if (Status s = search.Validate(); !s.ok()) return s;
  const auto start_time = std::chrono::steady_clock::now();
  RefineSummary& best = result->summary;
  const size_t num_stations = dataset.stations.size();
  if (!search.enabled) {
    out.skipped = "--search=false";
    return out;
  }
  if (!options.parameters.IsFree(RefineParameter::kStations)) {
    out.skipped = "the stations are held";
    return out;
  }
  if (!best.converged) {
    out.skipped = "the refinement did not converge";
    return out;
  }
  // The stations' covariance at the answer, computed here when the caller
  // did not ask for it (the experiments' solves).
  std::vector<Eigen::MatrixXd> covariance = best.station_covariance;
  if (!best.has_covariance) {
    auto problem = BuildProblem(dataset, best.estimate, options);
    if (problem.ok()) {
      RefineSummary with = best;
      ComputeCovariance(problem->get(), &with);
      if (with.has_covariance) covariance = with.station_covariance;
    }
  }
  if (covariance.size() != num_stations) {
    out.skipped = "no covariance at the answer (" + best.covariance_message + ")";
    return out;
  }
  const bool planar = dataset.robot.model.base == BaseType::kPlanar;
  const int dof = planar ? 3 : 6;
  const double threshold = ChiSquareQuantile(dof, search.ambiguity_confidence);

  // The variance factor: the cost's scale at the measured noise.
  int redundancy = 0;
  {
    auto problem = BuildProblem(dataset, best.estimate, options);
    if (!problem.ok()) {
      out.skipped = problem.message();
      return out;
    }
    redundancy = (*problem)->problem().NumResiduals() - static_cast<int>((*problem)->columns().size());
  }
  if (redundancy <= 0 || !(best.final_cost > 0.0)) {
    out.skipped = redundancy <= 0 ? "no redundancy" : "an exact fit";
    return out;
  }
  out.ran = true;
  // Floored at (1e-3)^2: on exact data (residuals at 1e-12 px) the measured
  // factor is rounding noise, and minima a rounding error apart would count
  // as distinct, or as lower.
  const auto variance_factor = [&](double cost) { return std::max(2.0 * cost / redundancy, kMinVarianceFactor); };

  // 1. One-station starts along each station's weakest axis.
  RefineOptions one = options;
  for (int p = 0; p < kNumRefineParameters; ++p) one.parameters.free[p] = false;
  one.parameters.Set(RefineParameter::kStations, true);
  one.driver.compute_covariance = false;
  one.observability.check = false;
  one.solver.threads = 1;
  const double s0 = variance_factor(best.final_cost);
  std::vector<std::vector<Minimum>> promising(num_stations);
  std::vector<int> starts(num_stations, 0);
  std::vector<std::string> errors(num_stations);
  ForEachOnThreads(num_stations, std::max(1, options.solver.threads), [&](size_t k) {
    const Eigen::MatrixXd c = s0 * covariance[k];
    if (c.rows() != dof || !c.allFinite()) return;
    const Dataset station = OneStation(dataset, static_cast<int>(k));
    if (station.observations.empty()) return;
    CalibrationEstimate seed = best.estimate;
    seed.world_from_base = {best.estimate.world_from_base[k]};
    auto at_answer = SolveFrom(station, seed, one, false);
    if (!at_answer.ok()) {
      errors[k] = at_answer.message();
      return;
    }
    const double c0 = at_answer->final_cost;
    // The weakest axis in the station's own sigmas: the correlation
    // matrix's principal axis, mapped back (metres and radians do not
    // compare, correlations do).
    const Eigen::VectorXd sd = c.diagonal().cwiseMax(0.0).cwiseSqrt();
    if (!(sd.minCoeff() > 0.0)) return;
    const Eigen::MatrixXd corr = sd.cwiseInverse().asDiagonal() * c * sd.cwiseInverse().asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(corr);
    const Eigen::VectorXd axis = sd.asDiagonal() * eig.eigenvectors().col(dof - 1) *
                                 std::sqrt(std::max(eig.eigenvalues()[dof - 1], 0.0));
    std::vector<Minimum> found;
    for (double step : search.steps_sigma) {
      for (double sign : {1.0, -1.0}) {
        if (options.driver.StopRequested()) return;
        seed.world_from_base = {StepStation(best.estimate.world_from_base[k], sign * step * axis, planar)};
        auto m = SolveFrom(station, seed, one, false);
        ++starts[k];
        if (!m.ok() || !m->converged) continue;
        const Rigid3d& p = m->estimate.world_from_base[0];
        // Back at the answer, or far above it: not worth a full solve.
        if (Mahalanobis(c, StationShift(best.estimate.world_from_base[k], p, planar)) <= search.distinct_sigmas)
          continue;
        if (2.0 * (m->final_cost - c0) / s0 > threshold) continue;
        bool seen = false;
        for (const Minimum& f : found)
          seen |= Mahalanobis(c, StationShift(f.estimate.world_from_base[0], p, planar)) <= search.distinct_sigmas;
        if (seen) continue;
        Minimum f;
        f.station = static_cast<int>(k);
        f.estimate = m->estimate;
        f.cost = m->final_cost;
        found.push_back(std::move(f));
      }
    }
    promising[k] = std::move(found);
  });
  if (options.driver.StopRequested()) return Status::Error("interrupted");
  for (size_t k = 0; k < num_stations; ++k) out.starts += starts[k];

  // 2. The promising starts refined in full.
  RefineOptions full = options;
  full.driver.compute_covariance = false;
  full.observability.check = false;
  std::vector<Minimum> minima;
  for (size_t k = 0; k < num_stations; ++k) {
    for (const Minimum& p : promising[k]) {
      if (options.driver.StopRequested()) return Status::Error("interrupted");
      CalibrationEstimate seed = best.estimate;
      seed.world_from_base[k] = p.estimate.world_from_base[0];
      auto m = SolveFrom(dataset, seed, full, false);
      ++out.full_solves;
      if (!m.ok() || !m->converged) continue;
      Minimum f;
      f.station = static_cast<int>(k);
      f.estimate = m->estimate;
      f.cost = m->final_cost;
      f.outliers = m->outliers.size();
      minima.push_back(std::move(f));
    }
  }

  // 3. The lowest becomes the answer; the answer it replaces is a minimum too.
  // Under a robust loss a lower cost can come from calling more features
  // outliers (the loss caps what each costs): such a minimum explains less
  // of the data and does not replace the answer.
  const MeasurementModel& m = options.measurement;
  const bool robust = m.point_loss.type != LossType::kNone || m.segment_loss.type != LossType::kNone ||
                      m.conic_loss.type != LossType::kNone;
  int lowest = -1;
  for (size_t j = 0; j < minima.size(); ++j) {
    const double reference = lowest < 0 ? best.final_cost : minima[lowest].cost;
    if (robust && minima[j].outliers > best.outliers.size()) continue;
    // Lower by more than the solver's tolerance (the same minimum reached
    // again costs the same to ~1e-10) and than rounding on exact data.
    if (minima[j].cost < reference * (1.0 - 1e-8) - 1e-9 * kMinVarianceFactor * redundancy)
      lowest = static_cast<int>(j);
  }
  if (lowest >= 0) {
    auto at = SolveFrom(dataset, minima[lowest].estimate, options, true);
    if (!at.ok()) {
      if (at.message() == "interrupted") return at.status();
    } else if (at->converged && at->has_covariance) {
      Minimum previous;
      previous.station = minima[lowest].station;
      previous.estimate = best.estimate;
      previous.cost = best.final_cost;
      previous.outliers = best.outliers.size();
      const Rigid3d from = best.estimate.world_from_base[previous.station];
      char buf[320];
      std::snprintf(buf, sizeof(buf),
                    "a lower minimum: station %d from %s to %s, cost %.6g to %.6g (the refinement from the seeds "
                    "had stopped in a higher one)",
                    previous.station, StationText(from, planar).c_str(),
                    StationText(at->estimate.world_from_base[previous.station], planar).c_str(), best.final_cost,
                    at->final_cost);
      out.improved = true;
      out.improvement = buf;
      const double initial = best.initial_cost;
      best = std::move(at).value();
      best.initial_cost = initial;
      result->seed_costs.emplace_back("search", best.final_cost);
      minima[lowest] = std::move(previous);
      covariance = best.station_covariance;
    }
  }

  // Every other distinct minimum within the likelihood-ratio threshold.
  const double s0_final = variance_factor(best.final_cost);
  std::vector<Minimum> kept;
  std::sort(minima.begin(), minima.end(), [](const Minimum& a, const Minimum& b) { return a.cost < b.cost; });
  for (Minimum& m : minima) {
    if (m.station >= static_cast<int>(covariance.size()) || covariance[m.station].rows() != dof) continue;
    const Eigen::MatrixXd c = s0_final * covariance[m.station];
    const Rigid3d& answer = best.estimate.world_from_base[m.station];
    const Rigid3d& other = m.estimate.world_from_base[m.station];
    const double distance = Mahalanobis(c, StationShift(answer, other, planar));
    if (!(distance > search.distinct_sigmas)) continue;
    const double ratio = 2.0 * (m.cost - best.final_cost) / s0_final;
    if (ratio > threshold) continue;
    bool seen = false;
    for (const Minimum& k : kept) {
      seen |= k.station == m.station &&
              Mahalanobis(c, StationShift(k.estimate.world_from_base[m.station], other, planar)) <=
                  search.distinct_sigmas;
    }
    if (seen) continue;
    AlternativeMinimum a;
    a.station = m.station;
    a.estimate = m.estimate;
    a.cost_difference = m.cost - best.final_cost;
    a.likelihood_ratio = ratio;
    a.threshold = threshold;
    a.distance_sigmas = distance;
    char buf[512];
    std::snprintf(buf, sizeof(buf),
                  "station %d at %s or %s (%.3g m apart, %.3g sigmas): likelihood ratio %.3g within %.3g "
                  "(chi-square, %d dof, %.4g %%): ambiguous, the data cannot tell them apart (activecal_plan "
                  "proposes the posture that separates them; the sigmas include the difference)",
                  m.station, StationText(answer, planar).c_str(), StationText(other, planar).c_str(),
                  (other.translation - answer.translation).norm(), distance, ratio, threshold, dof,
                  100.0 * search.ambiguity_confidence);
    a.message = buf;
    out.ambiguities.push_back(std::move(a));
    kept.push_back(m);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return out;
}

}  // namespace activecal

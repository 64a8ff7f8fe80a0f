#include "estimation/refine/global_search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "estimation/closed_form/point_thinning.h"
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
  std::snprintf(buf, sizeof(buf), "%d one-station starts along the stations' weakest axes%s, %d full refinements, %.3g s",
                starts, half_turns > 0 ? " and half-turned about the landmark" : "", full_solves, seconds);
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
// The one-station starts see at most this many points a view (SpreadPoints:
// a view's pose has 6 degrees of freedom, two dozen spread points fix it
// nearly as well as a board's 400), their cost differences scaled back by
// the residual counts; the full solves see every point.
constexpr size_t kStartPointsPerView = 24;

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

// The centroid of the landmark's points and round objects' centres in the
// world; nullopt for a landmark of none.
std::optional<Eigen::Vector3d> LandmarkCenterInWorld(const LandmarkSection& l) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const Eigen::Vector3d& p : l.points) sum += p, ++n;
  for (const Circle3d& c : l.circles) sum += c.center, ++n;
  for (const Sphere3d& s : l.spheres) sum += s.center, ++n;
  if (n == 0) return std::nullopt;
  return l.world_from_landmark * (sum / n);
}

// world_from_base turned by pi about the vertical through `pivot`.
Rigid3d HalfTurnAbout(const Rigid3d& world_from_base, const Eigen::Vector3d& pivot) {
  const Rigid3d turn(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())),
                     pivot - Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()) * pivot);
  return turn * world_from_base;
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
  // The problem's size, for the variance factor: from the stations' own
  // problems below, or from the whole one where it is built here anyway.
  int residuals = -1;
  int columns = static_cast<int>(best.column_names.size());
  if (!best.has_covariance) {
    auto problem = BuildProblem(dataset, best.estimate, options);
    if (problem.ok()) {
      residuals = (*problem)->problem().NumResiduals();
      columns = static_cast<int>((*problem)->columns().size());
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

  // 1. One-station starts along each station's weakest axis. They only
  // need to tell which basin a start falls in (the full solve refines it):
  // looser tolerances than the refinement's.
  RefineOptions one = options;
  for (int p = 0; p < kNumRefineParameters; ++p) one.parameters.free[p] = false;
  one.parameters.Set(RefineParameter::kStations, true);
  one.driver.compute_covariance = false;
  one.observability.check = false;
  one.solver.threads = 1;
  one.solver.function_tolerance = std::max(one.solver.function_tolerance, 1e-7);
  one.solver.parameter_tolerance = std::max(one.solver.parameter_tolerance, 1e-8);
  one.solver.max_iterations = std::min(one.solver.max_iterations, 50);
  // Per station: its views alone, its cost at the answer and its weakest axis.
  struct StationSetup {
    bool usable = false;
    Dataset views;         // the starts': points thinned
    int residuals = 0;     // of its problem with every point
    double scale = 1.0;    // residuals over the thinned problem's
    double cost_at_answer = 0.0;  // the thinned problem's
    Eigen::MatrixXd covariance;
    Eigen::VectorXd axis;
  };
  std::vector<StationSetup> setup(num_stations);
  const int threads = std::max(1, options.solver.threads);
  ForEachOnThreads(num_stations, threads, [&](size_t k) {
    StationSetup& st = setup[k];
    st.views = OneStation(dataset, static_cast<int>(k));
    if (st.views.observations.empty()) return;
    CalibrationEstimate seed = best.estimate;
    seed.world_from_base = {best.estimate.world_from_base[k]};
    // The answer is a minimum of the whole problem, so of this one: its
    // cost there is evaluated, not solved for.
    auto every = BuildProblem(st.views, seed, one);
    if (!every.ok()) return;
    st.residuals = (*every)->problem().NumResiduals();
    if (std::optional<Dataset> thinned = ThinnedPoints(st.views, kStartPointsPerView)) st.views = std::move(*thinned);
    auto at_answer = BuildProblem(st.views, seed, one);
    if (!at_answer.ok() || (*at_answer)->problem().NumResiduals() <= 0) return;
    st.scale = static_cast<double>(st.residuals) / (*at_answer)->problem().NumResiduals();
    double cost = 0.0;
    if (!(*at_answer)->problem().Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr))
      return;
    st.cost_at_answer = cost;
    st.usable = true;
  });
  if (options.driver.StopRequested()) return Status::Error("interrupted");
  // The variance factor: the cost's scale at the measured noise.
  if (residuals < 0) {
    residuals = 0;
    for (const StationSetup& st : setup) residuals += st.residuals;
  }
  const int redundancy = residuals - columns;
  if (redundancy <= 0 || !(best.final_cost > 0.0)) {
    out.skipped = redundancy <= 0 ? "no redundancy" : "an exact fit";
    return out;
  }
  out.ran = true;
  // Floored at (1e-3)^2: on exact data (residuals at 1e-12 px) the measured
  // factor is rounding noise, and minima a rounding error apart would count
  // as distinct, or as lower.
  const auto variance_factor = [&](double cost) { return std::max(2.0 * cost / redundancy, kMinVarianceFactor); };
  const double s0 = variance_factor(best.final_cost);
  for (size_t k = 0; k < num_stations; ++k) {
    StationSetup& st = setup[k];
    if (!st.usable) continue;
    st.usable = false;
    st.covariance = s0 * covariance[k];
    if (st.covariance.rows() != dof || !st.covariance.allFinite()) continue;
    // The weakest axis in the station's own sigmas: the correlation
    // matrix's principal axis, mapped back (metres and radians do not
    // compare, correlations do).
    const Eigen::VectorXd sd = st.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    if (!(sd.minCoeff() > 0.0)) continue;
    const Eigen::MatrixXd corr = sd.cwiseInverse().asDiagonal() * st.covariance * sd.cwiseInverse().asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(corr);
    st.axis = sd.asDiagonal() * eig.eigenvectors().col(dof - 1) * std::sqrt(std::max(eig.eigenvalues()[dof - 1], 0.0));
    st.usable = true;
  }
  // Every start of every station, side by side.
  struct Start {
    size_t station = 0;
    double step = 0.0;
    bool half_turn = false;      // instead of the step
    std::optional<Minimum> end;  // set when it converged
  };
  std::vector<Start> all;
  // A planar base's station also starts half-turned about the vertical
  // through the landmark's centre: a landmark symmetric under that turn (one
  // circle whose normal lies along the floor, a ring of like points) images
  // alike from both, however far apart; on any other it costs one start.
  const std::optional<Eigen::Vector3d> pivot =
      planar ? LandmarkCenterInWorld(dataset.landmark) : std::optional<Eigen::Vector3d>();
  for (size_t k = 0; k < num_stations; ++k) {
    if (!setup[k].usable) continue;
    for (double step : search.steps_sigma)
      for (double sign : {1.0, -1.0}) all.push_back(Start{k, sign * step, false, std::nullopt});
    if (pivot) {
      all.push_back(Start{k, 0.0, true, std::nullopt});
      ++out.half_turns;
    }
  }
  ForEachOnThreads(all.size(), threads, [&](size_t i) {
    if (options.driver.StopRequested()) return;
    Start& start = all[i];
    const StationSetup& st = setup[start.station];
    CalibrationEstimate seed = best.estimate;
    const Rigid3d& answer = best.estimate.world_from_base[start.station];
    seed.world_from_base = {start.half_turn ? HalfTurnAbout(answer, *pivot)
                                            : StepStation(answer, start.step * st.axis, planar)};
    auto m = SolveFrom(st.views, seed, one, false);
    if (!m.ok() || !m->converged) return;
    Minimum f;
    f.station = static_cast<int>(start.station);
    f.estimate = std::move(m->estimate);
    f.cost = m->final_cost;
    start.end = std::move(f);
  });
  if (options.driver.StopRequested()) return Status::Error("interrupted");
  out.starts = static_cast<int>(all.size());
  std::vector<std::vector<Minimum>> promising(num_stations);
  for (Start& start : all) {
    if (!start.end) continue;
    const StationSetup& st = setup[start.station];
    const Eigen::MatrixXd& c = st.covariance;
    const Rigid3d& p = start.end->estimate.world_from_base[0];
    // Back at the answer, or far above it: not worth a full solve.
    if (Mahalanobis(c, StationShift(best.estimate.world_from_base[start.station], p, planar)) <=
        search.distinct_sigmas)
      continue;
    if (2.0 * st.scale * (start.end->cost - st.cost_at_answer) / s0 > threshold) continue;
    bool seen = false;
    for (const Minimum& f : promising[start.station])
      seen |= Mahalanobis(c, StationShift(f.estimate.world_from_base[0], p, planar)) <= search.distinct_sigmas;
    if (!seen) promising[start.station].push_back(std::move(*start.end));
  }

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
  const bool robust = options.measurement.AnyRobustLoss();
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
    for (const AlternativeMinimum& k : out.ambiguities) {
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
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return out;
}

}  // namespace activecal

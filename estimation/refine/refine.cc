#include "estimation/refine/refine.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

#include "estimation/refine/covariance.h"

namespace activecal {

StatusOr<RefineResult> Refine(const Dataset& dataset, const std::vector<NamedSeed>& seeds,
                              const RefineOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (seeds.empty()) return Status::Error("no seed to start the refinement from");
  RefineResult result;
  std::vector<std::pair<std::unique_ptr<BundleProblem>, std::string>> candidates;
  for (const NamedSeed& seed : seeds) {
    auto bp = BuildProblem(dataset, seed.estimate, options);
    if (!bp.ok()) {
      result.rejected_seeds.push_back(seed.name + ": " + bp.message());
      continue;
    }
    const double cost = (*bp)->Cost();
    if (!std::isfinite(cost)) {
      result.rejected_seeds.push_back(seed.name + ": cost is not finite");
      continue;
    }
    result.seed_costs.emplace_back(seed.name, cost);
    candidates.emplace_back(std::move(bp).value(), seed.name);
  }
  if (candidates.empty()) {
    std::string why;
    for (const std::string& r : result.rejected_seeds) why += (why.empty() ? "" : "; ") + r;
    return Status::Error("no usable seed: " + why);
  }
  // Lowest initial cost first.
  std::stable_sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) {
    return a.first->Cost() < b.first->Cost();
  });
  if (!options.driver.refine_every_seed) candidates.resize(1);
  BundleProblem* first = candidates.front().first.get();
  if (options.observability.check) {
    for (int attempt = 0; attempt < kNumRefineParameters + kNumDistortionCoefficients + 1; ++attempt) {
      auto report = AnalyzeObservability(first);
      if (!report.ok()) return report.status();
      result.observability = std::move(report).value();
      if (result.observability.ok()) break;
      // Distortion coefficients are held by name, only those undetermined.
      const ObservabilityOptions& o = options.observability;
      if (!result.observability.undetermined_distortion.empty() &&
          (o.fix_undetermined_distortion || o.fix_unobservable)) {
        for (int k : result.observability.undetermined_distortion) {
          for (auto& c : candidates) c.first->FixDistortionCoefficient(k);
          result.fixed_distortion_by_observability.push_back(DistortionCoefficientName(k));
        }
        continue;
      }
      if (!options.observability.fix_unobservable) return Status::Error(result.observability.message);
      bool fixed_any = false;
      for (RefineParameter p : result.observability.undetermined) {
        if (p == RefineParameter::kStations || !first->IsFree(p)) continue;
        for (auto& c : candidates) c.first->Fix(p);
        result.fixed_by_observability.push_back(p);
        fixed_any = true;
        break;  // one at a time: fixing one often settles the rest
      }
      if (!fixed_any) {
        return Status::Error(result.observability.message +
                             " (nothing left that may be fixed: the stations themselves)");
      }
    }
    if (!result.observability.ok()) return Status::Error(result.observability.message);
  }
  // Solve from each candidate (or only the lowest-cost one) and keep the
  // lowest final cost: a seed's initial cost does not always tell which
  // basin it lies in (e.g. per-view PnP vs odometry at 6 m). The first is
  // solved alone; its final cost is the reference that abandons the others
  // (DriverOptions), which may then run side by side. The covariance is
  // computed once, for the winner.
  if (options.driver.StopRequested()) return Status::Error("interrupted");
  SolveControl first_control;
  first_control.compute_covariance = false;
  std::vector<RefineSummary> summaries(candidates.size());
  summaries[0] = Solve(candidates[0].first.get(), first_control);
  if (summaries[0].interrupted) return Status::Error("interrupted");
  const double reference = summaries[0].final_cost;
  const DriverOptions& driver = options.driver;
  const int max_iterations = options.solver.max_iterations;
  auto solve_other = [&](size_t k) {
    SolveControl control;
    control.compute_covariance = false;
    if (driver.abandon_cost_ratio > 0.0 && std::isfinite(reference)) {
      auto costs = std::make_shared<std::vector<double>>();
      control.abandon = [&driver, reference, max_iterations, costs](int iteration, double cost) {
        costs->push_back(cost);
        if (iteration < driver.abandon_after_iterations || !(cost > driver.abandon_cost_ratio * reference)) return false;
        const int w = driver.abandon_window;
        if (static_cast<int>(costs->size()) <= w) return false;
        // Geometric rate of the last w successful iterations, and the
        // iterations that rate needs from here to the reference.
        const double ratio = cost / (*costs)[costs->size() - 1 - w];
        if (!(ratio < 1.0)) return true;  // no progress at all
        const double per_iteration = std::log(ratio) / w;  // < 0
        const double needed = std::log(reference / cost) / per_iteration;
        return needed > max_iterations - iteration;
      };
    }
    summaries[k] = Solve(candidates[k].first.get(), control);
  };
  const int threads = std::max(1, std::min<int>(options.solver.threads, static_cast<int>(candidates.size()) - 1));
  if (threads <= 1) {
    for (size_t k = 1; k < candidates.size(); ++k) {
      if (options.driver.StopRequested()) return Status::Error("interrupted");
      solve_other(k);
    }
  } else {
    std::atomic<size_t> next{1};
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&]() {
        for (size_t k = next++; k < candidates.size(); k = next++) {
          if (options.driver.StopRequested()) break;
          solve_other(k);
        }
      });
    }
    for (std::thread& t : pool) t.join();
  }
  if (options.driver.StopRequested()) return Status::Error("interrupted");
  size_t best = 0;
  for (size_t k = 0; k < candidates.size(); ++k) {
    if (summaries[k].interrupted) return Status::Error("interrupted");
    if (summaries[k].abandoned) {
      std::ostringstream why;
      why << candidates[k].second << ": abandoned after " << summaries[k].iterations << " iterations at cost "
          << summaries[k].final_cost << " (the first seed's final cost: " << reference << ")";
      result.abandoned_seeds.push_back(why.str());
      continue;
    }
    if (summaries[k].final_cost < summaries[best].final_cost) best = k;
  }
  result.summary = std::move(summaries[best]);
  result.seed = candidates[best].second;
  if (options.driver.compute_covariance) ComputeCovariance(candidates[best].first.get(), &result.summary);
  return result;
}

}  // namespace activecal

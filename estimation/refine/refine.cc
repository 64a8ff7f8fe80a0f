#include "estimation/refine/refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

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
  // basin it lies in (e.g. per-view PnP vs odometry at 6 m).
  double best_cost = std::numeric_limits<double>::infinity();
  for (auto& c : candidates) {
    if (options.driver.should_stop && options.driver.should_stop()) return Status::Error("interrupted");
    RefineSummary s = Solve(c.first.get());
    if (s.interrupted) return Status::Error("interrupted");
    if (s.final_cost < best_cost) {
      best_cost = s.final_cost;
      result.summary = std::move(s);
      result.seed = c.second;
    }
  }
  return result;
}

}  // namespace activecal

// The refinement driver: from candidate seeds to one refined estimate, with
// the observability check before and the outliers and covariance after.
#ifndef ACTIVECAL_ESTIMATION_REFINE_REFINE_H_
#define ACTIVECAL_ESTIMATION_REFINE_REFINE_H_

#include <string>
#include <utility>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "estimation/refine/observability.h"
#include "estimation/refine/options.h"
#include "estimation/refine/problem.h"
#include "geometry/status.h"

namespace activecal {

// The whole refinement: each candidate seed is checked (a bad one is
// reported, never used silently) and costed; the observability check runs at
// the lowest-cost one (it refuses, or fixes the named parameters when
// options.fix_unobservable); then the solve runs from every usable seed
// (options.refine_every_seed, default) or from the lowest-cost one only, and
// the lowest final cost wins (the earlier seed on a tie); then the
// covariance, of the winner only. The lowest-cost seed is solved first and
// the others, side by side on options.solver.threads, are abandoned early
// when clearly losing against its final cost (DriverOptions). When
// options.should_stop fires, the result is the error "interrupted", never a
// partial estimate.
struct NamedSeed {
  std::string name;
  CalibrationEstimate estimate;
};
struct RefineResult {
  RefineSummary summary;
  ObservabilityReport observability;
  std::string seed;                                       // the one used
  std::vector<std::pair<std::string, double>> seed_costs;  // per usable candidate
  std::vector<std::string> rejected_seeds;                // "name: why"
  std::vector<std::string> abandoned_seeds;               // "name: abandoned after ..."
  std::vector<RefineParameter> fixed_by_observability;
  // Distortion coefficients held because the data cannot determine them
  // ("k3"), one by one rather than the whole of distortion.
  std::vector<std::string> fixed_distortion_by_observability;
};
StatusOr<RefineResult> Refine(const Dataset& dataset, const std::vector<NamedSeed>& seeds,
                              const RefineOptions& options);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_REFINE_H_

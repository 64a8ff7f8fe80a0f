// What the data determine, before solving: rank, condition and the
// parameters the data cannot determine, from the Fisher information of the
// refinement (estimation/refine/information.h).
//
// A parameter is reported as undetermined when it takes part (|component|
// >= 0.1 of the largest) in a direction of singular value below
// rank_tolerance, or when its predicted sigma exceeds the bounds of
// RefineOptions (max_relative_sigma ...; not applied to the stations, whose
// sigmas are the reported result): the first catches exact
// degeneracies (hand-eye rotation about the common axis of all postures;
// f against distance when every view is fronto-parallel at one depth; an
// open gauge), the second near ones (f when all views are far and nearly
// fronto-parallel).
#ifndef ACTIVECAL_ESTIMATION_REFINE_OBSERVABILITY_H_
#define ACTIVECAL_ESTIMATION_REFINE_OBSERVABILITY_H_

#include <string>
#include <vector>

#include "estimation/refine/information.h"
#include "estimation/refine/problem.h"
#include "geometry/status.h"

namespace activecal {

struct ObservabilityReport {
  InformationResult information;
  std::vector<RefineParameter> undetermined;  // named parameter groups
  // Of distortion, the coefficients (0..4: k1, k2, p1, p2, k3) undetermined.
  std::vector<int> undetermined_distortion;
  std::string message;                         // empty when everything is determined
  bool ok() const { return message.empty(); }
};

// Rank, condition and the parameters the data cannot determine.
StatusOr<ObservabilityReport> AnalyzeObservability(BundleProblem* problem);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_OBSERVABILITY_H_

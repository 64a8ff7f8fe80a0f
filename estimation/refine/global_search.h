// The lowest minimum, or the ambiguity stated. One refinement from the
// closed form finds the minimum of its basin; where a station is far from a
// landmark that spans few pixels for the noise, the cost has other minima
// along the station's weakest direction (its depth and heading together, or
// the planar landmark's mirrored tilt), some lower, some as low as the data
// can tell. SearchOtherMinima explores them cheaply:
//  1. for every station, starts along its covariance's weakest axis (in its
//     own sigmas: the principal axis of its correlation matrix) at
//     +-steps_sigma sigmas (3, 7, 15, 30), and a planar base's station
//     half-turned about the vertical through the landmark's centre (the
//     symmetry of one circle seen edge-on to the floor, however far
//     apart), each refined with only that station free (the
//     intrinsics, hand-eye and other stations held: a problem of one
//     station's views and 3 or 6 unknowns);
//  2. the starts that end at a distinct minimum (more than distinct_sigmas
//     from the answer in its covariance) with a cost within the ambiguity
//     threshold of the answer's, or lower, are refined in full;
//  3. the lowest full minimum becomes the answer (its covariance computed
//     there); every other distinct minimum whose likelihood ratio against
//     it (2 x the cost difference over the variance factor) is within the
//     chi-square quantile at ambiguity_confidence, with one degree of
//     freedom per station parameter, is an ambiguity: listed, and its
//     difference taken into the sigmas (uncertainty.h, model_alternatives).
// Measured in docs/minima.md; the paper's active calibration (Jin, Park and Lee, sec. 5) is
// what resolves an ambiguity: activecal_plan's next posture.
#ifndef ACTIVECAL_ESTIMATION_REFINE_GLOBAL_SEARCH_H_
#define ACTIVECAL_ESTIMATION_REFINE_GLOBAL_SEARCH_H_

#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "estimation/refine/options.h"
#include "estimation/refine/refine.h"
#include "geometry/status.h"

namespace activecal {

struct GlobalSearchOptions {
  // Search for other minima after the refinement (true), or trust its one
  // minimum (false: --search=false).
  bool enabled = true;
  // Starts along each station's weakest axis, in its sigmas (at the
  // measured noise), each with both signs: a geometric ladder, so that a
  // minimum 3 or 25 sigmas away is in some start's basin.
  std::vector<double> steps_sigma = {3.0, 7.0, 15.0, 30.0};
  // Another minimum is distinct when its station is more than this many
  // sigmas (Mahalanobis, the answer's covariance) from the answer's.
  double distinct_sigmas = 3.0;
  // The likelihood-ratio test's confidence: minima whose ratio against the
  // lowest is within the chi-square quantile at it are ambiguous.
  double ambiguity_confidence = 0.99;

  Status Validate() const;
};

// Another minimum the data cannot tell from the answer.
struct AlternativeMinimum {
  int station = 0;
  CalibrationEstimate estimate;  // the whole alternative
  double cost_difference = 0.0;  // its cost minus the answer's (0.5 sum of whitened squares)
  double likelihood_ratio = 0.0; // 2 x cost_difference / variance factor
  double threshold = 0.0;        // the chi-square quantile it is within
  double distance_sigmas = 0.0;  // its station from the answer's, in the answer's covariance
  // "station 3 at (x, y, theta) = (...) or (...), likelihood ratio ...: ambiguous"
  std::string message;
};

struct GlobalSearchSummary {
  bool ran = false;
  std::string skipped;    // why it did not run, when it did not
  int starts = 0;         // one-station refinements
  int half_turns = 0;     // of them, stations half-turned about the landmark (planar bases)
  int full_solves = 0;    // whole-problem refinements of promising starts
  double seconds = 0.0;
  // The answer was not the lowest minimum: the search found a lower one
  // (`improvement` says where and by how much).
  bool improved = false;
  std::string improvement;
  std::vector<AlternativeMinimum> ambiguities;
  // One line for the result: what ran and what it found.
  std::string Describe() const;
};

// `result` is the refinement's (with its covariance); `options` the
// refinement's, with the parameters the observability check held already
// held. Replaces result->summary by a lower minimum when it finds one (its
// covariance computed there; the observability report kept). Fails only
// when interrupted.
StatusOr<GlobalSearchSummary> SearchOtherMinima(const Dataset& dataset, const RefineOptions& options,
                                                const GlobalSearchOptions& search, RefineResult* result);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_GLOBAL_SEARCH_H_

// Active calibration: which arm posture to take next at a station so that
// its base pose becomes most certain (the "active" of Jin, Park
// and Lee's title).
//
// Candidates are drawn like the simulator's postures
// (estimation/simulation/posture_sampling.h): joints within the arm's limits (the
// dataset's `robot.arm_dh[j].limits`, +-pi where a joint has none), steered
// so that the camera looks at the landmark, kept when the whole landmark
// projects inside the image with a border and at a usable scale, all as
// predicted by the current estimate (its camera, hand-eye, station and
// landmark pose; joint offsets, when estimated, enter the prediction of the
// observations but not the aiming).
//
// Prediction. With residuals whitened to sigmas, the Fisher information of
// the refinement (estimation/refine/problem.h, the frame chain of eqs. 6-8
// and the reprojection residuals of eqs. 1-5, 9-10) is I = J^T J over its
// free parameters, and it is additive over observations. For a candidate c
// the predicted information is I_0 + J_c^T J_c, where I_0 is the
// information of the existing observations and J_c the Jacobian of the
// candidate's predicted observations: the landmark's features projected
// with the current estimate, noise-free (points; segments by two points at
// 1/4 and 3/4 along; circles and spheres by edge points). Both come from
// one problem built over the dataset plus every candidate, evaluated once
// at the current estimate. The station's predicted marginal covariance is
// the (x, y, theta) block of the inverse: the other stations are eliminated
// first (Schur complement; they share only the global parameters with the
// candidate's station), once for all candidates, then each candidate's
// small system over the station and the global parameters is inverted.
//
// Criteria on the predicted 3x3 covariance C of (x, y, theta):
//   trace_xy  C_xx + C_yy (m^2): the station position's uncertainty;
//   det       det C: the volume of the uncertainty ellipsoid (D-optimal);
//   heading   sqrt(C_theta,theta) (rad).
// For a spatial base, (x, y, theta) are the tangent's translation x, y and
// rotation about z.
#ifndef ACTIVECAL_ESTIMATION_PLANNING_POSTURE_PLANNER_H_
#define ACTIVECAL_ESTIMATION_PLANNING_POSTURE_PLANNER_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/refine/problem.h"
#include "estimation/dataset/dataset.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

enum class PostureCriterion { kTraceXy, kDet, kHeading };
const char* PostureCriterionName(PostureCriterion c);  // "trace_xy", "det", "heading"
StatusOr<PostureCriterion> ParsePostureCriterion(const std::string& name);

// The criterion's value of a 3x3 (x, y, theta) covariance; smaller is better.
double CriterionValue(PostureCriterion c, const Eigen::Matrix3d& covariance);

// Bounds on the work a planner call may be asked for (datasets/FORMAT.md,
// "Limits"): candidates per round, local search rounds, and candidates in
// all (each is kept with its prediction until the ranking is written).
inline constexpr int kMaxPlannerCandidates = 100'000;
inline constexpr int kMaxPlannerSearchRounds = 1'000;
inline constexpr int64_t kMaxPlannerCandidatesTotal = 200'000;

struct PosturePlannerOptions {
  int num_candidates = 50;          // postures to rank (accepted draws), at most kMaxPlannerCandidates
  int max_attempts_per_candidate = 20;  // draws give up after num_candidates * this
  uint64_t seed = 1;                // same seed, same candidates, same ranking
  PostureCriterion criterion = PostureCriterion::kTraceXy;

  // Sampling, as the simulator's (estimation/simulation/simulate.h, the corridor
  // scenario's values).
  double aim_jitter_rad = 0.15;  // aim within this of the optical axis
  double border_px = 10.0;       // every landmark point this far inside the image
  double min_extent_px = 8.0;    // the landmark at least this many pixels across

  // Local search after the first ranking (0: none, the plain best of
  // num_candidates). Each round draws num_candidates new postures around the
  // best search_keep so far (every joint moved by a normal step of
  // search_step_rad, clamped to its limits, then steered at the landmark
  // with a fresh aim jitter and checked as any draw) and ranks them with the
  // rest: the feasible set is searched more densely where the criterion is
  // small, at the cost of one more prediction per round.
  int search_rounds = 0;  // at most kMaxPlannerSearchRounds; candidates x (1 + rounds) at most kMaxPlannerCandidatesTotal
  int search_keep = 5;
  double search_step_rad = 0.25;

  // Predicted observations: edge points per circle or sphere; 0 takes the
  // mean of the station's existing conic observations (40 when it has none).
  int conic_edge_points = 0;

  // The measurement model and free parameters of the information: the
  // refinement's (sigma_px, priors, which parameters are free). Robust
  // losses are ignored (the information is the Gaussian one). Its
  // driver.should_stop is also polled between draws and between batches of
  // predictions: a stop ends PlanNextPosture with the error "interrupted".
  RefineOptions refine;

  Status Validate() const;
};

// The 3x3 (x, y, theta) covariance of a station and its sigmas.
struct StationSigmas {
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double sigma_x = 0.0, sigma_y = 0.0, sigma_theta = 0.0;  // m, m, rad
  double sigma_position = 0.0;                             // sqrt(var x + var y), m
  bool observable = true;  // false: the information is singular (sigmas +inf)
  static StationSigmas FromCovariance(const Eigen::Matrix3d& c);
  static StationSigmas Unobservable();
};

struct PostureCandidate {
  int draw = 0;                 // which draw of the sampler (0-based)
  Eigen::VectorXd joints;       // commanded joint angles, rad
  Rigid3d world_from_camera;    // predicted camera pose (eq. 6)
  StationSigmas predicted;      // the station's sigmas after adding it
  double criterion_value = 0.0;
};

struct PosturePlanSummary {
  int station = 0;
  PostureCriterion criterion = PostureCriterion::kTraceXy;
  StationSigmas current;         // before adding anything
  double current_criterion = 0.0;
  std::vector<PostureCandidate> ranked;  // best first (ties: earlier draw first)
  int draws = 0;                 // postures drawn
  int rejected_limits = 0;       // outside the joint limits
  int rejected_not_in_view = 0;  // landmark not wholly in view at a usable scale
};

// Ranks num_candidates postures for `station` by the predicted covariance.
// Errors: options that do not validate, a station out of range, an arm
// without joints, an estimate that does not fit the dataset, no posture
// with the landmark in view after every attempt.
StatusOr<PosturePlanSummary> PlanNextPosture(const Dataset& dataset,
                                             const CalibrationEstimate& estimate, int station,
                                             const PosturePlannerOptions& options);

// The noise-free observation `estimate` predicts at `station` with the arm
// at `joints`: the feature kinds (points, segments, which circles and
// spheres) of the station's existing observations (of the whole dataset
// when the station has none).
Observation PredictObservation(const Dataset& dataset, const CalibrationEstimate& estimate,
                               int station, const Eigen::VectorXd& joints,
                               int conic_edge_points = 0);

// The station's (x, y, theta) covariance with the dataset's observations
// (first) and with each of `candidates` added in turn (one entry per
// candidate, in order), by the Fisher information at `estimate`. Each
// candidate is an observation at `station`.
struct PredictedCovariances {
  StationSigmas current;
  std::vector<StationSigmas> with_candidate;
};
StatusOr<PredictedCovariances> PredictStationCovariances(
    const Dataset& dataset, const CalibrationEstimate& estimate, int station,
    const std::vector<Observation>& candidates, const RefineOptions& options);

// The station's (x, y, theta) marginal covariance from the refinement's
// information (ComputeInformation, estimation/refine/information.h) at
// `estimate`: what PredictStationCovariances is checked against.
StatusOr<StationSigmas> StationSigmasFromInformation(const Dataset& dataset,
                                                     const CalibrationEstimate& estimate,
                                                     int station, const RefineOptions& options);

// The active calibration aimed at an ambiguity (estimation/refine/
// global_search.h: another minimum the data cannot tell from the answer):
// for each posture in `joints` at `station`, how far apart the images the
// two predict are, in noise sigmas squared -- the sum over the landmark's
// features of the squared difference, whitened by sigma_px (points by
// their position; segments by the distance of the alternative's two points
// from the answer's line; conic edge points pairwise). It is the
// noncentrality of the likelihood ratio between the two that one more
// image at that posture adds: the posture with the largest separates them
// best. Postures where either prediction leaves a feature behind the
// camera get +inf (the image alone tells them apart).
std::vector<double> SeparationOf(const Dataset& dataset, const CalibrationEstimate& answer,
                                 const CalibrationEstimate& alternative, int station,
                                 const std::vector<Eigen::VectorXd>& joints, double sigma_px);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_PLANNING_POSTURE_PLANNER_H_

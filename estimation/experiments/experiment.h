// Monte Carlo experiments: a scenario is simulated many times over a sweep of
// conditions (pixel noise, postures per station, outlier rate, distance to
// the landmark), each method estimates the station poses and the camera, and
// the errors against the ground truth are collected with the Cramer-Rao bound
// beside them. Deterministic: every trial's seed derives from the experiment
// seed and the trial's place in the sweep, so the thread count never changes
// a number.
#ifndef ACTIVECAL_ESTIMATION_EXPERIMENTS_EXPERIMENT_H_
#define ACTIVECAL_ESTIMATION_EXPERIMENTS_EXPERIMENT_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "estimation/experiments/random_scene.h"
#include "estimation/refine/global_search.h"
#include "estimation/refine/options.h"
#include "estimation/refine/seeds.h"
#include "estimation/simulation/simulate.h"
#include "geometry/status.h"

namespace activecal {

// The methods an experiment can compare.
inline const std::vector<std::string>& KnownExperimentMethods() {
  static const std::vector<std::string> methods = {"closed_form", "refined", "opencv"};
  return methods;
}

// Bounds on the work a run may be asked for (datasets/FORMAT.md, "Limits"):
// every trial's record is held until the CSVs are written.
inline constexpr int kMaxTrials = 1'000'000;            // per sweep point
inline constexpr int64_t kMaxTrialRuns = 1'000'000;     // sweep points x trials x methods (or policies)
inline constexpr size_t kMaxSweepValues = 1'000;        // values of one sweep flag
inline constexpr int kMaxThreads = 256;

struct ExperimentOptions {
  int trials = 10;  // per sweep point; small by default, scale up by flag
  // Sweep lists; an empty list keeps the scenario's value. The sweep is the
  // Cartesian product of the lists.
  std::vector<double> noise_px;
  std::vector<int> postures;
  std::vector<double> outlier_rate;
  // Horizontal distance of every station from the landmark (m), keeping
  // each station's bearing; planar bases only.
  std::vector<double> distance_m;
  std::vector<std::string> methods = {"closed_form", "refined", "opencv"};
  int threads = 1;  // trials run in parallel; results do not depend on it
  uint64_t seed = 1;
  // Robust loss of the refinement when a sweep point has outliers (the
  // refinement uses none on outlier-free points).
  LossSpec outlier_loss = {LossType::kHuber, 2.0};
  bool compute_crlb = true;
  // Polled between trials and inside every refinement; true stops the run
  // and RunExperiment returns the error "interrupted" (e.g. on SIGINT).
  std::function<bool()> should_stop;
  // "refined" also refines from the truth, and records whether the seeded
  // run reached that global minimum: its final cost no higher than the
  // truth-seeded one's (to kConvergenceCostTolerance relative). Doubles the
  // refinement's time; off by default.
  bool check_convergence = false;
  // "refined" also runs the uncertainty analysis (measured pixel noise, the
  // robot's pose error estimated: estimation/refine/robot_noise.h) and
  // records whether the truth lies within coverage_sigmas of the estimate
  // on each hand-eye and station axis. Off by default.
  bool check_coverage = false;
  double coverage_sigmas = 3.0;
  // The robot noise in the weights of the scored answer
  // (RobotNoiseOptions::reweight; only with check_coverage).
  bool robot_weights = false;
  // Seeds of "refined" (CalibrateDataset's multi-start): any of nominal,
  // pnp, closed_form (both variants, each with its robust station pick)
  // and opencv. With check_convergence, the closed form alone measures the
  // convergence from the closed form.
  SeedSelection refine_seeds;
  // The priors of "refined" and of the bound; experiments use the stations'
  // odometry prior (0 and 0: none, the landmark alone). The prior is centred
  // on the dataset's odometry, which the simulator draws about the truth
  // with the scenario's nominal sigmas; with it the bound is the Bayesian
  // (van Trees) one, inverse of Fisher plus prior information, and the
  // efficiency compares the refinement's RMSE with that.
  PriorOptions priors;
  // Random scenes (random_scene.h) instead of the scenario: every trial of
  // every sweep point draws its own scene from its seed, with the point's
  // noise and outlier rate (the scenario gives their defaults only; no
  // postures or distance sweep). The summary then adds a table per range
  // bucket of the stations' distance to the landmark (RandomSceneTable).
  bool random_scenes = false;
  RandomSceneOptions random;
  // The search for other minima of "refined" (global_search.h).
  GlobalSearchOptions search;

  Status Validate() const;
};

// Relative cost tolerance of ExperimentOptions::check_convergence.
inline constexpr double kConvergenceCostTolerance = 1e-6;

struct SweepPoint {
  double noise_px = 0.0;
  int postures = 0;
  double outlier_rate = 0.0;
  double distance_m = 0.0;  // 0: the scenario's stations
};

// One method on one trial.
struct TrialRecord {
  int sweep = 0;
  int trial = 0;
  uint64_t seed = 0;
  std::string method;
  bool ok = false;
  std::string message;  // why it failed
  // RMS over the stations of the horizontal position error (m) and of the
  // heading error (rad); relative focal length error and absolute S error.
  double position_error_m = 0.0;
  double heading_error_rad = 0.0;
  double focal_rel_error = 0.0;
  double scale_error = 0.0;
  double seconds = 0.0;
  int iterations = 0;
  // Per station: true and estimated distance from the optical centre of its
  // first view to the landmark origin, position error (the paper's Table 1).
  std::vector<double> true_distance_m, estimated_distance_m, station_error_m;
  // sqrt of the mean over stations of the CRLB of var x + var y, and the
  // heading's; 0 when not computed.
  double crlb_position_m = 0.0;
  double crlb_heading_rad = 0.0;
  // check_convergence (refined only): the final cost, that of the
  // refinement seeded with the truth and its position error, and whether the
  // seeded run reached the global minimum (1, 0; -1 when not checked).
  double final_cost = 0.0;
  double truth_seeded_cost = 0.0;
  double truth_seeded_position_error_m = 0.0;
  int reached_global = -1;
  // check_coverage (refined only): axes checked and within coverage_sigmas
  // of the truth, for the hand-eye (3 translation, 3 rotation) and the
  // stations (x, y, heading each); the robot noise the analysis estimated
  // (m, rad per axis) and its pixel noise (px). -1: not checked.
  int hand_eye_axes = -1, hand_eye_within = 0;
  int station_axes = -1, station_within = 0;
  double robot_sigma_m = 0.0, robot_sigma_rad = 0.0, noise_sigma_px = 0.0;
  // The search for other minima (refined only; estimation/refine/
  // global_search.h): how many ambiguities it reported and whether it moved
  // the answer to a lower minimum. -1: not refined.
  int ambiguities = -1;
  int search_improved = -1;
  // The worst station's horizontal position error over its Cramer-Rao
  // sqrt(var x + var y) (NaN without the bound), and the median distance
  // from the stations' first cameras to the landmark (m).
  double worst_station_sigmas = std::numeric_limits<double>::quiet_NaN();
  double range_m = 0.0;
  std::string scene;  // random scenes: what was drawn
};

struct SummaryRow {
  SweepPoint point;
  std::string method;
  int trials_ok = 0;
  int trials_failed = 0;
  double position_median_m = 0.0, position_p90_m = 0.0, position_rmse_m = 0.0;
  double heading_median_rad = 0.0, heading_p90_rad = 0.0, heading_rmse_rad = 0.0;
  double focal_median = 0.0, focal_p90 = 0.0, focal_rmse = 0.0;
  double scale_median = 0.0, scale_p90 = 0.0, scale_rmse = 0.0;
  double sqrt_crlb_position_m = 0.0;  // over the trials of this point
  double sqrt_crlb_heading_rad = 0.0;
  double efficiency = 0.0;            // position RMSE / sqrt(CRLB); 0 if no bound
  int convergence_checked = 0;        // trials with reached_global >= 0
  int convergence_reached = 0;        // of which reached_global == 1
  // check_coverage: the fraction of axes within the sigmas (NaN: none) and
  // the median estimated robot noise (m, rad) and pixel noise (px).
  double hand_eye_coverage = std::numeric_limits<double>::quiet_NaN();
  double station_coverage = std::numeric_limits<double>::quiet_NaN();
  double robot_sigma_median_m = 0.0, robot_sigma_median_rad = 0.0, noise_sigma_median_px = 0.0;
  double seconds_median = 0.0;
};

struct ExperimentResult {
  std::vector<SweepPoint> sweep;
  std::vector<TrialRecord> trials;  // sweep-major, then trial, then method
  std::vector<SummaryRow> summary;
};

// The seed of one trial at one sweep point, derived from the experiment seed
// (also used by the posture loop's Monte Carlo, estimation/experiments/posture_experiment.h).
uint64_t ExperimentTrialSeed(uint64_t seed, int sweep, int trial);

// Builds the sweep (Cartesian product) for a scenario.
std::vector<SweepPoint> BuildSweep(const Scenario& scenario, const ExperimentOptions& options);

// The scenario at one sweep point.
StatusOr<Scenario> ScenarioAt(const Scenario& scenario, const SweepPoint& point);

// Runs every trial; `progress(done, total)` is called from worker threads
// after each trial (under a lock) when given.
StatusOr<ExperimentResult> RunExperiment(const Scenario& scenario, const ExperimentOptions& options,
                                         const std::function<void(int, int)>& progress = {});

// One method on one simulated dataset (used by RunExperiment and the
// planner's closed loop).
// The refinement is told the trial's pixel noise (whitening, observability
// bounds) and uses options.outlier_loss when the point has outliers.
TrialRecord RunMethod(const std::string& method, const Simulation& sim,
                      const ExperimentOptions& options, const SweepPoint& point);

std::vector<SummaryRow> Summarize(const std::vector<SweepPoint>& sweep,
                                  const std::vector<TrialRecord>& trials,
                                  const std::vector<std::string>& methods);

// Shared by the experiment outputs (here and estimation/experiments/posture_experiment.h).
double Rms(const std::vector<double>& v);    // root mean square; 0 for none
std::string CsvNumber(double v);             // %.9g; inf, -inf and nan spelled out
std::string CsvField(const std::string& s);  // quoted when it holds a comma, quote or newline

// CSV text: one row a trial and method / one row a sweep point and method.
std::string TrialsCsv(const ExperimentResult& result);
std::string SummaryCsv(const ExperimentResult& result);
// The printed table.
std::string SummaryTable(const ExperimentResult& result);
// Random scenes (ExperimentOptions::random_scenes), per noise and range
// bucket (under 2.5 m, 2.5-5 m, over 5 m): trials, how many reached the
// truth-seeded minimum or a lower one (with check_convergence), how many
// ended more than kFarSigmas Cramer-Rao sigmas from the truth and of those
// how many were flagged ambiguous, and each method's position RMSE over
// sqrt(CRLB). Empty when no trial has a range.
inline constexpr double kFarSigmas = 4.0;
std::string RandomSceneTable(const ExperimentResult& result);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_EXPERIMENTS_EXPERIMENT_H_

// Monte Carlo of the active-calibration loop: many trials of
// RunPostureLoop (estimation/planning/posture_loop.h) on a scenario, each policy
// (planned, random) on the same trial seeds, so that both start from the
// same simulated dataset and the same starting images. Collects the station
// position sigma against the number of images per policy and the number of
// images each policy needs to reach a target sigma.
//
// Deterministic: a trial's seed derives from the experiment seed and the
// trial's index (as RunExperiment's, estimation/experiments/experiment.h), the loop is
// serial inside, so the thread count never changes a number.
#ifndef ACTIVECAL_ESTIMATION_EXPERIMENTS_POSTURE_EXPERIMENT_H_
#define ACTIVECAL_ESTIMATION_EXPERIMENTS_POSTURE_EXPERIMENT_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "estimation/planning/posture_loop.h"
#include "estimation/simulation/simulate.h"
#include "geometry/status.h"

namespace activecal {

struct PostureExperimentOptions {
  std::vector<PosturePolicy> policies = {PosturePolicy::kPlanned, PosturePolicy::kRandom};
  int trials = 10;  // small by default, scale up by flag
  int threads = 1;  // trials run in parallel; results do not depend on it
  uint64_t seed = 1;
  // Station, start, budget, candidates, criterion; loop.planner.refine's
  // sigma_px is set to the scenario's pixel noise by RunPostureExperiment.
  PostureLoopOptions loop;
  // The sigma (m) both policies are measured against; 0 takes the median of
  // the random policy's sigma at the budget (the upper median, so that at
  // least half of the random trials reach it), or of the last policy's when
  // random is not run.
  double target_sigma_m = 0.0;

  Status Validate() const;
};

// One policy on one trial.
struct PostureTrialRecord {
  int trial = 0;
  uint64_t seed = 0;
  PosturePolicy policy = PosturePolicy::kPlanned;
  bool ok = false;
  std::string message;        // why it failed
  PostureLoopResult result;   // the start, then one step per added image
  double images_to_target = 0.0;  // ImagesToReach(result, target); +inf when never
};

// One policy at one number of images, over the trials that succeeded.
struct PostureSummaryRow {
  PosturePolicy policy = PosturePolicy::kPlanned;
  int images = 0;
  int trials = 0;
  double sigma_median_m = 0.0, sigma_p10_m = 0.0, sigma_p90_m = 0.0;
  double predicted_sigma_median_m = 0.0;  // NaN at the start (nothing predicted)
  double position_error_median_m = 0.0, position_error_rmse_m = 0.0;
  double heading_error_rmse_rad = 0.0;
};

// Images to the target per policy.
struct PostureReachRow {
  PosturePolicy policy = PosturePolicy::kPlanned;
  int trials = 0;           // that succeeded
  int trials_reaching = 0;  // reached the target within the budget
  double median_images = 0.0;  // over the trials, +inf when fewer than half reach it
  // Median over the trials of (random's images at the budget) / (this
  // policy's images to random's own final sigma in the same trial): the
  // paired ratio; 0 when random is not run.
  double paired_ratio_median = 0.0;
};

struct PostureExperimentResult {
  std::vector<PostureTrialRecord> trials;  // trial-major, then policy in the options' order
  std::vector<PostureSummaryRow> summary;  // policy-major, then images
  int start_postures = 0, budget = 0;  // images at the station: start, end
  double target_sigma_m = 0.0;
  bool target_from_flag = false;
  std::vector<PostureReachRow> reach;  // one per policy
  // Median images to the target of random over planned's; 0 when either is
  // missing or infinite. images_ratio counts every image at the station,
  // added_images_ratio only those the policies chose (the start's images,
  // shared by both, left out).
  double images_ratio = 0.0;
  double added_images_ratio = 0.0;
};

// Parses "planned,random" (any order, no repeats).
StatusOr<std::vector<PosturePolicy>> ParsePosturePolicies(const std::string& list);

// Runs every trial; `progress(done, total)` is called from worker threads
// after each loop (under a lock) when given. Errors: options or scenario
// that do not validate; a failing trial is recorded, not an error.
StatusOr<PostureExperimentResult> RunPostureExperiment(
    const Scenario& scenario, const PostureExperimentOptions& options,
    const std::function<void(int, int)>& progress = {});

// CSV text: one row a trial, policy and step / one row a policy and number
// of images / one row a policy's images to the target.
std::string PosturesCsv(const PostureExperimentResult& result);
std::string PosturesSummaryCsv(const PostureExperimentResult& result);
std::string PosturesReachCsv(const PostureExperimentResult& result);
// The printed table (both of the above summaries).
std::string PosturesSummaryTable(const PostureExperimentResult& result);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_EXPERIMENTS_POSTURE_EXPERIMENT_H_

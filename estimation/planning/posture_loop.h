// The closed loop of active calibration in simulation: a station
// starts with a few postures and adds one image at a time, the next posture
// chosen by the planner (estimation/planning/posture_planner.h) or at random from
// the same sampler, up to a budget. After every image the refinement
// (estimation/refine/refine.h, Refine) re-estimates everything and the
// station's sigma (from its information, ComputeInformation) and actual
// error (against the simulation's truth) are recorded.
//
// The planner only ever sees the current estimate; the image it asks for is
// simulated with the true robot, camera and station and the scenario's
// noise (SimulateObservation in estimation/simulation/simulate.h). Both policies draw
// their candidates from the same seeded sampler at each step: the random
// policy takes the first posture whose landmark is predicted in view, the
// planned one the best of num_candidates by the criterion (after the
// planner's local search, planner.search_rounds, when asked for).
#ifndef ACTIVECAL_ESTIMATION_PLANNING_POSTURE_LOOP_H_
#define ACTIVECAL_ESTIMATION_PLANNING_POSTURE_LOOP_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/planning/posture_planner.h"
#include "estimation/simulation/simulate.h"
#include "geometry/status.h"

namespace activecal {

enum class PosturePolicy { kPlanned, kRandom };
const char* PosturePolicyName(PosturePolicy p);  // "planned", "random"
StatusOr<PosturePolicy> ParsePosturePolicy(const std::string& name);

// The most images a loop may end with at its station (datasets/FORMAT.md,
// "Limits"): each step plans, simulates and refines once more.
inline constexpr int kMaxPostureBudget = 1'000;

struct PostureLoopOptions {
  PosturePolicy policy = PosturePolicy::kPlanned;
  int station = 0;         // the station whose postures are chosen; the others keep the scenario's
  int start_postures = 2;  // images at the station before the first choice
  int budget = 12;         // images at the station when the loop ends (start included)
  // Candidates per step, criterion, sampling and (in planner.refine) the
  // refinement's options. The loop turns off the refinement's ceres
  // covariance (the sigmas come from the information) and its observability
  // check (the first step's data are the scenario's).
  PosturePlannerOptions planner;

  PostureLoopOptions() { planner.num_candidates = 30; }
  Status Validate() const;
};

struct PostureLoopStep {
  int images = 0;              // images at the station after this step
  Eigen::VectorXd joints;      // the posture added (empty for the starting images)
  StationSigmas sigmas;        // refinement's information at its estimate
  // What the planner predicted for this posture before taking it (NaN for
  // the starting images).
  double predicted_sigma_position = 0.0;
  double position_error_m = 0.0;   // |refined (x, y) - true (x, y)|
  double heading_error_rad = 0.0;  // |refined theta - true theta| (wrapped)
};

struct PostureLoopResult {
  PosturePolicy policy = PosturePolicy::kPlanned;
  int station = 0;
  std::vector<PostureLoopStep> steps;  // the start, then one per added image
};

// Runs the loop on Simulate(scenario, seed); same scenario, seed and options,
// same result. Errors: options that do not validate, a scenario whose
// simulation fails, a refinement or planner failure (named, with the step).
StatusOr<PostureLoopResult> RunPostureLoop(const Scenario& scenario, uint64_t seed,
                                           const PostureLoopOptions& options);

// The number of images at which the station's position sigma first reaches
// `sigma_m`, interpolated between steps (linear in images, log in sigma);
// +inf when it never does within the loop.
double ImagesToReach(const PostureLoopResult& result, double sigma_m);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_PLANNING_POSTURE_LOOP_H_

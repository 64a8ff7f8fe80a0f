// The one mapping from command-line flag values to the options parts of the
// refinement (estimation/refine/options.h) and of the posture planner
// (estimation/planning/posture_planner.h), shared by activecal_calibrate,
// activecal_experiment and activecal_plan, and by the public API
// (activecal/activecal.h CalibrateOptions holds the same values).
//
// Each program keeps its own DEFINE_* lines (names, defaults and help text
// differ: --loss is "none" in activecal_calibrate and "huber", the loss at
// sweep points with outliers, in activecal_experiment) and passes the values
// in; these functions never read gflags themselves. An error names the flag,
// "--free: unknown parameter 'x' (known: ...)", ready for app::Fail.
#ifndef ACTIVECAL_ACTIVECAL_OPTIONS_FLAGS_H_
#define ACTIVECAL_ACTIVECAL_OPTIONS_FLAGS_H_

#include <string>

#include "estimation/planning/posture_planner.h"
#include "estimation/refine/options.h"
#include "geometry/status.h"

namespace activecal::app {

// --free and --fix: comma-separated parameter names (RefineParameterName),
// --free applied first; a name given to both is an error.
Status ApplyParameterFlags(const std::string& free, const std::string& fix, ParameterSelection* parameters);

// --loss (none, huber, cauchy, tukey) and --loss_scale_px (pixels). The
// scale is checked where the options are validated.
StatusOr<LossSpec> LossFromFlags(const std::string& loss, double loss_scale_px);

// --odometry_sigma_xy_m, --odometry_sigma_theta_rad and, for programs that
// define them, --floor_sigma_m, --floor_sigma_rad, --floor_height_m. The
// members not set keep PriorOptions' defaults (every prior off).
struct PriorFlags {
  double odometry_sigma_xy_m = PriorOptions().odometry_sigma_xy_m;
  double odometry_sigma_theta_rad = PriorOptions().odometry_sigma_theta_rad;
  double floor_sigma_m = PriorOptions().floor_sigma_m;
  double floor_sigma_rad = PriorOptions().floor_sigma_rad;
  double floor_height_m = PriorOptions().floor_height_m;
};
void ApplyPriorFlags(const PriorFlags& flags, PriorOptions* priors);

// Every refinement flag of activecal_calibrate. The defaults are the
// refinement's own (RefineOptions' parts), so a program that lacks a flag
// leaves that member as it is.
struct RefineFlags {
  std::string free, fix;  // --free, --fix
  std::string loss = LossTypeName(LossSpec().type);  // --loss, for points, segments and conics
  double loss_scale_px = LossSpec().scale_px;        // --loss_scale_px
  double sigma_px = MeasurementModel().sigma_px;     // --sigma_px
  PriorFlags priors;                                 // --odometry_*, --floor_*
  int threads = SolverOptions().threads;             // --threads (the solver's)
  int max_iterations = SolverOptions().max_iterations;              // --max_iterations
  bool fix_unobservable = ObservabilityOptions().fix_unobservable;  // --fix_unobservable
};
// --threads as a count: 0 (the programs' default) is the machine's cores
// (std::thread::hardware_concurrency, 1 when unknown); a negative count is
// left as it is for the options' Validate to refuse. Results do not depend
// on the count (SolverOptions::deterministic, the experiments' trials).
int ThreadsFromFlag(int threads);

// Fills the parameters, measurement, priors, solver and observability parts
// of `options` (the driver part is the program's: stop predicate, covariance)
// and validates the whole; the validation's message is returned as it is.
Status ApplyRefineFlags(const RefineFlags& flags, RefineOptions* options);

// The planner's candidates, local search rounds and criterion. The flags'
// names differ by program (activecal_plan --candidates, --search_rounds,
// --criterion; activecal_experiment --policy_candidates, ...), so the
// criterion's flag name comes along for its error message.
struct PlannerFlags {
  int candidates = PosturePlannerOptions().num_candidates;
  int search_rounds = PosturePlannerOptions().search_rounds;
  std::string criterion = PostureCriterionName(PosturePlannerOptions().criterion);
  std::string criterion_flag = "criterion";  // without the leading "--"
  std::string candidates_flag = "candidates";
  std::string search_rounds_flag = "search_rounds";
};
// Also checks the counts against the planner's limits (kMaxPlannerCandidates,
// kMaxPlannerSearchRounds, kMaxPlannerCandidatesTotal), naming the flags.
Status ApplyPlannerFlags(const PlannerFlags& flags, PosturePlannerOptions* planner);

}  // namespace activecal::app

#endif  // ACTIVECAL_ACTIVECAL_OPTIONS_FLAGS_H_

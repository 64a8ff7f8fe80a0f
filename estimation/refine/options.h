// What the joint refinement (estimation/refine/problem.h) is told, by concern:
// which parameters are free, the measurement model, the priors, the solver,
// the observability check and how the driver runs the solves
// (estimation/refine/refine.h). Each part validates itself; RefineOptions
// validates them all. Experiments, the planner and the programs embed these
// parts rather than re-declaring their fields.
#ifndef ACTIVECAL_ESTIMATION_REFINE_OPTIONS_H_
#define ACTIVECAL_ESTIMATION_REFINE_OPTIONS_H_

#include <array>
#include <functional>
#include <string>

#include "geometry/status.h"

namespace activecal {

// The parameters that can be fixed or freed by name.
enum class RefineParameter {
  kFocalLength,
  kScaleX,
  kPrincipalPoint,
  kDistortion,
  kHandFromCamera,
  kJointOffsets,
  kStations,
  kLandmark,
};
inline constexpr int kNumRefineParameters = 8;
// "focal_length", "scale_x", "principal_point", "distortion",
// "hand_from_camera", "joint_offsets", "stations", "landmark".
const char* RefineParameterName(RefineParameter p);
StatusOr<RefineParameter> ParseRefineParameter(const std::string& name);

// What is free. Defaults: focal_length, scale_x, principal_point,
// hand_from_camera and stations free; distortion, joint_offsets and the
// landmark fixed (datasets/FORMAT.md, the result contract).
// The distortion coefficients by name, in the camera block's order
// (geometry/camera.h): "k1", "k2", "p1", "p2", "k3".
inline constexpr int kNumDistortionCoefficients = 5;
const char* DistortionCoefficientName(int k);

struct ParameterSelection {
  std::array<bool, kNumRefineParameters> free = {true, true, true, false, true, false, true, false};
  // While distortion is free, the coefficients held at their seed anyway
  // (by name: the observability check holds the ones the data cannot
  // determine, activecal_calibrate frees k1 and k2 only by default).
  std::array<bool, kNumDistortionCoefficients> distortion_held = {false, false, false, false, false};

  bool IsFree(RefineParameter p) const { return free[static_cast<int>(p)]; }
  void Set(RefineParameter p, bool is_free) { free[static_cast<int>(p)] = is_free; }
  bool IsDistortionCoefficientFree(int k) const {
    return IsFree(RefineParameter::kDistortion) && !distortion_held[k];
  }
  // Applies a comma-separated list of names ("focal_length,distortion");
  // an unknown name is an error naming it. Empty lists are accepted. The
  // coefficient names k1, k2, p1, p2, k3 free or hold one coefficient:
  // freeing one while distortion is fixed frees distortion with only the
  // coefficients named; "distortion" frees or fixes them all.
  Status Apply(const std::string& names, bool is_free);
};

enum class LossType { kNone, kHuber, kCauchy, kTukey };
const char* LossTypeName(LossType t);
StatusOr<LossType> ParseLossType(const std::string& name);

struct LossSpec {
  LossType type = LossType::kNone;
  double scale_px = 2.0;  // where the loss leaves the quadratic, pixels
};

// The measurement model: the features' noise, which features count, robust
// losses and what an outlier is.
struct MeasurementModel {
  double sigma_px = 1.0;        // pixel noise sigma of points and segments
  double conic_sigma_px = 0.0;  // of conic edge points; 0: same as sigma_px
  // Robust losses per residual type; the scale is in pixels and is divided
  // by the sigma internally since residuals are whitened.
  LossSpec point_loss, segment_loss, conic_loss;
  void SetAllLosses(LossType type, double scale_px) {
    point_loss = segment_loss = conic_loss = LossSpec{type, scale_px};
  }
  bool use_points = true, use_segments = true, use_conics = true;
  // After the solve: features whose RMS residual exceeds this many sigmas
  // are reported as outliers.
  double outlier_threshold_sigmas = 4.0;

  // Whether any feature kind has a robust loss: the cost is then no sum of
  // squares (no likelihood-ratio test, a reprojection RMS that holds the
  // outliers the loss discounted).
  bool AnyRobustLoss() const {
    return point_loss.type != LossType::kNone || segment_loss.type != LossType::kNone ||
           conic_loss.type != LossType::kNone;
  }

  Status Validate() const;
};

// Priors. A sigma of 0 turns the prior off.
struct PriorOptions {
  double odometry_sigma_xy_m = 0.0;       // stations' odometry (planar bases)
  double odometry_sigma_theta_rad = 0.0;  // both or neither must be set
  // Joint encoder noise: > 0 makes every observation's joint angles a
  // parameter block held to the reported angles by this sigma.
  double joint_sigma_rad = 0.0;
  double joint_offset_sigma_rad = 0.05;  // prior on joint offsets when freed; 0: none
  // Floor prior on spatial bases (estimation/refine/costs/floor_prior_cost.h):
  // the base's origin at floor_height_m and its z axis vertical, within
  // these sigmas. Both 0: off; both positive: on (ignored for planar bases,
  // which are on the floor by construction).
  double floor_sigma_m = 0.0;
  double floor_sigma_rad = 0.0;
  double floor_height_m = 0.0;

  Status Validate() const;
};

// Ceres' Levenberg-Marquardt.
struct SolverOptions {
  // Threads for what does not change a number whatever their count: seeds
  // solved side by side (estimation/refine/refine.h), Jacobian evaluations
  // (information, observability, the bound). One solve and the covariance
  // (SuiteSparseQR) run on one thread unless `deterministic` is false.
  int threads = 1;
  // Ceres sums costs, gradients and the Schur complement per thread in the
  // order the threads finish, so a solve on several threads differs in the
  // last bits from run to run. true (default): every solve on one thread,
  // results identical for any `threads`; false: Ceres gets `threads` too
  // (faster on a single huge problem, results repeat only to rounding).
  bool deterministic = true;
  int max_iterations = 200;
  // Stop at the noise floor. The cost is 0.5 sum of squared whitened
  // residuals, about (residuals - parameters) / 2 at the minimum, and moving
  // the estimate by e standard deviations changes it by about e^2 / 2, so a
  // relative cost change below function_tolerance leaves the estimate within
  // sqrt(function_tolerance (residuals - parameters)) sigmas of the minimum:
  // 3e-4 sigma for the corridor (1,100 residuals), 0.02 sigma at 3 million.
  // Exact data (cost -> 0) never meet it and stop on the step
  // (parameter_tolerance) within 1e-8 m of the truth
  // (tests/estimation/refine/exact_test.cc).
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;
  bool verbose = false;  // Ceres' per-iteration log to stderr

  Status Validate() const;
};

// The observability check (estimation/refine/observability.h), run before
// solving.
struct ObservabilityOptions {
  bool check = true;
  // A direction of the column-scaled Jacobian with singular value below this
  // fraction of the largest is a rank deficiency.
  double rank_tolerance = 1e-6;
  // A parameter whose predicted sigma (from the same Jacobian, at sigma_px)
  // exceeds these is "not determined by the data" too:
  double max_relative_sigma = 0.1;  // focal_length, scale_x (fraction of value)
  double max_sigma_px = 50.0;       // principal point
  double max_sigma_rad = 0.1;       // rotations, headings, joint offsets
  double max_sigma_m = 1.0;         // translations, station positions
  double max_sigma_distortion = 1.0;
  // What to do about an undetermined parameter: refuse (default) or fix it
  // at its seed and go on (only the non-station parameters can be fixed).
  // Distortion is fixed coefficient by coefficient: only those the data
  // cannot determine.
  bool fix_unobservable = false;
  // Hold the distortion coefficients the data cannot determine without
  // refusing, even when fix_unobservable is off: for distortion freed by
  // default rather than asked for (activecal_calibrate's k1, k2).
  bool fix_undetermined_distortion = false;

  Status Validate() const;
};

// How the driver (estimation/refine/refine.h) runs the solves.
struct DriverOptions {
  // Polled after every solver iteration (and between seeds); returning true
  // aborts the solve, e.g. when the program got SIGINT. The summary then
  // says `interrupted` and Refine returns an error: an interrupted estimate
  // is never passed off as a result. Empty: never stop.
  std::function<bool()> should_stop;
  // The covariance of the result (the winning seed's solve only).
  bool compute_covariance = true;
  // Solve from every usable seed and keep the lowest final cost (true), or
  // only from the seed of lowest initial cost (false: cheaper for huge
  // problems).
  bool refine_every_seed = true;
  // Early abandonment of seeds that are clearly losing. The seed of lowest
  // initial cost is solved first; its final cost is the reference. Every
  // other seed's solve stops (reported in RefineResult::abandoned_seeds) once,
  // after at least abandon_after_iterations iterations, its cost is above
  // abandon_cost_ratio times the reference and, at the rate its last
  // abandon_window successful iterations lowered it (a geometric rate), it
  // would not reach the reference within the iteration limit: it sits in a
  // worse minimum or crawls towards the limit. The reference is fixed before
  // the others start, so solving them side by side (SolverOptions::threads)
  // abandons the same seeds. 0: never abandon.
  double abandon_cost_ratio = 1.5;
  int abandon_after_iterations = 5;
  int abandon_window = 3;

  bool StopRequested() const { return should_stop && should_stop(); }
  Status Validate() const;
};

struct RefineOptions {
  ParameterSelection parameters;
  MeasurementModel measurement;
  PriorOptions priors;
  SolverOptions solver;
  ObservabilityOptions observability;
  DriverOptions driver;

  Status Validate() const;
};

// What activecal_calibrate solves with when given no flags: RefineOptions'
// defaults (which the experiments keep) with distortion k1 and k2 free,
// held by name where the data cannot determine them
// (ObservabilityOptions::fix_undetermined_distortion).
RefineOptions ProgramDefaultOptions();

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_OPTIONS_H_

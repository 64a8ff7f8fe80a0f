// The joint refinement: one Ceres problem over the camera
// intrinsics, the hand-eye transform, every station's base pose and,
// optionally, joint offsets, joint angles and the landmark pose, tied
// together by the frame chain of the paper's eqs. (6)-(8):
//
//   world_from_camera = world_from_base(station) * base_from_arm
//                       * arm_from_hand(q + offsets) * hand_from_camera.
//
// Residuals (each whitened to sigmas, one functor per header):
//   points    estimation/refine/costs/point_reprojection_cost.h  (px, eqs. 1-5)
//   segments  estimation/refine/costs/line_reprojection_cost.h   (px, eqs. 9-10, 16-17)
//   conics    estimation/refine/costs/conic_sampson_cost.h       (px, eqs. 27-29)
//   priors    estimation/refine/costs/odometry_prior_cost.h, estimation/refine/costs/vector_prior_cost.h
// The feature residuals of one view share one residual block per kind
// (estimation/refine/costs/view_cost.h: the chain evaluated once per view);
// a kind under a robust loss has one block per feature instead, since a
// loss acts on a whole block. FeatureBlock says where each feature's
// residuals are.
//
// Gauge. The landmark's pose in the world is known a priori and fixed by
// default; it anchors the world frame, so the problem has no gauge freedom
// whenever the data determine everything else (checked by
// AnalyzeObservability in estimation/refine/observability.h). Freeing `landmark`
// without odometry priors re-opens the gauge (the whole scene can move); the
// observability check then names it.
//
// Linear solver. Every residual touches exactly one station, so the
// stations form an independent set: they are the first elimination group
// of a Schur solver and the reduced system holds only the handful of global
// parameters (intrinsics, hand-eye, offsets, landmark). Per-iteration cost is
// then linear in the number of observations. DENSE_SCHUR is used while the
// reduced system is small (<= kDenseSchurMaxSize columns), SPARSE_SCHUR
// (SuiteSparse in Debian's Ceres 2.1) beyond, e.g. when per-observation joint
// angles are estimated (they join the reduced system, as they share
// residuals with their station).
#ifndef ACTIVECAL_ESTIMATION_REFINE_PROBLEM_H_
#define ACTIVECAL_ESTIMATION_REFINE_PROBLEM_H_

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/problem.h>

#include "estimation/refine/chain.h"
#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "estimation/refine/options.h"
#include "geometry/status.h"

namespace activecal {

// One feature's residual block: which observation and feature it came from.
struct FeatureBlock {
  int observation = 0;
  std::string kind;  // "point", "segment", "conic"
  int index = 0;     // index within the observation's list of that kind
  int id = 0;        // landmark id (point, segment, circle or sphere)
  std::string label() const;  // e.g. "point 3"
  double sigma_px = 1.0;
  int num_residuals = 0;
  // The residual block holding it: the view's block of its kind (shared by
  // the view's features of that kind when the kind has no robust loss), its
  // residuals at [first_residual, first_residual + num_residuals).
  ceres::ResidualBlockId residual_block = nullptr;
  int first_residual = 0;
};

// One free column of the problem's Jacobian (tangent space) and its owner.
struct ParameterColumn {
  std::string name;        // e.g. "stations[2].theta", "hand_from_camera.rotation[1]"
  RefineParameter group;   // the name it is fixed or freed by
  int station = -1;        // its station, for station columns
  int block = 0;           // index into BundleProblem::free_blocks()
};

class BundleProblem {
 public:
  BundleProblem(const BundleProblem&) = delete;
  BundleProblem& operator=(const BundleProblem&) = delete;

  ceres::Problem& problem() { return *problem_; }
  const Dataset& dataset() const { return *dataset_; }
  // The current values of the parameter blocks.
  CalibrationEstimate Estimate() const;
  // Overwrites every parameter block with `estimate` (same dataset).
  void SetEstimate(const CalibrationEstimate& estimate);

  // The parameter blocks, for residuals a caller adds to problem() (a
  // measured offset, a prior of one's own; examples/custom_residual.cc):
  // hand_from_camera and a spatial station are [qw, qx, qy, qz, tx, ty, tz]
  // (estimation/refine/chain.h; a planar station is [x, y, theta]), the
  // intrinsics [f, S, cx, cy, k1, k2, p1, p2, k3].
  double* hand_from_camera_block() { return hand_from_camera_.data(); }
  double* station_block(int k) { return stations_.at(k).data(); }
  double* intrinsics_block() { return intrinsics_.data(); }

  const std::vector<FeatureBlock>& features() const { return features_; }
  // The free (non-constant) blocks in Jacobian column order, and a name for
  // every column.
  const std::vector<double*>& free_blocks() const { return free_blocks_; }
  const std::vector<ParameterColumn>& columns() const { return columns_; }
  // Whether each block of free_blocks() belongs to one station (the
  // Schur elimination group) and which.
  const std::vector<int>& free_block_station() const { return free_block_station_; }

  // Total cost (0.5 * sum of squared whitened residuals, losses applied).
  double Cost();
  // RMS in pixels of every feature residual component (no loss, no priors).
  double ReprojectionRmsPx();
  // The RMS residual in pixels (no loss) of every feature (features()
  // order), each residual block evaluated once (a view's block holds all its
  // features: asking feature by feature would evaluate it once per feature);
  // infinite where a block does not evaluate.
  std::vector<double> FeatureRmsPx();
  // Every feature's residuals in pixels (whitened residual times its sigma,
  // no loss), features() order; false when some block does not evaluate
  // (its features' lists are then empty).
  bool FeatureResiduals(std::vector<std::vector<double>>* residuals_px);
  // Whether every feature evaluates (no point behind the camera).
  bool AllFeaturesEvaluate();

  // Fixes a whole named parameter (e.g. after the observability check).
  void Fix(RefineParameter p);
  // Holds one distortion coefficient (0..4: k1, k2, p1, p2, k3) at its
  // current value, the others keeping their state.
  void FixDistortionCoefficient(int k);
  bool IsFree(RefineParameter p) const { return options_.parameters.IsFree(p); }
  const RefineOptions& options() const { return options_; }
  int reduced_size() const;  // columns outside the station group

 private:
  friend StatusOr<std::unique_ptr<BundleProblem>> BuildProblem(const Dataset&,
                                                                const CalibrationEstimate&,
                                                                const RefineOptions&);
  BundleProblem() = default;
  // The steps of BuildProblem.
  Status AddParameterBlocks(const CalibrationEstimate& seed);
  Status AddObservation(int index, const Eigen::VectorXd& joint_offsets);
  void AddPriors();
  Status CheckSeedEvaluates();
  void CollectFreeBlocks();
  void RefreshIntrinsics();  // the intrinsics block's manifold from the selection

  const Dataset* dataset_ = nullptr;
  RefineOptions options_;
  std::unique_ptr<ceres::Problem> problem_;
  BaseType base_ = BaseType::kPlanar;
  std::vector<std::array<double, kPoseBlockSize>> stations_;
  std::array<double, kPoseBlockSize> hand_from_camera_{};
  std::array<double, kIntrinsicsSize> intrinsics_{};
  std::array<double, kPoseBlockSize> landmark_{};
  std::vector<double> joint_offsets_;
  std::vector<std::vector<double>> joints_;  // per observation (encoder noise)
  bool arm_in_problem_ = false;
  std::shared_ptr<const DhArm> arm_;  // shared by the costs that evaluate the arm
  Camera camera_template_;  // pitch, size
  int num_distortion_ = 2;
  std::vector<FeatureBlock> features_;
  std::vector<double*> free_blocks_;
  std::vector<int> free_block_station_;
  std::vector<ParameterColumn> columns_;
};

// Builds the problem over `dataset` (kept by reference: it must outlive the
// problem) starting from `seed`. Fails with a message on options that do not
// validate, a station without observations, ids out of range, or a seed that
// does not evaluate (NaN, a point behind the camera).
StatusOr<std::unique_ptr<BundleProblem>> BuildProblem(const Dataset& dataset,
                                                      const CalibrationEstimate& seed,
                                                      const RefineOptions& options);

// One feature judged an outlier after the solve.
struct OutlierReport {
  int observation = 0;
  std::string feature;  // e.g. "point 3", "segment 1", "conic 0"
  double residual_px = 0.0;
};

struct RefineSummary {
  CalibrationEstimate estimate;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double reprojection_rms_px = 0.0;
  int iterations = 0;
  double solve_seconds = 0.0;
  std::string termination;  // Ceres' termination type and message
  bool converged = false;
  bool interrupted = false;  // options.should_stop fired during the solve
  bool abandoned = false;    // SolveControl::abandon stopped it
  std::vector<OutlierReport> outliers;

  // Covariance of the free parameters (ceres::Covariance), when computed.
  bool has_covariance = false;
  // Per station: planar bases (x, y, theta) 3x3 in m^2, m rad, rad^2;
  // spatial bases the 6x6 tangent covariance (rotation, translation).
  std::vector<Eigen::MatrixXd> station_covariance;
  // Per free column (BundleProblem::columns()), its standard deviation.
  std::vector<std::string> column_names;
  Eigen::VectorXd column_sigmas;
  std::string covariance_message;  // why it is missing, when it is
};

// How one solve runs beyond the problem's options: the driver's part
// (estimation/refine/refine.h).
struct SolveControl {
  bool compute_covariance = true;
  // Called after every successful iteration with its number (1, 2, ...) and
  // cost; true abandons the solve: the summary then says `abandoned`, has no
  // outlier list or covariance, and its estimate is where the solve stopped.
  std::function<bool(int iteration, double cost)> abandon;
};

// Solves the built problem in place; the covariance as options.driver says.
RefineSummary Solve(BundleProblem* problem);
RefineSummary Solve(BundleProblem* problem, const SolveControl& control);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_PROBLEM_H_

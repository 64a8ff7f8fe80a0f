// What the data determine, before solving, and the Cramer-Rao bound.
//
// Both start from the whitened Jacobian J of the refinement problem
// (estimation/refine/problem.h) over its free parameters, in the tangent
// space of the manifolds, evaluated with Problem::Evaluate into a CRSMatrix
// (no robust loss). With residuals whitened to sigmas, J^T J is the Fisher
// information and its inverse the covariance (at the assumed sigma_px).
//
// Method (any size, cost linear in the observations). The columns are
// scaled to unit norm (so the test is unit-free), H = D J^T J D is
// accumulated block-wise: one small dense block per station (x, y, theta or
// the 6 pose directions), station/global coupling blocks and the global
// block (intrinsics, hand-eye, offsets, landmark). Every station block is
// eliminated (Schur complement), leaving S = H_gg - sum_s H_gs H_ss^-1 H_sg.
// H is singular exactly when some H_ss or S is, so the rank is exact; the
// null directions of S are back-substituted into the stations so that a
// direction involving both a global parameter and station headings is
// reported with both. The condition reported is sqrt(max eigenvalue / min
// eigenvalue) over the H_ss and S pieces, a lower bound of the condition of
// the column-scaled J. Whenever J has at most 1e7 entries the rank, the
// null directions and the exact condition come instead from a dense SVD of
// the column-scaled J (the normal equations square the condition and, after
// the Schur elimination, resolve it only to ~1e6). Covariance: the global block is D S^-1 D, a station's
// D (H_ss^-1 + H_ss^-1 H_sg S^-1 H_gs H_ss^-1) D.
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
#ifndef ACTIVECAL_ESTIMATION_BUNDLE_ANALYSIS_H_
#define ACTIVECAL_ESTIMATION_BUNDLE_ANALYSIS_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/refine/problem.h"
#include "estimation/dataset/dataset.h"
#include "geometry/status.h"

namespace activecal {

struct InformationResult {
  std::vector<ParameterColumn> columns;  // BundleProblem::columns()
  int num_columns = 0;
  int rank = 0;
  double condition = 0.0;
  // Unit null directions of the column-scaled J (one per rank deficiency),
  // over all columns.
  std::vector<Eigen::VectorXd> null_directions;
  // sqrt(diag(covariance)) per column, parameter units (m, rad, px, f's
  // unit); +inf on columns in a null direction.
  Eigen::VectorXd sigmas;
  // Per station: its marginal covariance (planar: x, y, theta).
  std::vector<Eigen::MatrixXd> station_covariance;
};

// The information analysis at the problem's current parameter values.
StatusOr<InformationResult> ComputeInformation(BundleProblem* problem);

struct ObservabilityReport {
  InformationResult information;
  std::vector<RefineParameter> undetermined;  // named parameter groups
  std::string message;                         // empty when everything is determined
  bool ok() const { return message.empty(); }
};

// Rank, condition and the parameters the data cannot determine.
StatusOr<ObservabilityReport> AnalyzeObservability(BundleProblem* problem);

// The Cramer-Rao bound of the refinement on `dataset` (its observations set
// where the features are; the values do not matter for points, and only to
// second order for segments and conics): the problem is built at the ground
// truth, its whitened Jacobian gives J^T J, the inverse's diagonal bounds
// every free parameter's variance. Efficiency of an estimator is then
// RMSE / sqrt(CRLB) (1 = efficient).
struct CramerRaoBound {
  InformationResult information;
  std::vector<double> station_position_sigma_m;    // sqrt(var x + var y) per station
  std::vector<double> station_heading_sigma_rad;   // planar bases
  double focal_length_sigma = 0.0;                 // 0 when f is fixed
  double scale_x_sigma = 0.0;
};
StatusOr<CramerRaoBound> ComputeCramerRaoBound(const Dataset& dataset, const GroundTruth& truth,
                                               const RefineOptions& options);

// The whole refinement: each candidate seed is checked (a bad one is
// reported, never used silently) and costed; the observability check runs at
// the lowest-cost one (it refuses, or fixes the named parameters when
// options.fix_unobservable); then the solve runs from every usable seed
// (options.refine_every_seed, default) or from the lowest-cost one only, and
// the lowest final cost wins; then the covariance. When options.should_stop
// fires, the result is the error "interrupted", never a partial estimate.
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
  std::vector<RefineParameter> fixed_by_observability;
};
StatusOr<RefineResult> Refine(const Dataset& dataset, const std::vector<NamedSeed>& seeds,
                              const RefineOptions& options);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_BUNDLE_ANALYSIS_H_

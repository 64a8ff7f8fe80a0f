// The Fisher information of the joint refinement and the Schur elimination
// of its stations: the one place where the whitened Jacobian J of a problem
// (estimation/refine/problem.h) becomes J^T J. The observability check
// (observability.h), the Cramer-Rao bound (cramer_rao.h) and the posture
// planner (estimation/planning/posture_planner.h) all use it.
//
// J is taken over the problem's free parameters, in the tangent space of the
// manifolds, evaluated with Problem::Evaluate into a CRSMatrix (no robust
// loss). With residuals whitened to sigmas, J^T J is the Fisher information
// and its inverse the covariance (at the assumed sigma_px).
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
// the Schur elimination, resolve it only to ~1e6). Covariance: the global
// block is D S^-1 D, a station's D (H_ss^-1 + H_ss^-1 H_sg S^-1 H_gs H_ss^-1) D.
#ifndef ACTIVECAL_ESTIMATION_REFINE_INFORMATION_H_
#define ACTIVECAL_ESTIMATION_REFINE_INFORMATION_H_

#include <functional>
#include <vector>

#include <Eigen/Core>
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include "estimation/refine/problem.h"
#include "geometry/status.h"

namespace activecal {

// The whitened Jacobian (no robust loss) of the problem's free columns at the
// current parameter values, over `residual_blocks` in that order (every
// block in the problem's order when empty).
StatusOr<ceres::CRSMatrix> WhitenedJacobian(BundleProblem* problem,
                                            const std::vector<ceres::ResidualBlockId>& residual_blocks = {});

// J^T J of rows [row_begin, row_end) of J as runs of consecutive rows on the
// same columns (one residual block's rows: a view's every corner): for each
// run, its columns (k of them, J's column indices) and its k x k block
// B^T B, lower triangle filled. The caller scatters each run's block.
void ForEachRowRun(const ceres::CRSMatrix& j, int row_begin, int row_end,
                   const std::function<void(const int* columns, int k, const Eigen::MatrixXd& btb)>& add);

// J^T J of the whole J (num_cols x num_cols, both triangles).
Eigen::MatrixXd InformationMatrix(const ceres::CRSMatrix& j);

// J^T J held in the blocks of a Schur elimination: each column belongs to a
// group g >= 0 (eliminated; a station) or to the kept block (-1). Different
// groups never share a residual (stations never do), so group-group
// coupling is not held.
class BlockInformation {
 public:
  BlockInformation(std::vector<int> column_group, int num_groups);

  // Adds the rows [row_begin, row_end) of J.
  void AddRows(const ceres::CRSMatrix& j, int row_begin, int row_end);
  // Scales column c by d[c]: H <- D H D.
  void Scale(const Eigen::VectorXd& d);
  // D that scales every column to a unit diagonal (1 for an empty column).
  Eigen::VectorXd UnitDiagonalScale() const;

  int num_columns() const { return static_cast<int>(column_group_.size()); }
  int num_groups() const { return static_cast<int>(group_columns_.size()); }
  const std::vector<int>& kept_columns() const { return kept_columns_; }
  const std::vector<int>& group_columns(int g) const { return group_columns_[g]; }
  const Eigen::MatrixXd& kept() const { return hkk_; }       // H_kk
  const Eigen::MatrixXd& group(int g) const { return hgg_[g]; }    // H_gg
  const Eigen::MatrixXd& coupling(int g) const { return hgk_[g]; }  // H_gk
  // The largest eigenvalue over the diagonal blocks (1 when none is
  // positive): the reference of the rank tolerance.
  double LargestBlockEigenvalue() const;

 private:
  std::vector<int> column_group_, column_local_;
  std::vector<int> kept_columns_;
  std::vector<std::vector<int>> group_columns_;
  Eigen::MatrixXd hkk_;
  std::vector<Eigen::MatrixXd> hgg_, hgk_;
};

// Pseudo-inverse of a symmetric PSD matrix dropping eigenvalues below
// tol2 * reference (tol2 = rank_tolerance^2: eigenvalues of J^T J are
// squared singular values of J), with the dropped eigenvectors.
struct SymmetricInverse {
  Eigen::MatrixXd pinv;
  std::vector<Eigen::VectorXd> null_vectors;
  double min_eig = 0.0, max_eig = 0.0;
};
SymmetricInverse InvertSymmetric(const Eigen::MatrixXd& a, double tol2, double reference);

// Every group eliminated: S = H_kk - sum_g H_gk^T H_gg^+ H_gk, and each
// group's pseudo-inverse (empty groups: an empty inverse).
struct SchurElimination {
  std::vector<SymmetricInverse> group_inverse;
  Eigen::MatrixXd reduced;
};
SchurElimination EliminateGroups(const BlockInformation& h, double tol2, double reference);

// The information analysis at the problem's current parameter values.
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
StatusOr<InformationResult> ComputeInformation(BundleProblem* problem);

// Components of a null direction at least this fraction of its largest
// name the parameter.
inline constexpr double kNullComponentFraction = 0.1;

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_INFORMATION_H_

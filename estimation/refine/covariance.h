// The covariance of a refined estimate in the tangent space of the
// manifolds: every free column's sigma and each station's block. At the
// assumed sigma_px; the observability check (observability.h) says
// beforehand whether it exists.
//
// From the normal equations (NormalEquationsCovariance) where that is as
// exact as ceres::Covariance's SPARSE_QR, else from SPARSE_QR: on a 28-view,
// 408-corner board 0.02 s against 0.09 s, the sigmas the same to 1e-9.
#ifndef ACTIVECAL_ESTIMATION_REFINE_COVARIANCE_H_
#define ACTIVECAL_ESTIMATION_REFINE_COVARIANCE_H_

#include <optional>

#include <Eigen/Core>

#include "estimation/refine/problem.h"

namespace activecal {

// Where the normal equations are used: at most this many free columns (the
// dense J^T J and its eigen-decomposition), and a column-scaled J^T J whose
// condition is at most kNormalEquationsMaxCondition (its inverse then holds
// about 6 digits; the column-scaled J of a 28-view chessboard has condition
// 350, the bundled corridor's 4,400: 1.2e5 and 1.9e7 for J^T J).
inline constexpr int kNormalEquationsMaxColumns = 160;
inline constexpr double kNormalEquationsMaxCondition = 1e10;

// The covariance of every free column (BundleProblem::columns() order,
// tangent space, at the assumed sigma_px): (J^T J)^-1 with J the whitened
// Jacobian (estimation/refine/information.h), column-scaled before the
// inverse. Nullopt where a robust loss is in use (ceres' covariance applies
// it), there are more columns than kNormalEquationsMaxColumns or J^T J is
// worse conditioned than kNormalEquationsMaxCondition (rank deficiency
// included): SPARSE_QR is then the one to use.
std::optional<Eigen::MatrixXd> NormalEquationsCovariance(BundleProblem* problem);

// Fills summary->station_covariance, column_names, column_sigmas and
// has_covariance (or covariance_message, why there is none).
void ComputeCovariance(BundleProblem* problem, RefineSummary* summary);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COVARIANCE_H_

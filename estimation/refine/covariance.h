// The covariance of a refined estimate (ceres::Covariance, SPARSE_QR) in the
// tangent space of the manifolds: every free column's sigma and each
// station's block. At the assumed sigma_px; the observability check
// (observability.h) says beforehand whether it exists.
#ifndef ACTIVECAL_ESTIMATION_REFINE_COVARIANCE_H_
#define ACTIVECAL_ESTIMATION_REFINE_COVARIANCE_H_

#include "estimation/refine/problem.h"

namespace activecal {

// Fills summary->station_covariance, column_names, column_sigmas and
// has_covariance (or covariance_message, why there is none).
void ComputeCovariance(BundleProblem* problem, RefineSummary* summary);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COVARIANCE_H_

// The Cramer-Rao bound beside every estimate: the best any unbiased
// estimator can do on a dataset, from the Fisher information of the
// refinement (estimation/refine/information.h) at the ground truth.
#ifndef ACTIVECAL_ESTIMATION_REFINE_CRAMER_RAO_H_
#define ACTIVECAL_ESTIMATION_REFINE_CRAMER_RAO_H_

#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/refine/information.h"
#include "estimation/refine/options.h"
#include "geometry/status.h"

namespace activecal {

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

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_CRAMER_RAO_H_

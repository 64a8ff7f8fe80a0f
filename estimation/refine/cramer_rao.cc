#include "estimation/refine/cramer_rao.h"

#include <cmath>

#include "estimation/dataset/estimate.h"

namespace activecal {

StatusOr<CramerRaoBound> ComputeCramerRaoBound(const Dataset& dataset, const GroundTruth& truth,
                                               const RefineOptions& options) {
  // The bound is for the Gaussian model: no robust loss.
  RefineOptions o = options;
  o.measurement.SetAllLosses(LossType::kNone, 1.0);
  auto bp = BuildProblem(dataset, EstimateFromTruth(dataset, truth), o);
  if (!bp.ok()) return bp.status();
  auto info = ComputeInformation(bp->get());
  if (!info.ok()) return info.status();
  CramerRaoBound out;
  out.information = std::move(info).value();
  const int num_stations = static_cast<int>(dataset.stations.size());
  for (int s = 0; s < num_stations; ++s) {
    const Eigen::MatrixXd& c = out.information.station_covariance[s];
    if (c.rows() == 3) {
      out.station_position_sigma_m.push_back(std::sqrt(c(0, 0) + c(1, 1)));
      out.station_heading_sigma_rad.push_back(std::sqrt(c(2, 2)));
    } else if (c.rows() == 6) {
      out.station_position_sigma_m.push_back(std::sqrt(c(3, 3) + c(4, 4) + c(5, 5)));
      out.station_heading_sigma_rad.push_back(std::sqrt(c(2, 2)));
    } else {
      out.station_position_sigma_m.push_back(0.0);
      out.station_heading_sigma_rad.push_back(0.0);
    }
  }
  for (int c = 0; c < out.information.num_columns; ++c) {
    if (out.information.columns[c].name == "focal_length") {
      out.focal_length_sigma = out.information.sigmas[c];
    }
    if (out.information.columns[c].name == "scale_x") out.scale_x_sigma = out.information.sigmas[c];
  }
  return out;
}

}  // namespace activecal

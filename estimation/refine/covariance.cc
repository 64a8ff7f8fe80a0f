#include "estimation/refine/covariance.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <ceres/covariance.h>

#include "estimation/refine/information.h"

namespace activecal {

std::optional<Eigen::MatrixXd> NormalEquationsCovariance(BundleProblem* bp) {
  const MeasurementModel& m = bp->options().measurement;
  for (const LossSpec& l : {m.point_loss, m.segment_loss, m.conic_loss}) {
    if (l.type != LossType::kNone) return std::nullopt;
  }
  const int n = static_cast<int>(bp->columns().size());
  if (n == 0 || n > kNormalEquationsMaxColumns) return std::nullopt;
  auto jacobian = WhitenedJacobian(bp);
  if (!jacobian.ok()) return std::nullopt;
  const ceres::CRSMatrix& j = *jacobian;
  const Eigen::MatrixXd h = InformationMatrix(j);
  // Columns scaled to a unit diagonal: the condition is then unit-free.
  Eigen::VectorXd d(n);
  for (int c = 0; c < n; ++c) {
    if (!(h(c, c) > 0.0) || !std::isfinite(h(c, c))) return std::nullopt;  // an empty column
    d[c] = 1.0 / std::sqrt(h(c, c));
  }
  const Eigen::MatrixXd scaled = d.asDiagonal() * h * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  if (eig.info() != Eigen::Success) return std::nullopt;
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  if (!(lambda[0] > 0.0) || !(lambda[n - 1] <= kNormalEquationsMaxCondition * lambda[0])) return std::nullopt;
  const Eigen::MatrixXd& v = eig.eigenvectors();
  const Eigen::MatrixXd inverse = v * lambda.cwiseInverse().asDiagonal() * v.transpose();
  return Eigen::MatrixXd(d.asDiagonal() * inverse * d.asDiagonal());
}

void ComputeCovariance(BundleProblem* bp, RefineSummary* summary) {
  ceres::Covariance::Options co;
  // SuiteSparseQR's threads reorder its sums: one thread unless the results
  // may differ in the last bits with the count (SolverOptions::deterministic).
  co.num_threads = bp->options().solver.deterministic ? 1 : bp->options().solver.threads;
  co.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(co);
  const std::vector<double*>& blocks = bp->free_blocks();
  std::vector<std::pair<const double*, const double*>> pairs;
  for (double* b : blocks) pairs.emplace_back(b, b);
  summary->has_covariance = false;
  summary->station_covariance.clear();
  if (blocks.empty()) {
    summary->covariance_message = "no free parameters";
    return;
  }
  const std::optional<Eigen::MatrixXd> dense = NormalEquationsCovariance(bp);
  if (!dense && !covariance.Compute(pairs, &bp->problem())) {
    summary->covariance_message =
        "covariance not computed: the Jacobian is rank deficient at the solution";
    return;
  }
  summary->column_names.clear();
  summary->column_sigmas.resize(static_cast<int>(bp->columns().size()));
  int column = 0;
  const int num_stations = static_cast<int>(bp->dataset().stations.size());
  summary->station_covariance.assign(num_stations, Eigen::MatrixXd());
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int size = bp->problem().ParameterBlockTangentSize(blocks[b]);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(size, size);
    if (dense) {
      c = dense->block(column, column, size, size);
    } else {
      covariance.GetCovarianceBlockInTangentSpace(blocks[b], blocks[b], c.data());
    }
    for (int i = 0; i < size; ++i, ++column) {
      summary->column_names.push_back(bp->columns()[column].name);
      summary->column_sigmas[column] = std::sqrt(std::max(0.0, c(i, i)));
    }
    const int station = bp->free_block_station()[b];
    if (station >= 0) summary->station_covariance[station] = c;
  }
  summary->has_covariance = true;
}

}  // namespace activecal

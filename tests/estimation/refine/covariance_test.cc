// The normal equations' covariance (estimation/refine/covariance.h) against
// ceres::Covariance's SPARSE_QR on the same problem: the same matrix to a
// named tolerance where it is used (a planar-base scene, the 28-view
// chessboard with its spatial base and 5 distortion coefficients), and
// nothing where it must not be used (a robust loss, a rank-deficient
// problem), which ComputeCovariance then leaves to SPARSE_QR. And the
// Jacobian both read (information.h's WhitenedJacobian, written straight
// from each residual block's cost) against ceres::Problem::Evaluate's.
#include "estimation/refine/covariance.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <ceres/covariance.h>
#include <gtest/gtest.h>

#include "estimation/refine/information.h"
#include "estimation/refine/problem.h"
#include "tests/estimation/refine/bundle_scene.h"
#include "tests/estimation/refine/chessboard_scene.h"

namespace activecal {
namespace {

// Largest |C_ij - R_ij| / sqrt(R_ii R_jj): unit-free, and a correlation-
// sized error of 1e-9 means the sigmas agree to 9 digits.
constexpr double kSameCovariance = 1e-9;

// SPARSE_QR's covariance of every free column (columns() order).
std::optional<Eigen::MatrixXd> SparseQrCovariance(BundleProblem* bp) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(co);
  const std::vector<double*>& blocks = bp->free_blocks();
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t a = 0; a < blocks.size(); ++a)
    for (size_t b = a; b < blocks.size(); ++b) pairs.emplace_back(blocks[a], blocks[b]);
  if (!covariance.Compute(pairs, &bp->problem())) return std::nullopt;
  std::vector<int> offset(blocks.size() + 1, 0);
  for (size_t b = 0; b < blocks.size(); ++b) offset[b + 1] = offset[b] + bp->problem().ParameterBlockTangentSize(blocks[b]);
  Eigen::MatrixXd c(offset.back(), offset.back());
  for (size_t a = 0; a < blocks.size(); ++a) {
    for (size_t b = a; b < blocks.size(); ++b) {
      const int na = offset[a + 1] - offset[a], nb = offset[b + 1] - offset[b];
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block(na, nb);
      covariance.GetCovarianceBlockInTangentSpace(blocks[a], blocks[b], block.data());
      c.block(offset[a], offset[b], na, nb) = block;
      c.block(offset[b], offset[a], nb, na) = block.transpose();
    }
  }
  return c;
}

double Difference(const Eigen::MatrixXd& c, const Eigen::MatrixXd& reference) {
  double worst = 0.0;
  for (int i = 0; i < c.rows(); ++i)
    for (int j = 0; j < c.cols(); ++j)
      worst = std::max(worst, std::abs(c(i, j) - reference(i, j)) / std::sqrt(reference(i, i) * reference(j, j)));
  return worst;
}

void ExpectSameAsSparseQr(const Dataset& dataset, const CalibrationEstimate& at, const RefineOptions& options) {
  auto bp = BuildProblem(dataset, at, options);
  ASSERT_TRUE(bp.ok()) << bp.message();
  const std::optional<Eigen::MatrixXd> normal = NormalEquationsCovariance(bp->get());
  const std::optional<Eigen::MatrixXd> qr = SparseQrCovariance(bp->get());
  ASSERT_TRUE(normal.has_value());
  ASSERT_TRUE(qr.has_value());
  ASSERT_EQ(normal->rows(), static_cast<int>((*bp)->columns().size()));
  EXPECT_LT(Difference(*normal, *qr), kSameCovariance);
  std::printf("%d columns: largest difference %.3g\n", static_cast<int>(normal->rows()), Difference(*normal, *qr));
}

TEST(NormalEquationsCovariance, PlanarBaseSceneMatchesSparseQr) {
  testing::SceneSpec spec;
  spec.noise_px = 0.5;
  const testing::Scene scene = testing::MakeScene(spec);
  ExpectSameAsSparseQr(scene.dataset, EstimateFromTruth(scene.dataset, scene.truth), RefineOptions{});
}

TEST(NormalEquationsCovariance, ChessboardHandEyeMatchesSparseQr) {
  const testing::ChessboardScene scene = testing::MakeChessboardScene({});
  RefineOptions options;
  ASSERT_TRUE(options.parameters.Apply("distortion", true).ok());
  ExpectSameAsSparseQr(scene.dataset, EstimateFromTruth(scene.dataset, scene.truth), options);
}

TEST(NormalEquationsCovariance, LeftToSparseQrUnderARobustLoss) {
  const testing::Scene scene = testing::MakeScene(testing::SceneSpec{});
  RefineOptions options;
  options.measurement.SetAllLosses(LossType::kCauchy, 3.0);
  auto bp = BuildProblem(scene.dataset, EstimateFromTruth(scene.dataset, scene.truth), options);
  ASSERT_TRUE(bp.ok());
  EXPECT_FALSE(NormalEquationsCovariance(bp->get()).has_value());
}

TEST(NormalEquationsCovariance, LeftToSparseQrWhenRankDeficient) {
  // A free landmark opens the gauge (the whole scene moves in the floor
  // plane): J^T J is singular.
  const testing::Scene scene = testing::MakeScene(testing::SceneSpec{});
  RefineOptions options;
  options.parameters.Set(RefineParameter::kLandmark, true);
  auto bp = BuildProblem(scene.dataset, EstimateFromTruth(scene.dataset, scene.truth), options);
  ASSERT_TRUE(bp.ok());
  EXPECT_FALSE(NormalEquationsCovariance(bp->get()).has_value());
  // ComputeCovariance then says so, as SPARSE_QR does.
  RefineSummary summary;
  ComputeCovariance(bp->get(), &summary);
  EXPECT_FALSE(summary.has_covariance);
  EXPECT_NE(summary.covariance_message.find("rank deficient"), std::string::npos) << summary.covariance_message;
}

// The same Jacobian as ceres::Problem::Evaluate (free blocks, tangent
// spaces, no loss) over every block and over a reordered subset.
constexpr double kSameJacobian = 1e-12;

Eigen::MatrixXd Dense(const ceres::CRSMatrix& j) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(j.num_rows, j.num_cols);
  for (int r = 0; r < j.num_rows; ++r)
    for (int a = j.rows[r]; a < j.rows[r + 1]; ++a) d(r, j.cols[a]) += j.values[a];
  return d;
}

void ExpectSameJacobianAsCeres(const Dataset& dataset, const CalibrationEstimate& at, const RefineOptions& options) {
  auto bp = BuildProblem(dataset, at, options);
  ASSERT_TRUE(bp.ok()) << bp.message();
  std::vector<ceres::ResidualBlockId> all;
  (*bp)->problem().GetResidualBlocks(&all);
  std::vector<ceres::ResidualBlockId> subset(all.rbegin(), all.rend());
  subset.resize(std::max<size_t>(1, subset.size() / 2));
  for (const std::vector<ceres::ResidualBlockId>& blocks : {std::vector<ceres::ResidualBlockId>{}, subset}) {
    auto ours = WhitenedJacobian(bp->get(), blocks);
    ASSERT_TRUE(ours.ok()) << ours.message();
    ceres::Problem::EvaluateOptions eo;
    eo.parameter_blocks = (*bp)->free_blocks();
    eo.residual_blocks = blocks;
    eo.apply_loss_function = false;
    ceres::CRSMatrix reference;
    ASSERT_TRUE((*bp)->problem().Evaluate(eo, nullptr, nullptr, nullptr, &reference));
    ASSERT_EQ(ours->num_rows, reference.num_rows);
    ASSERT_EQ(ours->num_cols, reference.num_cols);
    const Eigen::MatrixXd a = Dense(*ours), b = Dense(reference);
    EXPECT_LE((a - b).cwiseAbs().maxCoeff(), kSameJacobian * b.cwiseAbs().maxCoeff());
    // And J^T J from its runs of rows as from every entry.
    EXPECT_LE((InformationMatrix(*ours) - b.transpose() * b).cwiseAbs().maxCoeff(),
              kSameJacobian * (b.transpose() * b).cwiseAbs().maxCoeff());
  }
}

TEST(WhitenedJacobian, SameAsCeresOnAPlanarBaseScene) {
  testing::SceneSpec spec;
  spec.noise_px = 0.5;
  const testing::Scene scene = testing::MakeScene(spec);
  ExpectSameJacobianAsCeres(scene.dataset, EstimateFromTruth(scene.dataset, scene.truth), RefineOptions{});
}

TEST(WhitenedJacobian, SameAsCeresOnTheChessboardWithDistortion) {
  testing::ChessboardSceneSpec spec;
  spec.views = 6;
  const testing::ChessboardScene scene = testing::MakeChessboardScene(spec);
  RefineOptions options;
  ASSERT_TRUE(options.parameters.Apply("distortion", true).ok());
  ExpectSameJacobianAsCeres(scene.dataset, EstimateFromTruth(scene.dataset, scene.truth), options);
}

}  // namespace
}  // namespace activecal

#include "geometry/triangular_factor.h"

#include <random>

#include <Eigen/SVD>
#include <gtest/gtest.h>

namespace activecal {
namespace {

// Exact to rounding: Householder QR is backward stable, so R's singular
// values and R^T R match A's to a few ulps of the largest.
constexpr double kTolerance = 1e-11;

Eigen::MatrixXd RandomMatrix(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd a(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) a(r, c) = n(rng);
  return a;
}

Eigen::MatrixXd FactorOf(const Eigen::MatrixXd& a) {
  TriangularFactor f(static_cast<int>(a.cols()));
  for (int r = 0; r < a.rows(); ++r) {
    auto row = f.NextRow();
    EXPECT_TRUE(row.isZero()) << "row " << r << " handed out dirty";
    row = a.row(r);
  }
  EXPECT_EQ(f.rows(), a.rows());
  return f.R();
}

// Over several blocks (kMinBlockRows and 4 x columns), a block's worth, and
// fewer rows than a block: R^T R = A^T A and the same singular values.
TEST(TriangularFactor, GivesTheFactorOfATallMatrixRowByRow) {
  for (const auto& [rows, cols] : {std::pair{5000, 10}, {256, 13}, {40, 5}, {3000, 90}}) {
    const Eigen::MatrixXd a = RandomMatrix(rows, cols, 7u + static_cast<unsigned>(rows));
    const Eigen::MatrixXd r = FactorOf(a);
    ASSERT_EQ(r.rows(), cols);
    ASSERT_EQ(r.cols(), cols);
    EXPECT_TRUE(r.isUpperTriangular()) << rows << " x " << cols;
    const Eigen::MatrixXd ata = a.transpose() * a;
    EXPECT_LT((r.transpose() * r - ata).norm(), kTolerance * ata.norm()) << rows << " x " << cols;
    const Eigen::VectorXd sa = Eigen::JacobiSVD<Eigen::MatrixXd>(a).singularValues();
    const Eigen::VectorXd sr = Eigen::JacobiSVD<Eigen::MatrixXd>(r).singularValues();
    EXPECT_LT((sa - sr).norm(), kTolerance * sa[0]) << rows << " x " << cols;
  }
}

// Fewer rows than columns: a trapezoid with A's singular values and right
// singular vectors.
TEST(TriangularFactor, FewerRowsThanColumnsGiveATrapezoid) {
  const Eigen::MatrixXd a = RandomMatrix(4, 7, 3u);
  const Eigen::MatrixXd r = FactorOf(a);
  ASSERT_EQ(r.rows(), 4);
  ASSERT_EQ(r.cols(), 7);
  for (int c = 0; c < 4; ++c)
    for (int row = c + 1; row < 4; ++row) EXPECT_EQ(r(row, c), 0.0);
  const Eigen::MatrixXd ata = a.transpose() * a;
  EXPECT_LT((r.transpose() * r - ata).norm(), kTolerance * ata.norm());
}

// A row-count hint below the rows given (a short wide A held in its own
// size) still takes every row; above it, nothing changes.
TEST(TriangularFactor, RowHintsBoundTheBufferNotTheRows) {
  for (const auto& [rows, hint] : {std::pair{3, 3}, {3, 2}, {600, 5}, {600, 100000}}) {
    const Eigen::MatrixXd a = RandomMatrix(rows, 6, 21u + static_cast<unsigned>(hint));
    TriangularFactor f(6, hint);
    for (int r = 0; r < rows; ++r) {
      auto row = f.NextRow();
      ASSERT_TRUE(row.isZero());
      row = a.row(r);
    }
    const Eigen::MatrixXd r = f.R();
    const Eigen::MatrixXd ata = a.transpose() * a;
    EXPECT_LT((r.transpose() * r - ata).norm(), kTolerance * ata.norm()) << rows << " rows, hint " << hint;
  }
}

// A least-squares solve from the factor of [A b] (b as the last column):
// R's back-substitution of Q^T b is the solution, the residual norm is the
// last diagonal entry.
TEST(TriangularFactor, SolvesLeastSquaresWithTheRightHandSideCarried) {
  const Eigen::MatrixXd a = RandomMatrix(2000, 4, 11u);
  const Eigen::VectorXd x_true = (Eigen::VectorXd(4) << 1.0, -2.0, 0.5, 3.0).finished();
  const Eigen::VectorXd noise = 1e-3 * RandomMatrix(2000, 1, 12u);
  const Eigen::VectorXd b = a * x_true + noise;
  Eigen::MatrixXd ab(2000, 5);
  ab << a, b;
  const Eigen::MatrixXd r = FactorOf(ab);
  const Eigen::VectorXd x = r.topLeftCorner(4, 4).triangularView<Eigen::Upper>().solve(r.col(4).head(4));
  const Eigen::VectorXd expected = a.colPivHouseholderQr().solve(b);
  EXPECT_LT((x - expected).norm(), 1e-12);
  EXPECT_NEAR(std::abs(r(4, 4)), (a * expected - b).norm(), 1e-12);
}

}  // namespace
}  // namespace activecal

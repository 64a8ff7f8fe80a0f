// The triangular factor R of a tall matrix A given row by row: A = QR
// (Householder, backward stable) has A's singular values, right singular
// vectors and column norms, and the least-squares solution of A x = b is
// R's back-substitution of Q^T b (b carried as A's last columns). Blocks of
// rows are stacked under the R so far and factored again (tall-skinny QR):
// A itself is never stored, and each factorization fits in cache.
//
// Why not one Eigen::HouseholderQR of A: a 28-view, 408-corner board gives
// a 45,696 x 10 station matrix (estimation/closed_form/station_pose.cc) and
// a 22,848 x 20 Jacobian (estimation/refine/information.cc); built whole,
// the matrix alone (zeroed, first touched page by page) cost as much as its
// factorization, and the factorization ran from memory, not from cache.
#ifndef ACTIVECAL_GEOMETRY_TRIANGULAR_FACTOR_H_
#define ACTIVECAL_GEOMETRY_TRIANGULAR_FACTOR_H_

#include <algorithm>

#include <Eigen/Core>
#include <Eigen/QR>

namespace activecal {

class TriangularFactor {
 public:
  // Rows of A per block: at least this many, and 4 x the columns (the R
  // carried along is refactored with every block).
  static constexpr int kMinBlockRows = 256;
  // `max_rows`, where known (> 0): A's rows, so that a short wide A is held
  // in no more than its own size (one block, factored once); more rows are
  // still taken, in full blocks.
  explicit TriangularFactor(int cols, int max_rows = 0)
      : cols_(cols), buffer_(Eigen::MatrixXd::Zero(BufferRows(cols, max_rows), cols)) {}

  // The next row of A, zero on return, to be written (in full or only its
  // nonzeros).
  Eigen::MatrixXd::RowXpr NextRow() {
    if (used_ == buffer_.rows()) {
      Fold();
      if (used_ == buffer_.rows()) {
        // More rows than max_rows said: a full block from here on.
        const Eigen::Index old_rows = buffer_.rows();
        buffer_.conservativeResize(BufferRows(cols_, 0), Eigen::NoChange);
        buffer_.bottomRows(buffer_.rows() - old_rows).setZero();
      }
    }
    ++rows_;
    return buffer_.row(used_++);
  }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  // R: min(rows, cols) x cols, upper triangular (trapezoidal for fewer rows
  // than columns, with A's singular values and right vectors all the same).
  Eigen::MatrixXd R() {
    Fold();
    const int k = std::min(used_, cols_);
    Eigen::MatrixXd r = buffer_.topRows(k);
    return r;
  }

 private:
  static int BufferRows(int cols, int max_rows) {
    const int block = std::max(kMinBlockRows, 4 * cols) + cols;
    return max_rows > 0 ? std::min(block, std::max(max_rows, 1)) : block;
  }

  void Fold() {
    if (used_ == 0) return;
    Eigen::Ref<Eigen::MatrixXd> block = buffer_.topRows(used_);
    const Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(block);  // in place
    const int k = std::min(used_, cols_);
    // Keep R (the upper triangle), clear the reflectors below it (the rows
    // below R are handed out again, zero).
    for (int c = 0; c < cols_; ++c) {
      for (int r = c + 1; r < used_; ++r) buffer_(r, c) = 0.0;
    }
    used_ = k;
  }

  int cols_;
  Eigen::MatrixXd buffer_;
  int used_ = 0;  // rows of buffer_ in use (R's first)
  int rows_ = 0;  // rows of A
};

}  // namespace activecal

#endif  // ACTIVECAL_GEOMETRY_TRIANGULAR_FACTOR_H_

#include "estimation/refine/information.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <ceres/manifold.h>
#include <glog/logging.h>

#include "geometry/triangular_factor.h"

namespace activecal {
namespace {

// Up to this many Jacobian entries (rows x columns) the rank and condition
// come from a dense SVD of the column-scaled J (80 MB of doubles).
constexpr double kDenseSvdMaxEntries = 1e7;

}  // namespace

StatusOr<ceres::CRSMatrix> WhitenedJacobian(BundleProblem* bp,
                                            const std::vector<ceres::ResidualBlockId>& residual_blocks) {
  // Each residual block's cost evaluated here and written straight into the
  // CRS matrix: ceres::Problem::Evaluate builds its own sparse matrix and
  // copies it into a CRSMatrix, which on a 28-view, 408-corner board
  // (22,848 rows) cost five times the evaluation itself.
  ceres::Problem& problem = bp->problem();
  std::vector<ceres::ResidualBlockId> blocks = residual_blocks;
  if (blocks.empty()) problem.GetResidualBlocks(&blocks);
  std::unordered_map<const double*, int> first_column;
  int n = 0;
  for (double* b : bp->free_blocks()) {
    first_column[b] = n;
    n += problem.ParameterBlockTangentSize(b);
  }
  if (n != static_cast<int>(bp->columns().size())) {
    return Status::Error("internal: Jacobian has " + std::to_string(n) + " columns, " +
                         std::to_string(bp->columns().size()) + " names");
  }
  // Within a row, columns follow the residual block's parameter order (not
  // sorted as Ceres' are): every reader here takes (column, value) pairs.
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  ceres::CRSMatrix j;
  j.num_cols = n;
  j.num_rows = 0;
  std::vector<double*> params;
  // Sized first: growing the arrays as they fill was most of the time.
  size_t rows = 0, entries = 0;
  for (ceres::ResidualBlockId id : blocks) {
    problem.GetParameterBlocksForResidualBlock(id, &params);
    const size_t m = static_cast<size_t>(problem.GetCostFunctionForResidualBlock(id)->num_residuals());
    size_t width = 0;
    for (double* p : params) {
      if (first_column.count(p) > 0) width += static_cast<size_t>(problem.ParameterBlockTangentSize(p));
    }
    rows += m;
    entries += m * width;
  }
  j.rows.resize(rows + 1);
  j.cols.resize(entries);
  j.values.resize(entries);
  j.rows[0] = 0;
  size_t next_entry = 0;  // j's entries written so far
  std::vector<RowMajor> ambient;
  std::vector<double*> jacobians;
  std::vector<double> residuals;
  std::vector<RowMajor> tangent;
  std::vector<int> offset;
  for (ceres::ResidualBlockId id : blocks) {
    const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
    problem.GetParameterBlocksForResidualBlock(id, &params);
    const int m = cost->num_residuals();
    const size_t np = params.size();
    ambient.resize(np);
    tangent.resize(np);
    jacobians.assign(np, nullptr);
    offset.assign(np, -1);
    for (size_t i = 0; i < np; ++i) {
      const auto it = first_column.find(params[i]);
      if (it == first_column.end()) continue;
      offset[i] = it->second;
      // NaN until written, as Ceres does: an entry the cost leaves unset
      // fails the finite test below instead of keeping a stale value.
      ambient[i].setConstant(m, problem.ParameterBlockSize(params[i]), std::numeric_limits<double>::quiet_NaN());
      jacobians[i] = ambient[i].data();
    }
    residuals.resize(static_cast<size_t>(m));
    if (!cost->Evaluate(params.data(), residuals.data(), jacobians.data()) ||
        !std::all_of(residuals.begin(), residuals.end(), [](double v) { return std::isfinite(v); })) {
      return Status::Error("the Jacobian cannot be evaluated at these parameter values");
    }
    for (size_t i = 0; i < np; ++i) {
      if (offset[i] < 0) continue;
      const ceres::Manifold* manifold = problem.GetManifold(params[i]);
      if (manifold == nullptr) {
        tangent[i] = ambient[i];
        continue;
      }
      RowMajor plus(manifold->AmbientSize(), manifold->TangentSize());
      if (!manifold->PlusJacobian(params[i], plus.data())) {
        return Status::Error("the Jacobian cannot be evaluated at these parameter values");
      }
      tangent[i] = ambient[i] * plus;
    }
    size_t width_total = 0;
    for (size_t i = 0; i < np; ++i) width_total += offset[i] < 0 ? 0 : static_cast<size_t>(tangent[i].cols());
    CHECK_LE(next_entry + static_cast<size_t>(m) * width_total, entries);
    CHECK_LE(static_cast<size_t>(j.num_rows + m), rows);
    for (int r = 0; r < m; ++r) {
      int* cols = j.cols.data() + next_entry;
      double* values = j.values.data() + next_entry;
      for (size_t i = 0; i < np; ++i) {
        if (offset[i] < 0) continue;
        const int width = static_cast<int>(tangent[i].cols());
        const double* from = tangent[i].data() + static_cast<Eigen::Index>(r) * width;  // row-major
        for (int c = 0; c < width; ++c) {
          *cols++ = offset[i] + c;
          *values++ = from[c];
        }
      }
      next_entry = static_cast<size_t>(cols - j.cols.data());
      j.rows[static_cast<size_t>(j.num_rows + r + 1)] = static_cast<int>(next_entry);
    }
    j.num_rows += m;
  }
  // The sizes counted above are the sizes written (a cost's parameter
  // blocks do not change between the two loops).
  CHECK_EQ(next_entry, entries);
  CHECK_EQ(static_cast<size_t>(j.num_rows), rows);
  for (double v : j.values) {
    if (!std::isfinite(v)) return Status::Error("the Jacobian cannot be evaluated at these parameter values");
  }
  return j;
}

BlockInformation::BlockInformation(std::vector<int> column_group, int num_groups)
    : column_group_(std::move(column_group)), group_columns_(num_groups) {
  column_local_.resize(column_group_.size());
  for (size_t c = 0; c < column_group_.size(); ++c) {
    const int g = column_group_[c];
    std::vector<int>& owner = g >= 0 ? group_columns_[g] : kept_columns_;
    column_local_[c] = static_cast<int>(owner.size());
    owner.push_back(static_cast<int>(c));
  }
  const int k = static_cast<int>(kept_columns_.size());
  hkk_ = Eigen::MatrixXd::Zero(k, k);
  hgg_.resize(num_groups);
  hgk_.resize(num_groups);
  for (int g = 0; g < num_groups; ++g) {
    const int size = static_cast<int>(group_columns_[g].size());
    hgg_[g] = Eigen::MatrixXd::Zero(size, size);
    hgk_[g] = Eigen::MatrixXd::Zero(size, k);
  }
}

void ForEachRowRun(const ceres::CRSMatrix& j, int row_begin, int row_end,
                   const std::function<void(const int* columns, int k, const Eigen::MatrixXd& btb)>& add) {
  // A run's B^T B at once, then one scatter a run instead of one a row.
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::MatrixXd g;
  int r = row_begin;
  while (r < row_end) {
    const int begin = j.rows[r], k = j.rows[r + 1] - begin;
    int e = r + 1;
    while (e < row_end && j.rows[e + 1] - j.rows[e] == k &&
           std::equal(j.cols.begin() + j.rows[e], j.cols.begin() + j.rows[e] + k, j.cols.begin() + begin)) {
      ++e;
    }
    // The run's values are contiguous in J: a row-major block, read in place.
    const Eigen::Map<const RowMajor> b(j.values.data() + begin, e - r, k);
    g.setZero(k, k);
    g.selfadjointView<Eigen::Lower>().rankUpdate(b.transpose());
    add(j.cols.data() + begin, k, g);
    r = e;
  }
}

Eigen::MatrixXd InformationMatrix(const ceres::CRSMatrix& j) {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(j.num_cols, j.num_cols);
  ForEachRowRun(j, 0, j.num_rows, [&h](const int* cols, int k, const Eigen::MatrixXd& g) {
    for (int a = 0; a < k; ++a) {
      for (int c = 0; c < k; ++c) h(cols[a], cols[c]) += a >= c ? g(a, c) : g(c, a);
    }
  });
  return h;
}

void BlockInformation::AddRows(const ceres::CRSMatrix& j, int row_begin, int row_end) {
  ForEachRowRun(j, row_begin, row_end, [this](const int* cols, int k, const Eigen::MatrixXd& g) {
    for (int a = 0; a < k; ++a) {
      const int ca = cols[a];
      const int ga = column_group_[ca];
      for (int c = 0; c < k; ++c) {
        const int cb = cols[c];
        const double v = a >= c ? g(a, c) : g(c, a);
        const int gb = column_group_[cb];
        if (ga >= 0 && gb >= 0) {
          if (ga == gb) hgg_[ga](column_local_[ca], column_local_[cb]) += v;
          // Different groups never share a residual.
        } else if (ga >= 0) {
          hgk_[ga](column_local_[ca], column_local_[cb]) += v;
        } else if (gb < 0) {
          hkk_(column_local_[ca], column_local_[cb]) += v;
        }
      }
    }
  });
}

Eigen::VectorXd BlockInformation::UnitDiagonalScale() const {
  Eigen::VectorXd d(num_columns());
  for (int c = 0; c < num_columns(); ++c) {
    const int g = column_group_[c], l = column_local_[c];
    const double h = g >= 0 ? hgg_[g](l, l) : hkk_(l, l);
    d[c] = h > 0.0 ? 1.0 / std::sqrt(h) : 1.0;
  }
  return d;
}

void BlockInformation::Scale(const Eigen::VectorXd& d) {
  const auto part = [&d](const std::vector<int>& columns) {
    Eigen::VectorXd p(columns.size());
    for (size_t i = 0; i < columns.size(); ++i) p[static_cast<Eigen::Index>(i)] = d[columns[i]];
    return p;
  };
  const Eigen::VectorXd dk = part(kept_columns_);
  hkk_ = dk.asDiagonal() * hkk_ * dk.asDiagonal();
  for (int g = 0; g < num_groups(); ++g) {
    const Eigen::VectorXd dg = part(group_columns_[g]);
    hgg_[g] = dg.asDiagonal() * hgg_[g] * dg.asDiagonal();
    hgk_[g] = dg.asDiagonal() * hgk_[g] * dk.asDiagonal();
  }
}

double BlockInformation::LargestBlockEigenvalue() const {
  double max_eig = 0.0;
  for (const Eigen::MatrixXd& h : hgg_) {
    if (h.size() == 0) continue;
    max_eig = std::max(max_eig, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(h, Eigen::EigenvaluesOnly)
                                    .eigenvalues()
                                    .maxCoeff());
  }
  if (hkk_.size() > 0) {
    max_eig = std::max(max_eig, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(hkk_, Eigen::EigenvaluesOnly)
                                    .eigenvalues()
                                    .maxCoeff());
  }
  return max_eig > 0.0 ? max_eig : 1.0;
}

SymmetricInverse InvertSymmetric(const Eigen::MatrixXd& a, double tol2, double reference) {
  SymmetricInverse out;
  const int n = static_cast<int>(a.rows());
  out.pinv = Eigen::MatrixXd::Zero(n, n);
  if (n == 0) return out;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(a);
  const Eigen::VectorXd& w = eig.eigenvalues();
  out.min_eig = w(0);
  out.max_eig = w(n - 1);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd v = eig.eigenvectors().col(i);
    if (w(i) <= tol2 * reference) {
      out.null_vectors.push_back(v);
    } else {
      out.pinv += v * v.transpose() / w(i);
    }
  }
  return out;
}

SchurElimination EliminateGroups(const BlockInformation& h, double tol2, double reference) {
  SchurElimination out;
  out.group_inverse.resize(h.num_groups());
  out.reduced = h.kept();
  const bool any_kept = !h.kept_columns().empty();
  for (int g = 0; g < h.num_groups(); ++g) {
    if (h.group_columns(g).empty()) continue;
    out.group_inverse[g] = InvertSymmetric(h.group(g), tol2, reference);
    if (any_kept) out.reduced -= h.coupling(g).transpose() * out.group_inverse[g].pinv * h.coupling(g);
  }
  return out;
}

StatusOr<InformationResult> ComputeInformation(BundleProblem* bp) {
  const RefineOptions& options = bp->options();
  InformationResult out;
  out.columns = bp->columns();
  const int n = static_cast<int>(out.columns.size());
  out.num_columns = n;
  const int num_stations = static_cast<int>(bp->dataset().stations.size());
  out.station_covariance.assign(num_stations, Eigen::MatrixXd());
  if (n == 0) {
    out.sigmas.resize(0);
    return out;
  }
  auto jacobian = WhitenedJacobian(bp);
  if (!jacobian.ok()) return Status::Error("the Jacobian cannot be evaluated at the seed");
  const ceres::CRSMatrix& j = *jacobian;

  // Stations are the eliminated groups, the global parameters the kept block.
  std::vector<int> group(n);
  for (int c = 0; c < n; ++c) group[c] = out.columns[c].station;
  BlockInformation h(group, num_stations);
  h.AddRows(j, 0, j.num_rows);
  // Column scaling to unit diagonal.
  const Eigen::VectorXd d = h.UnitDiagonalScale();
  h.Scale(d);
  const std::vector<int>& globals = h.kept_columns();
  const int g = static_cast<int>(globals.size());
  Eigen::VectorXd dg(g);
  for (int i = 0; i < g; ++i) dg[i] = d[globals[i]];

  // The scaled H has unit diagonal (or zero for an empty column), so its
  // largest eigenvalue lies in [1, n]; use the largest diagonal-block
  // eigenvalue as the reference.
  const double tol2 = options.observability.rank_tolerance * options.observability.rank_tolerance;
  const double max_eig = h.LargestBlockEigenvalue();
  double min_eig = std::numeric_limits<double>::infinity();

  const SchurElimination elimination = EliminateGroups(h, tol2, max_eig);
  const std::vector<SymmetricInverse>& inv = elimination.group_inverse;
  for (int s = 0; s < num_stations; ++s) {
    const std::vector<int>& cols = h.group_columns(s);
    if (cols.empty()) continue;
    min_eig = std::min(min_eig, inv[s].min_eig);
    for (const Eigen::VectorXd& v : inv[s].null_vectors) {
      Eigen::VectorXd full = Eigen::VectorXd::Zero(n);
      for (size_t i = 0; i < cols.size(); ++i) full[cols[i]] = v[static_cast<Eigen::Index>(i)];
      out.null_directions.push_back(full);
    }
  }
  const SymmetricInverse sinv = InvertSymmetric(elimination.reduced, tol2, max_eig);
  if (g > 0) min_eig = std::min(min_eig, sinv.min_eig);
  const bool dense = static_cast<double>(j.num_rows) * n <= kDenseSvdMaxEntries;
  if (dense) {
    // Small enough: the SVD of the column-scaled J itself, which resolves
    // condition numbers up to ~1e15 (the normal equations only ~1e7),
    // through its QR (J = Q R: the same singular values and right vectors,
    // R's SVD is n x n; Householder QR is backward stable, so nothing of the
    // condition is lost): 3x faster than the SVD of J itself on a 28-view,
    // 408-corner board (22,848 rows). R is accumulated block by block of
    // J's rows (geometry/triangular_factor.h), J never stored dense.
    TriangularFactor factor(n, j.num_rows);
    for (int r = 0; r < j.num_rows; ++r) {
      auto row = factor.NextRow();
      for (int a = j.rows[r]; a < j.rows[r + 1]; ++a) row[j.cols[a]] = j.values[a] * d[j.cols[a]];
    }
    const Eigen::MatrixXd a = factor.R();
    Eigen::BDCSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
    const Eigen::VectorXd& sv = svd.singularValues();
    out.null_directions.clear();
    for (int i = 0; i < sv.size(); ++i) {
      if (sv[i] <= options.observability.rank_tolerance * sv[0]) out.null_directions.push_back(svd.matrixV().col(i));
    }
    for (int i = static_cast<int>(sv.size()); i < n; ++i) {
      out.null_directions.push_back(svd.matrixV().col(i));  // fewer rows than columns
    }
    out.condition = sv[sv.size() - 1] > 0.0 ? sv[0] / sv[sv.size() - 1]
                                            : std::numeric_limits<double>::infinity();
    if (sv.size() < n) out.condition = std::numeric_limits<double>::infinity();
  } else {
    // Null directions of S, back-substituted into the stations.
    for (const Eigen::VectorXd& vg : sinv.null_vectors) {
      Eigen::VectorXd full = Eigen::VectorXd::Zero(n);
      for (int i = 0; i < g; ++i) full[globals[i]] = vg[i];
      for (int s = 0; s < num_stations; ++s) {
        const std::vector<int>& cols = h.group_columns(s);
        if (cols.empty()) continue;
        const Eigen::VectorXd vs = -inv[s].pinv * h.coupling(s) * vg;
        for (size_t i = 0; i < cols.size(); ++i) full[cols[i]] = vs[static_cast<Eigen::Index>(i)];
      }
      out.null_directions.push_back(full.normalized());
    }
    out.condition = min_eig > 0.0 ? std::sqrt(max_eig / min_eig) : std::numeric_limits<double>::infinity();
  }
  out.rank = n - static_cast<int>(out.null_directions.size());

  // Covariance in parameter units.
  out.sigmas.resize(n);
  for (int i = 0; i < g; ++i) {
    out.sigmas[globals[i]] = dg[i] * std::sqrt(std::max(0.0, sinv.pinv(i, i)));
  }
  for (int s = 0; s < num_stations; ++s) {
    const std::vector<int>& cols = h.group_columns(s);
    if (cols.empty()) continue;
    Eigen::MatrixXd c = inv[s].pinv;
    if (g > 0) {
      const Eigen::MatrixXd b = inv[s].pinv * h.coupling(s);
      c += b * sinv.pinv * b.transpose();
    }
    Eigen::VectorXd ds(cols.size());
    for (size_t i = 0; i < cols.size(); ++i) ds[static_cast<Eigen::Index>(i)] = d[cols[i]];
    c = ds.asDiagonal() * c * ds.asDiagonal();
    out.station_covariance[s] = c;
    for (size_t i = 0; i < cols.size(); ++i) {
      out.sigmas[cols[i]] = std::sqrt(std::max(0.0, c(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i))));
    }
  }
  for (const Eigen::VectorXd& v : out.null_directions) {
    const double m = v.cwiseAbs().maxCoeff();
    for (int c = 0; c < n; ++c) {
      if (std::abs(v[c]) >= kNullComponentFraction * m) {
        out.sigmas[c] = std::numeric_limits<double>::infinity();
      }
    }
  }
  return out;
}

}  // namespace activecal

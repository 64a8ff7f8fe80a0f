#include "estimation/closed_form/station_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include <Eigen/Dense>

#include "geometry/triangular_factor.h"

namespace activecal {

Status StationPoseOptions::Validate() const {
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return Status::Error("rank_tolerance must be in (0, 1)");
  return Status::Ok();
}

namespace {

// One linear constraint on the base point p_b of a landmark point (or on the
// rotated normal R n): a^T p_b + beta = 0, weighted.
struct Row {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double beta = 0.0;
  Eigen::Vector3d landmark = Eigen::Vector3d::Zero();  // P (or n for normal rows)
  bool is_normal = false;  // constrains R n, not R P + t
  int view = 0;
  double weight = 1.0;
};

std::vector<Row> BuildRows(const StationFeatures& f) {
  std::vector<Row> rows;
  rows.reserve(2 * f.rays.size() + f.plane_points.size() + 6 * f.located.size());
  // Each view's rotation once (a quaternion's matrix per row was a tenth of
  // a large board's station solve).
  std::vector<Eigen::Matrix3d> r_cb(f.camera_from_base.size());
  for (size_t v = 0; v < r_cb.size(); ++v) r_cb[v] = f.camera_from_base[v].RotationMatrix();
  const auto add = [&](int view, const Eigen::Vector3d& w, double rhs, const Eigen::Vector3d& p, bool normal) {
    const Rigid3d& cb = f.camera_from_base[view];
    Row row;
    row.a = r_cb[view].transpose() * w;
    row.beta = (normal ? 0.0 : w.dot(cb.translation)) - rhs;
    row.landmark = p;
    row.is_normal = normal;
    row.view = view;
    rows.push_back(row);
  };
  for (const auto& r : f.rays) {
    add(r.view, Eigen::Vector3d(-1.0, 0.0, r.ray.x()), 0.0, r.landmark_point, false);
    add(r.view, Eigen::Vector3d(0.0, -1.0, r.ray.y()), 0.0, r.landmark_point, false);
  }
  for (const auto& p : f.plane_points) add(p.view, p.normal, 0.0, p.landmark_point, false);
  for (const auto& l : f.located) {
    for (int k = 0; k < 3; ++k) add(l.view, Eigen::Vector3d::Unit(k), l.camera_point[k], l.landmark_point, false);
    if (l.has_normal) {
      for (int k = 0; k < 3; ++k) add(l.view, Eigen::Vector3d::Unit(k), l.camera_normal[k], l.landmark_normal, true);
    }
  }
  return rows;
}

// The Gram matrix G = A^T A of a tall matrix given row by row, blocks of
// rows at a time (one rank update each). Its eigenvectors are A's right
// singular vectors and its eigenvalues their squares, but only to eps x
// cond(A)^2 where the QR (TriangularFactor) keeps eps x cond(A): it is used
// where A is well enough conditioned for that to stay below 1e-11
// (kGramMinRatio), and the QR decides everything else (rank deficiency,
// near-degenerate geometry). A station's rows (45,696 x 10 on a 28-view,
// 408-corner board) are factored this way in a fifth of the QR's time; the
// stations met so far have ratios of 0.1-0.5.
constexpr double kGramMinRatio = 1e-2;  // smallest accepted sigma ratio of A
class GramAccumulator {
 public:
  static constexpr int kBlockRows = 256;
  explicit GramAccumulator(int cols)
      : gram_(Eigen::MatrixXd::Zero(cols, cols)), buffer_(Eigen::MatrixXd::Zero(kBlockRows, cols)) {}
  // The next row of A, zero on return (as TriangularFactor's).
  Eigen::MatrixXd::RowXpr NextRow() {
    if (used_ == kBlockRows) Flush();
    ++rows_;
    buffer_.row(used_).setZero();
    return buffer_.row(used_++);
  }
  int rows() const { return rows_; }
  int cols() const { return static_cast<int>(gram_.cols()); }
  // G, both triangles.
  Eigen::MatrixXd Gram() {
    Flush();
    return gram_.selfadjointView<Eigen::Lower>();
  }

 private:
  void Flush() {
    if (used_ == 0) return;
    gram_.selfadjointView<Eigen::Lower>().rankUpdate(buffer_.topRows(used_).transpose());
    used_ = 0;
  }
  Eigen::MatrixXd gram_;  // lower triangle
  Eigen::MatrixXd buffer_;
  int used_ = 0;
  int rows_ = 0;
};

// The accepted ratio: kGramMinRatio, or the caller's rank tolerance where
// that is stricter.
double GramRatio(double rank_tolerance) { return std::max(kGramMinRatio, rank_tolerance); }

// NullVector's answer from the Gram matrix: the unit null vector, or nullopt
// where A's conditioning (or A = 0) leaves the answer to the QR (*decided
// false).
std::optional<Eigen::VectorXd> NullVectorFromGram(GramAccumulator* a, double rank_tolerance, bool* decided) {
  *decided = false;
  const int n = a->cols();
  if (a->rows() < n - 1) return std::nullopt;
  const Eigen::MatrixXd g = a->Gram();
  Eigen::VectorXd d(n);
  for (int c = 0; c < n; ++c) {
    const double norm = std::sqrt(std::max(g(c, c), 0.0));  // A's column norm
    d[c] = norm > 0.0 ? 1.0 / norm : 1.0;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d.asDiagonal() * g * d.asDiagonal());
  if (eig.info() != Eigen::Success) return std::nullopt;
  const Eigen::VectorXd& l = eig.eigenvalues();  // ascending: sigma^2
  const double ratio = GramRatio(rank_tolerance);
  if (!(l[n - 1] > 0.0) || !(l[1] >= ratio * ratio * l[n - 1])) return std::nullopt;
  *decided = true;
  return Eigen::VectorXd((d.asDiagonal() * eig.eigenvectors().col(0)).normalized());
}

// SolveFullRank's answer from the Gram matrix of [A B] (B: k columns): X,
// or nullopt where A's conditioning (or A = 0) leaves the answer to the QR.
template <int N>
std::optional<Eigen::Matrix<double, N, Eigen::Dynamic>> SolveFromGram(GramAccumulator* ab, int k,
                                                                     double rank_tolerance) {
  if (ab->rows() < N) return std::nullopt;
  const Eigen::MatrixXd g = ab->Gram();
  const Eigen::Matrix<double, N, N> ata = g.template topLeftCorner<N, N>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(ata, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return std::nullopt;
  const auto& l = eig.eigenvalues();
  const double ratio = GramRatio(rank_tolerance);
  if (!(l[N - 1] > 0.0) || !(l[0] >= ratio * ratio * l[N - 1])) return std::nullopt;
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(ata);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, N, Eigen::Dynamic> x = llt.solve(g.block(0, N, N, k));
  if (!x.allFinite()) return std::nullopt;
  return x;
}

// Least squares A X = B of full column rank from the factor of [A B]
// (N + k columns: the right-hand sides share A's factor, as Q^T B is R's
// last k columns): X, or nullopt where A's smallest singular value is below
// rank_tolerance x its largest.
template <int N>
std::optional<Eigen::Matrix<double, N, Eigen::Dynamic>> SolveFullRank(TriangularFactor* ab, int k,
                                                                     double rank_tolerance) {
  if (ab->rows() < N) return std::nullopt;
  const Eigen::MatrixXd rab = ab->R();
  const Eigen::Matrix<double, N, N> r = rab.template topLeftCorner<N, N>().template triangularView<Eigen::Upper>();
  const Eigen::Matrix<double, N, 1> s = Eigen::JacobiSVD<Eigen::Matrix<double, N, N>>(r).singularValues();
  if (!(s[N - 1] > rank_tolerance * s[0])) return std::nullopt;
  const Eigen::Matrix<double, N, Eigen::Dynamic> qtb = rab.block(0, N, N, k);
  return Eigen::Matrix<double, N, Eigen::Dynamic>(r.template triangularView<Eigen::Upper>().solve(qtb));
}

// Homogeneous least squares: the unit null vector of A given as its factor
// (columns scaled to unit norm for conditioning), or nullopt when A's null
// space is not one direction.
std::optional<Eigen::VectorXd> NullVector(TriangularFactor* a, double rank_tolerance) {
  const int n = a->cols();
  if (a->rows() < n - 1) return std::nullopt;
  const Eigen::MatrixXd r = a->R();
  Eigen::VectorXd d(n);
  for (int c = 0; c < n; ++c) {
    const double norm = r.col(c).norm();  // A's column norm
    d[c] = norm > 0.0 ? 1.0 / norm : 1.0;
  }
  const Eigen::MatrixXd rs = r * d.asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(rs, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  if (s.size() < n - 1 || !(s[n - 2] > rank_tolerance * s[0])) return std::nullopt;
  Eigen::VectorXd v = d.asDiagonal() * svd.matrixV().col(n - 1);
  return v.normalized();
}

// The homogeneous least squares of the n-column rows `fill` writes (into a
// GramAccumulator or a TriangularFactor): through the Gram matrix where
// options allow and the rows are well conditioned, else the QR; *by_gram
// says which.
template <class Fill>
std::optional<Eigen::VectorXd> SolveHomogeneous(int n, const Fill& fill, const StationPoseOptions& options,
                                                bool* by_gram) {
  *by_gram = false;
  if (options.gram_when_well_conditioned) {
    GramAccumulator gram(n);
    fill(&gram);
    auto v = NullVectorFromGram(&gram, options.rank_tolerance, by_gram);
    if (*by_gram) return v;
  }
  TriangularFactor a(n);
  fill(&a);
  return NullVector(&a, options.rank_tolerance);
}

// Least squares A X = B (N unknowns, k right-hand sides) of the rows
// [A B] `fill` writes, the same way.
template <int N, class Fill>
std::optional<Eigen::Matrix<double, N, Eigen::Dynamic>> SolveLeastSquares(int k, const Fill& fill,
                                                                         const StationPoseOptions& options) {
  if (options.gram_when_well_conditioned) {
    GramAccumulator gram(N + k);
    fill(&gram);
    if (auto x = SolveFromGram<N>(&gram, k, options.rank_tolerance)) return x;
  }
  TriangularFactor ab(N + k);
  fill(&ab);
  return SolveFullRank<N>(&ab, k, options.rank_tolerance);
}

// Depth of a row's point in its camera, the point given in the frame that
// base_from_frame maps from (normal rows: +inf): each view's
// camera_from_frame composed once, its depth row kept.
class RowDepths {
 public:
  RowDepths(const StationFeatures& f, const Rigid3d& base_from_frame) {
    const Eigen::Matrix3d r_bf = base_from_frame.RotationMatrix();
    z_.resize(f.camera_from_base.size());
    for (size_t v = 0; v < z_.size(); ++v) {
      const Eigen::Matrix3d r_cb = f.camera_from_base[v].RotationMatrix();
      const Eigen::RowVector3d z_row = r_cb.row(2);
      z_[v].head<3>() = (z_row * r_bf).transpose();
      z_[v][3] = z_row.dot(base_from_frame.translation) + f.camera_from_base[v].translation.z();
    }
  }
  double operator()(const Row& row) const {
    if (row.is_normal) return std::numeric_limits<double>::infinity();
    const Eigen::Vector4d& z = z_[static_cast<size_t>(row.view)];
    return z.head<3>().dot(row.landmark) + z[3];
  }

 private:
  std::vector<Eigen::Vector4d> z_;  // per view: camera z as (row, offset) over the frame's points
};

// Spatial base: base_from_landmark from the rows over P in the landmark frame.
// *by_gram: whether the last solve's null vector came from the Gram matrix.
StatusOr<Rigid3d> SolveSpatial(const StationFeatures& f, std::vector<Row> rows, const StationPoseOptions& options,
                               bool* by_gram) {
  // A feature frame whose z = 0 is the points' best plane: a planar
  // landmark then leaves R's third column out of the point rows.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int np = 0;
  bool any_normal = false;
  for (const Row& r : rows) {
    if (r.is_normal) {
      any_normal = true;
      continue;
    }
    centroid += r.landmark;
    ++np;
  }
  if (np == 0) return Status::Error("no point, line or located feature");
  centroid /= np;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Row& r : rows) {
    if (!r.is_normal) scatter += (r.landmark - centroid) * (r.landmark - centroid).transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Matrix3d q = eig.eigenvectors();  // columns: smallest spread first
  Eigen::Matrix3d frame;  // feature_from_landmark rotation: rows = axes
  frame.row(0) = q.col(2).transpose();
  frame.row(1) = q.col(1).transpose();
  frame.row(2) = q.col(2).cross(q.col(1)).transpose();
  const bool planar = !any_normal && eig.eigenvalues()[0] <= 1e-12 * std::max(eig.eigenvalues()[2], 1e-300);
  const int rot_cols = planar ? 2 : 3;
  const int n = 3 * rot_cols + 4;
  // Each row's point in the feature frame (normals: rotated only), once.
  std::vector<Eigen::Vector3d> p(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    p[i] = r.is_normal ? Eigen::Vector3d(frame * r.landmark) : Eigen::Vector3d(frame * (r.landmark - centroid));
  }
  // Unknowns: columns of M = base_from_feature rotation (first rot_cols), t, 1.
  const auto solve = [&](const std::vector<Row>& rs) -> StatusOr<Rigid3d> {
    const auto fill = [&](auto* a) {
      for (size_t i = 0; i < rs.size(); ++i) {
        const Row& r = rs[i];
        auto row = a->NextRow();
        for (int c = 0; c < rot_cols; ++c) row.template segment<3>(3 * c) = r.weight * p[i][c] * r.a.transpose();
        if (!r.is_normal) row.template segment<3>(3 * rot_cols) = r.weight * r.a.transpose();
        row[n - 1] = r.weight * r.beta;
      }
    };
    const auto v = SolveHomogeneous(n, fill, options, by_gram);
    if (!v) return Status::Error("the features do not determine the base rotation");
    // The null vector's two signs: a planar landmark's rotation either way
    // (its third column is the cross product), a spatial one's only where M
    // keeps det > 0.
    std::vector<Eigen::Matrix3d> r_bf;
    for (double sign : {1.0, -1.0}) {
      Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
      for (int c = 0; c < rot_cols; ++c) m.col(c) = sign * v->segment<3>(3 * c);
      if (planar) {
        Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(Eigen::Matrix<double, 3, 2>(m.leftCols<2>()),
                                                           Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Eigen::Matrix<double, 3, 2> c2 = svd.matrixU().leftCols<2>() * svd.matrixV().transpose();
        Eigen::Matrix3d r;
        r.col(0) = c2.col(0);
        r.col(1) = c2.col(1);
        r.col(2) = c2.col(0).cross(c2.col(1));
        r_bf.push_back(r);
      } else if (m.determinant() > 0.0) {
        r_bf.push_back(ProjectToRotation(m));
      }
    }
    if (r_bf.empty()) return Status::Error("no solution puts the landmark in front of the cameras");
    // t with R fixed: a^T t = -(beta + a^T R p), one right-hand side per
    // sign (the same a rows, one factor).
    const int signs = static_cast<int>(r_bf.size());
    const auto fill_t = [&](auto* atb) {
      for (size_t i = 0; i < rs.size(); ++i) {
        const Row& r = rs[i];
        if (r.is_normal) continue;
        auto row = atb->NextRow();
        row.template head<3>() = r.weight * r.a.transpose();
        for (int j = 0; j < signs; ++j) row[3 + j] = -r.weight * (r.beta + r.a.dot(r_bf[j] * p[i]));
      }
    };
    const auto t_bf = SolveLeastSquares<3>(signs, fill_t, options);
    if (!t_bf) return Status::Error("the features do not determine the base translation");
    Rigid3d best;
    double best_score = std::numeric_limits<double>::infinity();
    for (int j = 0; j < signs; ++j) {
      // base_from_landmark = base_from_feature * feature_from_landmark.
      const Eigen::Vector3d t = t_bf->col(j);
      const Eigen::Matrix3d r_bl = r_bf[j] * frame;
      const Rigid3d base_from_landmark(r_bl, t - r_bl * centroid);
      const RowDepths depth(f, base_from_landmark);
      int behind = 0;
      double residual = 0.0;
      for (size_t i = 0; i < rs.size(); ++i) {
        const Row& r = rs[i];
        // A circle's normal rows count too: they tell the signs apart where
        // the points cannot (one circle, its centre alone).
        if (r.is_normal) {
          residual += std::pow(r.weight * (r.a.dot(r_bf[j] * p[i]) + r.beta), 2);
          continue;
        }
        if (!(depth(r) > 0.0)) ++behind;
        residual += std::pow(r.weight * (r.a.dot(r_bf[j] * p[i] + t) + r.beta), 2);
      }
      const double score = behind * 1e30 + residual;
      if (score < best_score) {
        best_score = score;
        best = base_from_landmark;
      }
    }
    if (!std::isfinite(best_score)) return Status::Error("no solution puts the landmark in front of the cameras");
    if (best_score >= 1e30) return Status::Error("the solution puts the landmark behind the cameras");
    return best;
  };
  auto first = solve(rows);
  if (!first.ok() || !options.depth_weighting) return first;
  const RowDepths depth(f, *first);
  for (Row& r : rows) {
    const double z = depth(r);
    r.weight = std::isfinite(z) ? 1.0 / std::max(z, 1e-6) : 1.0;
  }
  // Normal rows: weight like a feature at the station's median depth.
  std::vector<double> depths;
  for (const Row& r : rows) {
    if (!r.is_normal) depths.push_back(1.0 / r.weight);
  }
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  const double median = depths[depths.size() / 2];
  for (Row& r : rows) {
    if (r.is_normal) r.weight = 1.0 / std::max(median, 1e-6);
  }
  return solve(rows);
}

// Planar base: (c, s, e, g) of base_from_world over world points X.
StatusOr<Rigid3d> SolvePlanar(const StationFeatures& f, std::vector<Row> rows, const StationPoseOptions& options,
                              bool* by_gram) {
  const auto solve = [&](const std::vector<Row>& rs) -> StatusOr<Rigid3d> {
    const auto fill = [&](auto* a) {
      for (const Row& r : rs) {
        const Eigen::Vector3d& x = r.landmark;  // world frame here
        // p_b = (c x1 + s x2 + e, -s x1 + c x2 + g, x3); normals without e, g.
        auto row = a->NextRow();
        row[0] = r.a.x() * x.x() + r.a.y() * x.y();
        row[1] = r.a.x() * x.y() - r.a.y() * x.x();
        row[2] = r.is_normal ? 0.0 : r.a.x();
        row[3] = r.is_normal ? 0.0 : r.a.y();
        row[4] = r.a.z() * x.z() + r.beta;
        row *= r.weight;
      }
    };
    const auto v = SolveHomogeneous(5, fill, options, by_gram);
    if (!v) return Status::Error("the features do not determine the base pose");
    const double norm = std::hypot((*v)[0], (*v)[1]);
    if (!(norm > 0.0)) return Status::Error("no heading solution");
    // The null vector's two signs: (c, s) and (-c, -s), each with its (e, g)
    // from the same rows (one right-hand side per sign, one factor).
    const double cs[2][2] = {{(*v)[0] / norm, (*v)[1] / norm}, {-(*v)[0] / norm, -(*v)[1] / norm}};
    const auto fill_t = [&](auto* atb) {
      for (const Row& r : rs) {
        if (r.is_normal) continue;
        const Eigen::Vector3d& x = r.landmark;
        auto row = atb->NextRow();
        row[0] = r.weight * r.a.x();
        row[1] = r.weight * r.a.y();
        for (int j = 0; j < 2; ++j) {
          const double c = cs[j][0], s = cs[j][1];
          row[2 + j] = -r.weight * (r.a.x() * (c * x.x() + s * x.y()) + r.a.y() * (-s * x.x() + c * x.y()) +
                                    r.a.z() * x.z() + r.beta);
        }
      }
    };
    const auto solved = SolveLeastSquares<2>(2, fill_t, options);
    if (!solved) return Status::Error("the features do not determine the base position");
    Rigid3d best;
    double best_score = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 2; ++j) {
      const double c = cs[j][0], s = cs[j][1];
      const Eigen::Vector2d eg = solved->col(j);
      Pose2d pose;
      pose.theta = std::atan2(s, c);
      pose.x = -(c * eg[0] - s * eg[1]);
      pose.y = -(s * eg[0] + c * eg[1]);
      const Rigid3d world_from_base = PlanarToRigid3(pose);
      const Rigid3d base_from_world = world_from_base.Inverse();
      const RowDepths depth(f, base_from_world);
      const Eigen::Matrix3d r_bw = base_from_world.RotationMatrix();
      int behind = 0;
      double residual = 0.0;
      for (const Row& r : rs) {
        // Normal rows count too (the spatial case's comment).
        if (r.is_normal) {
          residual += std::pow(r.weight * (r.a.dot(r_bw * r.landmark) + r.beta), 2);
          continue;
        }
        if (!(depth(r) > 0.0)) ++behind;
        residual += std::pow(r.weight * (r.a.dot(r_bw * r.landmark + base_from_world.translation) + r.beta), 2);
      }
      const double score = behind * 1e30 + residual;
      if (score < best_score) {
        best_score = score;
        best = world_from_base;
      }
    }
    if (!std::isfinite(best_score)) return Status::Error("no heading solution");
    if (best_score >= 1e30) return Status::Error("the solution puts the landmark behind the cameras");
    return best;
  };
  auto first = solve(rows);
  if (!first.ok() || !options.depth_weighting) return first;
  const RowDepths depth(f, first->Inverse());
  std::vector<double> depths;
  for (Row& r : rows) {
    const double z = depth(r);
    if (std::isfinite(z)) {
      r.weight = 1.0 / std::max(z, 1e-6);
      depths.push_back(z);
    }
  }
  if (!depths.empty()) {
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    const double median = depths[depths.size() / 2];
    for (Row& r : rows) {
      if (r.is_normal) r.weight = 1.0 / std::max(median, 1e-6);
    }
  }
  return solve(rows);
}

}  // namespace

StatusOr<StationPoseSolution> SolveStationPose(const StationFeatures& features, const Rigid3d& world_from_landmark,
                                               BaseType base, const StationPoseOptions& options) {
  if (const Status s = options.Validate(); !s.ok()) return s;
  std::vector<Row> rows = BuildRows(features);
  if (rows.size() < 3) return Status::Error("too few features at the station for its pose");
  StationPoseSolution out;
  out.num_rows = static_cast<int>(rows.size());
  if (base == BaseType::kPlanar) {
    // Over world points: X = world_from_landmark P (normals rotated only).
    for (Row& r : rows) {
      r.landmark = r.is_normal ? Eigen::Vector3d(world_from_landmark.rotation * r.landmark)
                               : Eigen::Vector3d(world_from_landmark * r.landmark);
    }
    auto w = SolvePlanar(features, std::move(rows), options, &out.by_gram);
    if (!w.ok()) return w.status();
    out.world_from_base = *w;
    return out;
  }
  auto bl = SolveSpatial(features, std::move(rows), options, &out.by_gram);
  if (!bl.ok()) return bl.status();
  // world_from_base = world_from_landmark * landmark_from_base.
  out.world_from_base = world_from_landmark * bl->Inverse();
  return out;
}

}  // namespace activecal

#include "estimation/closed_form/station_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include <Eigen/Dense>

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
  const auto add = [&](int view, const Eigen::Vector3d& w, double rhs, const Eigen::Vector3d& p, bool normal) {
    const Rigid3d& cb = f.camera_from_base[view];
    const Eigen::Matrix3d r_cb = cb.RotationMatrix();
    Row row;
    row.a = r_cb.transpose() * w;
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

// The triangular factor R of a tall matrix A given row by row: A = QR
// (Householder, backward stable) has A's singular values, right singular
// vectors and column norms, and the least-squares solution of A x = b is
// R's back-substitution of Q^T b (b carried as A's last column). Blocks of
// kBlockRows rows are stacked under the R so far and factored again
// (tall-skinny QR): A itself is never stored, and each factorization fits
// in cache. One QR of a whole 45,696 x 10 station matrix (a 28-view,
// 408-corner board) was the larger part of the station's solve.
class TriangularFactor {
 public:
  static constexpr int kBlockRows = 256;
  explicit TriangularFactor(int cols) : cols_(cols), buffer_(Eigen::MatrixXd::Zero(kBlockRows + cols, cols)) {}

  // The next row of A, to be written in full.
  Eigen::MatrixXd::RowXpr NextRow() {
    if (used_ == buffer_.rows()) Fold();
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
  void Fold() {
    if (used_ == 0) return;
    Eigen::Ref<Eigen::MatrixXd> block = buffer_.topRows(used_);
    const Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(block);  // in place
    const int k = std::min(used_, cols_);
    // Keep R (the upper triangle), clear the reflectors below it.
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

// Least squares A x = b of full column rank from the factor of [A b]
// (N + 1 columns): x, or nullopt where A's smallest singular value is
// below rank_tolerance x its largest.
template <int N>
std::optional<Eigen::Matrix<double, N, 1>> SolveFullRank(TriangularFactor* ab, double rank_tolerance) {
  if (ab->rows() < N) return std::nullopt;
  const Eigen::MatrixXd rab = ab->R();
  const Eigen::Matrix<double, N, N> r = rab.template topLeftCorner<N, N>().template triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::Matrix<double, N, N>> svd(r);
  const auto& s = svd.singularValues();
  if (!(s[N - 1] > rank_tolerance * s[0])) return std::nullopt;
  const Eigen::Matrix<double, N, 1> qtb = rab.col(N).template head<N>();
  return Eigen::Matrix<double, N, 1>(r.template triangularView<Eigen::Upper>().solve(qtb));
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

// Depth of a row's point in its camera, the point given in the frame that
// base_from_frame maps from (normal rows: +inf).
double RowDepth(const StationFeatures& f, const Row& row, const Rigid3d& base_from_frame) {
  if (row.is_normal) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d p_b = base_from_frame * row.landmark;
  return (f.camera_from_base[row.view] * p_b).z();
}

// Spatial base: base_from_landmark from the rows over P in the landmark frame.
StatusOr<Rigid3d> SolveSpatial(const StationFeatures& f, std::vector<Row> rows, const StationPoseOptions& options) {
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
  // Unknowns: columns of M = base_from_feature rotation (first rot_cols), t, 1.
  const auto fill = [&](const std::vector<Row>& rs, TriangularFactor* a) {
    for (const Row& r : rs) {
      const Eigen::Vector3d p = r.is_normal ? Eigen::Vector3d(frame * r.landmark)
                                            : Eigen::Vector3d(frame * (r.landmark - centroid));
      auto row = a->NextRow();
      row.setZero();
      for (int c = 0; c < rot_cols; ++c) row.segment<3>(3 * c) = r.weight * p[c] * r.a.transpose();
      if (!r.is_normal) row.segment<3>(3 * rot_cols) = r.weight * r.a.transpose();
      row[n - 1] = r.weight * r.beta;
    }
  };
  const auto solve = [&](const std::vector<Row>& rs) -> StatusOr<Rigid3d> {
    TriangularFactor a(n);
    fill(rs, &a);
    const auto v = NullVector(&a, options.rank_tolerance);
    if (!v) return Status::Error("the features do not determine the base rotation");
    Rigid3d best;
    double best_score = std::numeric_limits<double>::infinity();
    for (double sign : {1.0, -1.0}) {
      Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
      for (int c = 0; c < rot_cols; ++c) m.col(c) = sign * v->segment<3>(3 * c);
      Eigen::Matrix3d r_bf;
      if (planar) {
        Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(Eigen::Matrix<double, 3, 2>(m.leftCols<2>()),
                                                           Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Eigen::Matrix<double, 3, 2> c2 = svd.matrixU().leftCols<2>() * svd.matrixV().transpose();
        r_bf.col(0) = c2.col(0);
        r_bf.col(1) = c2.col(1);
        r_bf.col(2) = c2.col(0).cross(c2.col(1));
      } else {
        if (m.determinant() <= 0.0) continue;
        r_bf = ProjectToRotation(m);
      }
      // t with R fixed: a^T t = -(beta + a^T R p).
      TriangularFactor atb(4);
      for (const Row& r : rs) {
        if (r.is_normal) continue;
        const Eigen::Vector3d p = frame * (r.landmark - centroid);
        auto row = atb.NextRow();
        row.head<3>() = r.weight * r.a.transpose();
        row[3] = -r.weight * (r.beta + r.a.dot(r_bf * p));
      }
      const auto solved = SolveFullRank<3>(&atb, options.rank_tolerance);
      if (!solved) return Status::Error("the features do not determine the base translation");
      const Eigen::Vector3d t_bf = *solved;
      // base_from_landmark = base_from_feature * feature_from_landmark.
      const Eigen::Matrix3d r_bl = r_bf * frame;
      const Rigid3d base_from_landmark(r_bl, t_bf - r_bl * centroid);
      int behind = 0;
      double residual = 0.0;
      for (const Row& r : rs) {
        if (r.is_normal) continue;
        if (!(RowDepth(f, r, base_from_landmark) > 0.0)) ++behind;
        residual += std::pow(r.weight * (r.a.dot(base_from_landmark * r.landmark) + r.beta), 2);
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
  for (Row& r : rows) {
    const double z = RowDepth(f, r, *first);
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
StatusOr<Rigid3d> SolvePlanar(const StationFeatures& f, std::vector<Row> rows, const StationPoseOptions& options) {
  const auto solve = [&](const std::vector<Row>& rs) -> StatusOr<Rigid3d> {
    TriangularFactor a(5);
    for (const Row& r : rs) {
      const Eigen::Vector3d& x = r.landmark;  // world frame here
      // p_b = (c x1 + s x2 + e, -s x1 + c x2 + g, x3); normals without e, g.
      auto row = a.NextRow();
      row[0] = r.a.x() * x.x() + r.a.y() * x.y();
      row[1] = r.a.x() * x.y() - r.a.y() * x.x();
      row[2] = r.is_normal ? 0.0 : r.a.x();
      row[3] = r.is_normal ? 0.0 : r.a.y();
      row[4] = r.a.z() * x.z() + r.beta;
      row *= r.weight;
    }
    const auto v = NullVector(&a, options.rank_tolerance);
    if (!v) return Status::Error("the features do not determine the base pose");
    Rigid3d best;
    double best_score = std::numeric_limits<double>::infinity();
    for (double sign : {1.0, -1.0}) {
      const double theta_c = sign * (*v)[0], theta_s = sign * (*v)[1];
      const double norm = std::hypot(theta_c, theta_s);
      if (!(norm > 0.0)) continue;
      const double c = theta_c / norm, s = theta_s / norm;
      // (e, g) with the heading fixed.
      TriangularFactor atb(3);
      for (const Row& r : rs) {
        if (r.is_normal) continue;
        const Eigen::Vector3d& x = r.landmark;
        auto row = atb.NextRow();
        row[0] = r.weight * r.a.x();
        row[1] = r.weight * r.a.y();
        row[2] = -r.weight * (r.a.x() * (c * x.x() + s * x.y()) + r.a.y() * (-s * x.x() + c * x.y()) +
                              r.a.z() * x.z() + r.beta);
      }
      const auto solved = SolveFullRank<2>(&atb, options.rank_tolerance);
      if (!solved) return Status::Error("the features do not determine the base position");
      const Eigen::Vector2d eg = *solved;
      Pose2d pose;
      pose.theta = std::atan2(s, c);
      pose.x = -(c * eg[0] - s * eg[1]);
      pose.y = -(s * eg[0] + c * eg[1]);
      const Rigid3d world_from_base = PlanarToRigid3(pose);
      const Rigid3d base_from_world = world_from_base.Inverse();
      int behind = 0;
      double residual = 0.0;
      for (const Row& r : rs) {
        if (r.is_normal) continue;
        if (!(RowDepth(f, r, base_from_world) > 0.0)) ++behind;
        residual += std::pow(r.weight * (r.a.dot(base_from_world * r.landmark) + r.beta), 2);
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
  const Rigid3d base_from_world = first->Inverse();
  std::vector<double> depths;
  for (Row& r : rows) {
    const double z = RowDepth(f, r, base_from_world);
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
    auto w = SolvePlanar(features, std::move(rows), options);
    if (!w.ok()) return w.status();
    out.world_from_base = *w;
    return out;
  }
  auto bl = SolveSpatial(features, std::move(rows), options);
  if (!bl.ok()) return bl.status();
  // world_from_base = world_from_landmark * landmark_from_base.
  out.world_from_base = world_from_landmark * bl->Inverse();
  return out;
}

}  // namespace activecal

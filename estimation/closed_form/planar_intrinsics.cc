#include "estimation/closed_form/planar_intrinsics.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>

namespace activecal {

Status PlanarIntrinsicsOptions::Validate() const {
  if (!(min_relative_singular_value > 0.0 && min_relative_singular_value < 1.0)) {
    return Status::Error("min_relative_singular_value must be in (0, 1)");
  }
  if (!(max_focal_ratio > 1.0)) return Status::Error("max_focal_ratio must be > 1");
  return Status::Ok();
}

namespace {

// Similarity taking points to zero mean and RMS distance sqrt(2).
Eigen::Matrix3d Normalizer(const std::vector<Eigen::Vector2d>& p) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& x : p) mean += x;
  mean /= static_cast<double>(p.size());
  double rms = 0.0;
  for (const auto& x : p) rms += (x - mean).squaredNorm();
  rms = std::sqrt(rms / p.size());
  const double s = rms > 0.0 ? std::sqrt(2.0) / rms : 1.0;
  Eigen::Matrix3d t;
  t << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  return t;
}

// The zero-skew constraint row of h_i^T B h_j over (B11, B22, B13, B23, B33).
Eigen::Matrix<double, 1, 5> ConstraintRow(const Eigen::Matrix3d& h, int i, int j) {
  const Eigen::Vector3d a = h.col(i), b = h.col(j);
  Eigen::Matrix<double, 1, 5> v;
  v << a[0] * b[0], a[1] * b[1], a[2] * b[0] + a[0] * b[2], a[2] * b[1] + a[1] * b[2], a[2] * b[2];
  return v;
}

}  // namespace

StatusOr<Eigen::Matrix3d> PlaneHomography(const PlanarView& view) {
  const size_t n = view.plane.size();
  if (n < 4 || view.uv.size() != n) return Status::Error("a homography needs >= 4 point pairs");
  const Eigen::Matrix3d tp = Normalizer(view.plane), tu = Normalizer(view.uv);
  // A^T A summed a block of rows at a time (one rank update per block runs
  // as a matrix product; one per row was most of a view's pose).
  constexpr int kBlock = 64;
  Eigen::Matrix<double, 9, 9> ata = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, kBlock> rows;  // A's rows as columns
  int used = 0;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d x = tp * view.plane[k].homogeneous();
    const Eigen::Vector3d u = tu * view.uv[k].homogeneous();
    rows.col(used) << 0, 0, 0, -x, u.y() * x;
    rows.col(used + 1) << x, 0, 0, 0, -u.x() * x;
    used += 2;
    if (used == kBlock) {
      ata.selfadjointView<Eigen::Lower>().rankUpdate(rows);
      used = 0;
    }
  }
  if (used > 0) ata.selfadjointView<Eigen::Lower>().rankUpdate(rows.leftCols(used));
  // H is the eigenvector of A^T A of the least eigenvalue: with the points
  // normalised A is well conditioned, and a 9 x 9 symmetric eigensolver
  // costs a fraction of an SVD of the 2n x 9 system (which cost as much as
  // the rest of a view's pose). The next eigenvalue must stand clear of
  // rounding (squared singular values: 1e-12 is a singular value ratio of
  // 1e-6).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(ata);
  if (eig.info() != Eigen::Success) return Status::Error("the homography's eigensolver failed");
  const Eigen::Matrix<double, 9, 1>& ev = eig.eigenvalues();
  if (!(ev[1] > 1e-12 * ev[8])) return Status::Error("the points do not determine a homography (collinear)");
  const Eigen::Matrix<double, 9, 1> h = eig.eigenvectors().col(0);
  Eigen::Matrix3d hn;
  hn << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8];
  Eigen::Matrix3d hm = tu.inverse() * hn * tp;
  if (std::abs(hm(2, 2)) > 1e-12) hm /= hm(2, 2);
  if (!hm.allFinite()) return Status::Error("the homography is not finite");
  return hm;
}

StatusOr<PlanarIntrinsics> PlanarIntrinsicsFromViews(const std::vector<PlanarView>& views, const Camera& nominal,
                                                     const PlanarIntrinsicsOptions& options) {
  if (const Status s = options.Validate(); !s.ok()) return s;
  Eigen::Matrix3d k_nominal = Eigen::Matrix3d::Identity();
  k_nominal(0, 0) = nominal.fx();
  k_nominal(1, 1) = nominal.fy();
  k_nominal(0, 2) = nominal.cx;
  k_nominal(1, 2) = nominal.cy;
  const Eigen::Matrix3d k_inv = k_nominal.inverse();
  std::vector<Eigen::Matrix3d> hs;
  for (const PlanarView& v : views) {
    auto h = PlaneHomography(v);
    if (!h.ok()) continue;
    Eigen::Matrix3d hn = k_inv * *h;
    // Columns 1 and 2 are K'^-1-free images of r1, r2 up to scale: unit RMS.
    const double scale = std::sqrt(0.5 * (hn.col(0).squaredNorm() + hn.col(1).squaredNorm()));
    if (!(scale > 0.0)) continue;
    hs.push_back(hn / scale);
  }
  PlanarIntrinsics out;
  out.views_used = static_cast<int>(hs.size());
  if (hs.size() < 2) {
    return Status::Error("fewer than 2 views with a homography (>= 4 points each) of the planar landmark");
  }
  Eigen::MatrixXd v(2 * hs.size(), 5);
  for (size_t k = 0; k < hs.size(); ++k) {
    v.row(2 * k) = ConstraintRow(hs[k], 0, 1);
    v.row(2 * k + 1) = ConstraintRow(hs[k], 0, 0) - ConstraintRow(hs[k], 1, 1);
  }
  const double ratio_limit = options.max_focal_ratio;
  const auto plausible = [&](double a, double b) {
    return std::isfinite(a) && std::isfinite(b) && a > 1.0 / ratio_limit && a < ratio_limit &&
           b > 1.0 / ratio_limit && b < ratio_limit;
  };
  std::ostringstream why;
  // Four parameters: B' (symmetric, zero skew) as the null vector of V.
  if (hs.size() >= 3) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(v, Eigen::ComputeFullV);
    const Eigen::VectorXd s = svd.singularValues();
    if (s[3] > options.min_relative_singular_value * s[0]) {
      Eigen::VectorXd b = svd.matrixV().col(4);
      if (b[0] < 0) b = -b;
      const double b11 = b[0], b22 = b[1], b13 = b[2], b23 = b[3], b33 = b[4];
      if (b11 > 0 && b22 > 0) {
        const double cy = -b23 / b22;
        const double lambda = b33 - (b13 * b13 - cy * b11 * b23) / b11;
        const double alpha = std::sqrt(lambda / b11), beta = std::sqrt(lambda / b22);
        const double cx = -b13 * alpha * alpha / lambda;
        if (lambda > 0 && plausible(alpha, beta)) {
          // K = K_nominal K', K' = [alpha 0 cx; 0 beta cy; 0 0 1].
          out.fx = k_nominal(0, 0) * alpha;
          out.fy = k_nominal(1, 1) * beta;
          out.cx = k_nominal(0, 0) * cx + k_nominal(0, 2);
          out.cy = k_nominal(1, 1) * cy + k_nominal(1, 2);
          out.principal_point_estimated = true;
          out.form = "fx, fy, cx, cy";
          return out;
        }
      }
      why << "the four-parameter solution is not a camera; ";
    } else {
      why << "the views do not determine the principal point (singular value ratio " << s[3] / s[0] << "); ";
    }
  } else {
    why << "2 views cannot determine the principal point; ";
  }
  // Two parameters (nominal principal point): B' = diag(1/a^2, 1/b^2, 1),
  // the constraints linear in (1/a^2, 1/b^2) with the B33 column moved right.
  Eigen::MatrixXd a(v.rows(), 2);
  a.col(0) = v.col(0);
  a.col(1) = v.col(1);
  const Eigen::VectorXd rhs = -v.col(4);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd2(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector2d s2 = svd2.singularValues();
  if (!(s2[1] > options.min_relative_singular_value * s2[0])) {
    why << "nor the focal lengths (the views are fronto-parallel or too far for perspective)";
    return Status::Error(why.str());
  }
  const Eigen::Vector2d x = svd2.solve(rhs);
  if (!(x[0] > 0 && x[1] > 0)) {
    why << "and the focal-length solution is not positive (too little perspective)";
    return Status::Error(why.str());
  }
  const double alpha = 1.0 / std::sqrt(x[0]), beta = 1.0 / std::sqrt(x[1]);
  if (!plausible(alpha, beta)) {
    why << "and the focal lengths are implausible (" << alpha << ", " << beta << " x nominal)";
    return Status::Error(why.str());
  }
  out.fx = k_nominal(0, 0) * alpha;
  out.fy = k_nominal(1, 1) * beta;
  out.cx = nominal.cx;
  out.cy = nominal.cy;
  out.principal_point_estimated = false;
  out.form = "fx, fy (nominal principal point)";
  return out;
}

}  // namespace activecal

#include "geometry/conic_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

namespace activecal {
namespace {

// What both fits share: the Hartley normalisation T (x' = T x) and the
// triangular factor R of the normalised design matrix with its columns in
// the order [x y 1 | x^2 xy y^2], so that the trailing 3x3 block of R is the
// quadratic part with the linear part projected out (Halir-Flusser's
// elimination, done with a QR factorisation rather than normal equations).
struct Prepared {
  Eigen::Matrix3d t = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 6, 6> r = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> singular_values = Eigen::Matrix<double, 6, 1>::Zero();
};

StatusOr<Prepared> Prepare(const std::vector<Eigen::Vector2d>& points,
                           const ConicFitOptions& options, const char* who) {
  CHECK(options.Validate().ok()) << "invalid ConicFitOptions: " << options.Validate().message();
  const int n = static_cast<int>(points.size());
  if (n < kMinConicPoints) {
    std::ostringstream os;
    os << who << ": " << n << " points; at least " << kMinConicPoints << " are needed";
    return Status::Error(os.str());
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) {
    if (!p.allFinite()) return Status::Error(std::string(who) + ": a point is not finite");
    mean += p;
  }
  mean /= n;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  double mean_distance = 0.0;
  for (const auto& p : points) {
    const Eigen::Vector2d d = p - mean;
    scatter += d * d.transpose();
    mean_distance += d.norm();
  }
  mean_distance /= n;
  const Eigen::Vector2d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter)
                                     .eigenvalues()
                                     .cwiseMax(0.0)
                                     .cwiseSqrt();  // ascending
  if (!(mean_distance > 0.0) || !(spread[1] > 0.0) ||
      spread[0] <= options.collinear_tolerance * spread[1]) {
    return Status::Error(std::string(who) +
                         ": the points are collinear (a line, or a circle seen edge-on)");
  }
  Prepared prep;
  const double s = std::sqrt(2.0) / mean_distance;
  prep.t << s, 0.0, -s * mean.x(), 0.0, s, -s * mean.y(), 0.0, 0.0, 1.0;

  Eigen::MatrixXd design(n, 6);
  for (int i = 0; i < n; ++i) {
    const double x = s * (points[i].x() - mean.x());
    const double y = s * (points[i].y() - mean.y());
    design.row(i) << x, y, 1.0, x * x, x * y, y * y;
  }
  // R of a 5x6 design (five points) is padded with a zero row.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(design);
  const int rows = std::min(n, 6);
  prep.r.topRows(rows) = qr.matrixQR().topRows(rows).triangularView<Eigen::Upper>();
  prep.singular_values = Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>>(prep.r).singularValues();
  // A conic is determined when the design matrix has rank >= 5.
  if (!(prep.singular_values[4] > options.rank_tolerance * prep.singular_values[0])) {
    return Status::Error(std::string(who) +
                         ": the points do not determine a conic (fewer than 5 distinct points "
                         "in general position)");
  }
  return prep;
}

// Conic of normalised coordinates (coefficient order A..F) back to pixels.
StatusOr<ConicFitSummary> Finish(const Eigen::Matrix<double, 6, 1>& normalised_coeffs,
                                 const Prepared& prep, const std::vector<Eigen::Vector2d>& points,
                                 const char* who) {
  const Eigen::Matrix3d q_norm = Conic::FromCoefficients(normalised_coeffs).Matrix();
  const Conic conic = Conic::FromMatrix(prep.t.transpose() * q_norm * prep.t).Normalized();
  const auto ellipse = conic.ToEllipse();
  if (!ellipse) {
    const auto& c = conic.coeffs;
    std::ostringstream os;
    os << who << ": the best-fitting conic is not a real ellipse (B^2 - 4AC = "
       << c[1] * c[1] - 4.0 * c[0] * c[2] << " of the normalised conic)";
    return Status::Error(os.str());
  }
  ConicFitSummary summary;
  summary.conic = conic;
  summary.ellipse = *ellipse;
  summary.num_points = static_cast<int>(points.size());
  summary.rms_sampson_px = RmsSampsonDistance(conic, points);
  return summary;
}

}  // namespace

double RmsSampsonDistance(const Conic& conic, const std::vector<Eigen::Vector2d>& points) {
  if (points.empty()) return 0.0;
  const Conic q = conic.Normalized();
  double sum = 0.0;
  for (const auto& p : points) {
    const double d = q.SampsonDistance(p);
    sum += d * d;
  }
  return std::sqrt(sum / points.size());
}

StatusOr<ConicFitSummary> FitConicAlgebraic(const std::vector<Eigen::Vector2d>& points,
                                            const ConicFitOptions& options) {
  const char* who = "algebraic conic fit";
  auto prep = Prepare(points, options, who);
  if (!prep.ok()) return prep.status();
  // min |D p| subject to |p| = 1: the right singular vector of R for the
  // smallest singular value (Zhang, section 3).
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(prep->r, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 6, 1> v = svd.matrixV().col(5);  // order x y 1 x^2 xy y^2
  Eigen::Matrix<double, 6, 1> coeffs;
  coeffs << v[3], v[4], v[5], v[0], v[1], v[2];
  return Finish(coeffs, *prep, points, who);
}

StatusOr<ConicFitSummary> FitEllipseDirect(const std::vector<Eigen::Vector2d>& points,
                                           const ConicFitOptions& options) {
  const char* who = "direct ellipse fit";
  auto prep = Prepare(points, options, who);
  if (!prep.ok()) return prep.status();
  const Eigen::Matrix3d r11 = prep->r.topLeftCorner<3, 3>();
  const Eigen::Matrix3d r12 = prep->r.topRightCorner<3, 3>();
  const Eigen::Matrix3d r22 = prep->r.bottomRightCorner<3, 3>();
  // Reduced scatter of the quadratic part (Halir-Flusser's M before C1^-1):
  // |D1 a1 + D2 a2|^2 minimised over a2 is |R22 a1|^2.
  const Eigen::Matrix3d reduced = r22.transpose() * r22;
  Eigen::Matrix3d c1_inv;  // inverse of the constraint matrix C1 of 4 a0 a2 - a1^2
  c1_inv << 0.0, 0.0, 0.5, 0.0, -1.0, 0.0, 0.5, 0.0, 0.0;
  const Eigen::Matrix3d m = c1_inv * reduced;
  const Eigen::EigenSolver<Eigen::Matrix3d> eig(m);
  if (eig.info() != Eigen::Success) {
    return Status::Error(std::string(who) + ": the reduced eigenproblem did not converge");
  }
  int best = -1;
  double best_lambda = std::numeric_limits<double>::infinity();
  Eigen::Vector3d a1 = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d v = eig.eigenvectors().col(k).real();
    const double constraint = 4.0 * v[0] * v[2] - v[1] * v[1];
    if (!(constraint > 0.0)) continue;
    // Fitzgibbon: exactly one eigenvector satisfies the constraint; under
    // round-off keep the one of least algebraic error.
    const double lambda = std::abs(eig.eigenvalues()[k].real());
    if (lambda < best_lambda) {
      best_lambda = lambda;
      best = k;
      a1 = v;
    }
  }
  if (best < 0) {
    return Status::Error(std::string(who) +
                         ": no eigenvector satisfies the ellipse constraint (degenerate data)");
  }
  // The linear part eliminated above: R11 a2 = -R12 a1.
  const Eigen::Vector3d a2 = -r11.triangularView<Eigen::Upper>().solve(r12 * a1);
  Eigen::Matrix<double, 6, 1> coeffs;
  coeffs << a1, a2;
  return Finish(coeffs, *prep, points, who);
}

}  // namespace activecal

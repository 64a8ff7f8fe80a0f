#include "geometry/conic.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace activecal {

Conic Conic::FromMatrix(const Eigen::Matrix3d& m) {
  const Eigen::Matrix3d s = 0.5 * (m + m.transpose());
  Eigen::Matrix<double, 6, 1> c;
  c << s(0, 0), 2.0 * s(0, 1), s(1, 1), 2.0 * s(0, 2), 2.0 * s(1, 2), s(2, 2);
  return FromCoefficients(c);
}

Conic Conic::FromEllipse(const EllipseParams& e) {
  // (R^T (x - c))^T diag(1/a^2, 1/b^2) (R^T (x - c)) = 1.
  const double ca = std::cos(e.angle), sa = std::sin(e.angle);
  Eigen::Matrix2d r;
  r << ca, -sa, sa, ca;
  const Eigen::Matrix2d m = r * Eigen::Vector2d(1.0 / (e.a * e.a), 1.0 / (e.b * e.b)).asDiagonal() *
                            r.transpose();
  Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
  q.topLeftCorner<2, 2>() = m;
  q.topRightCorner<2, 1>() = -m * e.center;
  q.bottomLeftCorner<1, 2>() = (-m * e.center).transpose();
  q(2, 2) = e.center.dot(m * e.center) - 1.0;
  return FromMatrix(q).Normalized();
}

Eigen::Matrix3d Conic::Matrix() const {
  const auto& c = coeffs;
  Eigen::Matrix3d m;
  m << c[0], 0.5 * c[1], 0.5 * c[3], 0.5 * c[1], c[2], 0.5 * c[4], 0.5 * c[3], 0.5 * c[4], c[5];
  return m;
}

Conic Conic::Normalized() const {
  const double n = coeffs.norm();
  if (!(n > 0.0)) return *this;
  Conic q = FromCoefficients(coeffs / n);
  const double trace = q.coeffs[0] + q.coeffs[2];
  if (trace < 0.0 || (trace == 0.0 && q.coeffs[5] > 0.0)) q.coeffs = -q.coeffs;
  return q;
}

bool Conic::IsEllipse() const {
  const Conic q = Normalized();
  const double a = q.coeffs[0], b = q.coeffs[1], c = q.coeffs[2];
  if (!(b * b - 4.0 * a * c < 0.0)) return false;
  // With A + C > 0 the quadratic part is positive definite; a real ellipse
  // needs the value at the centre to be negative.
  const Eigen::Matrix3d m = q.Matrix();
  const Eigen::Matrix2d m2 = m.topLeftCorner<2, 2>();
  const Eigen::Vector2d center = -m2.inverse() * m.topRightCorner<2, 1>();
  const double at_center = Eigen::Vector3d(center.x(), center.y(), 1.0).dot(
      m * Eigen::Vector3d(center.x(), center.y(), 1.0));
  return at_center < 0.0 && std::isfinite(at_center);
}

std::optional<EllipseParams> Conic::ToEllipse() const {
  if (!IsEllipse()) return std::nullopt;
  const Eigen::Matrix3d m = Normalized().Matrix();
  const Eigen::Matrix2d m2 = m.topLeftCorner<2, 2>();
  EllipseParams e;
  e.center = -m2.inverse() * m.topRightCorner<2, 1>();
  const double k = -Eigen::Vector3d(e.center.x(), e.center.y(), 1.0)
                        .dot(m * Eigen::Vector3d(e.center.x(), e.center.y(), 1.0));
  // (x - c)^T m2 (x - c) = k: semi-axes sqrt(k / lambda).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m2);
  const Eigen::Vector2d lambda = eig.eigenvalues();  // ascending: lambda0 gives the major axis
  e.a = std::sqrt(k / lambda[0]);
  e.b = std::sqrt(k / lambda[1]);
  const Eigen::Vector2d major = eig.eigenvectors().col(0);
  e.angle = std::atan2(major.y(), major.x());
  if (e.angle > M_PI / 2) e.angle -= M_PI;
  if (e.angle <= -M_PI / 2) e.angle += M_PI;
  return e;
}

double Conic::AlgebraicDistance(const Eigen::Vector2d& uv) const {
  const Conic q = Normalized();
  const auto& c = q.coeffs;
  const double u = uv.x(), v = uv.y();
  return c[0] * u * u + c[1] * u * v + c[2] * v * v + c[3] * u + c[4] * v + c[5];
}

double Conic::SampsonDistance(const Eigen::Vector2d& uv) const {
  const Conic q = Normalized();
  const auto& c = q.coeffs;
  const double u = uv.x(), v = uv.y();
  const double f = c[0] * u * u + c[1] * u * v + c[2] * v * v + c[3] * u + c[4] * v + c[5];
  const double gu = 2.0 * c[0] * u + c[1] * v + c[3];
  const double gv = c[1] * u + 2.0 * c[2] * v + c[4];
  const double g = std::hypot(gu, gv);
  return g > 0.0 ? std::abs(f) / g : std::abs(f) * 1e300;
}

namespace {

// Distance from (y0, y1), y0, y1 >= 0, to the ellipse (x0/e0)^2 + (x1/e1)^2 = 1
// with e0 >= e1 > 0. The closest point (e0 cos t, e1 sin t) lies in the same
// quadrant, t in [0, pi/2], where it solves
//   f(t) = (e0^2 - e1^2) sin t cos t - y0 e0 sin t + y1 e1 cos t = 0.
// For y0, y1 > 0, f / (sin t cos t) is strictly decreasing on (0, pi/2) with
// f(0) > 0 > f(pi/2): one root, found by bisection on t. (Eberly's bisection
// in s = t / e1^2 loses all precision when s + 1 cancels, i.e. for points
// inside near the major axis or the centre; this form has no cancellation.)
// The axes themselves are handled in closed form as in Eberly, "Distance from
// a Point to an Ellipse".
double DistanceFirstQuadrant(double e0, double e1, double y0, double y1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double diff = (e0 - e1) * (e0 + e1);
      double lo = 0.0, hi = 0.5 * M_PI;
      for (int i = 0; i < 200; ++i) {
        const double t = 0.5 * (lo + hi);
        if (t == lo || t == hi) break;
        const double st = std::sin(t), ct = std::cos(t);
        const double f = diff * st * ct - y0 * e0 * st + y1 * e1 * ct;
        if (f > 0.0) lo = t; else if (f < 0.0) hi = t; else { lo = hi = t; break; }
      }
      const double t = 0.5 * (lo + hi);
      return std::hypot(e0 * std::cos(t) - y0, e1 * std::sin(t) - y1);
    }
    return std::abs(y1 - e1);
  }
  const double numer = e0 * y0, denom = (e0 - e1) * (e0 + e1);
  if (numer < denom) {
    const double x0d = numer / denom;
    const double x0 = e0 * x0d;
    const double x1 = e1 * std::sqrt(std::max(0.0, 1.0 - x0d * x0d));
    return std::hypot(x0 - y0, x1);
  }
  return std::abs(y0 - e0);
}

}  // namespace

std::optional<double> Conic::GeometricDistance(const Eigen::Vector2d& uv) const {
  const auto e = ToEllipse();
  if (!e) return std::nullopt;
  const double ca = std::cos(e->angle), sa = std::sin(e->angle);
  const Eigen::Vector2d d = uv - e->center;
  const double y0 = std::abs(ca * d.x() + sa * d.y());
  const double y1 = std::abs(-sa * d.x() + ca * d.y());
  const double dist = DistanceFirstQuadrant(e->a, e->b, y0, y1);
  const double inside = (y0 / e->a) * (y0 / e->a) + (y1 / e->b) * (y1 / e->b) - 1.0;
  return inside < 0.0 ? -dist : dist;
}

double ConicDistance(const Conic& a, const Conic& b) {
  return (a.Normalized().coeffs - b.Normalized().coeffs).cwiseAbs().maxCoeff();
}

std::optional<Conic> ImageConicOfCircle(const Eigen::Matrix3d& K, const Eigen::Vector3d& center,
                                        const Eigen::Vector3d& normal, double radius) {
  const Eigen::Vector3d n = normal.normalized();
  // The plane n . x = n . c must not contain the optical centre.
  if (!(std::abs(n.dot(center)) > 1e-12 * std::max(1.0, center.norm()))) return std::nullopt;
  Eigen::Vector3d e1 = n.unitOrthogonal();
  Eigen::Vector3d e2 = n.cross(e1);
  Eigen::Matrix3d h;
  h.col(0) = e1;
  h.col(1) = e2;
  h.col(2) = center;
  const Eigen::Matrix3d kh_inv = (K * h).inverse();
  const Eigen::Matrix3d c0 = Eigen::Vector3d(1.0, 1.0, -radius * radius).asDiagonal();
  return Conic::FromMatrix(kh_inv.transpose() * c0 * kh_inv).Normalized();
}

std::optional<Conic> ImageConicOfSphere(const Eigen::Matrix3d& K, const Eigen::Vector3d& center,
                                        double radius) {
  const double d2 = center.squaredNorm();
  // In front, and the whole sphere in front of the camera plane.
  if (!(d2 > radius * radius) || !(center.z() > radius)) return std::nullopt;
  // Rays x inside the tangent cone satisfy (x . c)^2 > |x|^2 (|c|^2 - r^2).
  const Eigen::Matrix3d cone = (d2 - radius * radius) * Eigen::Matrix3d::Identity() -
                               center * center.transpose();
  const Eigen::Matrix3d k_inv = K.inverse();
  return Conic::FromMatrix(k_inv.transpose() * cone * k_inv).Normalized();
}

Eigen::Vector3d PointOnCircle3d(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius,
                                double angle) {
  const Eigen::Vector3d e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
  return center + radius * (std::cos(angle) * e1 + std::sin(angle) * e2);
}

std::optional<OccludingContour> SphereOccludingContour(const Eigen::Vector3d& center, double radius) {
  const double dist = center.norm();
  if (!(dist > radius)) return std::nullopt;
  OccludingContour c;
  c.axis = center / dist;
  c.center = center * (1.0 - radius * radius / (dist * dist));
  c.radius = radius * std::sqrt(dist * dist - radius * radius) / dist;
  return c;
}

}  // namespace activecal

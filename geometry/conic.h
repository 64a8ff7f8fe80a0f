// Image conics (paper section 5, eqs. 27-29).
//
// A conic is the zero set of
//   A u^2 + B u v + C v^2 + D u + E v + F = 0,                      (eq. 27)
// stored as the 6 coefficients (A, B, C, D, E, F), or as the symmetric matrix
//   Q = [A B/2 D/2; B/2 C E/2; D/2 E/2 F],  x^T Q x = 0, x = (u, v, 1). (eq. 28)
// Normalised conics have unit coefficient norm and, for ellipses, A + C > 0,
// so that points inside an ellipse have negative algebraic distance.
//
// The image of a 3-D circle or sphere is computed for the pinhole part of
// the camera (K); edge points of a distorted camera are undistorted first.
#ifndef ACTIVECAL_GEOMETRY_CONIC_H_
#define ACTIVECAL_GEOMETRY_CONIC_H_

#include <optional>

#include <Eigen/Core>

namespace activecal {

// Centre, semi-axes and orientation of an ellipse (eq. 29): the major semi-axis
// `a` lies along the direction `angle` (rad, from +u towards +v), `b` <= `a`.
struct EllipseParams {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double a = 1.0;
  double b = 1.0;
  double angle = 0.0;
};

struct Conic {
  Eigen::Matrix<double, 6, 1> coeffs = Eigen::Matrix<double, 6, 1>::Zero();

  static Conic FromCoefficients(const Eigen::Matrix<double, 6, 1>& c) {
    Conic q;
    q.coeffs = c;
    return q;
  }
  static Conic FromMatrix(const Eigen::Matrix3d& m);
  static Conic FromEllipse(const EllipseParams& e);

  Eigen::Matrix3d Matrix() const;
  // Unit coefficient norm, A + C >= 0 (or, when A + C == 0, F <= 0).
  Conic Normalized() const;
  // B^2 - 4AC < 0 and a real, non-degenerate curve.
  bool IsEllipse() const;
  std::optional<EllipseParams> ToEllipse() const;

  // x^T Q x of the normalised conic: zero on the curve, negative inside an ellipse.
  double AlgebraicDistance(const Eigen::Vector2d& uv) const;
  // First-order geometric distance |x^T Q x| / |grad| (pixels).
  double SampsonDistance(const Eigen::Vector2d& uv) const;
  // Exact orthogonal distance to an ellipse (pixels), signed: negative
  // inside. nullopt when the conic is not an ellipse.
  std::optional<double> GeometricDistance(const Eigen::Vector2d& uv) const;
};

// Largest coefficient difference between two conics after normalising both.
double ConicDistance(const Conic& a, const Conic& b);

// The image conic of a circle (centre c, unit normal n, radius r, all in the
// camera frame) under calibration K: Q = (K H)^-T diag(1, 1, -r^2) (K H)^-1
// with H = [e1 e2 c] mapping the circle plane's coordinates to the camera.
// nullopt when the circle's plane passes through the optical centre
// (seen edge-on, it images to a segment).
std::optional<Conic> ImageConicOfCircle(const Eigen::Matrix3d& K, const Eigen::Vector3d& center,
                                        const Eigen::Vector3d& normal, double radius);

// The image conic (the occluding contour) of a sphere of centre c and radius
// r in the camera frame: Q = K^-T ((|c|^2 - r^2) I - c c^T) K^-1. nullopt
// when the optical centre is inside the sphere or the sphere is not wholly in
// front of the camera (its contour is then not an ellipse).
std::optional<Conic> ImageConicOfSphere(const Eigen::Matrix3d& K, const Eigen::Vector3d& center,
                                        double radius);

// The same images on any scalar (Ceres Jets), as cone matrices in normalised
// camera coordinates x = (x/z, y/z, 1) and, mapped through the pinhole K,
// as image conic matrices in pixels; scale is arbitrary (no normalisation,
// so derivatives stay smooth). Used by the conic residuals of the bundle
// adjustment.
//
// Circle (centre c, unit normal n, radius r, camera frame): the ray through
// x meets the circle's plane at X = (n.c / n.x) x, and X lies on the circle
// when |X - c|^2 = r^2; multiplied by (n.x)^2 this is x^T C x = 0 with
//   C = (n.c)^2 I - (n.c)(n c^T + c n^T) + (|c|^2 - r^2) n n^T,
// negative inside the circle's image. It needs no in-plane basis.
template <typename T>
Eigen::Matrix<T, 3, 3> CircleConeMatrix(const Eigen::Matrix<T, 3, 1>& center,
                                        const Eigen::Matrix<T, 3, 1>& unit_normal,
                                        const T& radius) {
  const T nc = unit_normal.dot(center);
  return nc * nc * Eigen::Matrix<T, 3, 3>::Identity() -
         nc * (unit_normal * center.transpose() + center * unit_normal.transpose()) +
         (center.squaredNorm() - radius * radius) * unit_normal * unit_normal.transpose();
}

// Sphere: C = (|c|^2 - r^2) I - c c^T (see ImageConicOfSphere).
template <typename T>
Eigen::Matrix<T, 3, 3> SphereConeMatrix(const Eigen::Matrix<T, 3, 1>& center, const T& radius) {
  return (center.squaredNorm() - radius * radius) * Eigen::Matrix<T, 3, 3>::Identity() -
         center * center.transpose();
}

// Q = K^-T C K^-1 for K = [fx 0 cx; 0 fy cy; 0 0 1].
template <typename T>
Eigen::Matrix<T, 3, 3> ConeToImageConic(const Eigen::Matrix<T, 3, 3>& cone, const T& fx,
                                        const T& fy, const T& cx, const T& cy) {
  Eigen::Matrix<T, 3, 3> k_inv = Eigen::Matrix<T, 3, 3>::Identity();
  k_inv(0, 0) = T(1.0) / fx;
  k_inv(1, 1) = T(1.0) / fy;
  k_inv(0, 2) = -cx / fx;
  k_inv(1, 2) = -cy / fy;
  return k_inv.transpose() * cone * k_inv;
}

// The point at `angle` (rad) on the 3-D circle of `center`, unit `normal`
// and `radius`: center + radius (cos(angle) e1 + sin(angle) e2), with
// e1 = normal.unitOrthogonal() and e2 = normal x e1 (one fixed basis, so
// every edge sampler of circles and sphere outlines draws the same points).
Eigen::Vector3d PointOnCircle3d(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius,
                                double angle);

// The occluding contour of a sphere seen from the origin (the optical
// centre): the circle where the tangent cone from the origin touches the
// sphere, centre * (1 - r^2 / d^2) with radius r sqrt(d^2 - r^2) / d about
// the axis centre / d. Nullopt when the origin is not outside the sphere.
struct OccludingContour {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, origin to sphere
  double radius = 0.0;
};
std::optional<OccludingContour> SphereOccludingContour(const Eigen::Vector3d& center, double radius);

// Signed first-order geometric distance x^T Q x / |grad| of pixel (u, v) to
// the conic matrix Q (any scale; negative inside when Q is scaled so).
template <typename T>
T SampsonDistanceOfMatrix(const Eigen::Matrix<T, 3, 3>& q, const T& u, const T& v) {
  using std::sqrt;
  const Eigen::Matrix<T, 3, 1> x(u, v, T(1.0));
  const Eigen::Matrix<T, 3, 1> qx = q * x;
  const T f = x.dot(qx);
  const T gu = T(2.0) * qx[0], gv = T(2.0) * qx[1];
  return f / sqrt(gu * gu + gv * gv);
}

}  // namespace activecal

#endif  // ACTIVECAL_GEOMETRY_CONIC_H_

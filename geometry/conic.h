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

}  // namespace activecal

#endif  // ACTIVECAL_GEOMETRY_CONIC_H_

// Tests for geometry/conic.h: coefficients and matrix (eqs. 27, 28),
// normalisation, ellipse parameters (eq. 29), point-to-conic distances and
// the image conics of a 3-D circle and of a sphere.
#include "geometry/conic.h"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace activecal {
namespace {

// Round-off on normalised coefficients.
constexpr double kCoeffTol = 1e-12;
// Ellipse parameter recovery (pixels, radians) for ellipses up to ~100 px.
constexpr double kEllipseTol = 1e-9;
// Algebraic distance of projected curve points to a normalised image conic.
constexpr double kAlgebraicTol = 1e-9;
// Exact geometric distance against a dense brute-force search (pixels).
constexpr double kGeometricTol = 1e-8;
constexpr int kTrials = 100;

Eigen::Matrix3d TestK() {
  Eigen::Matrix3d k;
  k << 824.24, 0.0, 320.5, 0.0, 800.0, 240.25, 0.0, 0.0, 1.0;
  return k;
}

Eigen::Vector2d ProjectK(const Eigen::Matrix3d& k, const Eigen::Vector3d& p) {
  return (k * p).hnormalized();
}

// A point of the ellipse at parameter t.
Eigen::Vector2d EllipsePoint(const EllipseParams& e, double t) {
  const Eigen::Vector2d major(std::cos(e.angle), std::sin(e.angle));
  const Eigen::Vector2d minor(-std::sin(e.angle), std::cos(e.angle));
  return e.center + e.a * std::cos(t) * major + e.b * std::sin(t) * minor;
}

bool InsideEllipse(const EllipseParams& e, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - e.center;
  const double x = std::cos(e.angle) * d.x() + std::sin(e.angle) * d.y();
  const double y = -std::sin(e.angle) * d.x() + std::cos(e.angle) * d.y();
  return (x / e.a) * (x / e.a) + (y / e.b) * (y / e.b) < 1.0;
}

// Brute force: dense sampling of the parameter, then a golden-section search
// in the best sample's neighbourhood. Signed, negative inside.
double BruteForceDistance(const EllipseParams& e, const Eigen::Vector2d& p) {
  constexpr int kSamples = 20000;
  const double step = 2.0 * M_PI / kSamples;
  auto dist = [&](double t) { return (EllipsePoint(e, t) - p).norm(); };
  int best = 0;
  double best_d = dist(0.0);
  for (int i = 1; i < kSamples; ++i) {
    const double d = dist(i * step);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  double lo = (best - 1) * step, hi = (best + 1) * step;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (dist(m1) < dist(m2)) hi = m2; else lo = m1;
  }
  const double d = std::min(best_d, dist(0.5 * (lo + hi)));
  return InsideEllipse(e, p) ? -d : d;
}

Eigen::Matrix<double, 6, 1> Coeffs(double a, double b, double c, double d, double e, double f) {
  Eigen::Matrix<double, 6, 1> v;
  v << a, b, c, d, e, f;
  return v;
}

TEST(Conic, CoefficientsAndMatrix) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < kTrials; ++i) {
    const auto c = Coeffs(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
    const Conic q = Conic::FromCoefficients(c);
    const Eigen::Matrix3d m = q.Matrix();
    EXPECT_TRUE(m == m.transpose());
    EXPECT_EQ(m(0, 1), 0.5 * c[1]);
    EXPECT_EQ(m(0, 2), 0.5 * c[3]);
    EXPECT_EQ(m(1, 2), 0.5 * c[4]);
    EXPECT_LT((Conic::FromMatrix(m).coeffs - c).norm(), kCoeffTol);
    // x^T Q x is the polynomial of eq. (27).
    const double x = u(rng), y = u(rng);
    const double poly = c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x + c[4] * y + c[5];
    const Eigen::Vector3d h(x, y, 1.0);
    EXPECT_NEAR(h.dot(m * h), poly, 1e-12);
    // An asymmetric matrix is read through its symmetric part.
    Eigen::Matrix3d skewed = m;
    skewed(0, 1) += 0.7;
    skewed(1, 0) -= 0.7;
    EXPECT_LT((Conic::FromMatrix(skewed).coeffs - c).norm(), kCoeffTol);
  }
}

TEST(Conic, Normalisation) {
  const auto c = Coeffs(2.0, 0.5, 3.0, -1.0, 4.0, -20.0);
  const Conic q = Conic::FromCoefficients(c).Normalized();
  EXPECT_NEAR(q.coeffs.norm(), 1.0, kCoeffTol);
  EXPECT_GT(q.coeffs[0] + q.coeffs[2], 0.0);
  EXPECT_LT((q.coeffs - c / c.norm()).norm(), kCoeffTol);
  // Scale and sign do not matter.
  EXPECT_LT(ConicDistance(Conic::FromCoefficients(c), Conic::FromCoefficients(-7.5 * c)),
            kCoeffTol);
  EXPECT_LT((Conic::FromCoefficients(-0.01 * c).Normalized().coeffs - q.coeffs).norm(),
            kCoeffTol);
  // A + C = 0 (a rectangular hyperbola): F <= 0 decides.
  const Conic h = Conic::FromCoefficients(Coeffs(1.0, 0.0, -1.0, 0.0, 0.0, 2.0)).Normalized();
  EXPECT_LE(h.coeffs[5], 0.0);
  // The zero conic is left alone.
  EXPECT_EQ(Conic().Normalized().coeffs, Conic().coeffs);
  // Different conics are apart.
  EXPECT_GT(ConicDistance(Conic::FromCoefficients(c),
                          Conic::FromCoefficients(Coeffs(2.0, 0.5, 3.0, -1.0, 4.0, -21.0))),
            1e-3);
}

TEST(Conic, FromEllipseByHand) {
  // (u - 3)^2 / 4 + (v + 2)^2 = 1 expands to
  // 0.25 u^2 + v^2 - 1.5 u + 4 v + 5.25 = 0.
  EllipseParams e;
  e.center = Eigen::Vector2d(3.0, -2.0);
  e.a = 2.0;
  e.b = 1.0;
  e.angle = 0.0;
  const Conic q = Conic::FromEllipse(e);
  EXPECT_LT(ConicDistance(q, Conic::FromCoefficients(Coeffs(0.25, 0.0, 1.0, -1.5, 4.0, 5.25))),
            kCoeffTol);
  EXPECT_NEAR(q.coeffs.norm(), 1.0, kCoeffTol);
  // Rotated by 90 degrees, the major axis along v: (u - 3)^2 + (v + 2)^2 / 4 = 1,
  // u^2 + 0.25 v^2 - 6 u + v + 9 = 0.
  e.angle = M_PI / 2;
  EXPECT_LT(ConicDistance(Conic::FromEllipse(e),
                          Conic::FromCoefficients(Coeffs(1.0, 0.0, 0.25, -6.0, 1.0, 9.0))),
            kCoeffTol);
  // Inside is negative.
  EXPECT_LT(q.AlgebraicDistance(e.center), 0.0);
  EXPECT_GT(q.AlgebraicDistance(Eigen::Vector2d(10, 10)), 0.0);
}

TEST(Conic, EllipseRoundTrip) {
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> centre(-300.0, 900.0), axis(2.0, 120.0),
      angle(-M_PI / 2 + 1e-3, M_PI / 2);
  for (int i = 0; i < kTrials; ++i) {
    EllipseParams e;
    e.center = Eigen::Vector2d(centre(rng), centre(rng));
    const double a = axis(rng), b = axis(rng);
    e.a = std::max(a, b);
    e.b = std::min(a, b) * 0.95;  // keep the axes apart so the angle is defined
    e.angle = angle(rng);
    const Conic q = Conic::FromEllipse(e);
    ASSERT_TRUE(q.IsEllipse());
    const auto back = q.ToEllipse();
    ASSERT_TRUE(back.has_value());
    EXPECT_LT((back->center - e.center).norm(), kEllipseTol);
    EXPECT_NEAR(back->a, e.a, kEllipseTol);
    EXPECT_NEAR(back->b, e.b, kEllipseTol);
    EXPECT_NEAR(back->angle, e.angle, kEllipseTol * 10.0);
    // Points of the ellipse are on the conic.
    for (double t = 0.0; t < 2.0 * M_PI; t += 0.5) {
      EXPECT_LT(std::abs(q.AlgebraicDistance(EllipsePoint(e, t))), kAlgebraicTol);
    }
  }
  // An angle outside (-pi/2, pi/2] comes back wrapped by pi (same ellipse).
  EllipseParams e;
  e.center = Eigen::Vector2d(10, 20);
  e.a = 30;
  e.b = 10;
  e.angle = 2.0;
  const auto back = Conic::FromEllipse(e).ToEllipse();
  ASSERT_TRUE(back.has_value());
  EXPECT_NEAR(back->angle, 2.0 - M_PI, kEllipseTol);
  // A circle: equal axes.
  e.b = e.a;
  const auto circle = Conic::FromEllipse(e).ToEllipse();
  ASSERT_TRUE(circle.has_value());
  EXPECT_NEAR(circle->a, 30.0, kEllipseTol);
  EXPECT_NEAR(circle->b, 30.0, kEllipseTol);
}

TEST(Conic, IsEllipseRejectsOtherConics) {
  EXPECT_TRUE(Conic::FromCoefficients(Coeffs(1, 0, 1, 0, 0, -1)).IsEllipse());
  EXPECT_TRUE(Conic::FromCoefficients(Coeffs(-1, 0, -1, 0, 0, 1)).IsEllipse());  // sign-free
  EXPECT_FALSE(Conic::FromCoefficients(Coeffs(1, 0, -1, 0, 0, -1)).IsEllipse());  // hyperbola
  EXPECT_FALSE(Conic::FromCoefficients(Coeffs(1, 0, 0, 0, -1, 0)).IsEllipse());   // parabola
  EXPECT_FALSE(Conic::FromCoefficients(Coeffs(1, 0, 1, 0, 0, 1)).IsEllipse());    // imaginary
  EXPECT_FALSE(Conic::FromCoefficients(Coeffs(1, 0, 1, 0, 0, 0)).IsEllipse());    // a point
  EXPECT_FALSE(Conic().IsEllipse());
  EXPECT_FALSE(Conic::FromCoefficients(Coeffs(1, 0, -1, 0, 0, -1)).ToEllipse().has_value());
  EXPECT_FALSE(
      Conic::FromCoefficients(Coeffs(1, 0, -1, 0, 0, -1)).GeometricDistance({0, 0}).has_value());
}

TEST(Conic, DistancesToNormalOffsetPoints) {
  // Points moved off the ellipse along its normal by delta (less than the
  // smallest radius of curvature b^2 / a) are exactly delta away.
  EllipseParams e;
  e.center = Eigen::Vector2d(320, 240);
  e.a = 80;
  e.b = 25;
  e.angle = 0.3;
  const Conic q = Conic::FromEllipse(e);
  const Eigen::Vector2d major(std::cos(e.angle), std::sin(e.angle));
  const Eigen::Vector2d minor(-std::sin(e.angle), std::cos(e.angle));
  for (double t = 0.05; t < 2.0 * M_PI; t += 0.37) {
    const Eigen::Vector2d p = EllipsePoint(e, t);
    const Eigen::Vector2d n =
        (std::cos(t) / e.a * major + std::sin(t) / e.b * minor).normalized();
    EXPECT_LT(std::abs(q.AlgebraicDistance(p)), kAlgebraicTol);
    EXPECT_LT(q.SampsonDistance(p), kAlgebraicTol);
    EXPECT_LT(std::abs(*q.GeometricDistance(p)), kGeometricTol);
    for (const double delta : {1e-3, 0.5, 5.0}) {
      EXPECT_NEAR(*q.GeometricDistance(p + delta * n), delta, kGeometricTol) << t;
      EXPECT_NEAR(*q.GeometricDistance(p - delta * n), -delta, kGeometricTol) << t;
      EXPECT_GT(q.AlgebraicDistance(p + delta * n), 0.0);
      EXPECT_LT(q.AlgebraicDistance(p - delta * n), 0.0);
    }
    // Sampson is the first-order geometric distance: error O(delta^2 / b).
    const double delta = 1e-3;
    EXPECT_NEAR(q.SampsonDistance(p + delta * n), delta, 1e-2 * delta);
    EXPECT_NEAR(q.SampsonDistance(p - delta * n), delta, 1e-2 * delta);
  }
}

TEST(Conic, GeometricDistanceAgreesWithBruteForce) {
  std::mt19937 rng(33);
  std::vector<EllipseParams> ellipses;
  auto add = [&](double cx, double cy, double a, double b, double angle) {
    EllipseParams e;
    e.center = Eigen::Vector2d(cx, cy);
    e.a = a;
    e.b = b;
    e.angle = angle;
    ellipses.push_back(e);
  };
  add(320, 240, 80, 25, 0.3);
  add(-50, 400, 100, 5, -1.2);          // elongated
  add(100, 100, 40, 40 * (1 - 1e-7), 0.7);  // near-circular
  add(100, 100, 40, 40 * (1 - 1e-3), 0.0);
  add(0, 0, 40, 40, 0.0);               // a circle
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const EllipseParams& e : ellipses) {
    const Conic q = Conic::FromEllipse(e);
    const Eigen::Vector2d major(std::cos(e.angle), std::sin(e.angle));
    const Eigen::Vector2d minor(-std::sin(e.angle), std::cos(e.angle));
    std::vector<Eigen::Vector2d> points = {
        e.center,                                            // centre
        e.center + 0.5 * e.a * major, e.center - 0.9 * e.a * major,  // on the major axis inside
        e.center + 1.5 * e.a * major,                        // on the major axis outside
        e.center + 0.3 * e.b * minor, e.center - 2.0 * e.b * minor,  // on the minor axis
        e.center + e.a * major,                              // the vertices
        e.center + e.b * minor,
        e.center + 1e-6 * major + 1e-6 * minor,              // next to the centre
    };
    for (int i = 0; i < 40; ++i) {
      // Inside and outside, up to twice the major axis away.
      points.push_back(e.center + 2.0 * e.a * unit(rng) * major + 2.0 * e.a * unit(rng) * minor);
      // Inside only.
      const double s = std::abs(unit(rng));
      const double t = M_PI * unit(rng);
      points.push_back(e.center + s * e.a * std::cos(t) * major + s * e.b * std::sin(t) * minor);
    }
    for (const Eigen::Vector2d& p : points) {
      const auto d = q.GeometricDistance(p);
      ASSERT_TRUE(d.has_value());
      EXPECT_NEAR(*d, BruteForceDistance(e, p), kGeometricTol)
          << "ellipse a=" << e.a << " b=" << e.b << " point " << (p - e.center).transpose();
    }
  }
}

// Sample points of a circle (centre, unit normal, radius) from a basis built
// here, independently of the code under test.
std::vector<Eigen::Vector3d> CirclePoints(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                                          double radius, int count) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = n.cross(helper).normalized();
  const Eigen::Vector3d v = n.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double t = 2.0 * M_PI * i / count;
    points.push_back(centre + radius * (std::cos(t) * u + std::sin(t) * v));
  }
  return points;
}

TEST(ImageConicOfCircle, ProjectedCirclePointsLieOnTheConic) {
  std::mt19937 rng(34);
  std::uniform_real_distribution<double> lateral(-0.25, 0.25), depth(1.0, 8.0), radius(0.03, 0.4),
      unit(-1.0, 1.0);
  const Eigen::Matrix3d k = TestK();
  for (int i = 0; i < kTrials; ++i) {
    const double z = depth(rng);
    const Eigen::Vector3d centre(lateral(rng) * z, lateral(rng) * z, z);
    // A normal facing the camera within ~60 degrees.
    const Eigen::Vector3d normal =
        (-centre.normalized() + 0.9 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng))).normalized();
    const double r = radius(rng);
    const auto conic = ImageConicOfCircle(k, centre, normal, r);
    ASSERT_TRUE(conic.has_value());
    EXPECT_NEAR(conic->coeffs.norm(), 1.0, kCoeffTol);
    ASSERT_TRUE(conic->IsEllipse());
    for (const Eigen::Vector3d& p : CirclePoints(centre, normal, r, 24)) {
      const Eigen::Vector2d uv = ProjectK(k, p);
      EXPECT_LT(std::abs(conic->AlgebraicDistance(uv)), kAlgebraicTol);
      EXPECT_LT(std::abs(*conic->GeometricDistance(uv)), 1e-6);
    }
    // A larger concentric circle images outside, a smaller one inside.
    for (const Eigen::Vector3d& p : CirclePoints(centre, normal, 1.2 * r, 8)) {
      EXPECT_GT(conic->AlgebraicDistance(ProjectK(k, p)), 0.0);
    }
    EXPECT_LT(conic->AlgebraicDistance(ProjectK(k, centre)), 0.0);
    // The sign of the normal does not matter.
    const auto flipped = ImageConicOfCircle(k, centre, -normal, r);
    ASSERT_TRUE(flipped.has_value());
    EXPECT_LT(ConicDistance(*conic, *flipped), kCoeffTol * 100.0);
  }
}

TEST(ImageConicOfCircle, FrontalCircleByHand) {
  // A fronto-parallel circle of radius r at depth z on the optical axis images
  // to a pixel ellipse of semi-axes fx r / z and fy r / z at (cx, cy).
  const Eigen::Matrix3d k = TestK();
  const auto conic = ImageConicOfCircle(k, Eigen::Vector3d(0, 0, 4), Eigen::Vector3d(0, 0, 1), 0.2);
  ASSERT_TRUE(conic.has_value());
  const auto e = conic->ToEllipse();
  ASSERT_TRUE(e.has_value());
  EXPECT_LT((e->center - Eigen::Vector2d(320.5, 240.25)).norm(), kEllipseTol);
  EXPECT_NEAR(e->a, 824.24 * 0.2 / 4.0, kEllipseTol);
  EXPECT_NEAR(e->b, 800.0 * 0.2 / 4.0, kEllipseTol);
  EXPECT_NEAR(e->angle, 0.0, kEllipseTol);
}

TEST(ImageConicOfCircle, EdgeOnReturnsNullopt) {
  const Eigen::Matrix3d k = TestK();
  const Eigen::Vector3d centre(0.3, -0.2, 4.0);
  // A normal orthogonal to the viewing ray: the plane contains the centre.
  const Eigen::Vector3d normal = centre.cross(Eigen::Vector3d(1, 2, 3)).normalized();
  EXPECT_FALSE(ImageConicOfCircle(k, centre, normal, 0.1).has_value());
  // Slightly off edge-on is still a (thin) conic.
  EXPECT_TRUE(ImageConicOfCircle(k, centre, (normal + 1e-3 * centre.normalized()).normalized(), 0.1)
                  .has_value());
}

TEST(ImageConicOfSphere, OccludingContourPointsLieOnTheConic) {
  std::mt19937 rng(35);
  std::uniform_real_distribution<double> lateral(-0.3, 0.3), depth(1.0, 8.0), radius(0.05, 0.5);
  const Eigen::Matrix3d k = TestK();
  for (int i = 0; i < kTrials; ++i) {
    const double z = depth(rng);
    const Eigen::Vector3d c(lateral(rng) * z, lateral(rng) * z, z);
    const double r = radius(rng);
    const auto conic = ImageConicOfSphere(k, c, r);
    ASSERT_TRUE(conic.has_value());
    ASSERT_TRUE(conic->IsEllipse());
    // The contour: the circle of tangency, centre c (1 - r^2 / d^2), radius
    // r sqrt(d^2 - r^2) / d, in the plane normal to c.
    const double d = c.norm();
    const Eigen::Vector3d contour_centre = c * (1.0 - r * r / (d * d));
    const double contour_radius = r * std::sqrt(d * d - r * r) / d;
    for (const Eigen::Vector3d& x : CirclePoints(contour_centre, c, contour_radius, 24)) {
      // Sanity of the construction: on the sphere, the ray tangent to it.
      ASSERT_NEAR((x - c).norm(), r, 1e-12);
      ASSERT_NEAR((x - c).dot(x), 0.0, 1e-12);
      const Eigen::Vector2d uv = ProjectK(k, x);
      EXPECT_LT(std::abs(conic->AlgebraicDistance(uv)), kAlgebraicTol);
      EXPECT_LT(std::abs(*conic->GeometricDistance(uv)), 1e-6);
    }
    // The sphere's centre images inside; the same as the contour circle's conic.
    EXPECT_LT(conic->AlgebraicDistance(ProjectK(k, c)), 0.0);
    const auto as_circle = ImageConicOfCircle(k, contour_centre, c, contour_radius);
    ASSERT_TRUE(as_circle.has_value());
    EXPECT_LT(ConicDistance(*conic, *as_circle), 1e-9);
  }
}

TEST(ImageConicOfSphere, RejectsCentreInsideOrSphereBehind) {
  const Eigen::Matrix3d k = TestK();
  EXPECT_FALSE(ImageConicOfSphere(k, Eigen::Vector3d(0, 0, 0.5), 1.0).has_value());
  EXPECT_FALSE(ImageConicOfSphere(k, Eigen::Vector3d(3, 0, 0.5), 1.0).has_value());
  EXPECT_FALSE(ImageConicOfSphere(k, Eigen::Vector3d(0, 0, -3), 1.0).has_value());
  EXPECT_TRUE(ImageConicOfSphere(k, Eigen::Vector3d(0, 0, 1.01), 1.0).has_value());
}

}  // namespace
}  // namespace activecal

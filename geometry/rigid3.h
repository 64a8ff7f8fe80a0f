// Rigid transforms and planar poses.
//
// Naming: a transform that maps coordinates of frame b into frame a is called
// `a_from_b`, so that p_a = a_from_b * p_b = R p_b + t. Composition reads
// right to left: a_from_c = a_from_b * b_from_c. All lengths are metres, all
// angles radians.
//
// Quaternion order: stored as Eigen::Quaterniond (memory x, y, z, w); wherever
// this project writes a quaternion as four numbers (files, parameter blocks)
// the order is (w, x, y, z), which is also Ceres' order.
#ifndef ACTIVECAL_GEOMETRY_RIGID3_H_
#define ACTIVECAL_GEOMETRY_RIGID3_H_

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace activecal {

// The project's one pose type: a proper rigid transform of R^3.
struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& q, const Eigen::Vector3d& t)
      : rotation(q.normalized()), translation(t) {}
  Rigid3d(const Eigen::Matrix3d& r, const Eigen::Vector3d& t)
      : rotation(Eigen::Quaterniond(r).normalized()), translation(t) {}

  static Rigid3d Identity() { return Rigid3d(); }
  // From a 4x4 homogeneous or 3x4 [R | t] matrix (R is taken as given; use
  // ProjectToRotation first when it may not be orthonormal).
  static Rigid3d FromMatrix(const Eigen::Matrix4d& m) {
    return Rigid3d(Eigen::Matrix3d(m.topLeftCorner<3, 3>()),
                   Eigen::Vector3d(m.topRightCorner<3, 1>()));
  }
  // From angle-axis (rotation vector, |w| = angle) and translation.
  static Rigid3d FromAngleAxis(const Eigen::Vector3d& w, const Eigen::Vector3d& t);

  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
  Eigen::Vector3d AngleAxis() const;  // rotation vector, angle in [0, pi]
  Eigen::Matrix4d Matrix() const;     // 4x4 homogeneous
  Eigen::Matrix<double, 3, 4> Matrix3x4() const;

  Rigid3d Inverse() const {
    const Eigen::Quaterniond q_inv = rotation.conjugate();
    return Rigid3d(q_inv, -(q_inv * translation));
  }

  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const {
    return rotation * p + translation;
  }
  Rigid3d operator*(const Rigid3d& b_from_c) const {
    return Rigid3d(rotation * b_from_c.rotation,
                   rotation * b_from_c.translation + translation);
  }
};

// Quaternion <-> four numbers in this project's order (w, x, y, z).
inline Eigen::Vector4d QuaternionToWxyz(const Eigen::Quaterniond& q) {
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}
inline Eigen::Quaterniond QuaternionFromWxyz(const Eigen::Vector4d& wxyz) {
  // Eigen's 4-scalar constructor takes (w, x, y, z), unlike its memory order.
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized();
}

// The angle (rad) of the rotation that takes a to b.
double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);
double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// The nearest rotation (Frobenius norm) to an arbitrary 3x3 matrix, det = +1.
Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& m);

// Largest |R^T R - I| entry and |det R - 1|: how far m is from SO(3).
double OrthonormalityError(const Eigen::Matrix3d& m);

// The chordal L2 mean of rotations: the rotation nearest to the (weighted)
// sum of rotation matrices. Well defined whenever the rotations lie within 90
// degrees of each other. Empty input or all-zero weights return identity.
Eigen::Quaterniond MeanRotation(const std::vector<Eigen::Quaterniond>& rotations,
                                const std::vector<double>& weights = {});

// Mean pose: chordal mean of the rotations, arithmetic mean of translations.
Rigid3d MeanPose(const std::vector<Rigid3d>& poses, const std::vector<double>& weights = {});

// Wrap an angle into (-pi, pi].
double WrapAngle(double a);

// The pose of a mobile base on the floor plane z = 0 of the world: position
// (x, y) in metres, heading theta in radians about the world's +z axis.
struct Pose2d {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

// Lifts a planar pose to SE(3): world_from_base = [Rz(theta) | (x, y, 0)].
Rigid3d PlanarToRigid3(const Pose2d& world_from_base);
// Projects an SE(3) pose onto the floor: (x, y) of the translation and the
// heading of the rotated x axis. Exact for poses made by PlanarToRigid3.
Pose2d Rigid3ToPlanar(const Rigid3d& world_from_base);

// Templated helpers for Ceres cost functors: the same lift on Jets.
template <typename T>
Eigen::Matrix<T, 4, 4> PlanarToMatrix(const T& x, const T& y, const T& theta) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
  const T c = cos(theta), s = sin(theta);
  m(0, 0) = c;
  m(0, 1) = -s;
  m(1, 0) = s;
  m(1, 1) = c;
  m(0, 3) = x;
  m(1, 3) = y;
  return m;
}

}  // namespace activecal

#endif  // ACTIVECAL_GEOMETRY_RIGID3_H_

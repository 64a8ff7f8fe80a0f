// A serial arm described by a standard Denavit-Hartenberg table (paper
// section 3). Joint i contributes
//   A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),  theta_i = q_i + theta_offset_i,
// and arm_from_hand(q) = A_1 A_2 ... A_n. The paper's arm has 5 revolute
// joints and a gripper; any number of revolute joints is accepted. Optional
// joint offsets (for calibration) add to q.
#ifndef ACTIVECAL_KINEMATICS_DH_ARM_H_
#define ACTIVECAL_KINEMATICS_DH_ARM_H_

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"

namespace activecal {

struct DhJoint {
  double a = 0.0;             // link length along x_i, m
  double alpha = 0.0;         // link twist about x_i, rad
  double d = 0.0;             // link offset along z_{i-1}, m
  double theta_offset = 0.0;  // added to the joint angle, rad
  // Joint limits (rad); min > max means unlimited.
  double min_angle = 1.0;
  double max_angle = -1.0;
  bool HasLimits() const { return min_angle <= max_angle; }
};

// One DH transform A_i as a 4x4 matrix, on any scalar (Ceres Jets).
template <typename T>
Eigen::Matrix<T, 4, 4> DhTransform(const DhJoint& joint, const T& theta) {
  using std::cos;
  using std::sin;
  const T ct = cos(theta), st = sin(theta);
  const double ca = std::cos(joint.alpha), sa = std::sin(joint.alpha);
  Eigen::Matrix<T, 4, 4> m;
  m << ct, -st * ca, st * sa, T(joint.a) * ct,
       st, ct * ca, -ct * sa, T(joint.a) * st,
       T(0.0), T(sa), T(ca), T(joint.d),
       T(0.0), T(0.0), T(0.0), T(1.0);
  return m;
}

class DhArm {
 public:
  DhArm() = default;
  explicit DhArm(std::vector<DhJoint> joints) : joints_(std::move(joints)) {}

  int num_joints() const { return static_cast<int>(joints_.size()); }
  const std::vector<DhJoint>& joints() const { return joints_; }

  // arm_from_hand(q) as a 4x4 matrix; `offsets` (may be null) adds to q.
  template <typename T>
  Eigen::Matrix<T, 4, 4> ArmFromHandMatrix(const T* q, const T* offsets = nullptr) const {
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
    for (int i = 0; i < num_joints(); ++i) {
      T theta = q[i] + T(joints_[i].theta_offset);
      if (offsets != nullptr) theta += offsets[i];
      m = m * DhTransform(joints_[i], theta);
    }
    return m;
  }

  // arm_from_hand(q); q must have num_joints() entries.
  Rigid3d ArmFromHand(const Eigen::VectorXd& q) const;
  Rigid3d ArmFromHand(const Eigen::VectorXd& q, const Eigen::VectorXd& offsets) const;

  // True when every joint with limits has q within them.
  bool WithinLimits(const Eigen::VectorXd& q) const;

 private:
  std::vector<DhJoint> joints_;
};

}  // namespace activecal

#endif  // ACTIVECAL_KINEMATICS_DH_ARM_H_

// A serial arm described by a standard Denavit-Hartenberg table (paper
// section 3). Joint i contributes
//   A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),  theta_i = q_i + theta_offset_i,
// and arm_from_hand(q) = A_1 A_2 ... A_n. The paper's arm has 5 revolute
// joints and a gripper; any number of revolute joints is accepted. Optional
// joint offsets (for calibration) add to q.
//
// The same class holds an arm read from a URDF description instead
// (kinematics/urdf_chain.h, the dataset's `robot.urdf`): arm_from_hand is then
// the chain's base_from_tip, evaluated on any scalar too, so that everything
// built on the arm (the frame chain, the refinement's Jets, joint offsets,
// posture sampling within the limits) works on either description.
#ifndef ACTIVECAL_KINEMATICS_DH_ARM_H_
#define ACTIVECAL_KINEMATICS_DH_ARM_H_

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "kinematics/urdf_chain.h"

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
  // An arm whose kinematics are a URDF chain. joints() then holds one row
  // per movable joint carrying only its limits (a, alpha, d, theta_offset
  // unused and 0), for the code that samples postures within them.
  explicit DhArm(std::shared_ptr<const UrdfChain> chain);

  int num_joints() const { return static_cast<int>(joints_.size()); }
  const std::vector<DhJoint>& joints() const { return joints_; }
  // The URDF chain, or null for a DH table.
  const UrdfChain* urdf() const { return urdf_.get(); }
  bool is_urdf() const { return urdf_ != nullptr; }

  // arm_from_hand(q) as a 4x4 matrix; `offsets` (may be null) adds to q.
  template <typename T>
  Eigen::Matrix<T, 4, 4> ArmFromHandMatrix(const T* q, const T* offsets = nullptr) const {
    if (urdf_) return urdf_->ArmFromHandMatrix(q, offsets);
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
  std::shared_ptr<const UrdfChain> urdf_;  // shared: arms are copied with their datasets
};

// A URDF robot with the kinematics of a DH table (rows as kinematics/dh_arm.h):
// revolute joint i about its z axis, its origin the previous row's
// Tz(d) Tx(a) Rx(alpha) times Rz(theta_offset_i), its limits the row's, and a
// fixed joint to `tip_link` with the last row's Tz(d) Tx(a) Rx(alpha); links
// base_link, link_1 ... link_n, tip_link; joints joint_1 ... joint_n. Its
// chain from base_link to tip_link is the table's arm_from_hand to rounding.
std::string UrdfFromDh(const std::vector<DhJoint>& rows, const std::string& base_link,
                       const std::string& tip_link, const std::string& robot_name = "dh_arm");

}  // namespace activecal

#endif  // ACTIVECAL_KINEMATICS_DH_ARM_H_

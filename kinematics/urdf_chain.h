// A serial chain read from a URDF robot description (the ROS format robots
// are described in), between a base link and a tip link: the arm part of the
// frame chain (paper eqs. 6-8) when the arm is not given as a DH table.
//
// URDF's joint model: a joint's `origin` (xyz, rpy: R = Rz(yaw) Ry(pitch)
// Rx(roll), fixed axes) is parent_link_from_joint at zero motion; the joint
// moves its child link by a rotation about `axis` (revolute, continuous) or
// a translation along it (prismatic), in the joint frame; the child link's
// frame is the joint frame after the motion. So
//
//   base_from_tip(q) = O_1 M_1(q_1) O_2 M_2(q_2) ... O_n M_n(q_n) O_tip,
//
// with the fixed joints between movable ones folded into the next origin and
// those after the last movable joint into O_tip. Joint offsets (calibration)
// add to q as for a DH arm (kinematics/dh_arm.h): radians for revolute
// joints, metres for prismatic ones.
//
// Parsing uses urdfdom (liburdfdom-dev); the evaluation is templated, so the
// refinement differentiates it on Ceres Jets exactly as a DH table.
#ifndef ACTIVECAL_KINEMATICS_URDF_CHAIN_H_
#define ACTIVECAL_KINEMATICS_URDF_CHAIN_H_

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct UrdfJoint {
  enum class Type { kRevolute, kContinuous, kPrismatic };
  std::string name;
  Type type = Type::kRevolute;
  // Parent link (or the previous movable joint's frame) to this joint's
  // frame at zero motion, fixed joints before it included.
  Rigid3d parent_from_joint;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, joint frame
  bool has_limits = false;  // revolute and prismatic joints with <limit>
  double lower = 0.0, upper = 0.0;
};

class UrdfChain {
 public:
  UrdfChain() = default;
  UrdfChain(std::vector<UrdfJoint> joints, const Rigid3d& last_from_tip, std::string base_link,
            std::string tip_link)
      : joints_(std::move(joints)),
        last_from_tip_(last_from_tip),
        base_link_(std::move(base_link)),
        tip_link_(std::move(tip_link)) {
    for (const UrdfJoint& j : joints_) origins_.push_back(j.parent_from_joint.Matrix());
    tip_matrix_ = last_from_tip_.Matrix();
  }

  int num_joints() const { return static_cast<int>(joints_.size()); }
  const std::vector<UrdfJoint>& joints() const { return joints_; }
  // The movable joints' names, in chain order (base to tip).
  std::vector<std::string> JointNames() const;
  const std::string& base_link() const { return base_link_; }
  const std::string& tip_link() const { return tip_link_; }
  // The last movable joint's frame (after its motion) to the tip link.
  const Rigid3d& last_from_tip() const { return last_from_tip_; }

  // base_from_tip(q) as a 4x4 matrix on any scalar; `offsets` (may be null)
  // add to q.
  template <typename T>
  Eigen::Matrix<T, 4, 4> ArmFromHandMatrix(const T* q, const T* offsets = nullptr) const {
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
    for (int i = 0; i < num_joints(); ++i) {
      const UrdfJoint& joint = joints_[i];
      T value = q[i];
      if (offsets != nullptr) value += offsets[i];
      m = m * origins_[i].cast<T>() * JointMotion(joint, value);
    }
    return m * tip_matrix_.cast<T>();
  }

  Rigid3d ArmFromHand(const Eigen::VectorXd& q) const;

 private:
  // The joint's motion by `value` (rad or m) in its own frame: Rodrigues'
  // formula R = I + sin(a) K + (1 - cos(a)) K^2 about the unit axis, or a
  // translation along it.
  template <typename T>
  static Eigen::Matrix<T, 4, 4> JointMotion(const UrdfJoint& joint, const T& value) {
    using std::cos;
    using std::sin;
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
    const Eigen::Vector3d& a = joint.axis;
    if (joint.type == UrdfJoint::Type::kPrismatic) {
      for (int k = 0; k < 3; ++k) m(k, 3) = T(a[k]) * value;
      return m;
    }
    Eigen::Matrix3d k;
    k << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
    const Eigen::Matrix3d k2 = k * k;
    const T s = sin(value), c = T(1.0) - cos(value);
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) {
        m(r, col) = T(r == col ? 1.0 : 0.0) + s * T(k(r, col)) + c * T(k2(r, col));
      }
    }
    return m;
  }

  std::vector<UrdfJoint> joints_;
  Rigid3d last_from_tip_;
  std::string base_link_, tip_link_;
  // The origins and the tip offset as matrices, computed once.
  std::vector<Eigen::Matrix4d> origins_;
  Eigen::Matrix4d tip_matrix_ = Eigen::Matrix4d::Identity();
};

// The chain from `base_link` to `tip_link` of the URDF in `xml`. Errors (one
// line, naming the link or joint): not URDF, an unknown link, a tip that
// does not descend from the base, a floating or planar joint on the way, a
// mimic joint, a zero axis.
StatusOr<UrdfChain> ParseUrdfChain(const std::string& xml, const std::string& base_link,
                                   const std::string& tip_link);

// The URDF `<origin xyz=".." rpy=".."/>` numbers of a pose: xyz in metres
// and rpy (roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll), written so
// that urdfdom reads back the same pose to about 1e-16 (17 significant
// digits; away from pitch = +-90 degrees the angles are unique).
Eigen::Vector3d UrdfRpy(const Eigen::Matrix3d& r);
std::string UrdfOriginAttributes(const Rigid3d& parent_from_child);


}  // namespace activecal

#endif  // ACTIVECAL_KINEMATICS_URDF_CHAIN_H_

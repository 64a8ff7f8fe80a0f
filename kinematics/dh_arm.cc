#include "kinematics/dh_arm.h"

#include <glog/logging.h>

namespace activecal {

Rigid3d DhArm::ArmFromHand(const Eigen::VectorXd& q) const {
  CHECK_EQ(q.size(), num_joints());
  return Rigid3d::FromMatrix(ArmFromHandMatrix<double>(q.data()));
}

Rigid3d DhArm::ArmFromHand(const Eigen::VectorXd& q, const Eigen::VectorXd& offsets) const {
  CHECK_EQ(q.size(), num_joints());
  CHECK_EQ(offsets.size(), num_joints());
  return Rigid3d::FromMatrix(ArmFromHandMatrix<double>(q.data(), offsets.data()));
}

bool DhArm::WithinLimits(const Eigen::VectorXd& q) const {
  CHECK_EQ(q.size(), num_joints());
  for (int i = 0; i < num_joints(); ++i) {
    const DhJoint& j = joints_[i];
    if (j.HasLimits() && (q[i] < j.min_angle || q[i] > j.max_angle)) return false;
  }
  return true;
}

}  // namespace activecal

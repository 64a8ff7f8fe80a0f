#include "kinematics/dh_arm.h"

#include <cstdio>
#include <sstream>
#include <string>

#include <glog/logging.h>

namespace activecal {

DhArm::DhArm(std::shared_ptr<const UrdfChain> chain) : urdf_(std::move(chain)) {
  CHECK(urdf_ != nullptr);
  for (const UrdfJoint& j : urdf_->joints()) {
    DhJoint row;
    if (j.has_limits) {
      row.min_angle = j.lower;
      row.max_angle = j.upper;
    }
    joints_.push_back(row);
  }
}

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

std::string UrdfFromDh(const std::vector<DhJoint>& rows, const std::string& base_link,
                       const std::string& tip_link, const std::string& robot_name) {
  const auto row_transform = [](const DhJoint& j) {
    // Tz(d) Tx(a) Rx(alpha): A_i without its Rz(theta).
    return Rigid3d(Eigen::Matrix3d(Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX())),
                   Eigen::Vector3d(j.a, 0.0, j.d));
  };
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<robot name=\"" << robot_name << "\">\n  <link name=\"" << base_link << "\"/>\n";
  for (size_t i = 0; i < rows.size(); ++i) x << "  <link name=\"link_" << i + 1 << "\"/>\n";
  x << "  <link name=\"" << tip_link << "\"/>\n";
  Rigid3d previous;  // the previous row's Tz(d) Tx(a) Rx(alpha)
  for (size_t i = 0; i < rows.size(); ++i) {
    const DhJoint& j = rows[i];
    const Rigid3d origin =
        previous * Rigid3d(Eigen::Matrix3d(Eigen::AngleAxisd(j.theta_offset, Eigen::Vector3d::UnitZ())),
                           Eigen::Vector3d::Zero());
    const bool limited = j.HasLimits();
    x << "  <joint name=\"joint_" << i + 1 << "\" type=\"" << (limited ? "revolute" : "continuous") << "\">\n"
      << "    <parent link=\"" << (i == 0 ? base_link : "link_" + std::to_string(i)) << "\"/><child link=\"link_"
      << i + 1 << "\"/>\n    <origin " << UrdfOriginAttributes(origin) << "/>\n    <axis xyz=\"0 0 1\"/>\n";
    if (limited) {
      char buf[128];
      std::snprintf(buf, sizeof(buf), "    <limit lower=\"%.17g\" upper=\"%.17g\" effort=\"1\" velocity=\"1\"/>\n",
                    j.min_angle, j.max_angle);
      x << buf;
    }
    x << "  </joint>\n";
    previous = row_transform(j);
  }
  x << "  <joint name=\"" << tip_link << "_fixed\" type=\"fixed\">\n    <parent link=\""
    << (rows.empty() ? base_link : "link_" + std::to_string(rows.size())) << "\"/><child link=\"" << tip_link
    << "\"/>\n    <origin " << UrdfOriginAttributes(previous) << "/>\n  </joint>\n</robot>\n";
  return x.str();
}

}  // namespace activecal

#include "kinematics/urdf_chain.h"

#include <cstdio>
#include <mutex>

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

namespace activecal {
namespace {

// urdfdom reports through console_bridge; its messages are collected (not
// printed) so that a bad URDF gives the one-line error of the project's
// readers. console_bridge's handler is process-wide: parsing is serialised.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

Rigid3d FromUrdfPose(const urdf::Pose& p) {
  return Rigid3d(Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z),
                 Eigen::Vector3d(p.position.x, p.position.y, p.position.z));
}

std::string Quoted(const std::string& name) { return "'" + name + "'"; }

}  // namespace

std::vector<std::string> UrdfChain::JointNames() const {
  std::vector<std::string> names;
  for (const UrdfJoint& j : joints_) names.push_back(j.name);
  return names;
}

Rigid3d UrdfChain::ArmFromHand(const Eigen::VectorXd& q) const {
  CHECK_EQ(q.size(), num_joints());
  return Rigid3d::FromMatrix(ArmFromHandMatrix<double>(q.data()));
}

StatusOr<UrdfChain> ParseUrdfChain(const std::string& xml, const std::string& base_link,
                                   const std::string& tip_link) {
  if (base_link.empty()) return Status::Error("no base link named (the URDF link the arm starts from)");
  if (tip_link.empty()) return Status::Error("no tip link named (the URDF link of the hand or flange)");
  urdf::ModelInterfaceSharedPtr model;
  std::string parser_error;
  {
    static std::mutex mutex;
    std::lock_guard<std::mutex> lock(mutex);
    CollectingHandler handler;
    console_bridge::useOutputHandler(&handler);
    model = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    parser_error = handler.first_error;
  }
  if (!model) {
    return Status::Error("not a valid URDF" + (parser_error.empty() ? std::string() : ": " + parser_error));
  }
  if (!model->getLink(base_link)) return Status::Error("no link " + Quoted(base_link) + " in the URDF");
  urdf::LinkConstSharedPtr link = model->getLink(tip_link);
  if (!link) return Status::Error("no link " + Quoted(tip_link) + " in the URDF");

  // Walk from the tip up to the base, then read the joints base to tip.
  std::vector<urdf::JointConstSharedPtr> path;
  while (link->name != base_link) {
    if (!link->parent_joint) {
      return Status::Error("link " + Quoted(tip_link) + " does not descend from " + Quoted(base_link) +
                           " (the URDF's root is " + Quoted(model->getRoot()->name) + ")");
    }
    path.push_back(link->parent_joint);
    link = model->getLink(link->parent_joint->parent_link_name);
    if (!link) return Status::Error("joint " + Quoted(path.back()->name) + " has an unknown parent link");
  }
  std::vector<UrdfJoint> joints;
  Rigid3d pending;  // fixed joints since the last movable one
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const urdf::Joint& j = **it;
    const Rigid3d origin = FromUrdfPose(j.parent_to_joint_origin_transform);
    if (j.type == urdf::Joint::FIXED) {
      pending = pending * origin;
      continue;
    }
    UrdfJoint joint;
    joint.name = j.name;
    switch (j.type) {
      case urdf::Joint::REVOLUTE:
        joint.type = UrdfJoint::Type::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        joint.type = UrdfJoint::Type::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        joint.type = UrdfJoint::Type::kPrismatic;
        break;
      default:
        return Status::Error("joint " + Quoted(j.name) +
                             " is floating, planar or of unknown type: only revolute, continuous, prismatic "
                             "and fixed joints can lie between the base and the tip");
    }
    if (j.mimic) {
      return Status::Error("joint " + Quoted(j.name) + " mimics " + Quoted(j.mimic->joint_name) +
                           ": mimic joints between the base and the tip are not supported");
    }
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!(axis.norm() > 0.0)) return Status::Error("joint " + Quoted(j.name) + " has a zero axis");
    joint.axis = axis.normalized();
    joint.parent_from_joint = pending * origin;
    pending = Rigid3d();
    if (joint.type != UrdfJoint::Type::kContinuous && j.limits && j.limits->lower < j.limits->upper) {
      joint.has_limits = true;
      joint.lower = j.limits->lower;
      joint.upper = j.limits->upper;
    }
    joints.push_back(joint);
  }
  return UrdfChain(std::move(joints), pending, base_link, tip_link);
}

Eigen::Vector3d UrdfRpy(const Eigen::Matrix3d& r) {
  // R = Rz(yaw) Ry(pitch) Rx(roll). Yaw from the first column, then pitch
  // and roll from R with the yaw taken out, so that the three angles
  // reproduce R to rounding even near pitch = +-90 degrees, where yaw and
  // roll trade off.
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const Eigen::Matrix3d without_yaw = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r;
  const double pitch = std::atan2(-without_yaw(2, 0), without_yaw(0, 0));
  const double roll = std::atan2(-without_yaw(1, 2), without_yaw(1, 1));
  return Eigen::Vector3d(roll, pitch, yaw);
}

std::string UrdfOriginAttributes(const Rigid3d& parent_from_child) {
  const Eigen::Vector3d& t = parent_from_child.translation;
  const Eigen::Vector3d rpy = UrdfRpy(parent_from_child.RotationMatrix());
  char buf[256];
  std::snprintf(buf, sizeof(buf), "xyz=\"%.17g %.17g %.17g\" rpy=\"%.17g %.17g %.17g\"", t.x(), t.y(), t.z(),
                rpy.x(), rpy.y(), rpy.z());
  return buf;
}

}  // namespace activecal

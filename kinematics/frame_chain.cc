#include "kinematics/frame_chain.h"

namespace activecal {

Rigid3d BaseFromHand(const RobotModel& robot, const Eigen::VectorXd& q) {
  return robot.base_from_arm * robot.arm.ArmFromHand(q);
}

Rigid3d BaseFromHand(const RobotModel& robot, const Eigen::VectorXd& q,
                     const Eigen::VectorXd& joint_offsets) {
  return robot.base_from_arm * robot.arm.ArmFromHand(q, joint_offsets);
}

Rigid3d BaseFromCamera(const Rigid3d& base_from_hand, const Rigid3d& hand_from_camera) {
  return base_from_hand * hand_from_camera;
}

Rigid3d WorldFromCamera(const Rigid3d& world_from_base, const Rigid3d& base_from_hand,
                        const Rigid3d& hand_from_camera) {
  return world_from_base * base_from_hand * hand_from_camera;
}

Rigid3d WorldFromBase(const Rigid3d& world_from_camera, const Rigid3d& base_from_hand,
                      const Rigid3d& hand_from_camera) {
  return world_from_camera * BaseFromCamera(base_from_hand, hand_from_camera).Inverse();
}

}  // namespace activecal

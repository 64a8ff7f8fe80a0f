// The frame chain of a mobile-task robot (paper eqs. 6-8):
//
//   world_from_camera = world_from_base * base_from_hand * hand_from_camera,
//   base_from_hand    = base_from_arm * arm_from_hand(q),
//
// and its inversion, the base pose from a camera pose:
//
//   world_from_base = world_from_camera * inverse(base_from_hand * hand_from_camera).
//
// The base is either planar (x, y, theta on the floor z = 0, a mobile base)
// or spatial (a full SE(3) pose, e.g. a fixed arm viewing a target).
#ifndef ACTIVECAL_KINEMATICS_FRAME_CHAIN_H_
#define ACTIVECAL_KINEMATICS_FRAME_CHAIN_H_

#include <optional>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "kinematics/dh_arm.h"

namespace activecal {

enum class BaseType { kPlanar, kSpatial };

struct RobotModel {
  BaseType base = BaseType::kPlanar;
  Rigid3d base_from_arm;
  DhArm arm;
  Rigid3d hand_from_camera;
};

// base_from_hand from joint angles (eq. 7), offsets optional.
Rigid3d BaseFromHand(const RobotModel& robot, const Eigen::VectorXd& q);
Rigid3d BaseFromHand(const RobotModel& robot, const Eigen::VectorXd& q,
                     const Eigen::VectorXd& joint_offsets);

// base_from_camera = base_from_hand * hand_from_camera.
Rigid3d BaseFromCamera(const Rigid3d& base_from_hand, const Rigid3d& hand_from_camera);

// Eq. (6): world_from_camera from the base pose and the arm.
Rigid3d WorldFromCamera(const Rigid3d& world_from_base, const Rigid3d& base_from_hand,
                        const Rigid3d& hand_from_camera);

// Eq. (8), inverted: the base pose that puts the camera at world_from_camera.
Rigid3d WorldFromBase(const Rigid3d& world_from_camera, const Rigid3d& base_from_hand,
                      const Rigid3d& hand_from_camera);

// The same on any scalar, with 4x4 matrices (Ceres cost functors).
template <typename T>
Eigen::Matrix<T, 4, 4> WorldFromCameraMatrix(const Eigen::Matrix<T, 4, 4>& world_from_base,
                                             const Eigen::Matrix<T, 4, 4>& base_from_hand,
                                             const Eigen::Matrix<T, 4, 4>& hand_from_camera) {
  return world_from_base * base_from_hand * hand_from_camera;
}

// Inverse of a 4x4 rigid transform on any scalar.
template <typename T>
Eigen::Matrix<T, 4, 4> InverseRigidMatrix(const Eigen::Matrix<T, 4, 4>& m) {
  Eigen::Matrix<T, 4, 4> inv = Eigen::Matrix<T, 4, 4>::Identity();
  inv.template topLeftCorner<3, 3>() = m.template topLeftCorner<3, 3>().transpose();
  inv.template topRightCorner<3, 1>() =
      -(m.template topLeftCorner<3, 3>().transpose() * m.template topRightCorner<3, 1>());
  return inv;
}

}  // namespace activecal

#endif  // ACTIVECAL_KINEMATICS_FRAME_CHAIN_H_

// The frame chain of the joint refinement on Ceres Jets (paper eqs. 6-8):
//
//   world_from_camera = world_from_base(station) * base_from_arm
//                       * arm_from_hand(q + offsets) * hand_from_camera,
//   camera_from_landmark = inverse(world_from_camera) * world_from_landmark.
//
// Parameter block layouts shared by every cost of the refinement:
//   planar station  [x, y, theta]                      (kPlanarStationSize)
//   spatial station [qw, qx, qy, qz, tx, ty, tz]       (kPoseBlockSize)
//   hand_from_camera, world_from_landmark: pose blocks [qw, qx, qy, qz, tx, ty, tz]
//   intrinsics      [f, S, cx, cy, k1, k2, p1, p2, k3] (geometry/camera.h)
//   joint offsets, joints: one number per joint (rad)
// Quaternions are in Ceres' (w, x, y, z) order (geometry/rigid3.h) and live
// on ceres::QuaternionManifold; ceres::QuaternionToRotation normalises, so a
// block that drifts off the unit sphere still maps to a rotation.
#ifndef ACTIVECAL_ESTIMATION_REFINE_CHAIN_H_
#define ACTIVECAL_ESTIMATION_REFINE_CHAIN_H_

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <ceres/autodiff_cost_function.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/jet.h>
#include <ceres/rotation.h>

#include "geometry/camera.h"
#include "geometry/rigid3.h"
#include "kinematics/dh_arm.h"
#include "kinematics/frame_chain.h"

namespace activecal {

constexpr int kPlanarStationSize = 3;
constexpr int kPoseBlockSize = 7;

// Pose block <-> Rigid3d.
inline void RigidToPoseBlock(const Rigid3d& pose, double* block) {
  block[0] = pose.rotation.w();
  block[1] = pose.rotation.x();
  block[2] = pose.rotation.y();
  block[3] = pose.rotation.z();
  block[4] = pose.translation.x();
  block[5] = pose.translation.y();
  block[6] = pose.translation.z();
}
inline Rigid3d PoseBlockToRigid(const double* block) {
  return Rigid3d(Eigen::Quaterniond(block[0], block[1], block[2], block[3]),
                 Eigen::Vector3d(block[4], block[5], block[6]));
}

// The scalar part of a double or a (nested) Jet: used where a cost needs a
// value-only decision (a foot point) that must not carry derivatives.
inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return ScalarPart(x.a);
}

template <typename T>
Eigen::Matrix<T, 4, 4> PoseBlockToMatrix(const T* block) {
  Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
  T r[9];
  ceres::QuaternionToRotation(block, r);  // row-major, normalising
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r[3 * i + j];
    m(i, 3) = block[4 + i];
  }
  return m;
}

// What a cost needs to know about its observation's place in the chain,
// besides the parameter blocks.
struct ViewGeometry {
  BaseType base = BaseType::kPlanar;
  double pixel_pitch_x = 1.0;  // dx, dy of the camera (sensor spec, fixed)
  double pixel_pitch_y = 1.0;
  // The observation's base_from_hand when the arm is not part of the
  // problem (joint offsets fixed, no joint noise): the fixed-size cost.
  Eigen::Matrix4d base_from_hand = Eigen::Matrix4d::Identity();
  // When the arm is in the problem (joint offsets or joints estimated):
  // arm_from_hand(q + offsets) is evaluated in the cost (dynamic-size cost).
  std::shared_ptr<const DhArm> arm;
  Eigen::Matrix4d base_from_arm = Eigen::Matrix4d::Identity();

  bool uses_arm() const { return arm != nullptr; }
  int station_size() const {
    return base == BaseType::kPlanar ? kPlanarStationSize : kPoseBlockSize;
  }
};

template <typename T>
Eigen::Matrix<T, 4, 4> WorldFromBaseMatrix(BaseType base, const T* station) {
  if (base == BaseType::kPlanar) return PlanarToMatrix(station[0], station[1], station[2]);
  return PoseBlockToMatrix(station);
}

// camera_from_landmark of one observation (eqs. 6-8 inverted).
template <typename T>
Eigen::Matrix<T, 4, 4> CameraFromLandmarkMatrix(const ViewGeometry& view, const T* station,
                                                const T* hand_from_camera,
                                                const T* world_from_landmark,
                                                const Eigen::Matrix<T, 4, 4>& base_from_hand) {
  const Eigen::Matrix<T, 4, 4> world_from_camera = WorldFromCameraMatrix<T>(
      WorldFromBaseMatrix(view.base, station), base_from_hand,
      PoseBlockToMatrix(hand_from_camera));
  return InverseRigidMatrix(world_from_camera) * PoseBlockToMatrix(world_from_landmark);
}

// The chain around a feature residual. `Feature` provides
//   template <typename T> bool Residuals(const T* intrinsics, const ViewGeometry&,
//                                        const Eigen::Matrix<T, 4, 4>& camera_from_landmark,
//                                        T* residuals) const;
// and this adapter evaluates the chain for it, in two forms:
//  - fixed arm: blocks (station, hand_from_camera, intrinsics, landmark);
//  - with the arm: blocks (station, hand_from_camera, intrinsics, landmark,
//    joint_offsets, joints), each of num_joints numbers.
template <typename Feature>
class ChainedCost {
 public:
  ChainedCost(ViewGeometry view, Feature feature)
      : view_(std::move(view)), feature_(std::move(feature)) {}

  template <typename T>
  bool operator()(const T* station, const T* hand_from_camera, const T* intrinsics,
                  const T* world_from_landmark, T* residuals) const {
    const Eigen::Matrix<T, 4, 4> base_from_hand = view_.base_from_hand.cast<T>();
    return feature_.Residuals(intrinsics, view_,
                              CameraFromLandmarkMatrix(view_, station, hand_from_camera,
                                                       world_from_landmark, base_from_hand),
                              residuals);
  }

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    const Eigen::Matrix<T, 4, 4> base_from_hand =
        view_.base_from_arm.cast<T>() * view_.arm->ArmFromHandMatrix(blocks[5], blocks[4]);
    return feature_.Residuals(blocks[2], view_,
                              CameraFromLandmarkMatrix(view_, blocks[0], blocks[1], blocks[3],
                                                       base_from_hand),
                              residuals);
  }

  // The cost function for `num_residuals` residuals (ceres::DYNAMIC allowed
  // only through the arm form or `dynamic_residuals`).
  static ceres::CostFunction* Create(ViewGeometry view, Feature feature, int num_residuals) {
    const bool uses_arm = view.uses_arm();
    const int num_joints = uses_arm ? view.arm->num_joints() : 0;
    const int station_size = view.station_size();
    auto* functor = new ChainedCost(std::move(view), std::move(feature));
    if (uses_arm) {
      // Joint count is known at run time only; stride 8 keeps the number of
      // Jet passes small for the ~40 parameters involved.
      auto* cost = new ceres::DynamicAutoDiffCostFunction<ChainedCost, 8>(functor);
      cost->AddParameterBlock(station_size);
      cost->AddParameterBlock(kPoseBlockSize);
      cost->AddParameterBlock(kIntrinsicsSize);
      cost->AddParameterBlock(kPoseBlockSize);
      cost->AddParameterBlock(num_joints);
      cost->AddParameterBlock(num_joints);
      cost->SetNumResiduals(num_residuals);
      return cost;
    }
    if (station_size == kPlanarStationSize) {
      return new ceres::AutoDiffCostFunction<ChainedCost, ceres::DYNAMIC, kPlanarStationSize,
                                             kPoseBlockSize, kIntrinsicsSize, kPoseBlockSize>(
          functor, num_residuals);
    }
    return new ceres::AutoDiffCostFunction<ChainedCost, ceres::DYNAMIC, kPoseBlockSize,
                                           kPoseBlockSize, kIntrinsicsSize, kPoseBlockSize>(
        functor, num_residuals);
  }

 private:
  ViewGeometry view_;
  Feature feature_;
};

// Camera of the intrinsics block on any scalar.
template <typename T>
CameraT<T> CameraFromBlock(const T* intrinsics, const ViewGeometry& view) {
  return CameraT<T>::FromParameters(intrinsics, view.pixel_pitch_x, view.pixel_pitch_y);
}

// Transforms a landmark-frame point into the camera frame.
template <typename T>
Eigen::Matrix<T, 3, 1> TransformPoint(const Eigen::Matrix<T, 4, 4>& camera_from_landmark,
                                      const Eigen::Vector3d& p) {
  return camera_from_landmark.template topLeftCorner<3, 3>() * p.cast<T>() +
         camera_from_landmark.template topRightCorner<3, 1>();
}

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_CHAIN_H_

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

#include <algorithm>
#include <array>
#include <cmath>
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

// The parameter blocks of every feature cost, in this order (the arm's two
// only when the arm is in the problem).
enum ChainCostBlock {
  kStationBlock = 0,
  kHandFromCameraBlock = 1,
  kIntrinsicsBlock = 2,
  kLandmarkBlock = 3,
  kJointOffsetsBlock = 4,
  kJointsBlock = 5,
};
inline constexpr int kMaxCostBlocks = 6;

// camera_from_landmark as [R | t] (3 x 4), composed as rotations and
// translations (eqs. 6-8 inverted):
//   world_from_camera = world_from_base * base_from_hand * hand_from_camera,
//   camera_from_landmark = inverse(world_from_camera) * world_from_landmark.
// A fixed base_from_hand stays in doubles (Eigen mixes them with Jets), so a
// derivative pass carries only what varies. joint_offsets and joints are read
// only when view.uses_arm().
template <typename T>
Eigen::Matrix<T, 3, 4> CameraFromLandmark34(const ViewGeometry& view, const T* station, const T* hand_from_camera,
                                            const T* world_from_landmark, const T* joint_offsets, const T* joints) {
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  auto pose = [](const T* block, Mat3* r, Vec3* t) {
    T m[9];
    ceres::QuaternionToRotation(block, m);  // row-major, normalising
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) (*r)(i, j) = m[3 * i + j];
      (*t)(i) = block[4 + i];
    }
  };
  Mat3 r_wb, r_hc, r_wl;
  Vec3 t_wb, t_hc, t_wl;
  if (view.base == BaseType::kPlanar) {
    using std::cos;
    using std::sin;
    const T c = cos(station[2]), s = sin(station[2]);
    r_wb << c, -s, T(0.0), s, c, T(0.0), T(0.0), T(0.0), T(1.0);
    t_wb << station[0], station[1], T(0.0);
  } else {
    pose(station, &r_wb, &t_wb);
  }
  pose(hand_from_camera, &r_hc, &t_hc);
  pose(world_from_landmark, &r_wl, &t_wl);
  Mat3 r_wc;
  Vec3 t_wc;
  if (view.uses_arm()) {
    const Eigen::Matrix<T, 4, 4> arm_from_hand = view.arm->ArmFromHandMatrix(joints, joint_offsets);
    const Eigen::Matrix3d r_ba = view.base_from_arm.topLeftCorner<3, 3>();
    const Eigen::Vector3d t_ba = view.base_from_arm.topRightCorner<3, 1>();
    const Mat3 r_bh = r_ba * arm_from_hand.template topLeftCorner<3, 3>();
    const Vec3 t_bh = r_ba * arm_from_hand.template topRightCorner<3, 1>() + t_ba;
    const Mat3 r_wh = r_wb * r_bh;
    r_wc = r_wh * r_hc;
    t_wc = r_wh * t_hc + r_wb * t_bh + t_wb;
  } else {
    const Eigen::Matrix3d r_bh = view.base_from_hand.topLeftCorner<3, 3>();
    const Eigen::Vector3d t_bh = view.base_from_hand.topRightCorner<3, 1>();
    const Mat3 r_wh = r_wb * r_bh;
    r_wc = r_wh * r_hc;
    t_wc = r_wh * t_hc + r_wb * t_bh + t_wb;
  }
  Eigen::Matrix<T, 3, 4> c;
  c.template leftCols<3>() = r_wc.transpose() * r_wl;
  c.col(3) = r_wc.transpose() * (t_wl - t_wc);
  return c;
}

using Matrix34d = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;

// The chain of one view and its derivative: camera_from_landmark C = [R | t]
// and, for the blocks asked for, dC / d(block) in the blocks' ambient
// coordinates (quaternions as 4 numbers: Ceres applies the manifolds), one
// column per ambient parameter, rows the 12 entries of C row by row (entry
// (a, b) is row 4 a + b).
struct ChainDerivative {
  Matrix34d camera_from_landmark;
  Eigen::Matrix<double, 12, Eigen::Dynamic> jacobian;
  std::array<int, kMaxCostBlocks> first_column{};  // per cost block, -1 when not asked for
  std::array<int, kMaxCostBlocks> size{};          // ambient size of each chain block
};

// ceres::QuaternionToRotation (normalising) of q = (w, x, y, z) and its
// derivative with respect to each of the four: R = M(q) / |q|^2 with M the
// scaled rotation (quadratic in q), so dR/dq_i = (dM/dq_i - 2 q_i R) / |q|^2.
inline void RotationAndDerivatives(const double* q, Eigen::Matrix3d* r, std::array<Eigen::Matrix3d, 4>* dr) {
  const double a = q[0], b = q[1], c = q[2], d = q[3];
  const double n = a * a + b * b + c * c + d * d;
  Eigen::Matrix3d m;
  m << a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (a * c + b * d),  //
      2 * (a * d + b * c), a * a - b * b + c * c - d * d, 2 * (c * d - a * b),    //
      2 * (b * d - a * c), 2 * (a * b + c * d), a * a - b * b - c * c + d * d;
  *r = m / n;
  std::array<Eigen::Matrix3d, 4> dm;
  dm[0] << a, -d, c, d, a, -b, -c, b, a;
  dm[1] << b, c, d, c, -b, -a, d, a, -b;
  dm[2] << -c, b, a, b, c, d, -a, d, -c;
  dm[3] << -d, -a, b, a, -d, c, b, c, d;
  for (int i = 0; i < 4; ++i) (*dr)[i] = (2.0 * dm[i] - 2.0 * q[i] * *r) / n;
}

// The chain and its derivative by hand, for every case but the arm's own
// blocks (joint offsets, joints) asked for: with R_wc, t_wc the camera in
// the world and d = t_wl - t_wc,
//   C = [R_wc^T R_wl | R_wc^T d],
// a change dR_wc, dt_wc, dR_wl, dt_wl moves it by
//   [dR_wc^T R_wl + R_wc^T dR_wl | dR_wc^T d + R_wc^T (dt_wl - dt_wc)],
// where R_wc = R_wb R_bh R_hc and t_wc = R_wb (R_bh t_hc + t_bh) + t_wb.
// The Jets it replaces (8 wide, two or three passes over the chain) were
// most of a refinement's Jacobian time; tests/estimation/refine/costs_test.cc
// holds both to the autodiff reference.
inline void EvaluateChainByHand(const ViewGeometry& view, double const* const* blocks, int columns,
                                ChainDerivative* out) {
  const double* station = blocks[kStationBlock];
  Eigen::Matrix3d r_wb, d_r_wb_theta = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t_wb;
  std::array<Eigen::Matrix3d, 4> d_r_wb, d_r_hc, d_r_wl;
  const bool planar = view.base == BaseType::kPlanar;
  if (planar) {
    const double c = std::cos(station[2]), s = std::sin(station[2]);
    r_wb << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
    d_r_wb_theta << -s, -c, 0.0, c, -s, 0.0, 0.0, 0.0, 0.0;
    t_wb << station[0], station[1], 0.0;
  } else {
    RotationAndDerivatives(station, &r_wb, &d_r_wb);
    t_wb << station[4], station[5], station[6];
  }
  Eigen::Matrix3d r_hc, r_wl;
  RotationAndDerivatives(blocks[kHandFromCameraBlock], &r_hc, &d_r_hc);
  RotationAndDerivatives(blocks[kLandmarkBlock], &r_wl, &d_r_wl);
  const Eigen::Vector3d t_hc(blocks[kHandFromCameraBlock][4], blocks[kHandFromCameraBlock][5],
                             blocks[kHandFromCameraBlock][6]);
  const Eigen::Vector3d t_wl(blocks[kLandmarkBlock][4], blocks[kLandmarkBlock][5], blocks[kLandmarkBlock][6]);
  Eigen::Matrix4d base_from_hand = view.base_from_hand;
  if (view.uses_arm()) {
    base_from_hand = view.base_from_arm *
                     view.arm->ArmFromHandMatrix<double>(blocks[kJointsBlock], blocks[kJointOffsetsBlock]);
  }
  const Eigen::Matrix3d r_bh = base_from_hand.topLeftCorner<3, 3>();
  const Eigen::Vector3d t_bh = base_from_hand.topRightCorner<3, 1>();
  const Eigen::Matrix3d r_bc = r_bh * r_hc;
  const Eigen::Vector3d t_bc = r_bh * t_hc + t_bh;  // the camera in the base frame
  const Eigen::Matrix3d r_wh = r_wb * r_bh;
  const Eigen::Matrix3d r_wc = r_wh * r_hc;
  const Eigen::Vector3d t_wc = r_wb * t_bc + t_wb;
  const Eigen::Vector3d d = t_wl - t_wc;
  const Eigen::Matrix3d r_cw = r_wc.transpose();
  out->camera_from_landmark.leftCols<3>() = r_cw * r_wl;
  out->camera_from_landmark.col(3) = r_cw * d;
  out->jacobian.setZero(12, columns);
  // One column from the change of C's rotation part (dc_r) and translation
  // part (dc_t).
  const auto put = [out](int column, const Eigen::Matrix3d& dc_r, const Eigen::Vector3d& dc_t) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) out->jacobian(4 * a + b, column) = dc_r(a, b);
      out->jacobian(4 * a + 3, column) = dc_t(a);
    }
  };
  const Eigen::Matrix3d zero = Eigen::Matrix3d::Zero();
  // A change of the camera's pose in the world (dR_wc, dt_wc).
  const auto camera_moves = [&](int column, const Eigen::Matrix3d& d_r_wc, const Eigen::Vector3d& d_t_wc) {
    put(column, d_r_wc.transpose() * r_wl, d_r_wc.transpose() * d - r_cw * d_t_wc);
  };
  if (const int c0 = out->first_column[kStationBlock]; c0 >= 0) {
    if (planar) {
      camera_moves(c0, zero, Eigen::Vector3d::UnitX());
      camera_moves(c0 + 1, zero, Eigen::Vector3d::UnitY());
      camera_moves(c0 + 2, d_r_wb_theta * r_bc, d_r_wb_theta * t_bc);
    } else {
      for (int i = 0; i < 4; ++i) camera_moves(c0 + i, d_r_wb[i] * r_bc, d_r_wb[i] * t_bc);
      for (int k = 0; k < 3; ++k) camera_moves(c0 + 4 + k, zero, Eigen::Vector3d::Unit(k));
    }
  }
  if (const int c0 = out->first_column[kHandFromCameraBlock]; c0 >= 0) {
    for (int i = 0; i < 4; ++i) camera_moves(c0 + i, r_wh * d_r_hc[i], Eigen::Vector3d::Zero());
    for (int k = 0; k < 3; ++k) camera_moves(c0 + 4 + k, zero, r_wh.col(k));
  }
  if (const int c0 = out->first_column[kLandmarkBlock]; c0 >= 0) {
    for (int i = 0; i < 4; ++i) put(c0 + i, r_cw * d_r_wl[i], Eigen::Vector3d::Zero());
    for (int k = 0; k < 3; ++k) put(c0 + 4 + k, zero, r_cw.col(k));
  }
}

// Evaluates the chain once for a view's blocks (in ChainCostBlock order).
// want[b] asks for the derivative of block b (the intrinsics, block 2, never
// enter the chain). By hand (EvaluateChainByHand) unless the arm's blocks
// are asked for; then from Jets in passes of kChainStride parameters, only
// the blocks asked for seeded.
inline constexpr int kChainStride = 8;
inline void EvaluateChain(const ViewGeometry& view, int num_joints, double const* const* blocks,
                          const std::array<bool, kMaxCostBlocks>& want, ChainDerivative* out) {
  const bool arm = view.uses_arm();
  out->size = {view.station_size(), kPoseBlockSize, 0, kPoseBlockSize, arm ? num_joints : 0, arm ? num_joints : 0};
  const double* no_joints = nullptr;
  const double* offsets = arm ? blocks[kJointOffsetsBlock] : no_joints;
  const double* joints = arm ? blocks[kJointsBlock] : no_joints;
  int columns = 0;
  for (int b = 0; b < kMaxCostBlocks; ++b) {
    const bool asked = b != kIntrinsicsBlock && want[b] && out->size[b] > 0;
    out->first_column[b] = asked ? columns : -1;
    if (asked) columns += out->size[b];
  }
  if (columns > 0 && out->first_column[kJointOffsetsBlock] < 0 && out->first_column[kJointsBlock] < 0) {
    EvaluateChainByHand(view, blocks, columns, out);
    return;
  }
  out->jacobian.resize(12, columns);
  if (columns == 0) {
    out->camera_from_landmark = CameraFromLandmark34<double>(view, blocks[kStationBlock], blocks[kHandFromCameraBlock],
                                                             blocks[kLandmarkBlock], offsets, joints);
    return;
  }
  using Jet = ceres::Jet<double, kChainStride>;
  std::array<std::vector<Jet>, kMaxCostBlocks> x;
  for (int b = 0; b < kMaxCostBlocks; ++b) {
    x[b].resize(out->size[b]);
    for (int i = 0; i < out->size[b]; ++i) x[b][i] = Jet(blocks[b][i]);
  }
  for (int begin = 0; begin < columns; begin += kChainStride) {
    for (int b = 0; b < kMaxCostBlocks; ++b) {
      for (int i = 0; i < out->size[b]; ++i) {
        x[b][i].v.setZero();
        const int column = out->first_column[b] < 0 ? -1 : out->first_column[b] + i;
        if (column >= begin && column < begin + kChainStride) x[b][i].v[column - begin] = 1.0;
      }
    }
    const Eigen::Matrix<Jet, 3, 4> c =
        CameraFromLandmark34<Jet>(view, x[kStationBlock].data(), x[kHandFromCameraBlock].data(),
                                  x[kLandmarkBlock].data(), arm ? x[kJointOffsetsBlock].data() : nullptr,
                                  arm ? x[kJointsBlock].data() : nullptr);
    const int width = std::min(kChainStride, columns - begin);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 4; ++b) {
        out->camera_from_landmark(a, b) = c(a, b).a;
        out->jacobian.block(4 * a + b, begin, 1, width) = c(a, b).v.head(width).transpose();
      }
    }
  }
}

// A feature's residuals and their derivatives with respect to the 12
// entries of camera_from_landmark (row by row, as ChainDerivative) and the 9
// intrinsics, from its templated Residuals (the interface of ChainedCost
// below) on Jets of those 21 numbers: one pass for a feature whose
// residuals are not worth deriving by hand (segments, conics).
inline constexpr int kFeatureJetSize = 12 + kIntrinsicsSize;
template <typename Feature>
bool FeatureDerivativesByJets(const Feature& feature, const double* intrinsics, const ViewGeometry& view,
                              const Matrix34d& camera_from_landmark, int num_residuals, double* residuals,
                              double* d_chain, double* d_intrinsics) {
  if (d_chain == nullptr && d_intrinsics == nullptr) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topRows<3>() = camera_from_landmark;
    return feature.Residuals(intrinsics, view, m, residuals);
  }
  using Jet = ceres::Jet<double, kFeatureJetSize>;
  Eigen::Matrix<Jet, 4, 4> m = Eigen::Matrix<Jet, 4, 4>::Identity();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 4; ++b) m(a, b) = Jet(camera_from_landmark(a, b), 4 * a + b);
  Jet k[kIntrinsicsSize];
  for (int i = 0; i < kIntrinsicsSize; ++i) k[i] = Jet(intrinsics[i], 12 + i);
  std::vector<Jet> r(num_residuals);
  if (!feature.Residuals(k, view, m, r.data())) return false;
  for (int i = 0; i < num_residuals; ++i) {
    residuals[i] = r[i].a;
    if (d_chain != nullptr) Eigen::Map<Eigen::Matrix<double, 1, 12>>(d_chain + 12 * i) = r[i].v.head<12>().transpose();
    if (d_intrinsics != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 1, kIntrinsicsSize>>(d_intrinsics + kIntrinsicsSize * i) =
          r[i].v.tail<kIntrinsicsSize>().transpose();
    }
  }
  return true;
}

// The reference form of a feature cost: the whole chain and the feature on
// autodiff Jets, one residual block per feature. The refinement uses the
// per-view costs of estimation/refine/costs/view_cost.h; this form is the
// reference they are tested against (tests/estimation/refine/costs_test.cc).
// `Feature` provides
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

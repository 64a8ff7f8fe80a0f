// Tests for kinematics/frame_chain.h: the frame chain of eqs. (6)-(8) and
// its inversion (the base pose from a camera pose).
#include "kinematics/frame_chain.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace activecal {
namespace {

// Round-off of a chain of four metre-scale transforms.
constexpr double kTight = 1e-12;
constexpr int kTrials = 200;

Eigen::Vector3d RandomVector(std::mt19937* rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
}

Rigid3d RandomPose(std::mt19937* rng, double scale) {
  return Rigid3d::FromAngleAxis(RandomVector(rng, 2.0), RandomVector(rng, scale));
}

DhJoint Joint(double a, double alpha, double d, double theta_offset = 0.0) {
  DhJoint j;
  j.a = a;
  j.alpha = alpha;
  j.d = d;
  j.theta_offset = theta_offset;
  return j;
}

RobotModel TestRobot() {
  RobotModel robot;
  robot.base = BaseType::kPlanar;
  robot.base_from_arm =
      Rigid3d::FromAngleAxis(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.1, 0.0, 0.45));
  robot.arm = DhArm({Joint(0.02, M_PI / 2, 0.35, 0.1), Joint(0.30, 0.0, 0.0, M_PI / 2),
                     Joint(0.25, 0.0, 0.01, -0.2), Joint(0.0, M_PI / 2, 0.0, M_PI / 2),
                     Joint(0.0, 0.0, 0.12, 0.0)});
  robot.hand_from_camera =
      Rigid3d::FromAngleAxis(Eigen::Vector3d(0.02, -0.03, 1.5), Eigen::Vector3d(0.03, 0.01, 0.05));
  return robot;
}

Eigen::VectorXd RandomJoints(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  Eigen::VectorXd q(5);
  for (int i = 0; i < 5; ++i) q[i] = u(*rng);
  return q;
}

double PoseGap(const Rigid3d& a, const Rigid3d& b) {
  return std::max((a.translation - b.translation).norm(),
                  RotationAngleBetween(a.rotation, b.rotation));
}

TEST(FrameChain, WorldFromCameraIsTheProduct) {
  const RobotModel robot = TestRobot();
  std::mt19937 rng(51);
  std::uniform_real_distribution<double> xy(-10.0, 10.0), th(-M_PI, M_PI);
  for (int i = 0; i < kTrials; ++i) {
    const Rigid3d world_from_base = PlanarToRigid3({xy(rng), xy(rng), th(rng)});
    const Eigen::VectorXd q = RandomJoints(&rng);
    const Rigid3d base_from_hand = BaseFromHand(robot, q);
    const Rigid3d world_from_camera =
        WorldFromCamera(world_from_base, base_from_hand, robot.hand_from_camera);
    // Eq. (6) as a product of 4x4 matrices.
    const Eigen::Matrix4d expected = world_from_base.Matrix() * robot.base_from_arm.Matrix() *
                                     robot.arm.ArmFromHand(q).Matrix() *
                                     robot.hand_from_camera.Matrix();
    EXPECT_LT((world_from_camera.Matrix() - expected).cwiseAbs().maxCoeff(), kTight);
    // A camera-frame point carried link by link.
    const Eigen::Vector3d p_camera = RandomVector(&rng, 5.0);
    const Eigen::Vector3d p_world =
        world_from_base *
        (robot.base_from_arm * (robot.arm.ArmFromHand(q) * (robot.hand_from_camera * p_camera)));
    EXPECT_LT((world_from_camera * p_camera - p_world).norm(), kTight * 10.0);
    // base_from_camera.
    EXPECT_LT(PoseGap(BaseFromCamera(base_from_hand, robot.hand_from_camera),
                      base_from_hand * robot.hand_from_camera),
              kTight);
    // The template used by the costs agrees.
    const Eigen::Matrix4d templated = WorldFromCameraMatrix<double>(
        world_from_base.Matrix(), base_from_hand.Matrix(), robot.hand_from_camera.Matrix());
    EXPECT_LT((templated - expected).cwiseAbs().maxCoeff(), kTight);
  }
}

TEST(FrameChain, WorldFromBaseInvertsTheChain) {
  const RobotModel robot = TestRobot();
  std::mt19937 rng(52);
  std::uniform_real_distribution<double> xy(-10.0, 10.0), th(-M_PI, M_PI);
  for (int i = 0; i < kTrials; ++i) {
    const Pose2d planar{xy(rng), xy(rng), th(rng)};
    const Rigid3d world_from_base = PlanarToRigid3(planar);
    const Rigid3d base_from_hand = BaseFromHand(robot, RandomJoints(&rng));
    const Rigid3d world_from_camera =
        WorldFromCamera(world_from_base, base_from_hand, robot.hand_from_camera);
    const Rigid3d back = WorldFromBase(world_from_camera, base_from_hand, robot.hand_from_camera);
    EXPECT_LT(PoseGap(back, world_from_base), kTight);
    const Pose2d planar_back = Rigid3ToPlanar(back);
    EXPECT_NEAR(planar_back.x, planar.x, kTight);
    EXPECT_NEAR(planar_back.y, planar.y, kTight);
    EXPECT_NEAR(WrapAngle(planar_back.theta - planar.theta), 0.0, kTight);

    // A spatial base (a fixed arm) inverts the same way.
    const Rigid3d spatial = RandomPose(&rng, 5.0);
    const Rigid3d back_spatial = WorldFromBase(
        WorldFromCamera(spatial, base_from_hand, robot.hand_from_camera), base_from_hand,
        robot.hand_from_camera);
    EXPECT_LT(PoseGap(back_spatial, spatial), kTight);
  }
}

TEST(FrameChain, InverseRigidMatrix) {
  std::mt19937 rng(53);
  for (int i = 0; i < kTrials; ++i) {
    const Rigid3d pose = RandomPose(&rng, 5.0);
    const Eigen::Matrix4d inv = InverseRigidMatrix<double>(pose.Matrix());
    EXPECT_LT((inv - pose.Inverse().Matrix()).cwiseAbs().maxCoeff(), kTight);
    EXPECT_LT((inv * pose.Matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), kTight);
  }
}

TEST(FrameChain, BaseFromHandFromJointsOrGivenDirectly) {
  // An observation may report base_from_hand directly (a robot controller)
  // instead of joint angles: both give the same camera pose.
  const RobotModel robot = TestRobot();
  std::mt19937 rng(54);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::VectorXd q = RandomJoints(&rng);
    const Rigid3d from_joints = BaseFromHand(robot, q);
    // The controller's report: composed independently, from matrices.
    const Rigid3d reported = Rigid3d::FromMatrix(robot.base_from_arm.Matrix() *
                                                 robot.arm.ArmFromHandMatrix<double>(q.data()));
    EXPECT_LT(PoseGap(from_joints, reported), kTight);
    const Rigid3d world_from_base = RandomPose(&rng, 5.0);
    EXPECT_LT(PoseGap(WorldFromCamera(world_from_base, from_joints, robot.hand_from_camera),
                      WorldFromCamera(world_from_base, reported, robot.hand_from_camera)),
              kTight);

    // Joint offsets: the same as shifted joint angles.
    const Eigen::VectorXd offsets = 0.02 * RandomJoints(&rng);
    EXPECT_LT(PoseGap(BaseFromHand(robot, q, offsets), BaseFromHand(robot, q + offsets)), kTight);
    EXPECT_GT(PoseGap(BaseFromHand(robot, q, offsets), from_joints), 1e-6);
  }
}

}  // namespace
}  // namespace activecal

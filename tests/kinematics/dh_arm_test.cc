// Tests for kinematics/dh_arm.h: forward kinematics of standard DH tables
// (A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha), theta = q + theta_offset) against
// hand computations and an independent product of elementary transforms.
#include "kinematics/dh_arm.h"

#include <cmath>
#include <random>

#include <ceres/jet.h>
#include <gtest/gtest.h>

namespace activecal {
namespace {

// Round-off of a product of a few transforms with metre-sized links.
constexpr double kTight = 1e-12;
// A Jet derivative against a central finite difference.
constexpr double kDerivativeTol = 1e-7;
constexpr int kTrials = 200;

DhJoint Joint(double a, double alpha, double d, double theta_offset = 0.0) {
  DhJoint j;
  j.a = a;
  j.alpha = alpha;
  j.d = d;
  j.theta_offset = theta_offset;
  return j;
}

// A 5-joint arm like the paper's: a vertical base joint, shoulder, elbow,
// wrist pitch and wrist roll, with offsets on every parameter.
DhArm FiveJointArm() {
  return DhArm({Joint(0.02, M_PI / 2, 0.35, 0.1), Joint(0.30, 0.0, 0.0, M_PI / 2),
                Joint(0.25, 0.0, 0.01, -0.2), Joint(0.0, M_PI / 2, 0.0, M_PI / 2),
                Joint(0.0, 0.0, 0.12, 0.0)});
}

// The same transform as an explicit product of elementary motions.
Eigen::Isometry3d ElementaryProduct(const DhArm& arm, const Eigen::VectorXd& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < arm.num_joints(); ++i) {
    const DhJoint& j = arm.joints()[i];
    t = t * Eigen::AngleAxisd(q[i] + j.theta_offset, Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0.0, 0.0, j.d) * Eigen::Translation3d(j.a, 0.0, 0.0) *
        Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX());
  }
  return t;
}

Eigen::VectorXd RandomJoints(std::mt19937* rng, int n) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = u(*rng);
  return q;
}

TEST(DhArm, SingleJointMatrixByHand) {
  // Rz(theta) Tz(d) Tx(a) Rx(alpha) with theta = 90 deg, alpha = 90 deg:
  // x goes to y, y to z, z to x, the origin to (0, a, d).
  const DhJoint j = Joint(0.5, M_PI / 2, 0.2);
  const Eigen::Matrix4d m = DhTransform(j, M_PI / 2);
  Eigen::Matrix4d expected;
  expected << 0, 0, 1, 0, 1, 0, 0, 0.5, 0, 1, 0, 0.2, 0, 0, 0, 1;
  EXPECT_LT((m - expected).cwiseAbs().maxCoeff(), kTight);
}

TEST(DhArm, PlanarTwoLinkByHand) {
  const double l1 = 0.7, l2 = 0.45;
  const DhArm arm({Joint(l1, 0.0, 0.0), Joint(l2, 0.0, 0.0)});
  std::mt19937 rng(41);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::VectorXd q = RandomJoints(&rng, 2);
    const Rigid3d hand = arm.ArmFromHand(q);
    const Eigen::Vector3d end(l1 * std::cos(q[0]) + l2 * std::cos(q[0] + q[1]),
                              l1 * std::sin(q[0]) + l2 * std::sin(q[0] + q[1]), 0.0);
    EXPECT_LT((hand.translation - end).norm(), kTight);
    const Eigen::Matrix3d rz =
        Eigen::AngleAxisd(q[0] + q[1], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_LT((hand.RotationMatrix() - rz).cwiseAbs().maxCoeff(), kTight);
  }
  // Stretched out along x.
  EXPECT_LT((arm.ArmFromHand(Eigen::Vector2d(0, 0)).translation - Eigen::Vector3d(l1 + l2, 0, 0))
                .norm(),
            kTight);
}

TEST(DhArm, ArticulatedThreeLinkByHand) {
  // Base column d1 with twist 90 deg, then a planar shoulder-elbow pair:
  //   r = l2 cos q2 + l3 cos(q2 + q3),
  //   end = (r cos q1, r sin q1, d1 + l2 sin q2 + l3 sin(q2 + q3)).
  const double d1 = 0.4, l2 = 0.3, l3 = 0.25;
  const DhArm arm({Joint(0.0, M_PI / 2, d1), Joint(l2, 0.0, 0.0), Joint(l3, 0.0, 0.0)});
  std::mt19937 rng(42);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::VectorXd q = RandomJoints(&rng, 3);
    const double r = l2 * std::cos(q[1]) + l3 * std::cos(q[1] + q[2]);
    const Eigen::Vector3d end(r * std::cos(q[0]), r * std::sin(q[0]),
                              d1 + l2 * std::sin(q[1]) + l3 * std::sin(q[1] + q[2]));
    const Rigid3d hand = arm.ArmFromHand(q);
    EXPECT_LT((hand.translation - end).norm(), kTight);
    // The hand's x axis points along the forearm.
    const Eigen::Vector3d forearm(std::cos(q[0]) * std::cos(q[1] + q[2]),
                                  std::sin(q[0]) * std::cos(q[1] + q[2]), std::sin(q[1] + q[2]));
    EXPECT_LT((hand.rotation * Eigen::Vector3d::UnitX() - forearm).norm(), kTight);
  }
}

TEST(DhArm, FiveJointArmMatchesElementaryProduct) {
  const DhArm arm = FiveJointArm();
  ASSERT_EQ(arm.num_joints(), 5);
  std::mt19937 rng(43);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::VectorXd q = RandomJoints(&rng, 5);
    const Eigen::Isometry3d expected = ElementaryProduct(arm, q);
    const Rigid3d hand = arm.ArmFromHand(q);
    EXPECT_LT((hand.Matrix() - expected.matrix()).cwiseAbs().maxCoeff(), kTight);
    EXPECT_LT((arm.ArmFromHandMatrix<double>(q.data()) - expected.matrix()).cwiseAbs().maxCoeff(),
              kTight);
    EXPECT_LT(OrthonormalityError(hand.RotationMatrix()), kTight);
  }
}

TEST(DhArm, EmptyTableIsIdentity) {
  const DhArm arm;
  EXPECT_EQ(arm.num_joints(), 0);
  const Rigid3d hand = arm.ArmFromHand(Eigen::VectorXd(0));
  EXPECT_LT(hand.translation.norm(), kTight);
  EXPECT_LT(RotationAngleBetween(hand.rotation, Eigen::Quaterniond::Identity()), kTight);
}

TEST(DhArm, JointOffsetsAddToTheAngles) {
  const DhArm arm = FiveJointArm();
  std::mt19937 rng(44);
  std::uniform_real_distribution<double> small(-0.05, 0.05);
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd q = RandomJoints(&rng, 5);
    Eigen::VectorXd offsets(5);
    for (int k = 0; k < 5; ++k) offsets[k] = small(rng);
    const Rigid3d with = arm.ArmFromHand(q, offsets);
    const Rigid3d shifted = arm.ArmFromHand(q + offsets);
    EXPECT_LT((with.Matrix() - shifted.Matrix()).cwiseAbs().maxCoeff(), kTight);
    EXPECT_LT((with.Matrix() - ElementaryProduct(arm, q + offsets).matrix()).cwiseAbs().maxCoeff(),
              kTight);
    // Zero offsets change nothing.
    EXPECT_LT((arm.ArmFromHand(q, Eigen::VectorXd::Zero(5)).Matrix() - arm.ArmFromHand(q).Matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              kTight);
  }
  // The table's theta_offset is the same as adding to q.
  const DhArm plain({Joint(0.7, 0.0, 0.0), Joint(0.45, 0.0, 0.0)});
  const DhArm offset({Joint(0.7, 0.0, 0.0, 0.3), Joint(0.45, 0.0, 0.0, -0.1)});
  const Eigen::Vector2d q(0.2, 0.5);
  EXPECT_LT((offset.ArmFromHand(q).Matrix() - plain.ArmFromHand(Eigen::Vector2d(0.5, 0.4)).Matrix())
                .cwiseAbs()
                .maxCoeff(),
            kTight);
}

TEST(DhArm, Limits) {
  DhJoint limited = Joint(0.3, 0.0, 0.0);
  limited.min_angle = -1.0;
  limited.max_angle = 1.5;
  ASSERT_TRUE(limited.HasLimits());
  const DhJoint free = Joint(0.2, 0.0, 0.0);
  ASSERT_FALSE(free.HasLimits());
  const DhArm arm({limited, free});
  EXPECT_TRUE(arm.WithinLimits(Eigen::Vector2d(0.0, 100.0)));  // the free joint is unlimited
  EXPECT_TRUE(arm.WithinLimits(Eigen::Vector2d(-1.0, 0.0)));   // bounds are inclusive
  EXPECT_TRUE(arm.WithinLimits(Eigen::Vector2d(1.5, 0.0)));
  EXPECT_FALSE(arm.WithinLimits(Eigen::Vector2d(-1.0001, 0.0)));
  EXPECT_FALSE(arm.WithinLimits(Eigen::Vector2d(1.6, 0.0)));
  // A zero-width range fixes the joint.
  DhJoint fixed = limited;
  fixed.min_angle = fixed.max_angle = 0.25;
  EXPECT_TRUE(fixed.HasLimits());
  EXPECT_TRUE(DhArm({fixed}).WithinLimits(Eigen::VectorXd::Constant(1, 0.25)));
  EXPECT_FALSE(DhArm({fixed}).WithinLimits(Eigen::VectorXd::Constant(1, 0.26)));
}

TEST(DhArm, JetDerivativesMatchFiniteDifferences) {
  using Jet = ceres::Jet<double, 10>;
  const DhArm arm = FiveJointArm();
  std::mt19937 rng(45);
  const Eigen::VectorXd q = RandomJoints(&rng, 5);
  const Eigen::VectorXd offsets = 0.01 * RandomJoints(&rng, 5);
  // Derivatives with respect to q (0..4) and the offsets (5..9).
  Jet q_jet[5], offsets_jet[5];
  for (int k = 0; k < 5; ++k) {
    q_jet[k] = Jet(q[k], k);
    offsets_jet[k] = Jet(offsets[k], 5 + k);
  }
  const Eigen::Matrix<Jet, 4, 4> m = arm.ArmFromHandMatrix<Jet>(q_jet, offsets_jet);
  const Eigen::Matrix4d m0 = arm.ArmFromHand(q, offsets).Matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(m(r, c).a, m0(r, c), kTight);
  }
  for (int k = 0; k < 5; ++k) {
    const double h = 1e-6;
    Eigen::VectorXd qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    const Eigen::Matrix4d fd =
        (arm.ArmFromHand(qp, offsets).Matrix() - arm.ArmFromHand(qm, offsets).Matrix()) / (2 * h);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        EXPECT_NEAR(m(r, c).v[k], fd(r, c), kDerivativeTol) << k << " " << r << c;
        // An offset enters exactly like its joint angle.
        EXPECT_EQ(m(r, c).v[5 + k], m(r, c).v[k]);
      }
    }
  }
}

}  // namespace
}  // namespace activecal

// Tests for geometry/rigid3.h: composition, inverse, rotation conversions,
// rotation distances, projection onto SO(3), rotation/pose means, angle
// wrapping and the planar base pose.
#include "geometry/rigid3.h"

#include <cmath>
#include <random>
#include <vector>

#include <ceres/rotation.h>
#include <gtest/gtest.h>

namespace activecal {
namespace {

// Round-off bounds for a handful of double operations on unit-sized data.
constexpr double kTight = 1e-12;
constexpr int kTrials = 200;

Eigen::Vector3d RandomVector(std::mt19937* rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
}

Eigen::Quaterniond RandomRotation(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(*rng), n(*rng), n(*rng), n(*rng)).normalized();
}

Rigid3d RandomPose(std::mt19937* rng) {
  return Rigid3d(RandomRotation(rng), RandomVector(rng, 5.0));
}

// Two quaternions represent the same rotation (q and -q are identified).
double QuaternionGap(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

TEST(Rigid3d, ComposeMatchesMatrixProductAndPointChain) {
  std::mt19937 rng(1);
  for (int i = 0; i < kTrials; ++i) {
    const Rigid3d a_from_b = RandomPose(&rng);
    const Rigid3d b_from_c = RandomPose(&rng);
    const Eigen::Vector3d p_c = RandomVector(&rng, 3.0);
    const Rigid3d a_from_c = a_from_b * b_from_c;
    EXPECT_LT(((a_from_c * p_c) - (a_from_b * (b_from_c * p_c))).norm(), kTight);
    EXPECT_LT((a_from_c.Matrix() - a_from_b.Matrix() * b_from_c.Matrix()).cwiseAbs().maxCoeff(),
              kTight);
    // p_a = R p_b + t, by hand.
    const Eigen::Vector3d by_hand = a_from_b.RotationMatrix() * p_c + a_from_b.translation;
    EXPECT_LT((a_from_b * p_c - by_hand).norm(), kTight);
  }
}

TEST(Rigid3d, ComposeByHand) {
  // b_from_c: 90 degrees about z then (1, 0, 0); a_from_b: translation (0, 0, 2).
  const Rigid3d b_from_c = Rigid3d::FromAngleAxis(Eigen::Vector3d(0, 0, M_PI / 2),
                                                  Eigen::Vector3d(1, 0, 0));
  const Rigid3d a_from_b(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 2));
  // (1, 0, 0) in c -> (0, 1, 0) rotated -> (1, 1, 0) in b -> (1, 1, 2) in a.
  EXPECT_LT(((a_from_b * b_from_c) * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 1, 2)).norm(),
            kTight);
}

TEST(Rigid3d, InverseRoundTrip) {
  std::mt19937 rng(2);
  for (int i = 0; i < kTrials; ++i) {
    const Rigid3d a_from_b = RandomPose(&rng);
    const Rigid3d b_from_a = a_from_b.Inverse();
    const Eigen::Vector3d p = RandomVector(&rng, 3.0);
    EXPECT_LT((b_from_a * (a_from_b * p) - p).norm(), kTight);
    const Rigid3d identity = a_from_b * b_from_a;
    EXPECT_LT(identity.translation.norm(), kTight);
    EXPECT_LT(RotationAngleBetween(identity.rotation, Eigen::Quaterniond::Identity()), kTight);
    EXPECT_LT((b_from_a.Matrix() - a_from_b.Matrix().inverse()).cwiseAbs().maxCoeff(), kTight);
    const Rigid3d back = b_from_a.Inverse();
    EXPECT_LT((back.translation - a_from_b.translation).norm(), kTight);
    EXPECT_LT(QuaternionGap(back.rotation, a_from_b.rotation), kTight);
  }
}

TEST(Rigid3d, MatrixForms) {
  std::mt19937 rng(3);
  const Rigid3d pose = RandomPose(&rng);
  const Eigen::Matrix4d m = pose.Matrix();
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  EXPECT_TRUE(pose.Matrix3x4() == m.topRows<3>());
  const Rigid3d back = Rigid3d::FromMatrix(m);
  EXPECT_LT((back.translation - pose.translation).norm(), kTight);
  EXPECT_LT(QuaternionGap(back.rotation, pose.rotation), kTight);
  const Eigen::Vector3d p(0.3, -1.2, 2.5);
  EXPECT_LT(((m * p.homogeneous()).head<3>() - pose * p).norm(), kTight);
}

TEST(Rigid3d, RotationConversionsByHand) {
  // 90 degrees about +z: matrix, quaternion (w, x, y, z) and angle-axis.
  Eigen::Matrix3d rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Vector4d wxyz(std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5));
  const Eigen::Vector3d aa(0.0, 0.0, M_PI / 2);

  const Rigid3d from_matrix(rz, Eigen::Vector3d::Zero());
  const Rigid3d from_quaternion(QuaternionFromWxyz(wxyz), Eigen::Vector3d::Zero());
  const Rigid3d from_angle_axis = Rigid3d::FromAngleAxis(aa, Eigen::Vector3d::Zero());
  for (const Rigid3d& r : {from_matrix, from_quaternion, from_angle_axis}) {
    EXPECT_LT((r.RotationMatrix() - rz).cwiseAbs().maxCoeff(), kTight);
    EXPECT_LT((r.AngleAxis() - aa).norm(), kTight);
    const Eigen::Vector4d q = QuaternionToWxyz(r.rotation);
    EXPECT_LT(std::min((q - wxyz).norm(), (q + wxyz).norm()), kTight);
  }
  // The stated order (w, x, y, z) is Ceres' order.
  double r_ceres[9];
  ceres::QuaternionToRotation(wxyz.data(), r_ceres);  // row major
  EXPECT_LT((Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r_ceres) - rz)
                .cwiseAbs()
                .maxCoeff(),
            kTight);
}

TEST(Rigid3d, RotationConversionsRoundTripAndAgreeWithCeres) {
  std::mt19937 rng(4);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Quaterniond q = RandomRotation(&rng);
    const Rigid3d pose(q, Eigen::Vector3d::Zero());
    const Eigen::Matrix3d r = pose.RotationMatrix();
    EXPECT_LT(OrthonormalityError(r), kTight);

    // matrix -> quaternion -> matrix
    const Rigid3d from_r(r, Eigen::Vector3d::Zero());
    EXPECT_LT(QuaternionGap(from_r.rotation, q), kTight);
    // quaternion -> (w, x, y, z) -> quaternion
    EXPECT_LT(QuaternionGap(QuaternionFromWxyz(QuaternionToWxyz(q)), q), kTight);
    // quaternion -> angle-axis -> matrix
    const Eigen::Vector3d w = pose.AngleAxis();
    EXPECT_LE(w.norm(), M_PI + kTight);
    const Rigid3d from_w = Rigid3d::FromAngleAxis(w, Eigen::Vector3d::Zero());
    EXPECT_LT((from_w.RotationMatrix() - r).cwiseAbs().maxCoeff(), kTight);

    // Independent conversions from Ceres.
    double r_ceres[9];
    ceres::AngleAxisToRotationMatrix(w.data(), r_ceres);  // column major
    EXPECT_LT((Eigen::Map<Eigen::Matrix3d>(r_ceres) - r).cwiseAbs().maxCoeff(), kTight);
    const Eigen::Vector4d wxyz = QuaternionToWxyz(q);
    double w_ceres[3];
    ceres::QuaternionToAngleAxis(wxyz.data(), w_ceres);
    EXPECT_LT((Eigen::Map<Eigen::Vector3d>(w_ceres) - w).norm(), 1e-10)
        << "angle " << w.norm();
  }
}

TEST(Rigid3d, AngleAxisNearPiAndZero) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -2).normalized();
  for (const double angle : {0.0, 1e-9, 1.0, M_PI - 1e-6, M_PI}) {
    const Rigid3d r = Rigid3d::FromAngleAxis(angle * axis, Eigen::Vector3d::Zero());
    const Eigen::Vector3d w = r.AngleAxis();
    EXPECT_NEAR(w.norm(), angle, 1e-9) << angle;
    const Rigid3d back = Rigid3d::FromAngleAxis(w, Eigen::Vector3d::Zero());
    EXPECT_LT((back.RotationMatrix() - r.RotationMatrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
  // A quaternion with w < 0 (angle > pi written the long way) still gives |w| <= pi.
  const Eigen::Quaterniond long_way(Eigen::AngleAxisd(1.5 * M_PI, axis));
  const Rigid3d r(Eigen::Quaterniond(-long_way.w(), -long_way.x(), -long_way.y(), -long_way.z()),
                  Eigen::Vector3d::Zero());
  EXPECT_NEAR(r.AngleAxis().norm(), 0.5 * M_PI, kTight);
  EXPECT_LT((r.AngleAxis() + 0.5 * M_PI * axis).norm(), kTight);
}

TEST(Rigid3d, RotationAngleBetween) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle_dist(0.0, M_PI);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Quaterniond a = RandomRotation(&rng);
    const double angle = angle_dist(rng);
    const Eigen::Vector3d axis = RandomVector(&rng, 1.0).normalized();
    const Eigen::Quaterniond b = a * Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis));
    EXPECT_NEAR(RotationAngleBetween(a, b), angle, 1e-10);
    EXPECT_NEAR(RotationAngleBetween(b, a), angle, 1e-10);
    // Sign of the quaternion does not matter.
    EXPECT_NEAR(RotationAngleBetween(a, Eigen::Quaterniond(-b.coeffs())), angle, 1e-10);
    EXPECT_NEAR(RotationAngleBetween(a.toRotationMatrix(), b.toRotationMatrix()), angle, 1e-10);
  }
  // Accurate at tiny angles (an acos form would lose it).
  const Eigen::Quaterniond a = RandomRotation(&rng);
  const Eigen::Quaterniond b = a * Eigen::Quaterniond(Eigen::AngleAxisd(1e-9, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(RotationAngleBetween(a, b), 1e-9, 1e-15);
  EXPECT_EQ(RotationAngleBetween(a, a), 0.0);
}

TEST(Rigid3d, ProjectToRotation) {
  std::mt19937 rng(6);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Matrix3d r = RandomRotation(&rng).toRotationMatrix();
    // A rotation is its own projection; so is a positive multiple.
    EXPECT_LT((ProjectToRotation(r) - r).cwiseAbs().maxCoeff(), kTight);
    EXPECT_LT((ProjectToRotation(3.0 * r) - r).cwiseAbs().maxCoeff(), kTight);
    // A perturbed rotation comes back orthonormal with det +1, near r.
    Eigen::Matrix3d noisy = r;
    for (int k = 0; k < 9; ++k) noisy(k) += 1e-3 * RandomVector(&rng, 1.0).x();
    const Eigen::Matrix3d p = ProjectToRotation(noisy);
    EXPECT_LT(OrthonormalityError(p), kTight);
    EXPECT_NEAR(p.determinant(), 1.0, kTight);
    EXPECT_LT(RotationAngleBetween(p, r), 5e-3);
    // It is the Frobenius-nearest rotation: no better than small moves away.
    const double best = (p - noisy).norm();
    for (int k = 0; k < 10; ++k) {
      const Eigen::Matrix3d moved =
          p * Eigen::AngleAxisd(1e-4, RandomVector(&rng, 1.0).normalized()).toRotationMatrix();
      EXPECT_GE((moved - noisy).norm(), best - kTight);
    }
  }
  // A reflection is projected to a proper rotation, never det -1.
  const Eigen::Matrix3d reflection = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  const Eigen::Matrix3d p = ProjectToRotation(reflection);
  EXPECT_NEAR(p.determinant(), 1.0, kTight);
  EXPECT_LT(OrthonormalityError(p), kTight);
  // Hand computation: diag(2, 3, 4) is nearest to the identity.
  EXPECT_LT((ProjectToRotation(Eigen::Vector3d(2, 3, 4).asDiagonal()) - Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff(),
            kTight);
}

TEST(Rigid3d, OrthonormalityError) {
  EXPECT_EQ(OrthonormalityError(Eigen::Matrix3d::Identity()), 0.0);
  // R^T R - I = 0.21 I, det - 1 = 0.331.
  EXPECT_NEAR(OrthonormalityError(1.1 * Eigen::Matrix3d::Identity()), 0.331, kTight);
  // A reflection is orthogonal but det = -1: error 2.
  EXPECT_NEAR(OrthonormalityError(Eigen::Vector3d(1, 1, -1).asDiagonal()), 2.0, kTight);
  // A shear: R^T R has a 0.01 and 0.1 off the diagonal.
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = 0.1;
  EXPECT_NEAR(OrthonormalityError(shear), 0.1, kTight);
}

TEST(Rigid3d, MeanRotationOfSymmetricSetIsTheCentre) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Quaterniond centre = RandomRotation(&rng);
    std::vector<Eigen::Quaterniond> rotations;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d w = RandomVector(&rng, 0.6);
      // centre * exp(w) and centre * exp(-w): symmetric about centre.
      rotations.push_back(centre * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized())));
      rotations.push_back(centre *
                          Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), -w.normalized())));
    }
    // Signs of the inputs must not matter.
    rotations[1].coeffs() *= -1.0;
    EXPECT_LT(RotationAngleBetween(MeanRotation(rotations), centre), kTight);
    // Equal weights on each symmetric pair keep the symmetry.
    const std::vector<double> weights = {1, 1, 2, 2, 0.5, 0.5, 3, 3};
    EXPECT_LT(RotationAngleBetween(MeanRotation(rotations, weights), centre), kTight);
  }
}

TEST(Rigid3d, MeanRotationWeightsByHand) {
  // Two rotations about one axis, angles 0 and theta, weights w1, w2: the
  // weighted sum's plane block is [w1 + w2 c, -w2 s; w2 s, w1 + w2 c], a
  // scaled rotation by atan2(w2 s, w1 + w2 c).
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -0.5, 1.0).normalized();
  const Eigen::Quaterniond base(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 0, 0)));
  const double theta = 1.2;
  for (const auto& w : std::vector<std::pair<double, double>>{{1, 1}, {1, 3}, {5, 0.5}, {0, 1}}) {
    const std::vector<Eigen::Quaterniond> rotations = {
        base, base * Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis))};
    const double expected =
        std::atan2(w.second * std::sin(theta), w.first + w.second * std::cos(theta));
    const Eigen::Quaterniond mean = MeanRotation(rotations, {w.first, w.second});
    const Eigen::Quaterniond want = base * Eigen::Quaterniond(Eigen::AngleAxisd(expected, axis));
    EXPECT_LT(RotationAngleBetween(mean, want), kTight) << w.first << " " << w.second;
  }
  // Equal weights: exactly half way.
  const std::vector<Eigen::Quaterniond> two = {
      base, base * Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis))};
  EXPECT_LT(RotationAngleBetween(MeanRotation(two),
                                 base * Eigen::Quaterniond(Eigen::AngleAxisd(theta / 2, axis))),
            kTight);
  // Degenerate input: identity.
  EXPECT_LT(RotationAngleBetween(MeanRotation({}), Eigen::Quaterniond::Identity()), kTight);
  EXPECT_LT(RotationAngleBetween(MeanRotation(two, {0.0, 0.0}), Eigen::Quaterniond::Identity()),
            kTight);
}

TEST(Rigid3d, MeanPose) {
  std::mt19937 rng(8);
  const Rigid3d centre = RandomPose(&rng);
  std::vector<Rigid3d> poses;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d w = RandomVector(&rng, 0.5);
    const Eigen::Vector3d dt = RandomVector(&rng, 0.2);
    poses.emplace_back(centre.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized())),
                       centre.translation + dt);
    poses.emplace_back(centre.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), -w.normalized())),
                       centre.translation - dt);
  }
  const Rigid3d mean = MeanPose(poses);
  EXPECT_LT(RotationAngleBetween(mean.rotation, centre.rotation), kTight);
  EXPECT_LT((mean.translation - centre.translation).norm(), kTight);

  // Weighted translations: sum w_i t_i / sum w_i.
  const std::vector<double> weights = {1, 2, 3, 4, 5, 6};
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int k = 0; k < 6; ++k) t += weights[k] * poses[k].translation;
  t /= 21.0;
  std::vector<Eigen::Quaterniond> rotations;
  for (const Rigid3d& p : poses) rotations.push_back(p.rotation);
  const Rigid3d weighted = MeanPose(poses, weights);
  EXPECT_LT((weighted.translation - t).norm(), kTight);
  EXPECT_LT(RotationAngleBetween(weighted.rotation, MeanRotation(rotations, weights)), kTight);

  // One pose with all the weight is returned unchanged.
  const Rigid3d only = MeanPose(poses, {0, 0, 1, 0, 0, 0});
  EXPECT_LT((only.translation - poses[2].translation).norm(), kTight);
  EXPECT_LT(RotationAngleBetween(only.rotation, poses[2].rotation), kTight);
  // Empty: identity.
  EXPECT_LT(MeanPose({}).translation.norm(), kTight);
}

TEST(Rigid3d, WrapAngle) {
  EXPECT_NEAR(WrapAngle(0.0), 0.0, kTight);
  EXPECT_NEAR(WrapAngle(1.0), 1.0, kTight);
  EXPECT_NEAR(WrapAngle(-1.0), -1.0, kTight);
  EXPECT_NEAR(WrapAngle(2.0 * M_PI + 0.5), 0.5, kTight);
  EXPECT_NEAR(WrapAngle(-2.0 * M_PI - 0.5), -0.5, kTight);
  EXPECT_NEAR(WrapAngle(3.0 * M_PI / 2.0), -M_PI / 2.0, kTight);
  EXPECT_NEAR(WrapAngle(-3.0 * M_PI / 2.0), M_PI / 2.0, kTight);
  EXPECT_NEAR(WrapAngle(101.0), 101.0 - 16.0 * 2.0 * M_PI, 1e-11);
  // The interval is (-pi, pi]: both ends map to +pi.
  EXPECT_EQ(WrapAngle(M_PI), M_PI);
  EXPECT_EQ(WrapAngle(-M_PI), M_PI);
  EXPECT_NEAR(WrapAngle(3.0 * M_PI), M_PI, kTight);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (int i = 0; i < kTrials; ++i) {
    const double a = u(rng);
    const double w = WrapAngle(a);
    EXPECT_GT(w, -M_PI);
    EXPECT_LE(w, M_PI);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
  }
}

TEST(Rigid3d, PlanarLiftAndProjection) {
  // Hand computation: (1, 2, 90 deg) maps base x to world y.
  const Rigid3d lifted = PlanarToRigid3({1.0, 2.0, M_PI / 2});
  EXPECT_LT((lifted * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 3, 0)).norm(), kTight);
  EXPECT_LT((lifted * Eigen::Vector3d(0, 0, 1) - Eigen::Vector3d(1, 2, 1)).norm(), kTight);

  std::mt19937 rng(10);
  std::uniform_real_distribution<double> xy(-20.0, 20.0), th(-M_PI + 1e-6, M_PI);
  for (int i = 0; i < kTrials; ++i) {
    const Pose2d p{xy(rng), xy(rng), th(rng)};
    const Rigid3d r = PlanarToRigid3(p);
    // On the floor: z = 0 and the z axis is kept.
    EXPECT_EQ(r.translation.z(), 0.0);
    EXPECT_LT((r.rotation * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), kTight);
    const Pose2d back = Rigid3ToPlanar(r);
    EXPECT_NEAR(back.x, p.x, kTight);
    EXPECT_NEAR(back.y, p.y, kTight);
    EXPECT_NEAR(WrapAngle(back.theta - p.theta), 0.0, kTight);
    // The template used by Ceres costs agrees.
    const Eigen::Matrix4d m = PlanarToMatrix(p.x, p.y, p.theta);
    EXPECT_LT((m - r.Matrix()).cwiseAbs().maxCoeff(), kTight);
  }
  // Projection of a lifted pose composed with another planar one is the
  // planar composition.
  const Pose2d a{1.0, -2.0, 0.4}, b{0.5, 0.3, -1.1};
  const Pose2d ab = Rigid3ToPlanar(PlanarToRigid3(a) * PlanarToRigid3(b));
  EXPECT_NEAR(ab.x, a.x + std::cos(a.theta) * b.x - std::sin(a.theta) * b.y, kTight);
  EXPECT_NEAR(ab.y, a.y + std::sin(a.theta) * b.x + std::cos(a.theta) * b.y, kTight);
  EXPECT_NEAR(ab.theta, a.theta + b.theta, kTight);
}

}  // namespace
}  // namespace activecal

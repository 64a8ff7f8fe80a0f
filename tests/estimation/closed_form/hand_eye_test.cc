// AX = XB (hand_eye.h) on exact motions, with noise, and on degenerate
// motions; the located-points form on exact points.
#include <gtest/gtest.h>

#include <random>

#include "estimation/closed_form/hand_eye.h"

namespace activecal {
namespace {

constexpr double kExactTranslationTolM = 1e-9;
constexpr double kExactRotationTolRad = 1e-9;

Rigid3d RandomPose(std::mt19937* rng, double angle, double translation) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Rigid3d::FromAngleAxis(angle * Eigen::Vector3d(u(*rng), u(*rng), u(*rng)),
                                translation * Eigen::Vector3d(u(*rng), u(*rng), u(*rng)));
}

// Views at one station: base_from_hand_i random, world_from_camera_i from
// the true X and a world_from_base.
struct Motions {
  std::vector<Rigid3d> base_from_hand, world_from_camera;
};

Motions MakeMotions(const Rigid3d& x, int views, std::mt19937* rng, bool one_axis) {
  Motions m;
  const Rigid3d world_from_base = RandomPose(rng, 1.0, 2.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < views; ++i) {
    const Rigid3d hand = one_axis ? Rigid3d::FromAngleAxis(Eigen::Vector3d(0, 0, 0.8 * u(*rng)),
                                                           Eigen::Vector3d(0.3, 0.1, 0.5))
                                  : RandomPose(rng, 0.6, 0.4);
    m.base_from_hand.push_back(hand);
    m.world_from_camera.push_back(world_from_base * hand * x);
  }
  return m;
}

std::vector<MotionPair> Pairs(const Motions& m) {
  std::vector<MotionPair> pairs;
  for (size_t i = 0; i < m.base_from_hand.size(); ++i)
    for (size_t j = i + 1; j < m.base_from_hand.size(); ++j)
      pairs.push_back({m.base_from_hand[j].Inverse() * m.base_from_hand[i],
                       m.world_from_camera[j].Inverse() * m.world_from_camera[i]});
  return pairs;
}

TEST(HandEye, ExactMotionsGiveX) {
  std::mt19937 rng(7);
  const Rigid3d x = RandomPose(&rng, 1.5, 0.1);
  const Rigid3d nominal = x * RandomPose(&rng, 0.1, 0.02);
  auto he = SolveHandEye(Pairs(MakeMotions(x, 6, &rng, false)), nominal);
  ASSERT_TRUE(he.ok()) << he.message();
  EXPECT_TRUE(he->rotation_determined);
  EXPECT_TRUE(he->translation_determined);
  EXPECT_TRUE(he->degenerate.empty()) << he->degenerate;
  EXPECT_LT(RotationAngleBetween(he->hand_from_camera.rotation, x.rotation), kExactRotationTolRad);
  EXPECT_LT((he->hand_from_camera.translation - x.translation).norm(), kExactTranslationTolM);
}

TEST(HandEye, NoisyCameraPosesStayNearX) {
  std::mt19937 rng(8);
  const Rigid3d x = RandomPose(&rng, 1.5, 0.1);
  Motions m = MakeMotions(x, 10, &rng, false);
  // 1 mrad and 1 mm on every camera pose.
  for (Rigid3d& w : m.world_from_camera) w = w * RandomPose(&rng, 1e-3, 1e-3);
  auto he = SolveHandEye(Pairs(m), Rigid3d());
  ASSERT_TRUE(he.ok()) << he.message();
  EXPECT_LT(RotationAngleBetween(he->hand_from_camera.rotation, x.rotation), 3e-3);
  EXPECT_LT((he->hand_from_camera.translation - x.translation).norm(), 5e-3);
  EXPECT_GT(he->rotation_rms_rad, 0.0);
}

TEST(HandEye, OneAxisIsNamedAndKeepsTheNominalAboutIt) {
  std::mt19937 rng(9);
  const Rigid3d x = RandomPose(&rng, 1.5, 0.1);
  // The nominal differs from the truth only about the hand's z axis (the
  // motions' one axis) and along it: nothing the motions can correct.
  const Rigid3d nominal = Rigid3d::FromAngleAxis(Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(0, 0, 0.03)) * x;
  auto he = SolveHandEye(Pairs(MakeMotions(x, 6, &rng, true)), nominal);
  ASSERT_TRUE(he.ok()) << he.message();
  EXPECT_FALSE(he->rotation_determined);
  EXPECT_NE(he->degenerate.find("share one axis"), std::string::npos) << he->degenerate;
  // The nominal is already right in every direction the motions give.
  EXPECT_LT(RotationAngleBetween(he->hand_from_camera.rotation, nominal.rotation), kExactRotationTolRad);
}

TEST(HandEye, TooSmallRotationsAreNamed) {
  std::mt19937 rng(10);
  const Rigid3d x = RandomPose(&rng, 1.5, 0.1);
  Motions m;
  for (int i = 0; i < 4; ++i) {
    const Rigid3d hand = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.001 * i, 0, 0), Eigen::Vector3d(0.1 * i, 0, 0));
    m.base_from_hand.push_back(hand);
    m.world_from_camera.push_back(hand * x);
  }
  auto he = SolveHandEye(Pairs(m), x);
  ASSERT_TRUE(he.ok()) << he.message();
  EXPECT_FALSE(he->rotation_determined);
  EXPECT_NE(he->degenerate.find("below"), std::string::npos) << he->degenerate;
}

TEST(HandEye, LocatedPointsExact) {
  std::mt19937 rng(11);
  const Rigid3d x = RandomPose(&rng, 1.5, 0.1);
  const std::vector<Eigen::Vector3d> landmark = {{0, 0, 0}, {0.2, 0, 0}, {0, 0.15, 0}, {0.1, 0.1, 0.05}};
  std::vector<LocatedPointView> views;
  for (int station = 0; station < 2; ++station) {
    const Motions m = MakeMotions(x, 5, &rng, false);
    const Rigid3d world_from_base = m.world_from_camera[0] * (m.base_from_hand[0] * x).Inverse();
    for (size_t i = 0; i < m.base_from_hand.size(); ++i) {
      LocatedPointView v;
      v.station = station;
      v.base_from_hand = m.base_from_hand[i];
      for (size_t k = 0; k < landmark.size(); ++k) {
        v.point_ids.push_back(static_cast<int>(k));
        v.camera_points.push_back(m.world_from_camera[i].Inverse() * (world_from_base * landmark[k]));
      }
      views.push_back(v);
    }
  }
  auto he = SolveHandEyeFromLocatedPoints(views, Rigid3d());
  ASSERT_TRUE(he.ok()) << he.message();
  EXPECT_LT(RotationAngleBetween(he->hand_from_camera.rotation, x.rotation), kExactRotationTolRad);
  EXPECT_LT((he->hand_from_camera.translation - x.translation).norm(), kExactTranslationTolM);
}

TEST(HandEye, RefusesNoPairs) {
  EXPECT_FALSE(SolveHandEye({}, Rigid3d()).ok());
  HandEyeOptions bad;
  bad.min_pair_rotation_rad = -1.0;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace activecal

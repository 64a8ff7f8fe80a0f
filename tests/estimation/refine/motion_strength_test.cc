// The motion's strength for the hand-eye translation
// (estimation/refine/motion_strength.h): exact rotation sets first (one
// axis, small rotations, rich rotations, a planar base's single view), then
// the fixed-arm chessboard scene with weak and with ordinary motion through
// the whole uncertainty analysis: the weak one named, the ordinary one not.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "estimation/refine/calibration.h"
#include "estimation/refine/motion_strength.h"
#include "estimation/refine/uncertainty.h"
#include "tests/estimation/refine/hand_eye_scene.h"

namespace activecal {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Exact sets: directions to this |cos|, angles to this (rad).
constexpr double kDirectionTolerance = 1e-9;
constexpr double kAngleTolerance = 1e-9;

Eigen::Matrix3d Rot(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(MotionStrength, RotationsAboutOneAxisLeaveTheTranslationAlongItOpen) {
  const Eigen::Matrix3d r0 = Rot(Eigen::Vector3d(1, 2, 3), 0.7);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();  // hand frame
  std::vector<Eigen::Matrix3d> views;
  for (int i = 0; i < 7; ++i) views.push_back(r0 * Rot(axis, (-45.0 + 15.0 * i) * kDeg));
  const MotionStrength m = AnalyzeMotionStrength({views}, /*planar_base=*/false);
  ASSERT_TRUE(m.computed);
  EXPECT_EQ(m.pairs, 21);
  EXPECT_NEAR(m.max_relative_rad, 90.0 * kDeg, kAngleTolerance);
  EXPECT_NEAR(m.effective_rad[0], 0.0, 1e-6);
  EXPECT_NEAR(std::abs(m.directions.col(0).dot(axis)), 1.0, kDirectionTolerance);
  EXPECT_GT(m.effective_rad[1], 30.0 * kDeg);
  // Across the axis: the mean squared chord of the header, by pairs with
  // the self-pairs counted.
  const Eigen::Vector3d across = axis.unitOrthogonal();
  double chord2 = 0.0;
  for (const auto& a : views)
    for (const auto& b : views) chord2 += (a * across - b * across).squaredNorm();
  chord2 /= 49.0;
  EXPECT_NEAR(m.effective_rad[1], 2.0 * std::asin(0.5 * std::sqrt(chord2)), 1e-9);
}

TEST(MotionStrength, SmallRotationsAreWeakInEveryDirection) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Matrix3d> views;
  for (int i = 0; i < 16; ++i)
    views.push_back(Rot(Eigen::Vector3d(g(rng), g(rng), g(rng)), 3.0 * kDeg));  // within 6 deg of each other
  const MotionStrength m = AnalyzeMotionStrength({views}, false);
  ASSERT_TRUE(m.computed);
  EXPECT_LE(m.max_relative_rad, 6.0 * kDeg + kAngleTolerance);
  EXPECT_LT(m.effective_rad[2], 6.0 * kDeg);
  EXPECT_GT(m.effective_rad[0], 0.5 * kDeg);
}

TEST(MotionStrength, RichRotationsAreStrongEverywhereAndStationsPoolOnlyTheirOwnViews) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Matrix3d> a, b;
  for (int i = 0; i < 10; ++i) a.push_back(Rot(Eigen::Vector3d(g(rng), g(rng), g(rng)), 40.0 * kDeg));
  const MotionStrength one = AnalyzeMotionStrength({a}, false);
  EXPECT_GT(one.effective_rad[0], 25.0 * kDeg);
  // A second station turned far away but without motion of its own adds
  // pairs of no rotation: between stations nothing is compared.
  for (int i = 0; i < 10; ++i) b.push_back(Rot(Eigen::Vector3d(0, 0, 1), 2.0));
  const MotionStrength two = AnalyzeMotionStrength({a, b}, false);
  EXPECT_EQ(two.pairs, 90);
  EXPECT_NEAR(two.max_relative_rad, one.max_relative_rad, kAngleTolerance);
  EXPECT_LT(two.effective_rad[0], one.effective_rad[0]);
}

TEST(MotionStrength, APlanarBaseAbsorbsOnlyHorizontalOffsets) {
  // One view per station: a spatial base absorbs everything, a planar one
  // leaves the height (the hand's axis that is vertical) determined.
  const Eigen::Matrix3d r = Rot(Eigen::Vector3d(1, 0, 0), 0.4);
  const MotionStrength spatial = AnalyzeMotionStrength({{r}, {r}}, false);
  EXPECT_FALSE(spatial.computed);
  const MotionStrength planar = AnalyzeMotionStrength({{r}, {r}}, true);
  ASSERT_TRUE(planar.computed);
  EXPECT_EQ(planar.pairs, 0);
  EXPECT_NEAR(planar.effective_rad[2], 90.0 * kDeg, 1e-9);  // chord sqrt(2): the height in full
  EXPECT_NEAR(std::abs(planar.directions.col(2).dot(r.transpose() * Eigen::Vector3d::UnitZ())), 1.0,
              kDirectionTolerance);
  EXPECT_NEAR(planar.effective_rad[0], 0.0, 1e-6);
}

// The fixed-arm chessboard scene through the whole analysis. Weak motion
// seen face on cannot give f (nor the centre): `hold_intrinsics` gives
// the true ones and holds them, as a user with a calibrated camera would.
UncertaintySummary AnalyzeScene(const testing::HandEyeSpec& spec, bool hold_intrinsics = false) {
  testing::HandEyeScene scene = testing::MakeHandEyeScene(spec);
  CalibrationOptions options;
  options.refine = ProgramDefaultOptions();
  if (hold_intrinsics) {
    scene.dataset.camera.camera = scene.truth.camera;
    for (RefineParameter p : {RefineParameter::kFocalLength, RefineParameter::kScaleX,
                              RefineParameter::kPrincipalPoint, RefineParameter::kDistortion})
      options.refine.parameters.Set(p, false);
  }
  auto run = CalibrateDataset(scene.dataset, options);
  EXPECT_TRUE(run.ok()) << run.message();
  if (!run.ok()) return {};
  auto u = AnalyzeUncertainty(scene.dataset, run->refine, options.refine);
  EXPECT_TRUE(u.ok()) << u.message();
  return u.ok() ? *u : UncertaintySummary();
}

TEST(MotionStrength, AWeakMotionSceneIsNamedWithTheComponentAndTheFix) {
  testing::HandEyeSpec spec;
  spec.views = 16;
  spec.tilt_rad = 6.0 * kDeg;  // every view within a few degrees of face-on
  spec.roll_rad = 3.0 * kDeg;
  spec.azimuth_span_rad = 0.1;
  spec.x_across_base_y = true;
  const UncertaintySummary u = AnalyzeScene(spec, /*hold_intrinsics=*/true);
  ASSERT_TRUE(u.motion.computed);
  EXPECT_LT(u.motion.max_relative_rad, 10.0 * kDeg);
  ASSERT_EQ(u.motion_warnings.size(), 1u);
  const std::string& w = u.motion_warnings.front();
  EXPECT_NE(w.find("hand_from_camera.translation"), std::string::npos) << w;
  EXPECT_NE(w.find("about at least two different axes"), std::string::npos) << w;
  EXPECT_NE(w.find("mm along it"), std::string::npos) << w;  // the model's sigma there
}

TEST(MotionStrength, RollAloneIsNamedWithItsAxis) {
  testing::HandEyeSpec spec;
  spec.views = 16;
  spec.tilt_rad = 1.0 * kDeg;
  spec.roll_rad = 40.0 * kDeg;  // turning about the optical axis only
  spec.azimuth_span_rad = 0.1;
  spec.x_across_base_y = true;
  const UncertaintySummary u = AnalyzeScene(spec, /*hold_intrinsics=*/true);
  ASSERT_EQ(u.motion_warnings.size(), 1u);
  const std::string& w = u.motion_warnings.front();
  EXPECT_NE(w.find("nearly all about one axis"), std::string::npos) << w;
  EXPECT_NE(w.find("rotate about an axis other than"), std::string::npos) << w;
  // The axis is the camera's optical axis, in the hand frame.
  const testing::HandEyeScene scene = testing::MakeHandEyeScene(spec);
  const Eigen::Vector3d optical = scene.truth.hand_from_camera.RotationMatrix().col(2);
  EXPECT_GT(std::abs(u.motion.directions.col(0).dot(optical)), 0.95);
}

TEST(MotionStrength, OrdinaryMotionIsNotNamed) {
  for (bool eye_to_hand : {false, true}) {
    testing::HandEyeSpec spec;
    spec.eye_to_hand = eye_to_hand;
    const UncertaintySummary u = AnalyzeScene(spec);
    ASSERT_TRUE(u.motion.computed) << eye_to_hand;
    EXPECT_GT(u.motion.effective_rad[0], 10.0 * kDeg) << eye_to_hand;
    EXPECT_TRUE(u.motion_warnings.empty()) << u.motion_warnings.front();
  }
}

}  // namespace
}  // namespace activecal

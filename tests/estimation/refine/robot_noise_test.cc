// The robot's pose error in the uncertainty model and the jackknife beside
// it (estimation/refine/robot_noise.h), on the fixed-arm chessboard scene of
// tests/estimation/refine/hand_eye_scene.h with the flange error injected:
// the correction's Jacobian against finite differences, the pixel-only case
// left as it was, the injected robot noise found again, given sigmas held,
// and the jackknife agreeing with a right model and catching a wrong one.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "estimation/refine/calibration.h"
#include "estimation/refine/chain.h"
#include "estimation/refine/options.h"
#include "estimation/refine/robot_noise.h"
#include "estimation/refine/uncertainty.h"
#include "tests/estimation/refine/hand_eye_scene.h"

namespace activecal {
namespace {

using testing::HandEyeScene;
using testing::HandEyeSpec;
using testing::MakeHandEyeScene;

// Finite differences of the correction's Jacobian (step, tolerance).
constexpr double kStep = 1e-6;
constexpr double kJacobianTolerance = 1e-7;
// Without robot noise the estimate's own noise floor on this scene (54
// corners a view, 0.3 px, 0.55 m): well under these.
constexpr double kNoRobotMaxMm = 0.25;
constexpr double kNoRobotMaxDeg = 0.03;
// The estimated robot noise against the injected (one draw of 40 views):
// relative.
constexpr double kRobotNoiseTolerance = 0.35;
constexpr double kPixelTolerance = 0.25;
// The model's sigmas against the pixel-only ones when there is no robot
// noise: relative.
constexpr double kClassicTolerance = 0.25;
// A second weighted Gauss-Newton step against the first (the chain's
// curvature over a step of millimetres).
constexpr double kSecondStepFraction = 0.05;
// REML's pixel noise against the simulated one (relative), over this many
// draws.
constexpr double kRemlPixelTolerance = 0.15;
constexpr uint32_t kRemlSeeds = 6;

struct Calibrated {
  HandEyeScene scene;
  CalibrationRun run;
  CalibrationOptions options;
};

Calibrated Calibrate(const HandEyeSpec& spec) {
  Calibrated r;
  r.scene = MakeHandEyeScene(spec);
  r.options.refine = ProgramDefaultOptions();
  auto run = CalibrateDataset(r.scene.dataset, r.options);
  EXPECT_TRUE(run.ok()) << run.message();
  if (run.ok()) r.run = *run;
  return r;
}

UncertaintySummary Analyze(const Calibrated& r, const UncertaintyOptions& u = {}) {
  auto s = AnalyzeUncertainty(r.scene.dataset, r.run.refine, r.options.refine, u);
  EXPECT_TRUE(s.ok()) << s.message();
  return s.ok() ? *s : UncertaintySummary();
}

// p' = Exp(delta) p (eye-in-hand) or p Exp(delta)^-1 (eye-to-hand), by
// composing poses.
Eigen::Matrix<double, 7, 1> Moved(HandEyeSetup setup, const double* p, const Eigen::Matrix<double, 6, 1>& delta) {
  const Rigid3d pose = PoseBlockToRigid(p);
  const Rigid3d e = Rigid3d::FromAngleAxis(delta.head<3>(), delta.tail<3>());
  const Rigid3d moved = setup == HandEyeSetup::kEyeToHand ? pose * e.Inverse() : e * pose;
  Eigen::Matrix<double, 7, 1> out;
  RigidToPoseBlock(moved, out.data());
  if (out.head<4>().dot(Eigen::Vector4d(p[0], p[1], p[2], p[3])) < 0) out.head<4>() *= -1.0;
  return out;
}

TEST(RobotNoise, FlangeCorrectionJacobianMatchesFiniteDifferences) {
  const Rigid3d pose = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.3, -1.1, 0.7), Eigen::Vector3d(0.12, -0.4, 0.9));
  double p[7];
  RigidToPoseBlock(pose, p);
  for (HandEyeSetup setup : {HandEyeSetup::kEyeInHand, HandEyeSetup::kEyeToHand}) {
    const Eigen::Matrix<double, 7, 6> j = FlangeCorrectionJacobian(setup, p);
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d[k] = kStep;
      const Eigen::Matrix<double, 7, 1> fd = (Moved(setup, p, d) - Moved(setup, p, -d)) / (2 * kStep);
      EXPECT_LT((fd - j.col(k)).norm(), kJacobianTolerance) << HandEyeSetupName(setup) << " column " << k;
    }
  }
}

TEST(RobotNoise, WithoutRobotNoiseTheEstimateIsNearZeroAndTheSigmasClassic) {
  HandEyeSpec spec;
  spec.views = 20;
  const Calibrated r = Calibrate(spec);
  const UncertaintySummary u = Analyze(r);
  ASSERT_TRUE(u.noise.robot_modelled) << u.noise.robot_message;
  EXPECT_TRUE(u.noise.robot_estimated);
  EXPECT_LT(1e3 * u.noise.robot_sigma_translation_m, kNoRobotMaxMm);
  EXPECT_LT(u.noise.robot_sigma_rotation_rad * 180 / M_PI, kNoRobotMaxDeg);
  UncertaintyOptions pixel_only;
  pixel_only.robot.model = false;
  const UncertaintySummary c = Analyze(r, pixel_only);
  EXPECT_FALSE(c.noise.robot_modelled);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(u.hand_eye.translation_sigma_m[i] / c.hand_eye.translation_sigma_m[i], 1.0, kClassicTolerance);
    EXPECT_NEAR(u.hand_eye.rotation_sigma_rad[i] / c.hand_eye.rotation_sigma_rad[i], 1.0, kClassicTolerance);
  }
}

TEST(RobotNoise, FindsTheInjectedRobotNoiseAndTheJackknifeAgrees) {
  for (bool eye_to_hand : {false, true}) {
    HandEyeSpec spec;
    spec.eye_to_hand = eye_to_hand;
    spec.views = 40;
    spec.robot_sigma_m = 1e-3;
    spec.robot_sigma_rad = 0.1 * M_PI / 180;
    const Calibrated r = Calibrate(spec);
    const UncertaintySummary u = Analyze(r);
    SCOPED_TRACE(eye_to_hand ? "eye_to_hand" : "eye_in_hand");
    ASSERT_TRUE(u.noise.robot_modelled) << u.noise.robot_message;
    // A planar target seen nearly face on moves alike under a flange
    // rotation omega and a translation omega d (d the camera's distance to
    // it): one draw cannot split the two, so their joint effect at the
    // target is what is checked here; the split is a Monte Carlo figure
    // (activecal_experiment --coverage, docs/results.md).
    const auto at_target = [&](double sigma_m, double sigma_rad) {
      return std::hypot(sigma_m, sigma_rad * spec.distance);
    };
    EXPECT_NEAR(at_target(u.noise.robot_sigma_translation_m, u.noise.robot_sigma_rotation_rad) /
                    at_target(spec.robot_sigma_m, spec.robot_sigma_rad),
                1.0, kRobotNoiseTolerance);
    // The pixel component is the simulated 0.3 px, not the robot's share.
    EXPECT_NEAR(u.noise.sigma_px / spec.noise_px, 1.0, kPixelTolerance);
    const Eigen::Vector3d error =
        r.run.refine.summary.estimate.hand_from_camera.translation - r.scene.truth.hand_from_camera.translation;
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(error[i]), 3.0 * u.hand_eye.translation_sigma_m[i]) << i;
    EXPECT_GT(u.noise.residual_sigma_px, u.noise.sigma_px);
    ASSERT_TRUE(u.has_resampled) << u.resampling_message;
    ASSERT_TRUE(u.hand_eye.has_resampled);
    for (int i = 0; i < 3; ++i) {
      const double ratio = u.hand_eye.resampled_translation_sigma_m[i] / u.hand_eye.translation_sigma_m[i];
      EXPECT_GT(ratio, 0.5) << "axis " << i;
      EXPECT_LT(ratio, 2.0) << "axis " << i;
    }
    for (const std::string& w : u.warnings) EXPECT_EQ(w.find("leaving one view out"), std::string::npos) << w;
  }
}

TEST(RobotNoise, APixelOnlyModelIsCaughtByTheJackknife) {
  HandEyeSpec spec;
  spec.views = 40;
  spec.robot_sigma_m = 2e-3;
  spec.robot_sigma_rad = 0.2 * M_PI / 180;
  const Calibrated r = Calibrate(spec);
  UncertaintyOptions pixel_only;
  pixel_only.robot.model = false;
  const UncertaintySummary u = Analyze(r, pixel_only);
  ASSERT_TRUE(u.hand_eye.has_resampled);
  double worst = 0.0;
  for (int i = 0; i < 3; ++i)
    worst = std::max(worst, u.hand_eye.resampled_translation_sigma_m[i] / u.hand_eye.translation_sigma_m[i]);
  EXPECT_GT(worst, 2.0);
  bool warned = false;
  for (const std::string& w : u.warnings) warned = warned || w.find("leaving one view out") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_FALSE(u.resampling_warnings.empty());
  // The truth is outside the pixel-only sigmas but inside the model's.
  const UncertaintySummary m = Analyze(r);
  const Eigen::Vector3d error =
      r.run.refine.summary.estimate.hand_from_camera.translation - r.scene.truth.hand_from_camera.translation;
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(error[i]), 3.0 * m.hand_eye.translation_sigma_m[i]) << i;
}

// An over-confident model is named from 6 views (the costlier mistake),
// saying that the jackknife has few views; a pessimistic one needs 10.
TEST(RobotNoise, AnOverConfidentSigmaIsNamedFromFewViews) {
  HandEyeSpec spec;
  spec.views = 8;
  spec.robot_sigma_m = 3e-3;
  spec.robot_sigma_rad = 0.3 * M_PI / 180;
  const Calibrated r = Calibrate(spec);
  UncertaintyOptions pixel_only;
  pixel_only.robot.model = false;
  const UncertaintySummary u = Analyze(r, pixel_only);
  ASSERT_TRUE(u.has_resampled) << u.resampling_message;
  ASSERT_FALSE(u.resampling_warnings.empty());
  EXPECT_NE(u.resampling_warnings[0].find("few views"), std::string::npos) << u.resampling_warnings[0];
  EXPECT_NE(u.resampling_warnings[0].find("trust the larger sigma"), std::string::npos) << u.resampling_warnings[0];
}

TEST(RobotNoise, GivenSigmasAreHeld) {
  HandEyeSpec spec;
  spec.views = 12;
  const Calibrated r = Calibrate(spec);
  UncertaintyOptions given;
  given.robot.given_sigma_translation_m = 0.5e-3;
  given.robot.given_sigma_rotation_rad = 0.05 * M_PI / 180;
  const UncertaintySummary u = Analyze(r, given);
  ASSERT_TRUE(u.has_covariance) << u.covariance_message;
  ASSERT_TRUE(u.noise.robot_modelled) << u.noise.robot_message << " " << u.warnings.size();
  EXPECT_FALSE(u.noise.robot_estimated);
  EXPECT_DOUBLE_EQ(u.noise.robot_sigma_translation_m, 0.5e-3);
  EXPECT_DOUBLE_EQ(u.noise.robot_sigma_rotation_rad, 0.05 * M_PI / 180);
  // A given robot noise only adds to the pixel-only sigmas.
  UncertaintyOptions pixel_only;
  pixel_only.robot.model = false;
  const UncertaintySummary c = Analyze(r, pixel_only);
  for (int i = 0; i < 3; ++i) EXPECT_GT(u.hand_eye.translation_sigma_m[i], c.hand_eye.translation_sigma_m[i]);
}

// The robot noise in the weights (RobotNoiseOptions::reweight): with the
// components held at the same values, the weighted answer is the
// generalised least-squares one, so (i) its covariance is at most the
// pixel-weighted answer's sandwich on every axis (Gauss-Markov: GLS is the
// best linear unbiased estimate under that covariance), (ii) a second
// weighted step from it barely moves (one Gauss-Newton step already solved
// the weighted normal equations up to the chain's curvature), and (iii) the
// truth lies within its 3 sigma.
TEST(RobotNoise, WeightedAnswerIsTheGeneralisedLeastSquaresOne) {
  for (bool eye_to_hand : {false, true}) {
    SCOPED_TRACE(eye_to_hand ? "eye_to_hand" : "eye_in_hand");
    HandEyeSpec spec;
    spec.eye_to_hand = eye_to_hand;
    spec.views = 30;
    spec.robot_sigma_m = 2e-3;
    spec.robot_sigma_rad = 0.2 * M_PI / 180;
    const Calibrated r = Calibrate(spec);
    UncertaintyOptions sandwich;
    sandwich.robot.given_sigma_translation_m = spec.robot_sigma_m;
    sandwich.robot.given_sigma_rotation_rad = spec.robot_sigma_rad;
    sandwich.given_sigma_px = spec.noise_px;
    UncertaintyOptions weighted = sandwich;
    weighted.robot.reweight = true;
    const UncertaintySummary s = Analyze(r, sandwich);
    const UncertaintySummary w = Analyze(r, weighted);
    EXPECT_FALSE(s.reweighted_estimate.has_value());
    ASSERT_TRUE(w.reweighted_estimate.has_value());
    ASSERT_TRUE(s.hand_eye.has_sigma && w.hand_eye.has_sigma);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(w.hand_eye.translation_sigma_m[i], s.hand_eye.translation_sigma_m[i] * (1.0 + 1e-9)) << i;
      EXPECT_LE(w.hand_eye.rotation_sigma_rad[i], s.hand_eye.rotation_sigma_rad[i] * (1.0 + 1e-9)) << i;
    }
    const Rigid3d& first = r.run.refine.summary.estimate.hand_from_camera;
    const Rigid3d& moved = w.reweighted_estimate->hand_from_camera;
    const double step = (moved.translation - first.translation).norm();
    EXPECT_GT(step, 0.0);
    RefineResult again = r.run.refine;
    again.summary.estimate = *w.reweighted_estimate;
    auto second = AnalyzeUncertainty(r.scene.dataset, again, r.options.refine, weighted);
    ASSERT_TRUE(second.ok()) << second.message();
    ASSERT_TRUE(second->reweighted_estimate.has_value());
    EXPECT_LT((second->reweighted_estimate->hand_from_camera.translation - moved.translation).norm(),
              kSecondStepFraction * step);
    const Eigen::Vector3d error = moved.translation - r.scene.truth.hand_from_camera.translation;
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(error[i]), 3.0 * w.hand_eye.translation_sigma_m[i]) << i;
    // Pixel weighting stays the default.
    EXPECT_FALSE(Analyze(r).reweighted_estimate.has_value());
  }
}

// REML against MINQUE where the robot noise dominates (2 mm / 0.2 deg
// against 0.3 px on a board 0.55 m away): MINQUE's components alone
// (reml = false) are off by more than 15 % in the pixel noise in 5 of these
// 6 draws, putting the robot's share into it; REML's pixel noise stays at the simulated 0.3 px in every draw and the
// truth within its 3 sigma. The coverage over 500 draws is a Monte Carlo
// figure (docs/uncertainty.md, fixed arm).
TEST(RobotNoise, RemlKeepsThePixelNoiseWhereTheRobotDominates) {
  for (uint32_t seed = 1; seed <= kRemlSeeds; ++seed) {
    HandEyeSpec spec;
    spec.views = 24;
    spec.seed = seed;
    spec.robot_sigma_m = 2e-3;
    spec.robot_sigma_rad = 0.2 * M_PI / 180;
    const Calibrated r = Calibrate(spec);
    SCOPED_TRACE("seed " + std::to_string(seed));
    const UncertaintySummary reml = Analyze(r);
    ASSERT_TRUE(reml.noise.robot_modelled);
    EXPECT_NEAR(reml.noise.sigma_px / spec.noise_px, 1.0, kRemlPixelTolerance);
    const Eigen::Vector3d error =
        r.run.refine.summary.estimate.hand_from_camera.translation - r.scene.truth.hand_from_camera.translation;
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(error[i]), 3.0 * reml.hand_eye.translation_sigma_m[i]) << i;
  }
}

TEST(RobotNoise, RefusesNegativeGivenSigmas) {
  RobotNoiseOptions o;
  o.given_sigma_translation_m = -1.0;
  EXPECT_FALSE(o.Validate().ok());
  o.given_sigma_translation_m = std::nan("");
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace activecal

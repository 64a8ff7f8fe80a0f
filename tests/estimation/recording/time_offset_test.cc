// The time offset from the camera's and the hand's turns
// (estimation/recording/time_offset.h) on exact synthetic turns: a hand
// that stops and turns about changing axes, its camera's stamps 30 ms late;
// exact, then with noise on the camera's angles, then a camera whose angles
// are scaled (nominal intrinsics), then the two cases with no answer: a hand
// that only translates and a camera that does not follow the hand.
#include "estimation/recording/time_offset.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace activecal {
namespace {

constexpr double kTrueOffsetS = -0.030;  // robot time = stamp - 30 ms
constexpr double kExactTolS = 2e-4;      // the parabola on a 1 ms grid, exact data
constexpr double kNoisyTolS = 3e-3;

// Stops of 0.6 s, turns of 0.8 s (smooth start and stop) about an axis
// that changes from move to move.
Eigen::Quaterniond HandRotation(double t) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const double period = 1.4;
  for (int k = 0; k < 12; ++k) {
    const double in = t - k * period - 0.6;
    double w = 0.0;
    if (in >= 0.8) {
      w = 1.0;
    } else if (in > 0.0) {
      const double s = in / 0.8;
      w = s * s * (3.0 - 2.0 * s);
    }
    if (w == 0.0) break;
    const Eigen::Vector3d axis = Eigen::Vector3d(std::sin(k), std::cos(1.7 * k), 0.5).normalized();
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(0.4 * w, axis));
  }
  return q;
}

PoseAt Hand(bool turns = true) {
  return [turns](double t) -> StatusOr<Rigid3d> {
    if (t < 0.0 || t > 17.0) return Status::Error("outside the recording");
    return Rigid3d(turns ? HandRotation(t) : Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1 * t, 0.0, 0.0));
  };
}

// Frames at 10 Hz, stamps `late` after exposure; the camera's turn between
// consecutive exposures, times `scale`, plus noise.
TimeOffsetEstimate EstimateFromTurns(double scale, double noise_rad, uint32_t seed, bool turns = true, bool follows = true) {
  TimeOffsetEstimator estimator(TimeOffsetOptions(), 0.0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 0.1);
  const PoseAt hand = Hand(turns);
  for (int j = 1; j < 150; ++j) {
    const double e0 = 0.5 + 0.1 * (j - 1), e1 = 0.5 + 0.1 * j;  // exposures
    const double s0 = e0 - kTrueOffsetS, s1 = e1 - kTrueOffsetS;  // stamps
    std::vector<double> angles;
    if (!estimator.HandTurns(s0, s1, hand, &angles)) continue;
    double camera = HandRotation(e0).angularDistance(HandRotation(e1)) * scale + noise_rad * gauss(rng);
    if (!follows) camera = u(rng);
    estimator.AddPair(std::abs(camera), angles);
  }
  return estimator.Estimate();
}

TEST(TimeOffset, ExactTurnsGiveTheOffset) {
  const TimeOffsetEstimate e = EstimateFromTurns(1.0, 0.0, 1);
  ASSERT_TRUE(e.observable) << e.reason;
  EXPECT_NEAR(e.offset_s, kTrueOffsetS, kExactTolS);
  EXPECT_NEAR(e.scale, 1.0, 1e-3);
  EXPECT_GT(e.pairs, 40);
}

TEST(TimeOffset, NoisyAndScaledCameraAnglesStillGiveIt) {
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    const TimeOffsetEstimate e = EstimateFromTurns(1.0, 0.05 * M_PI / 180.0, seed);
    ASSERT_TRUE(e.observable) << e.reason;
    EXPECT_NEAR(e.offset_s, kTrueOffsetS, kNoisyTolS) << seed;
    EXPECT_GT(e.sigma_s, 0.0);
    // The standard error is the size of the error: within 4 sigma.
    EXPECT_LT(std::abs(e.offset_s - kTrueOffsetS), 4.0 * e.sigma_s + kExactTolS) << seed;
  }
  const TimeOffsetEstimate scaled = EstimateFromTurns(1.25, 0.05 * M_PI / 180.0, 9);
  ASSERT_TRUE(scaled.observable) << scaled.reason;
  EXPECT_NEAR(scaled.offset_s, kTrueOffsetS, kNoisyTolS);
  EXPECT_NEAR(scaled.scale, 1.25, 0.02);
}

TEST(TimeOffset, AHandThatOnlyTranslatesOrACameraThatDoesNotFollowGivesNoAnswer) {
  const TimeOffsetEstimate still = EstimateFromTurns(1.0, 0.0, 1, /*turns=*/false);
  EXPECT_FALSE(still.observable);
  EXPECT_EQ(still.pairs, 0);
  EXPECT_NE(still.reason.find("frame pairs with the hand turning"), std::string::npos) << still.reason;
  const TimeOffsetEstimate random = EstimateFromTurns(1.0, 0.0, 1, true, /*follows=*/false);
  EXPECT_FALSE(random.observable);
  EXPECT_FALSE(random.reason.empty());
}

TEST(TimeOffset, OptionsAreValidated) {
  TimeOffsetOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.search_s = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o = TimeOffsetOptions();
  o.step_s = 0.1;  // more than a quarter of the search
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace activecal

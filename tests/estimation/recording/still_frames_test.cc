// The still-frame rule (estimation/recording/still_frames.h) on poses given
// as functions of time: a hand at rest, moving above and below the
// thresholds, a pose missing, a still period ended by motion or by drift.
#include "estimation/recording/still_frames.h"

#include <gtest/gtest.h>

namespace activecal {
namespace {

PoseAt Moving(double speed_m_per_s, double turn_rad_per_s = 0.0) {
  return [=](double t) -> StatusOr<Rigid3d> {
    return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(turn_rad_per_s * t, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(0.3 + speed_m_per_s * t, 0.1, 0.5));
  };
}

TEST(StillFrames, AtRestTheFirstFrameOfThePeriodIsKept) {
  StillFrameSelector selector{StillFrameOptions()};
  const StillFrameVerdict a = selector.Decide(10.0, Moving(0.0));
  EXPECT_TRUE(a.still && a.new_period) << a.reason;
  EXPECT_EQ(a.moved_m, 0.0);
  EXPECT_TRUE(a.reason.empty());
  const StillFrameVerdict b = selector.Decide(10.1, Moving(0.0));
  EXPECT_TRUE(b.still);
  EXPECT_FALSE(b.new_period);
  EXPECT_NE(b.reason.find("still period's first frame is kept"), std::string::npos);
}

TEST(StillFrames, MovingAboveTheThresholdIsLeftOutBelowItKept) {
  StillFrameOptions o;  // 0.2 s window, 0.5 mm, 0.05 deg
  // 10 mm/s: 1 mm from the stamp's pose at the window's ends... half: 1 mm over 0.1 s.
  StillFrameSelector fast{o};
  const StillFrameVerdict v = fast.Decide(10.0, Moving(0.01));
  EXPECT_FALSE(v.still);
  EXPECT_NEAR(v.moved_m, 0.001, 1e-12);
  EXPECT_NE(v.reason.find("moving: the hand moved 1 mm"), std::string::npos) << v.reason;
  // 4 mm/s: 0.4 mm at the window's ends.
  StillFrameSelector slow{o};
  EXPECT_TRUE(slow.Decide(10.0, Moving(0.004)).still);
  // Turning 1 deg/s: 0.1 deg at the ends, over 0.05 deg.
  StillFrameSelector turning{o};
  const StillFrameVerdict t = turning.Decide(10.0, Moving(0.0, M_PI / 180.0));
  EXPECT_FALSE(t.still);
  EXPECT_NEAR(t.turned_rad, 0.1 * M_PI / 180.0, 1e-9);
}

TEST(StillFrames, NoPoseOrAWindowNotCoveredIsLeftOutWithTheLookupsReason) {
  StillFrameSelector selector{StillFrameOptions()};
  const PoseAt none = [](double) -> StatusOr<Rigid3d> { return Status::Error("frame tool0 not in /tf"); };
  const StillFrameVerdict v = selector.Decide(10.0, none);
  EXPECT_FALSE(v.still);
  EXPECT_NE(v.reason.find("no pose at its stamp: frame tool0 not in /tf"), std::string::npos);
  const PoseAt until = [](double t) -> StatusOr<Rigid3d> {
    if (t > 10.05) return Status::Error("extrapolation into the future");
    return Rigid3d::Identity();
  };
  const StillFrameVerdict w = selector.Decide(10.0, until);
  EXPECT_FALSE(w.still);
  EXPECT_NE(w.reason.find("not covered"), std::string::npos) << w.reason;
}

TEST(StillFrames, MotionOrDriftStartsANewPeriod) {
  StillFrameSelector selector{StillFrameOptions()};
  EXPECT_TRUE(selector.Decide(10.0, Moving(0.0)).new_period);
  EXPECT_FALSE(selector.Decide(11.0, Moving(0.05)).still);
  // At rest again (at another place): a new period.
  const PoseAt elsewhere = [](double) -> StatusOr<Rigid3d> { return Rigid3d(Eigen::Quaterniond::Identity(), {1, 0, 0}); };
  EXPECT_TRUE(selector.Decide(12.0, elsewhere).new_period);
  // A drift of 2 mm/s, frames 0.1 s apart: still each (0.2 mm over the
  // window), the third 0.4 mm and the fourth 0.6 mm from the kept one.
  StillFrameSelector drift{StillFrameOptions()};
  EXPECT_TRUE(drift.Decide(20.0, Moving(0.002)).new_period);
  EXPECT_FALSE(drift.Decide(20.1, Moving(0.002)).new_period);
  EXPECT_FALSE(drift.Decide(20.2, Moving(0.002)).new_period);
  const StillFrameVerdict fourth = drift.Decide(20.3, Moving(0.002));
  EXPECT_TRUE(fourth.still && fourth.new_period);
}

TEST(StillFrames, OptionsAreValidated) {
  StillFrameOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.window_s = -1.0;
  EXPECT_FALSE(o.Validate().ok());
  o = StillFrameOptions();
  o.max_translation_m = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o = StillFrameOptions();
  o.samples = 2;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace activecal

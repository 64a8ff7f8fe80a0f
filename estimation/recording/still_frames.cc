#include "estimation/recording/still_frames.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace activecal {
namespace {

double RotationBetween(const Rigid3d& a, const Rigid3d& b) { return a.rotation.angularDistance(b.rotation); }

std::string Millimetres(double m) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.3g mm", m * 1e3);
  return text;
}

std::string Degrees(double rad) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.3g deg", rad * 180.0 / 3.14159265358979323846);
  return text;
}

}  // namespace

Status StillFrameOptions::Validate() const {
  if (!(window_s >= 0.0 && window_s <= 60.0)) return Status::Error("still window: expected 0 to 60 s");
  if (!(max_translation_m > 0.0 && max_translation_m < 1.0))
    return Status::Error("still translation threshold: expected more than 0 and under 1 m");
  if (!(max_rotation_rad > 0.0 && max_rotation_rad < 1.0))
    return Status::Error("still rotation threshold: expected more than 0 and under 1 rad");
  if (samples < 3 || samples > 1000) return Status::Error("still window samples: expected 3 to 1000");
  return Status::Ok();
}

StillFrameVerdict StillFrameSelector::Decide(double stamp_s, const PoseAt& pose_at) {
  StillFrameVerdict v;
  const auto at_stamp = pose_at(stamp_s);
  if (!at_stamp.ok()) {
    v.reason = "no pose at its stamp: " + at_stamp.message();
    period_pose_.reset();
    return v;
  }
  for (int i = 0; i < options_.samples; ++i) {
    const double t = stamp_s - 0.5 * options_.window_s + options_.window_s * i / (options_.samples - 1);
    const auto pose = pose_at(t);
    if (!pose.ok()) {
      v.reason = "the window around its stamp is not covered by the robot's poses: " + pose.message();
      period_pose_.reset();
      return v;
    }
    v.moved_m = std::max(v.moved_m, (pose->translation - at_stamp->translation).norm());
    v.turned_rad = std::max(v.turned_rad, RotationBetween(*pose, *at_stamp));
  }
  if (v.moved_m > options_.max_translation_m || v.turned_rad > options_.max_rotation_rad) {
    v.reason = "moving: the hand moved " + Millimetres(v.moved_m) + " and turned " + Degrees(v.turned_rad) +
               " within the window (thresholds " + Millimetres(options_.max_translation_m) + ", " +
               Degrees(options_.max_rotation_rad) + ")";
    period_pose_.reset();
    return v;
  }
  v.still = true;
  v.base_from_hand = *at_stamp;
  // The same still period while the pose stays within the thresholds of the
  // period's kept frame (a slow drift starts a new one).
  if (period_pose_.has_value() &&
      (at_stamp->translation - period_pose_->translation).norm() <= options_.max_translation_m &&
      RotationBetween(*at_stamp, *period_pose_) <= options_.max_rotation_rad) {
    v.reason = "still, but its still period's first frame is kept";
    return v;
  }
  period_pose_ = *at_stamp;
  v.new_period = true;
  return v;
}

}  // namespace activecal

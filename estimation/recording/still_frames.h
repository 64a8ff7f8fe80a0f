// Which images of a recording were taken while the hand stood still.
//
// A hand-eye pair needs the image and the robot's pose at the same instant;
// in a recording the two come from different clocks and rates (camera at
// 10-30 Hz, /tf at 100 Hz or more), so a frame taken while the arm moves
// pairs the image with a pose that is off by speed times the stamps' error.
// A frame is kept only where the hand's pose (base_from_hand, looked up at
// the image's stamp plus the camera-to-robot time offset) stays within
// `max_translation_m` and `max_rotation_rad` of its value at the stamp over
// the whole window [stamp - window/2, stamp + window/2]: then neither a
// stamp error up to half the window nor the exposure time moves the pose
// by more than the thresholds. Of each still period (consecutive still
// frames, no moving frame between them, their poses within the thresholds
// of the period's first) one frame is kept: the first whose whole window is
// still, so that the choice is made as the recording streams by and memory
// does not grow with its length.
#ifndef ACTIVECAL_ESTIMATION_RECORDING_STILL_FRAMES_H_
#define ACTIVECAL_ESTIMATION_RECORDING_STILL_FRAMES_H_

#include <functional>
#include <optional>
#include <string>

#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct StillFrameOptions {
  double window_s = 0.2;                  // the window around each stamp, s
  double max_translation_m = 0.5e-3;      // the hand's largest move over it, m
  double max_rotation_rad = 0.05 * 3.14159265358979323846 / 180.0;  // and turn, rad (0.05 deg)
  int samples = 21;                       // poses looked up across the window (>= 3)
  Status Validate() const;
};

// The verdict on one frame.
struct StillFrameVerdict {
  bool still = false;
  bool new_period = false;   // still, and the first frame of its still period: the one kept
  Rigid3d base_from_hand;    // at the stamp (valid when still)
  double moved_m = 0.0;      // the largest translation over the window from the stamp's pose
  double turned_rad = 0.0;   // the largest rotation
  std::string reason;        // why left out ("" when kept)
};

// Looks up base_from_hand at a time (seconds, robot clock); an error names
// why there is none (the time outside the recorded transforms, a frame
// missing).
using PoseAt = std::function<StatusOr<Rigid3d>(double)>;

// Decides frame after frame, in stamp order; keeps the current period.
class StillFrameSelector {
 public:
  explicit StillFrameSelector(const StillFrameOptions& options) : options_(options) {}
  // `stamp_s` on the robot's clock (the image's stamp plus the offset).
  StillFrameVerdict Decide(double stamp_s, const PoseAt& pose_at);
  // A frame left out for another reason (the robot's poses too sparse
  // around it): the current still period ends, as after motion.
  void EndPeriod() { period_pose_.reset(); }

 private:
  StillFrameOptions options_;
  std::optional<Rigid3d> period_pose_;  // the kept frame's pose of the current period
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_RECORDING_STILL_FRAMES_H_

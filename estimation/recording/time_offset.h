// The time offset between a recording's camera and its robot, from how fast
// each turns.
//
// The camera is rigid on the hand (or the target is, eye-to-hand), so
// between two frames the camera turns by the same angle as the hand: the
// angle of a rotation is unchanged by the fixed hand-eye conjugation
// (angle(X^-1 R X) = angle(R)), so no calibration is needed first. For
// each pair of consecutive frames (stamps s0 < s1) the camera's turn
// theta_cam comes from the target's pose in each image (solvePnP with the
// nominal intrinsics), the hand's turn theta_hand(delta) from /tf between
// s0 + delta and s1 + delta, for every candidate offset delta on a grid
// across +-search_s. The offset is the delta that minimises
//
//   cost(delta) = sum (theta_cam - k(delta) theta_hand(delta))^2,
//
// k(delta) the least-squares scale (it absorbs the nominal intrinsics'
// bias on the camera's angles), refined to below the grid's step by a
// parabola through the three lowest points; its standard error is
// sqrt(2 s^2 / cost''), s^2 = cost_min / (pairs - 2), the Gauss-Newton
// variance of a one-parameter least-squares fit. The sums are accumulated
// pair by pair, so memory does not grow with the recording.
//
// Only pairs in which the hand turns carry information: a recording whose
// hand only translates leaves the offset unobservable, and Estimate says
// so instead of returning a number; so does one in which the camera does
// not turn as the hand does (under 75 % of its turning explained, or at a
// rate off by more than a factor of 2). A camera turn over 90 degrees between
// two frames is a detector's flip of a symmetric board, not motion, and the
// pair is left out.
#ifndef ACTIVECAL_ESTIMATION_RECORDING_TIME_OFFSET_H_
#define ACTIVECAL_ESTIMATION_RECORDING_TIME_OFFSET_H_

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "estimation/recording/still_frames.h"
#include "geometry/status.h"

namespace activecal {

struct TimeOffsetOptions {
  double search_s = 0.2;   // candidates -search_s .. +search_s around the offset given
  double step_s = 0.001;   // the grid's step (the parabola refines below it)
  int min_pairs = 8;       // turning pairs needed for an estimate
  double max_sigma_s = 0.005;  // a larger standard error: not observable
  Status Validate() const;
};

struct TimeOffsetEstimate {
  bool observable = false;
  double offset_s = 0.0;   // added to image stamps (as BagImportOptions::time_offset_s)
  double sigma_s = 0.0;
  int pairs = 0;           // frame pairs used (the hand turning in them)
  double scale = 1.0;      // k at the offset: the camera's angles over the hand's
  std::string reason;      // why not observable
};

class TimeOffsetEstimator {
 public:
  // `centre_s`: the offset the candidates are centred on.
  TimeOffsetEstimator(const TimeOffsetOptions& options, double centre_s);

  // The hand's turn between s0 + delta and s1 + delta for every candidate;
  // false when a lookup fails or the hand does not turn for any candidate
  // (then the pair carries nothing and the images need not be decoded).
  bool HandTurns(double s0, double s1, const PoseAt& pose_at, std::vector<double>* hand_angles) const;
  // One pair: the camera's turn, the hand's from HandTurns.
  void AddPair(double camera_angle_rad, const std::vector<double>& hand_angles);

  TimeOffsetEstimate Estimate() const;
  double candidate(int i) const { return centre_ + (i - half_) * options_.step_s; }
  int candidates() const { return 2 * half_ + 1; }

 private:
  TimeOffsetOptions options_;
  double centre_;
  int half_;
  int pairs_ = 0;
  double sum_cc_ = 0.0;
  std::vector<double> sum_ch_, sum_hh_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_RECORDING_TIME_OFFSET_H_

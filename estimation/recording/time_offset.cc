#include "estimation/recording/time_offset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace activecal {
namespace {

constexpr double kMinTurnRad = 1e-5;  // below: the hand does not turn in the pair

}  // namespace

Status TimeOffsetOptions::Validate() const {
  if (!(search_s > 0.0 && search_s <= 2.0)) return Status::Error("time offset search: expected more than 0 to 2 s");
  if (!(step_s > 0.0 && step_s <= search_s / 4)) return Status::Error("time offset step: expected up to a quarter of the search");
  if (search_s / step_s > 100000) return Status::Error("time offset search: more than 200000 candidates");
  if (min_pairs < 3) return Status::Error("time offset: at least 3 pairs");
  if (!(max_sigma_s > 0.0)) return Status::Error("time offset: the largest standard error must be positive");
  return Status::Ok();
}

TimeOffsetEstimator::TimeOffsetEstimator(const TimeOffsetOptions& options, double centre_s)
    : options_(options), centre_(centre_s), half_(static_cast<int>(std::lround(options.search_s / options.step_s))) {
  sum_ch_.assign(candidates(), 0.0);
  sum_hh_.assign(candidates(), 0.0);
}

bool TimeOffsetEstimator::HandTurns(double s0, double s1, const PoseAt& pose_at,
                                    std::vector<double>* hand_angles) const {
  hand_angles->assign(candidates(), 0.0);
  bool turns = false;
  for (int i = 0; i < candidates(); ++i) {
    const double d = candidate(i);
    const auto a = pose_at(s0 + d);
    const auto b = pose_at(s1 + d);
    if (!a.ok() || !b.ok()) return false;
    (*hand_angles)[i] = a->rotation.angularDistance(b->rotation);
    turns = turns || (*hand_angles)[i] > kMinTurnRad;
  }
  return turns;
}

void TimeOffsetEstimator::AddPair(double camera_angle_rad, const std::vector<double>& hand_angles) {
  if (!(camera_angle_rad < M_PI / 2) || static_cast<int>(hand_angles.size()) != candidates()) return;
  ++pairs_;
  sum_cc_ += camera_angle_rad * camera_angle_rad;
  for (int i = 0; i < candidates(); ++i) {
    sum_ch_[i] += camera_angle_rad * hand_angles[i];
    sum_hh_[i] += hand_angles[i] * hand_angles[i];
  }
}

TimeOffsetEstimate TimeOffsetEstimator::Estimate() const {
  TimeOffsetEstimate e;
  e.pairs = pairs_;
  char text[200];
  if (pairs_ < options_.min_pairs) {
    std::snprintf(text, sizeof(text), "%d frame pairs with the hand turning and the target seen in both (%d needed)",
                  pairs_, options_.min_pairs);
    e.reason = text;
    return e;
  }
  std::vector<double> cost(candidates(), std::numeric_limits<double>::infinity());
  int best = -1;
  for (int i = 0; i < candidates(); ++i) {
    if (sum_hh_[i] <= 0.0) continue;
    cost[i] = sum_cc_ - sum_ch_[i] * sum_ch_[i] / sum_hh_[i];
    if (best < 0 || cost[i] < cost[best]) best = i;
  }
  if (best < 0) {
    e.reason = "the hand does not turn at any candidate offset";
    return e;
  }
  if (best == 0 || best == candidates() - 1) {
    std::snprintf(text, sizeof(text), "the best offset lies at the edge of the search (%+.3f s): widen it or give "
                  "--time_offset_s near the truth", candidate(best));
    e.reason = text;
    e.offset_s = candidate(best);
    return e;
  }
  // The parabola through the lowest point and its neighbours.
  const double c0 = cost[best - 1], c1 = cost[best], c2 = cost[best + 1];
  const double h = options_.step_s;
  const double curvature = (c0 - 2.0 * c1 + c2) / (h * h);
  double shift = 0.0;
  if (curvature > 0.0) shift = std::clamp(0.5 * h * (c0 - c2) / (c0 - 2.0 * c1 + c2), -h, h);
  e.offset_s = candidate(best) + shift;
  e.scale = sum_ch_[best] / sum_hh_[best];
  const double minimum = std::max(0.0, c1 - 0.25 * curvature * shift * shift);
  const double s2 = minimum / std::max(1, pairs_ - 2);
  e.sigma_s = curvature > 0.0 ? std::sqrt(2.0 * s2 / curvature) : std::numeric_limits<double>::infinity();
  // The camera must turn as the hand does: most of its turning explained
  // (a camera that slips on its mount, a target that moves, or images that
  // do not change while the hand turns are not a clock offset), at about
  // the hand's rate (the nominal intrinsics bias the angles, not by half).
  const double explained = sum_cc_ > 0.0 ? 1.0 - minimum / sum_cc_ : 0.0;
  if (explained < 0.75 || e.scale < 0.5 || e.scale > 2.0) {
    std::snprintf(text, sizeof(text), "the camera's turns do not follow the hand's (%.0f %% explained, at %.2f times "
                  "its rate)", 100.0 * explained, e.scale);
    e.reason = text;
    return e;
  }
  if (!(e.sigma_s <= options_.max_sigma_s)) {
    std::snprintf(text, sizeof(text), "its standard error %.3g ms is over %.3g ms (the hand turns too little or "
                  "too evenly)", e.sigma_s * 1e3, options_.max_sigma_s * 1e3);
    e.reason = text;
    return e;
  }
  e.observable = true;
  return e;
}

}  // namespace activecal

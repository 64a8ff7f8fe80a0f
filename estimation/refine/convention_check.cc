#include "estimation/refine/convention_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "estimation/closed_form/point_thinning.h"
#include "estimation/refine/calibration.h"

namespace activecal {
namespace {

constexpr int kMinPoints = 4;        // a view's points for a target pose
constexpr int kMinStationViews = 3;  // views for a robot-world hand-eye solution
// The readings differ by hundreds of pixels: a view's points thinned to this
// many, spread over the image (point_thinning.h), tell them apart as well as
// the 400 corners of a large board do, at a small part of the cost of the
// camera fit, the PnP and the closed forms of each reading. 24 as the closed
// form's searches (a view's pose has 6 degrees of freedom); the check runs
// beside the calibration, which it slowed by a fifth of the 28-view image
// run at 48.
constexpr size_t kCheckPointsPerView = 24;

std::string Px(double v) {
  char buf[32];
  if (!std::isfinite(v)) return "no fit";
  std::snprintf(buf, sizeof(buf), v < 10.0 ? "%.2f px" : "%.0f px", v);
  return buf;
}

std::string M(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f m", v);
  return buf;
}

cv::Mat ToCv(const Eigen::Matrix3d& r) {
  cv::Mat m(3, 3, CV_64F);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m.at<double>(a, b) = r(a, b);
  return m;
}

cv::Mat ToCv(const Eigen::Vector3d& t) { return (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z()); }

Rigid3d FromCv(const cv::Mat& r, const cv::Mat& t) {
  cv::Mat rm;
  if (r.total() == 3) {
    cv::Rodrigues(r, rm);
  } else {
    rm = r;
  }
  Eigen::Matrix3d e;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) e(a, b) = rm.at<double>(a, b);
  return Rigid3d(ProjectToRotation(e), Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
}

// The views' target poses: cv::calibrateCamera on up to `max_views` views
// (evenly picked), then solvePnP with its camera for every view. Views with
// fewer than kMinPoints points have none.
struct ViewPoses {
  Camera camera;
  std::vector<std::optional<Rigid3d>> camera_from_landmark;  // per observation
};

ViewPoses EstimateViewPoses(const Dataset& d, int max_views) {
  ViewPoses out;
  out.camera = d.camera.camera;
  out.camera_from_landmark.assign(d.observations.size(), std::nullopt);
  std::vector<size_t> usable;
  std::vector<std::vector<cv::Point3f>> object(d.observations.size());
  std::vector<std::vector<cv::Point2f>> image(d.observations.size());
  for (size_t i = 0; i < d.observations.size(); ++i) {
    for (const PointObservation& p : d.observations[i].points) {
      if (p.id < 0 || p.id >= static_cast<int>(d.landmark.points.size())) continue;
      const Eigen::Vector3d& x = d.landmark.points[p.id];
      object[i].emplace_back(static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z()));
      image[i].emplace_back(static_cast<float>(p.uv.x()), static_cast<float>(p.uv.y()));
    }
    if (object[i].size() >= static_cast<size_t>(kMinPoints)) usable.push_back(i);
  }
  cv::Mat k = cv::Mat(ToOpenCvCameraMatrix(out.camera)).clone();
  cv::Mat dist = cv::Mat(ToOpenCvDistortion(out.camera), true).reshape(1, 1);
  if (usable.size() >= 3) {
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    const size_t n = std::min(usable.size(), static_cast<size_t>(std::max(3, max_views)));
    for (size_t j = 0; j < n; ++j) {
      const size_t i = usable[j * usable.size() / n];
      obj.push_back(object[i]);
      img.push_back(image[i]);
    }
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat k_fit = k.clone(), dist_fit = dist.clone();
    try {
      // CALIB_USE_LU: each Levenberg-Marquardt step solved by LU, not by an
      // SVD of the 129 x 129 normal equations of 20 views (most of
      // the check's time on the 28-view board, beside the calibration on a
      // 2-core machine); the readings differ by hundreds of pixels, far
      // beyond what the two solvers' rounding changes.
      cv::calibrateCamera(obj, img, cv::Size(std::max(1, d.camera.width), std::max(1, d.camera.height)), k_fit,
                          dist_fit, rvecs, tvecs,
                          cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K3 | cv::CALIB_FIX_TANGENT_DIST |
                              cv::CALIB_USE_LU);
      std::vector<double> dv(dist_fit.begin<double>(), dist_fit.end<double>());
      const auto camera = FromOpenCv(cv::Matx33d(k_fit), dv, out.camera.pixel_pitch_x, out.camera.pixel_pitch_y,
                                     d.camera.width, d.camera.height);
      if (camera && camera->focal_length > 0.0) {
        out.camera = *camera;
        k = k_fit;
        dist = dist_fit;
      }
    } catch (const cv::Exception&) {
      // A non-planar or degenerate target: the nominal camera then.
    }
  }
  for (size_t i : usable) {
    cv::Mat rvec, tvec;
    try {
      if (!cv::solvePnP(object[i], image[i], k, dist, rvec, tvec, false, cv::SOLVEPNP_SQPNP)) continue;
    } catch (const cv::Exception&) {
      continue;
    }
    const Rigid3d pose = FromCv(rvec, tvec);
    if (pose.translation.allFinite()) out.camera_from_landmark[i] = pose;
  }
  return out;
}

// One reading's robot-world hand-eye (Shah) per station, the hand-eye
// averaged over stations as the OpenCV baseline does; false when no station
// has enough views.
bool FitHandEye(const Dataset& d, const ViewPoses& views, Rigid3d* hand_from_camera,
                std::vector<std::optional<Rigid3d>>* world_from_base) {
  std::map<int, std::vector<size_t>> by_station;
  for (size_t i = 0; i < d.observations.size(); ++i) {
    if (views.camera_from_landmark[i] && d.observations[i].base_from_hand) by_station[d.observations[i].station].push_back(i);
  }
  world_from_base->assign(d.stations.size(), std::nullopt);
  std::vector<Rigid3d> hand_eyes;
  for (const auto& [station, list] : by_station) {
    if (list.size() < static_cast<size_t>(kMinStationViews)) continue;
    std::vector<cv::Mat> r_w2c, t_w2c, r_b2g, t_b2g;
    for (size_t i : list) {
      const Rigid3d& c = *views.camera_from_landmark[i];
      r_w2c.push_back(ToCv(c.RotationMatrix()));
      t_w2c.push_back(ToCv(c.translation));
      const Rigid3d hand_from_base = d.observations[i].base_from_hand->Inverse();
      r_b2g.push_back(ToCv(hand_from_base.RotationMatrix()));
      t_b2g.push_back(ToCv(hand_from_base.translation));
    }
    cv::Mat r_b2w, t_b2w, r_g2c, t_g2c;
    try {
      cv::calibrateRobotWorldHandEye(r_w2c, t_w2c, r_b2g, t_b2g, r_b2w, t_b2w, r_g2c, t_g2c,
                                     cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH);
    } catch (const cv::Exception&) {
      continue;
    }
    const Rigid3d camera_from_hand = FromCv(r_g2c, t_g2c);
    const Rigid3d landmark_from_base = FromCv(r_b2w, t_b2w);
    if (!camera_from_hand.translation.allFinite() || !landmark_from_base.translation.allFinite()) continue;
    hand_eyes.push_back(camera_from_hand.Inverse());
    (*world_from_base)[station] = d.landmark.world_from_landmark * landmark_from_base;
  }
  if (hand_eyes.empty()) return false;
  *hand_from_camera = MeanPose(hand_eyes);
  return true;
}

// The closed form's whole-chain RMS for one reading (see the header).
ConventionTrial Try(const Dataset& dataset, const ViewPoses& views, PoseReading reading, bool fit_hand_eye) {
  ConventionTrial trial;
  trial.reading = reading;
  Dataset d = WithPoseReading(dataset, reading);
  d.camera.camera = views.camera;
  if (fit_hand_eye) {
    std::vector<std::optional<Rigid3d>> bases;
    if (!FitHandEye(d, views, &trial.hand_from_camera, &bases)) {
      trial.message = "no robot-world hand-eye solution";
      return trial;
    }
    d.robot.model.hand_from_camera = trial.hand_from_camera;
    for (size_t k = 0; k < d.stations.size(); ++k) {
      if (!bases[k]) continue;
      if (d.robot.model.base == BaseType::kSpatial) {
        d.stations[k].world_from_base = *bases[k];
      } else {
        d.stations[k].odometry = Rigid3ToPlanar(*bases[k]);
      }
    }
    if (!bases.empty() && bases.front()) trial.world_from_base = *bases.front();
  } else {
    trial.hand_from_camera = d.robot.model.hand_from_camera;
  }
  // The check tells readings apart by hundreds of pixels: the closed form
  // without its one-dimensional searches and second pass is enough, and a
  // fraction of the cost on large boards.
  CalibrationOptions quick;
  quick.closed_form.search_focal_length = false;
  quick.closed_form.passes = 1;
  auto closed = BestClosedForm(d, quick);
  if (!closed.ok()) {
    trial.message = closed.message();
    return trial;
  }
  trial.ok = std::isfinite(closed->reprojection_rms_px);
  trial.rms_px = trial.ok ? closed->reprojection_rms_px : std::numeric_limits<double>::infinity();
  if (!closed->estimate.world_from_base.empty() && !fit_hand_eye) trial.world_from_base = closed->estimate.world_from_base.front();
  return trial;
}

bool JointsLookLikeDegrees(const Dataset& d) {
  double largest = 0.0;
  for (const Observation& o : d.observations) {
    if (o.joints) largest = std::max(largest, o.joints->cwiseAbs().maxCoeff());
  }
  return largest > 2.0 * M_PI + 0.01;
}

}  // namespace

const char* PoseReadingName(PoseReading reading) {
  switch (reading) {
    case PoseReading::kAsGiven:
      return "as_given";
    case PoseReading::kInverted:
      return "inverted";
    case PoseReading::kTransposed:
      return "transposed";
    case PoseReading::kTransposedInverse:
      return "transposed_inverse";
    case PoseReading::kMillimetres:
      return "millimetres";
    case PoseReading::kMetres:
      return "metres";
    case PoseReading::kInvertedMillimetres:
      return "inverted_millimetres";
    case PoseReading::kJointsInDegrees:
      return "joints_in_degrees";
    case PoseReading::kReread:
      return "reread";
  }
  return "?";
}

Dataset WithPoseReading(const Dataset& dataset, PoseReading reading) {
  Dataset d = dataset;
  for (Observation& o : d.observations) {
    if (reading == PoseReading::kJointsInDegrees) {
      if (o.joints) *o.joints *= M_PI / 180.0;
      continue;
    }
    if (!o.base_from_hand) continue;
    Rigid3d& b = *o.base_from_hand;
    switch (reading) {
      case PoseReading::kAsGiven:
      case PoseReading::kJointsInDegrees:
      case PoseReading::kReread:
        break;
      case PoseReading::kInverted:
        b = b.Inverse();
        break;
      case PoseReading::kTransposed:
        b = Rigid3d(Eigen::Matrix3d(b.RotationMatrix().transpose()), b.translation);
        break;
      case PoseReading::kTransposedInverse: {
        const Rigid3d inverse = b.Inverse();
        b = Rigid3d(Eigen::Matrix3d(inverse.RotationMatrix().transpose()), inverse.translation).Inverse();
        break;
      }
      case PoseReading::kMillimetres:
        b.translation *= 1e-3;
        break;
      case PoseReading::kMetres:
        b.translation *= 1e3;
        break;
      case PoseReading::kInvertedMillimetres:
        b = b.Inverse();
        b.translation *= 1e-3;
        break;
    }
  }
  return d;
}

Status ConventionCheckOptions::Validate() const {
  if (!(bad_fit_px > 0.0)) return Status::Error("bad_fit_px must be positive");
  if (!(improvement > 1.0)) return Status::Error("improvement must exceed 1");
  if (!(good_fit_px > 0.0)) return Status::Error("good_fit_px must be positive");
  if (max_calibration_views < 3) return Status::Error("max_calibration_views must be at least 3");
  return Status::Ok();
}

StatusOr<ConventionCheckSummary> CheckConventions(const Dataset& given, const ConventionCheckOptions& options,
                                                  const std::vector<PoseReread>& rereads) {
  if (Status s = options.Validate(); !s.ok()) return s;
  const std::optional<Dataset> thinned = ThinnedPoints(given, kCheckPointsPerView);
  const Dataset& dataset = thinned ? *thinned : given;
  ConventionCheckSummary summary;
  std::map<int, int> posed_per_station;
  bool any_joints = false, any_non_identity = false;
  for (const Observation& o : dataset.observations) {
    any_joints = any_joints || o.joints.has_value();
    if (!o.base_from_hand) continue;
    ++posed_per_station[o.station];
    any_non_identity = any_non_identity || !o.base_from_hand->translation.isZero() ||
                       RotationAngleBetween(o.base_from_hand->rotation, Eigen::Quaterniond::Identity()) > 0.0;
  }
  int best_station = 0;
  for (const auto& [station, count] : posed_per_station) best_station = std::max(best_station, count);
  std::vector<PoseReading> readings;
  bool fit_hand_eye = false;
  if (best_station >= kMinStationViews && any_non_identity) {
    readings = {PoseReading::kInverted,    PoseReading::kTransposed, PoseReading::kTransposedInverse,
                PoseReading::kMillimetres, PoseReading::kMetres,     PoseReading::kInvertedMillimetres};
    fit_hand_eye = true;
  } else if (any_joints && JointsLookLikeDegrees(dataset)) {
    readings = {PoseReading::kJointsInDegrees};
  } else {
    summary.not_applicable = any_joints ? "the joint angles are within +-2 pi"
                                        : "no station has 3 or more robot poses (base_from_hand)";
    return summary;
  }
  summary.applicable = true;
  const ViewPoses views = EstimateViewPoses(dataset, options.max_calibration_views);
  summary.trials.push_back(Try(dataset, views, PoseReading::kAsGiven, fit_hand_eye));
  const double as_given = summary.trials.front().rms_px;
  if (!options.always_try && as_given <= options.bad_fit_px) return summary;
  summary.tried = true;
  for (PoseReading r : readings) summary.trials.push_back(Try(dataset, views, r, fit_hand_eye));
  if (fit_hand_eye) {
    for (size_t k = 0; k < rereads.size(); ++k) {
      if (rereads[k].base_from_hand.size() != dataset.observations.size()) continue;
      Dataset d = dataset;
      for (size_t i = 0; i < d.observations.size(); ++i) d.observations[i].base_from_hand = rereads[k].base_from_hand[i];
      ConventionTrial trial = Try(d, views, PoseReading::kAsGiven, fit_hand_eye);
      trial.reading = PoseReading::kReread;
      trial.reread = static_cast<int>(k);
      summary.trials.push_back(std::move(trial));
    }
  }
  const ConventionTrial* best = nullptr;
  for (size_t i = 1; i < summary.trials.size(); ++i) {
    if (summary.trials[i].ok && (!best || summary.trials[i].rms_px < best->rms_px)) best = &summary.trials[i];
  }
  if (!best || !(best->rms_px < options.good_fit_px) || !(best->rms_px * options.improvement < as_given)) {
    if (as_given > options.bad_fit_px) {
      summary.finding = "the poses fit badly as given (closed-form RMS " + Px(as_given) +
                        ") and no usual mistake (inverted, transposed, mm/m" +
                        (rereads.empty() ? "" : ", the numbers read " + std::to_string(rereads.size()) + " other ways") +
                        ") fits better" +
                        (best ? " (best: " + std::string(PoseReadingName(best->reading)) + ", " + Px(best->rms_px) + ")"
                              : std::string());
    }
    return summary;
  }
  summary.reading = best->reading;
  const std::string fits = "(closed-form RMS " + Px(best->rms_px) + ", as given " + Px(as_given) + ")";
  switch (best->reading) {
    case PoseReading::kInverted:
    case PoseReading::kInvertedMillimetres: {
      // Which of the two physical readings: see the header.
      const double camera_to_hand = best->hand_from_camera.translation.norm();
      const double target_to_base = best->world_from_base.translation.norm();
      const bool camera_near_hand = camera_to_hand < target_to_base;
      const bool claimed_in_hand = dataset.robot.setup == HandEyeSetup::kEyeInHand;
      const bool direction = camera_near_hand == claimed_in_hand;
      const bool mm = best->reading == PoseReading::kInvertedMillimetres;
      summary.fix = mm ? ConventionFix::kDirectionAndMillimetres
                       : (direction ? ConventionFix::kPoseDirection : ConventionFix::kSetup);
      summary.finding = std::string("the poses fit when inverted") + (mm ? " and read in millimetres " : " ") + fits +
                        "; the chain then puts the camera " + M(camera_to_hand) + " from the " +
                        (claimed_in_hand ? "hand" : "base") + " and the target " + M(target_to_base) + " from the " +
                        (claimed_in_hand ? "base" : "hand") + ", " +
                        (direction ? std::string("as in the ") + HandEyeSetupName(dataset.robot.setup) +
                                         " setup given: the poses are the other direction"
                                   : std::string("as a ") +
                                         (claimed_in_hand ? "fixed camera looking at a target on the hand"
                                                          : "camera on the hand looking at a fixed target") +
                                         ": the setup is the other one");
      break;
    }
    case PoseReading::kTransposed:
    case PoseReading::kTransposedInverse:
      summary.fix = ConventionFix::kTransposed;
      summary.finding = "the poses fit with their rotations transposed " + fits;
      break;
    case PoseReading::kMillimetres:
      summary.fix = ConventionFix::kMillimetres;
      summary.finding = "the poses fit with their translations read in millimetres " + fits;
      break;
    case PoseReading::kMetres:
      summary.fix = ConventionFix::kMetres;
      summary.finding = "the poses fit with their translations read in metres " + fits;
      break;
    case PoseReading::kJointsInDegrees:
      summary.fix = ConventionFix::kJointsInDegrees;
      summary.finding = "the joint angles fit when read in degrees " + fits;
      break;
    case PoseReading::kReread:
      summary.fix = ConventionFix::kReread;
      summary.reread_flags = rereads[best->reread].flags;
      summary.finding = "the poses fit " + rereads[best->reread].what + " " + fits;
      break;
    case PoseReading::kAsGiven:
      break;
  }
  return summary;
}

}  // namespace activecal

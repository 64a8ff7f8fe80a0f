#include "estimation/dataset/estimate.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace activecal {
namespace {

bool AllFinitePose(const Rigid3d& pose) {
  return pose.rotation.coeffs().allFinite() && pose.translation.allFinite();
}

}  // namespace

std::vector<Pose2d> CalibrationEstimate::PlanarStations() const {
  std::vector<Pose2d> out;
  for (const Rigid3d& p : world_from_base) out.push_back(Rigid3ToPlanar(p));
  return out;
}

Status CheckEstimate(const Dataset& dataset, const CalibrationEstimate& e) {
  if (e.world_from_base.size() != dataset.stations.size()) {
    return Status::Error("seed has " + std::to_string(e.world_from_base.size()) +
                         " station poses for " + std::to_string(dataset.stations.size()) +
                         " stations");
  }
  const Camera& c = e.camera;
  bool finite = std::isfinite(c.focal_length) && std::isfinite(c.scale_x) && std::isfinite(c.cx) &&
                std::isfinite(c.cy);
  for (double d : c.distortion) finite = finite && std::isfinite(d);
  if (!finite) return Status::Error("seed camera is not finite");
  if (!(c.focal_length > 0.0) || !(c.scale_x > 0.0)) {
    return Status::Error("seed camera has a non-positive focal length or scale");
  }
  if (!AllFinitePose(e.hand_from_camera)) return Status::Error("seed hand_from_camera is not finite");
  if (!AllFinitePose(e.world_from_landmark)) return Status::Error("seed landmark pose is not finite");
  for (size_t k = 0; k < e.world_from_base.size(); ++k) {
    if (!AllFinitePose(e.world_from_base[k])) {
      return Status::Error("seed pose of station " + std::to_string(k) + " is not finite");
    }
  }
  if (e.joint_offsets.size() != 0 &&
      (e.joint_offsets.size() != dataset.robot.model.arm.num_joints() ||
       !e.joint_offsets.allFinite())) {
    return Status::Error("seed joint offsets have the wrong size or are not finite");
  }
  return Status::Ok();
}

CalibrationEstimate NominalCalibration(const Dataset& dataset) {
  CalibrationEstimate e;
  e.camera = dataset.camera.camera;
  e.camera.width = dataset.camera.width;
  e.camera.height = dataset.camera.height;
  e.num_distortion = dataset.camera.num_distortion;
  e.hand_from_camera = dataset.robot.model.hand_from_camera;
  e.world_from_landmark = dataset.landmark.world_from_landmark;
  e.joint_offsets = Eigen::VectorXd::Zero(dataset.robot.model.arm.num_joints());
  return e;
}

CalibrationEstimate EstimateFromTruth(const Dataset& dataset, const GroundTruth& truth) {
  CalibrationEstimate e;
  e.camera = truth.camera;
  e.camera.pixel_pitch_x = dataset.camera.camera.pixel_pitch_x;
  e.camera.pixel_pitch_y = dataset.camera.camera.pixel_pitch_y;
  e.camera.width = dataset.camera.width;
  e.camera.height = dataset.camera.height;
  e.num_distortion = dataset.camera.num_distortion;
  e.hand_from_camera = truth.hand_from_camera;
  for (size_t k = 0; k < truth.num_stations(); ++k) e.world_from_base.push_back(truth.WorldFromBase(k));
  e.world_from_landmark = dataset.landmark.world_from_landmark;
  e.joint_offsets = Eigen::VectorXd::Zero(dataset.robot.model.arm.num_joints());
  return e;
}

bool EstimateErrors::AllFinite() const {
  return std::isfinite(position_rms_m) && std::isfinite(heading_rms_rad) && std::isfinite(focal_rel) &&
         std::isfinite(scale_x);
}

EstimateErrors CompareWithTruth(const CalibrationEstimate& e, const GroundTruth& t) {
  EstimateErrors r;
  double sp = 0.0, sh = 0.0;
  const size_t n = std::min(t.num_stations(), e.world_from_base.size());
  for (size_t k = 0; k < n; ++k) {
    double dp = 0.0, dh = 0.0;
    if (t.base == BaseType::kPlanar) {
      const Pose2d a = Rigid3ToPlanar(e.world_from_base[k]);
      const Pose2d& b = t.planar_stations[k];
      dp = std::hypot(a.x - b.x, a.y - b.y);
      dh = std::abs(WrapAngle(a.theta - b.theta));
    } else {
      const Rigid3d& b = t.spatial_stations[k];
      dp = (e.world_from_base[k].translation - b.translation).norm();
      dh = RotationAngleBetween(e.world_from_base[k].rotation, b.rotation);
    }
    r.position_m.push_back(dp);
    r.heading_rad.push_back(dh);
    sp += dp * dp;
    sh += dh * dh;
  }
  r.position_rms_m = std::sqrt(sp / std::max<size_t>(n, 1));
  r.heading_rms_rad = std::sqrt(sh / std::max<size_t>(n, 1));
  r.focal_length = e.camera.focal_length - t.camera.focal_length;
  r.focal_rel = r.focal_length / t.camera.focal_length;
  r.scale_x = e.camera.scale_x - t.camera.scale_x;
  return r;
}

}  // namespace activecal

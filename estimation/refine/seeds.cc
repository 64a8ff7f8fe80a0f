#include "estimation/refine/seeds.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "estimation/refine/opencv_baseline.h"

namespace activecal {

StatusOr<CalibrationEstimate> NominalSeed(const Dataset& dataset) {
  CalibrationEstimate e = NominalCalibration(dataset);
  if (dataset.robot.model.base != BaseType::kPlanar) {
    return Status::Error("no odometry for a spatial base");
  }
  for (size_t k = 0; k < dataset.stations.size(); ++k) {
    if (!dataset.stations[k].odometry) {
      return Status::Error("station " + std::to_string(k) + " has no odometry");
    }
    e.world_from_base.push_back(PlanarToRigid3(*dataset.stations[k].odometry));
  }
  return e;
}

StatusOr<CalibrationEstimate> SeedFromCameraPoses(const Dataset& dataset,
                                                  const CalibrationEstimate& base,
                                                  const std::vector<Rigid3d>& world_from_camera) {
  if (world_from_camera.size() != dataset.observations.size()) {
    return Status::Error("one camera pose per observation is needed");
  }
  CalibrationEstimate e = base;
  e.world_from_base.clear();
  std::vector<std::vector<Rigid3d>> per_station(dataset.stations.size());
  for (size_t i = 0; i < dataset.observations.size(); ++i) {
    const Observation& o = dataset.observations[i];
    const Rigid3d& wc = world_from_camera[i];
    if (!wc.rotation.coeffs().allFinite() || !wc.translation.allFinite()) continue;
    const Rigid3d base_from_hand = ObservationBaseFromHand(
        dataset.robot.model, o, o.joints && base.joint_offsets.size() ? &base.joint_offsets : nullptr);
    per_station[o.station].push_back(WorldFromBase(wc, base_from_hand, base.hand_from_camera));
  }
  for (size_t k = 0; k < per_station.size(); ++k) {
    if (per_station[k].empty()) {
      return Status::Error("station " + std::to_string(k) + " has no view with a camera pose");
    }
    const Rigid3d mean = MeanPose(per_station[k]);
    e.world_from_base.push_back(dataset.robot.model.base == BaseType::kPlanar
                                    ? PlanarToRigid3(Rigid3ToPlanar(mean))
                                    : mean);
  }
  return e;
}

StatusOr<CalibrationEstimate> PnpSeed(const Dataset& dataset, const CalibrationEstimate& base) {
  const cv::Matx33d k = ToOpenCvCameraMatrix(base.camera);
  const std::vector<double> dist = ToOpenCvDistortion(base.camera);
  std::vector<Rigid3d> world_from_camera(dataset.observations.size());
  for (size_t i = 0; i < dataset.observations.size(); ++i) {
    const Observation& o = dataset.observations[i];
    world_from_camera[i].translation.setConstant(std::numeric_limits<double>::quiet_NaN());
    if (o.points.size() < 4) continue;
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    for (const PointObservation& p : o.points) {
      if (p.id < 0 || p.id >= static_cast<int>(dataset.landmark.points.size())) continue;
      const Eigen::Vector3d& x = dataset.landmark.points[p.id];
      object.emplace_back(x.x(), x.y(), x.z());
      image.emplace_back(p.uv.x(), p.uv.y());
    }
    if (object.size() < 4) continue;
    cv::Mat rvec, tvec;
    bool ok = false;
    try {
      ok = cv::solvePnP(object, image, k, dist, rvec, tvec, false, cv::SOLVEPNP_SQPNP);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) continue;
    cv::Mat r;
    cv::Rodrigues(rvec, r);
    Eigen::Matrix3d rot;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) rot(a, b) = r.at<double>(a, b);
    const Rigid3d camera_from_landmark(
        rot, Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
    world_from_camera[i] = dataset.landmark.world_from_landmark * camera_from_landmark.Inverse();
  }
  return SeedFromCameraPoses(dataset, base, world_from_camera);
}

const char* SeedKindName(SeedKind kind) {
  switch (kind) {
    case SeedKind::kNominal:
      return "nominal";
    case SeedKind::kPnp:
      return "pnp";
    case SeedKind::kClosedForm:
      return "closed_form";
    case SeedKind::kOpenCv:
      return "opencv";
  }
  return "?";
}

bool SeedSelection::Any() const {
  for (bool u : use) {
    if (u) return true;
  }
  return false;
}

StatusOr<SeedSelection> SeedSelection::FromNames(const std::vector<std::string>& names) {
  SeedSelection s;
  s.use.fill(false);
  for (const std::string& name : names) {
    bool known = false;
    for (int k = 0; k < kNumSeedKinds; ++k) {
      if (name == SeedKindName(static_cast<SeedKind>(k))) {
        s.use[k] = true;
        known = true;
      }
    }
    if (!known) return Status::Error("unknown seed '" + name + "' (nominal, pnp, closed_form, opencv)");
  }
  return s;
}

Status SeedOptions::Validate() const {
  if (!kinds.Any()) return Status::Error("at least one seed is needed");
  if (opencv_max_observations < 0) return Status::Error("opencv_max_observations must be >= 0");
  return Status::Ok();
}

namespace {

// The OpenCV pipeline's estimate as a seed, when it gives every station.
StatusOr<CalibrationEstimate> OpenCvSeed(const Dataset& dataset) {
  auto opencv = RunOpenCvBaseline(dataset);
  if (!opencv.ok()) return opencv.status();
  for (bool ok : opencv->station_ok) {
    if (!ok) return Status::Error("a station has too few usable views");
  }
  CalibrationEstimate e = NominalCalibration(dataset);
  e.camera = opencv->camera;
  e.hand_from_camera = opencv->hand_from_camera;
  e.world_from_base = opencv->world_from_base;
  return e;
}

}  // namespace

std::vector<NamedSeed> MakeSeeds(const Dataset& dataset, const SeedOptions& options,
                                 const CalibrationEstimate* closed_form, const std::string& closed_form_failure,
                                 std::vector<std::string>* unavailable) {
  std::vector<NamedSeed> seeds;
  const auto offer = [&](SeedKind kind, const std::string& name, StatusOr<CalibrationEstimate> seed) {
    if (!options.kinds.Uses(kind)) return;
    if (seed.ok()) {
      seeds.push_back(NamedSeed{name, std::move(seed).value()});
    } else if (unavailable) {
      unavailable->push_back(name + ": " + seed.message());
    }
  };
  offer(SeedKind::kNominal, "nominal", NominalSeed(dataset));
  if (options.kinds.Uses(SeedKind::kPnp)) offer(SeedKind::kPnp, "pnp", PnpSeed(dataset, NominalCalibration(dataset)));
  if (closed_form != nullptr) {
    offer(SeedKind::kClosedForm, "closed_form", *closed_form);
  } else if (options.kinds.Uses(SeedKind::kClosedForm) && unavailable) {
    unavailable->push_back("closed_form: " + closed_form_failure);
  }
  if (options.kinds.Uses(SeedKind::kOpenCv) &&
      static_cast<int>(dataset.observations.size()) <= options.opencv_max_observations) {
    offer(SeedKind::kOpenCv, "opencv", OpenCvSeed(dataset));
  }
  return seeds;
}

std::vector<NamedSeed> DatasetSeeds(const Dataset& dataset, std::vector<std::string>* unavailable) {
  SeedOptions options;
  options.kinds = SeedSelection();
  options.kinds.Set(SeedKind::kClosedForm, false);
  options.kinds.Set(SeedKind::kOpenCv, false);
  return MakeSeeds(dataset, options, nullptr, "", unavailable);
}

}  // namespace activecal

#include "activecal/calibrate_settings.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "activecal/options_flags.h"
#include "estimation/dataset/dataset.h"
#include "estimation/dataset/pose_formats.h"
#include "estimation/io/strict_number.h"

namespace activecal {

StatusOr<Rigid3d> LinkFromOptical(const std::string& text) {
  if (text == "rep103") return CameraLinkExport::Rep103LinkFromOptical();
  std::vector<double> v;
  std::string token;
  std::istringstream in(text);
  while (in >> token) {
    for (std::string part; !token.empty();) {
      const size_t comma = token.find(',');
      part = token.substr(0, comma);
      token = comma == std::string::npos ? "" : token.substr(comma + 1);
      if (part.empty()) continue;
      double x = 0.0;
      if (ParseDecimalNumber(part, &x) != NumberSyntax::kOk) return Status::Error("'" + part + "' is not a number");
      v.push_back(x);
    }
  }
  PoseConvention c;
  c.format = PoseFormat::kXyzQuatXyzw;
  std::string warning;
  auto pose = PoseFromNumbers(v, c, &warning);
  if (!pose.ok()) return Status::Error("expected rep103 or x y z qx qy qz qw: " + pose.message());
  return *pose;
}

bool NamesDistortion(const std::string& list) {
  std::string padded = "," + list + ",";
  padded.erase(std::remove(padded.begin(), padded.end(), ' '), padded.end());
  for (const char* name : {"distortion", "k1", "k2", "p1", "p2", "k3"}) {
    if (padded.find("," + std::string(name) + ",") != std::string::npos ||
        padded.find(",distortion." + std::string(name) + ",") != std::string::npos)
      return true;
  }
  return false;
}

StatusOr<CalibrateJobOptions> JobOptionsFrom(const api::CalibrateOptions& o, const std::string& prefix) {
  // The refinement's flags name themselves "--free: ..."; the API's fields
  // have no dashes.
  const auto named = [&prefix](const std::string& message) {
    if (prefix.empty() && message.rfind("--", 0) == 0) return message.substr(2);
    return message;
  };
  CalibrateJobOptions job;
  // Distortion k1, k2 free by default (ProgramDefaultOptions); the
  // observability check holds by name the coefficients the data cannot
  // determine, without refusing since the user did not ask for them, unless
  // `free` names distortion.
  job.refine = ProgramDefaultOptions();
  job.refine.observability.fix_undetermined_distortion = !NamesDistortion(o.free);
  if (!(o.sigma_px >= 0.0) || !std::isfinite(o.sigma_px)) return Status::Error("sigma_px must be a positive number");
  if (o.sigma_px > 0.0) job.given_sigma_px = o.sigma_px;
  job.robot.model = o.robot_noise;
  job.robot.jackknife = o.jackknife;
  job.robot.reweight = o.robot_weights;
  // A robot sigma (< 0: estimated), in SI units (scale: per field unit).
  const auto given_sigma = [&prefix](const char* name, double value, double scale,
                                     std::optional<double>* out) -> Status {
    if (value < 0.0) return Status::Ok();
    if (!std::isfinite(value))
      return Status::Error(prefix + name + ": must be a finite number >= 0, got " + std::to_string(value));
    *out = scale * value;
    return Status::Ok();
  };
  if (Status s = given_sigma("robot_sigma_mm", o.robot_sigma_mm, 1e-3, &job.robot.given_sigma_translation_m); !s.ok())
    return s;
  if (Status s = given_sigma("robot_sigma_deg", o.robot_sigma_deg, M_PI / 180.0, &job.robot.given_sigma_rotation_rad);
      !s.ok())
    return s;
  const bool robot_given = job.robot.given_sigma_translation_m || job.robot.given_sigma_rotation_rad;
  if (robot_given && !o.robot_noise)
    return Status::Error(prefix + "robot_sigma_mm / " + prefix + "robot_sigma_deg: given with " + prefix +
                         "robot_noise=false");
  if (o.robot_weights && !o.robot_noise)
    return Status::Error(prefix + "robot_weights: given with " + prefix + "robot_noise=false");
  job.poor_fit.max_rms_px = o.max_rms_px;
  job.poor_fit.max_outlier_fraction = o.max_outlier_fraction;
  if (Status s = job.poor_fit.Validate(); !s.ok()) return Status::Error(named(s.message()));
  // As activecal_experiment's --threads (a count from the user is bounded
  // before any thread is made).
  if (o.threads > 256) return Status::Error(prefix + "threads: at most 256, got " + std::to_string(o.threads));
  app::RefineFlags flags;
  flags.free = o.free;
  flags.fix = o.fix;
  flags.loss = o.loss;
  flags.loss_scale_px = o.loss_scale_px;
  if (job.given_sigma_px) flags.sigma_px = *job.given_sigma_px;
  flags.priors = {o.odometry_sigma_xy_m, o.odometry_sigma_theta_rad, o.floor_sigma_m, o.floor_sigma_rad,
                  o.floor_height_m};
  flags.threads = o.threads;
  flags.max_iterations = o.max_iterations;
  flags.fix_unobservable = o.fix_unobservable;
  if (Status s = app::ApplyRefineFlags(flags, &job.refine); !s.ok()) return Status::Error(named(s.message()));
  job.refine.driver.should_stop = o.should_stop;
  if (!o.camera_link.empty()) {
    if (!ValidFrameName(o.camera_link))
      return Status::Error(prefix + "camera_link: '" + o.camera_link + "' is not a ROS frame name");
    auto link = LinkFromOptical(o.camera_link_from_optical);
    if (!link.ok()) return Status::Error(prefix + "camera_link_from_optical: " + link.message());
    job.camera_link.name = o.camera_link;
    job.camera_link.link_from_optical = *link;
  }
  job.search = o.search;
  // The lens model by the data (calibration.h), unless the user chose it.
  if (o.distortion_trial && !NamesDistortion(o.free) && !NamesDistortion(o.fix))
    job.distortion_trial = {false, false, true, true, true};
  job.check_conventions = o.check_conventions;
  job.detection_threads = app::ThreadsFromFlag(o.threads);
  job.should_stop = o.should_stop;
  job.allow_poor_fit_name = prefix + "allow_poor_fit";
  return job;
}

}  // namespace activecal

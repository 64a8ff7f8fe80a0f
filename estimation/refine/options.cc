#include "estimation/refine/options.h"

#include <cmath>
#include <sstream>

namespace activecal {
namespace {

constexpr const char* kParameterNames[kNumRefineParameters] = {
    "focal_length", "scale_x",  "principal_point", "distortion",
    "hand_from_camera", "joint_offsets", "stations", "landmark"};

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

// Residuals are divided by their sigmas (whitened), so a sigma of 1e-300
// overflows every residual to infinity and the solver fails far from the
// cause; sigmas are held to a range in which whitening is exact. Pixels:
// 1e-6 to 1e6 px; priors (metres, radians): 1e-9 to 1e6, or 0 for off.
constexpr double kMinSigmaPx = 1e-6, kMaxSigmaPx = 1e6;
constexpr double kMinPriorSigma = 1e-9, kMaxPriorSigma = 1e6;
bool SigmaPx(double v) { return std::isfinite(v) && v >= kMinSigmaPx && v <= kMaxSigmaPx; }
bool PriorSigma(double v) { return v == 0.0 || (std::isfinite(v) && v >= kMinPriorSigma && v <= kMaxPriorSigma); }

}  // namespace

const char* RefineParameterName(RefineParameter p) { return kParameterNames[static_cast<int>(p)]; }

const char* DistortionCoefficientName(int k) {
  static const char* kNames[kNumDistortionCoefficients] = {"k1", "k2", "p1", "p2", "k3"};
  return k >= 0 && k < kNumDistortionCoefficients ? kNames[k] : "?";
}

StatusOr<RefineParameter> ParseRefineParameter(const std::string& name) {
  for (int i = 0; i < kNumRefineParameters; ++i) {
    if (name == kParameterNames[i]) return static_cast<RefineParameter>(i);
  }
  std::string known;
  for (int i = 0; i < kNumRefineParameters; ++i) {
    known += (i ? ", " : "") + std::string(kParameterNames[i]);
  }
  return Status::Error("unknown parameter '" + name + "' (known: " + known +
                       ", and the distortion coefficients k1, k2, p1, p2, k3)");
}

Status ParameterSelection::Apply(const std::string& names, bool is_free) {
  std::stringstream stream(names);
  std::string name;
  while (std::getline(stream, name, ',')) {
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (name.empty()) continue;
    int coefficient = -1;
    for (int k = 0; k < kNumDistortionCoefficients; ++k) {
      const std::string n = DistortionCoefficientName(k);
      if (name == n || name == "distortion." + n) coefficient = k;
    }
    if (coefficient >= 0) {
      if (is_free && !IsFree(RefineParameter::kDistortion)) {
        Set(RefineParameter::kDistortion, true);
        distortion_held.fill(true);
      }
      distortion_held[coefficient] = !is_free;
      continue;
    }
    const auto p = ParseRefineParameter(name);
    if (!p.ok()) return p.status();
    Set(*p, is_free);
    if (*p == RefineParameter::kDistortion) distortion_held.fill(false);
  }
  return Status::Ok();
}

const char* LossTypeName(LossType t) {
  switch (t) {
    case LossType::kNone:
      return "none";
    case LossType::kHuber:
      return "huber";
    case LossType::kCauchy:
      return "cauchy";
    case LossType::kTukey:
      return "tukey";
  }
  return "none";
}

StatusOr<LossType> ParseLossType(const std::string& name) {
  for (LossType t : {LossType::kNone, LossType::kHuber, LossType::kCauchy, LossType::kTukey}) {
    if (name == LossTypeName(t)) return t;
  }
  return Status::Error("unknown loss '" + name + "' (known: none, huber, cauchy, tukey)");
}

Status MeasurementModel::Validate() const {
  if (!Positive(sigma_px)) return Status::Error("sigma_px must be a positive number");
  if (!SigmaPx(sigma_px)) return Status::Error("sigma_px must be in [1e-6, 1e6] px");
  if (!NonNegative(conic_sigma_px)) return Status::Error("conic_sigma_px must be >= 0");
  if (conic_sigma_px != 0.0 && !SigmaPx(conic_sigma_px)) {
    return Status::Error("conic_sigma_px must be 0 or in [1e-6, 1e6] px");
  }
  for (const LossSpec* l : {&point_loss, &segment_loss, &conic_loss}) {
    if (l->type != LossType::kNone && !Positive(l->scale_px)) {
      return Status::Error("loss_scale_px must be a positive number");
    }
    if (l->type != LossType::kNone && !SigmaPx(l->scale_px)) {
      return Status::Error("loss_scale_px must be in [1e-6, 1e6] px");
    }
  }
  if (!Positive(outlier_threshold_sigmas)) {
    return Status::Error("outlier_threshold_sigmas must be positive");
  }
  if (!use_points && !use_segments && !use_conics) {
    return Status::Error("no feature type is enabled (points, segments, conics)");
  }
  return Status::Ok();
}

Status PriorOptions::Validate() const {
  if (!NonNegative(odometry_sigma_xy_m) || !NonNegative(odometry_sigma_theta_rad) ||
      ((odometry_sigma_xy_m > 0.0) != (odometry_sigma_theta_rad > 0.0))) {
    return Status::Error("odometry sigmas must both be positive (prior on) or both 0 (off)");
  }
  if (!NonNegative(floor_sigma_m) || !NonNegative(floor_sigma_rad) ||
      ((floor_sigma_m > 0.0) != (floor_sigma_rad > 0.0)) || !std::isfinite(floor_height_m)) {
    return Status::Error("floor prior sigmas must both be positive (prior on) or both 0 (off), and the "
                         "floor height finite");
  }
  if (!NonNegative(joint_sigma_rad)) return Status::Error("joint_sigma_rad must be >= 0");
  if (!NonNegative(joint_offset_sigma_rad)) {
    return Status::Error("joint_offset_sigma_rad must be >= 0");
  }
  for (double v : {odometry_sigma_xy_m, odometry_sigma_theta_rad, floor_sigma_m, floor_sigma_rad, joint_sigma_rad,
                   joint_offset_sigma_rad}) {
    if (!PriorSigma(v)) return Status::Error("prior sigmas must be 0 (off) or in [1e-9, 1e6] (m, rad)");
  }
  return Status::Ok();
}

Status SolverOptions::Validate() const {
  if (threads < 1) return Status::Error("threads must be >= 1");
  if (max_iterations < 0) return Status::Error("max_iterations must be >= 0");
  if (!Positive(function_tolerance) || !Positive(gradient_tolerance) || !Positive(parameter_tolerance)) {
    return Status::Error("solver tolerances must be positive");
  }
  return Status::Ok();
}

Status ObservabilityOptions::Validate() const {
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    return Status::Error("rank_tolerance must be in (0, 1)");
  }
  if (!Positive(max_relative_sigma) || !Positive(max_sigma_px) || !Positive(max_sigma_rad) ||
      !Positive(max_sigma_m) || !Positive(max_sigma_distortion)) {
    return Status::Error("observability sigma bounds must be positive");
  }
  return Status::Ok();
}

Status DriverOptions::Validate() const {
  if (!(abandon_cost_ratio == 0.0 || abandon_cost_ratio >= 1.0) || !std::isfinite(abandon_cost_ratio)) {
    return Status::Error("abandon_cost_ratio must be 0 (never abandon) or >= 1");
  }
  if (abandon_after_iterations < 1 || abandon_window < 1) {
    return Status::Error("abandon_after_iterations and abandon_window must be >= 1");
  }
  return Status::Ok();
}

Status RefineOptions::Validate() const {
  for (const Status& s : {measurement.Validate(), priors.Validate(), solver.Validate(), observability.Validate(),
                          driver.Validate()}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

RefineOptions ProgramDefaultOptions() {
  RefineOptions o;
  o.parameters.Set(RefineParameter::kDistortion, true);
  o.parameters.distortion_held = {false, false, true, true, true};  // k1, k2 free; p1, p2, k3 held
  o.observability.fix_undetermined_distortion = true;
  return o;
}

}  // namespace activecal

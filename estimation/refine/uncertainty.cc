#include "estimation/refine/uncertainty.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include <Eigen/Geometry>
#include <ceres/covariance.h>
#include <ceres/manifold.h>

#include "estimation/io/strict_number.h"
#include "estimation/refine/chi_square.h"
#include "estimation/refine/covariance.h"
#include "estimation/refine/problem.h"
#include "kinematics/urdf_chain.h"

namespace activecal {
namespace {

// The robot noise in the weights (robot_noise.h): at most this many
// relinearised weighted steps; a step under this many sigmas on every
// column ends them (with the components settled).
constexpr int kMaxWeightedSteps = 100;
constexpr int kMinWeightedSteps = 10;
constexpr double kWeightedStepsFlops = 4e9;  // p^3 times the iterations: a few seconds at most
constexpr double kWeightedStepSigmas = 0.01;
// The components' iteration: done when none changes by more than this
// (relative, in variance: half of it in sigma); a robot component the pixel-weighted estimate
// left at 0 starts from this (rad, m): 0.0006 deg, 0.01 mm.
constexpr double kComponentTolerance = 1e-2;
constexpr double kNegligibleComponent = 1e-3;
constexpr std::pair<double, double> kComponentFloor = {1e-5, 1e-5};

// `options` with the components (s0, sigma_rot^2, sigma_trans^2) held.
RobotNoiseOptions HeldAt(const RobotNoiseOptions& options, const Eigen::Vector3d& components) {
  RobotNoiseOptions held = options;
  held.given_pixel_variance_factor = components[0];
  held.given_sigma_rotation_rad = std::sqrt(components[1]);
  held.given_sigma_translation_m = std::sqrt(components[2]);
  return held;
}

// x <- x [+] step on every free block of `bp` (its manifold's Plus),
// `step` in BundleProblem::columns() order.
void ApplyTangentStep(BundleProblem* bp, const Eigen::VectorXd& step) {
  int offset = 0;
  for (double* block : bp->free_blocks()) {
    const int size = bp->problem().ParameterBlockSize(block);
    const int tangent = bp->problem().ParameterBlockTangentSize(block);
    const std::vector<double> x(block, block + size);
    const ceres::Manifold* manifold = bp->problem().GetManifold(block);
    if (manifold) {
      manifold->Plus(x.data(), step.data() + offset, block);
    } else {
      for (int c = 0; c < size; ++c) block[c] = x[c] + step[offset + c];
    }
    offset += tangent;
  }
}

constexpr double kDegPerRad = 180.0 / M_PI;

// The problem the refinement ended on: its options with the parameters
// the observability check held, at the refined estimate.
StatusOr<std::unique_ptr<BundleProblem>> RebuildProblem(const Dataset& dataset, const RefineResult& result,
                                                        const RefineOptions& options) {
  RefineOptions o = options;
  for (RefineParameter p : result.fixed_by_observability) o.parameters.Set(p, false);
  for (const std::string& name : result.fixed_distortion_by_observability) {
    for (int k = 0; k < kNumDistortionCoefficients; ++k) {
      if (name == DistortionCoefficientName(k)) o.parameters.distortion_held[k] = true;
    }
  }
  return BuildProblem(dataset, result.summary.estimate, o);
}

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

// Jackknife against model: a ratio outside [1 / limit, limit] on a hand-eye
// or station axis is named, with its likely cause.
// A station is judged only on at least resampling_min_views views of its
// own: its jackknife spread comes mostly from them, and fewer give too wide
// a spread to judge (six views: a factor 2 either way is common).
// Not on an exact fit (the measured variance factor under
// kMinVarianceFactor): both sigmas are rounding noise there, their ratio
// says nothing.
void AddResamplingWarnings(const UncertaintyOptions& u, const Dataset& dataset, UncertaintySummary* out) {
  const int views = out->resampled_views;
  if (!out->has_resampled || views < std::min(u.resampling_min_views, u.resampling_min_views_optimistic)) return;
  if (out->noise.a_posteriori && out->noise.variance_factor < kMinVarianceFactor) return;
  std::vector<int> station_views(dataset.stations.size(), 0);
  for (const Observation& o : dataset.observations)
    if (o.station >= 0 && o.station < static_cast<int>(station_views.size())) ++station_views[o.station];
  // min_optimistic: the views needed to name a model sigma that is too small
  // (too large always needs resampling_min_views).
  const auto check = [&](const std::string& what, const char* const axes[3], const Eigen::Vector3d& model,
                         const Eigen::Vector3d& resampled, double unit, const char* unit_name, int min_optimistic) {
    double worst = 1.0;
    int axis = -1;
    for (int i = 0; i < 3; ++i) {
      if (!(model[i] > 0.0) || !std::isfinite(resampled[i])) continue;
      const double r = resampled[i] / model[i];
      if (std::abs(std::log(r)) > std::abs(std::log(worst))) {
        worst = r;
        axis = i;
      }
    }
    if (axis < 0 || (worst <= u.resampling_ratio_limit && worst >= 1.0 / u.resampling_ratio_limit)) return;
    if (worst > 1.0 ? views < min_optimistic : views < u.resampling_min_views) return;
    char buf[512];
    std::snprintf(buf, sizeof(buf), "%s %s: the model's sigma is %.3g %s, leaving one view out at a time moves it "
                  "%.3g %s (%.2gx, %d views): ", what.c_str(), axes[axis], model[axis] * unit, unit_name,
                  resampled[axis] * unit, unit_name, worst, out->resampled_views);
    std::string cause = worst > 1.0
        ? "the views disagree more than the noise model allows (robot poses wrong by more than "
          "--robot_sigma_mm / --robot_sigma_deg, poses paired with the wrong images, a moving target or "
          "time offset, or an unmodelled lens): trust the larger sigma"
        : "the noise model is pessimistic here (a --sigma_px or --robot_sigma_* given too large)";
    if (views < u.resampling_min_views) cause += " (few views: the jackknife is itself uncertain)";
    out->resampling_warnings.push_back(buf + cause);
    out->warnings.push_back(out->resampling_warnings.back());
  };
  static const char* const kT[3] = {"translation x", "translation y", "translation z"};
  static const char* const kR[3] = {"rotation about x", "rotation about y", "rotation about z"};
  static const char* const kP[3] = {"x", "y", "heading"};
  const PoseSigma& h = out->hand_eye;
  if (h.has_sigma && h.has_resampled) {
    const int o = u.resampling_min_views_optimistic;
    check(h.name, kT, h.translation_sigma_m, h.resampled_translation_sigma_m, 1e3, "mm", o);
    check(h.name, kR, h.rotation_sigma_rad, h.resampled_rotation_sigma_rad, kDegPerRad, "deg", o);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 0; k < out->stations.size(); ++k) {
    const PoseSigma& s = out->stations[k];
    if (!s.has_sigma || !s.has_resampled) continue;
    if (k >= station_views.size() || station_views[k] < u.resampling_min_views) continue;
    if (s.planar) {
      const Eigen::Vector3d m = s.planar_sigma, r = s.resampled_planar_sigma;
      check(s.name, kP, Eigen::Vector3d(m.x(), m.y(), nan), Eigen::Vector3d(r.x(), r.y(), nan), 1e3, "mm",
            u.resampling_min_views);
      check(s.name, kP, Eigen::Vector3d(nan, nan, m.z()), Eigen::Vector3d(nan, nan, r.z()), kDegPerRad, "deg",
            u.resampling_min_views);
    } else {
      check(s.name, kT, s.translation_sigma_m, s.resampled_translation_sigma_m, 1e3, "mm", u.resampling_min_views);
    }
  }
}

// The motion's strength for the hand-eye translation (motion_strength.h)
// and, when some direction's effective rotation is under the limit, the
// warning naming the component, the direction and the motion that fixes
// it, with the model's sigma along that direction (`ctt`: the translation's
// covariance, m^2; zero when there is none).
void WeakMotion(const Dataset& dataset, const CalibrationEstimate& e, const Eigen::Matrix3d& ctt,
                const UncertaintyOptions& u, UncertaintySummary* out) {
  std::vector<std::vector<Eigen::Matrix3d>> rotations(dataset.stations.size());
  const Eigen::VectorXd* offsets = e.joint_offsets.size() > 0 ? &e.joint_offsets : nullptr;
  for (const Observation& o : dataset.observations) {
    if (o.station < 0 || o.station >= static_cast<int>(rotations.size())) continue;
    rotations[o.station].push_back(ObservationBaseFromHand(dataset.robot.model, o, offsets).RotationMatrix());
  }
  out->motion = AnalyzeMotionStrength(rotations, dataset.robot.model.base == BaseType::kPlanar);
  const MotionStrength& m = out->motion;
  const double limit = u.weak_rotation_deg / kDegPerRad;
  if (!m.computed || !(m.effective_rad[0] < limit)) return;
  const bool eye_to_hand = dataset.robot.setup == HandEyeSetup::kEyeToHand;
  const char* name = eye_to_hand ? "base_from_camera" : "hand_from_camera";
  const char* frame = eye_to_hand ? "base's" : "hand's";
  Eigen::Vector3d axis = m.directions.col(0);
  // The largest component positive, for a stable print.
  int big = 0;
  axis.cwiseAbs().maxCoeff(&big);
  if (axis[big] < 0) axis = -axis;
  char dir[96];
  std::snprintf(dir, sizeof(dir), "(%.2f, %.2f, %.2f)", axis.x(), axis.y(), axis.z());
  char sigma[96] = "";
  const double var = axis.dot(ctt * axis);
  if (var > 0.0) std::snprintf(sigma, sizeof(sigma), " (sigma %.3g mm along it)", 1e3 * std::sqrt(var));
  char buf[1024];
  if (m.effective_rad[1] < limit) {
    std::snprintf(buf, sizeof(buf),
                  "weak motion: the hand's rotations between views are small (largest %.1f deg, median %.1f deg; "
                  "effective %.1f deg, under %.0f deg): the hand-eye translation (%s.translation) is weakly "
                  "determined in every direction, worst along the %s %s%s, and rests on the images' depth and the "
                  "intrinsics alone; rotate the hand between views by 30 deg or more about at least two different "
                  "axes",
                  m.max_relative_rad * kDegPerRad, m.median_relative_rad * kDegPerRad, m.effective_rad[0] * kDegPerRad,
                  u.weak_rotation_deg, name, frame, dir, sigma);
  } else {
    std::snprintf(buf, sizeof(buf),
                  "weak motion: the hand's rotations between views are nearly all about one axis, the %s %s "
                  "(effective rotation %.1f deg for a translation along it, %.1f deg across; largest relative "
                  "rotation %.1f deg): the hand-eye translation (%s.translation) along that axis is weakly "
                  "determined%s; rotate about an axis other than %s",
                  frame, dir, m.effective_rad[0] * kDegPerRad, m.effective_rad[1] * kDegPerRad,
                  m.max_relative_rad * kDegPerRad, name, sigma, dir);
  }
  out->motion_warnings.push_back(buf);
  out->warnings.push_back(buf);
}

// The rotation from a to b as a rotation vector about the parent's axes,
// log(R_b R_a^T): the unit of the rotation columns' sigmas.
Eigen::Vector3d RotationShift(const Rigid3d& a, const Rigid3d& b) {
  const Eigen::AngleAxisd d(Eigen::Matrix3d(b.RotationMatrix() * a.RotationMatrix().transpose()));
  return d.angle() * d.axis();
}

// A pose's shift from a to b in its sigmas' axes: planar (x, y, theta), or
// rotation vector and translation.
struct PoseShift {
  Eigen::Vector3d planar = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};
PoseShift ShiftOf(const Rigid3d& a, const Rigid3d& b, bool planar) {
  PoseShift s;
  if (planar) {
    const Pose2d pa = Rigid3ToPlanar(a), pb = Rigid3ToPlanar(b);
    s.planar = Eigen::Vector3d(pb.x - pa.x, pb.y - pa.y, std::remainder(pb.theta - pa.theta, 2 * M_PI));
  } else {
    s.rotation = RotationShift(a, b);
    s.translation = b.translation - a.translation;
  }
  return s;
}

// The difference between two estimates in a column's physical unit
// (column_sigmas' units), 0 for a column it cannot name.
double ColumnShift(const std::string& name, const CalibrationEstimate& e, const CalibrationEstimate& alt,
                   bool planar) {
  const auto pose_column = [](const PoseShift& s, const std::string& rest) {
    if (rest.rfind(".rotation[", 0) == 0 && rest.size() > 10) return s.rotation[rest[10] - '0'];
    static const char* kAxes[6] = {".translation.x", ".translation.y", ".translation.z", ".x", ".y", ".theta"};
    for (int i = 0; i < 3; ++i) {
      if (rest == kAxes[i]) return s.translation[i];
      if (rest == kAxes[3 + i]) return s.planar[i];
    }
    return 0.0;
  };
  if (name.rfind("hand_from_camera", 0) == 0)
    return pose_column(ShiftOf(e.hand_from_camera, alt.hand_from_camera, false), name.substr(16));
  if (name.rfind("landmark", 0) == 0)
    return pose_column(ShiftOf(e.world_from_landmark, alt.world_from_landmark, false), name.substr(8));
  if (name.rfind("stations[", 0) == 0) {
    const size_t close = name.find(']');
    if (close == std::string::npos) return 0.0;
    const size_t k = std::stoul(name.substr(9, close - 9));
    if (k >= e.world_from_base.size() || k >= alt.world_from_base.size()) return 0.0;
    return pose_column(ShiftOf(e.world_from_base[k], alt.world_from_base[k], planar), name.substr(close + 1));
  }
  if (name == "focal_length") return alt.camera.focal_length - e.camera.focal_length;
  if (name == "scale_x") return alt.camera.scale_x - e.camera.scale_x;
  if (name == "principal_point.cx") return alt.camera.cx - e.camera.cx;
  if (name == "principal_point.cy") return alt.camera.cy - e.camera.cy;
  if (name == "fx") return alt.camera.fx() - e.camera.fx();
  if (name == "fy") return alt.camera.fy() - e.camera.fy();
  for (int k = 0; k < kNumDistortionCoefficients; ++k)
    if (name == std::string("distortion.") + DistortionCoefficientName(k))
      return alt.camera.distortion[k] - e.camera.distortion[k];
  if (name.rfind("joint_offsets[", 0) == 0) {
    const size_t j = std::stoul(name.substr(14));
    const double a = j < static_cast<size_t>(e.joint_offsets.size()) ? e.joint_offsets[j] : 0.0;
    const double b = j < static_cast<size_t>(alt.joint_offsets.size()) ? alt.joint_offsets[j] : 0.0;
    return b - a;
  }
  return 0.0;
}

// Every sigma widened by the difference between the answer and another
// estimate, in quadrature; the hand-eye's shift returned.
PoseShift WidenBy(const Dataset& dataset, const CalibrationEstimate& e, const CalibrationEstimate& alt,
                  UncertaintySummary* out) {
  const bool planar = dataset.robot.model.base == BaseType::kPlanar;
  const auto widen = [](double sigma, double shift) { return std::sqrt(sigma * sigma + shift * shift); };
  for (auto& [name, sigma] : out->column_sigmas) sigma = widen(sigma, ColumnShift(name, e, alt, planar));
  for (ParameterSigma& p : out->intrinsics)
    if (p.free) p.sigma = widen(p.sigma, ColumnShift(p.name, e, alt, planar));
  const auto widen_pose = [&](const PoseShift& d, PoseSigma* p) {
    if (!p->has_sigma) return;
    for (int i = 0; i < 3; ++i) {
      if (p->planar) {
        p->planar_sigma[i] = widen(p->planar_sigma[i], d.planar[i]);
      } else {
        p->translation_sigma_m[i] = widen(p->translation_sigma_m[i], d.translation[i]);
        p->rotation_sigma_rad[i] = widen(p->rotation_sigma_rad[i], d.rotation[i]);
      }
    }
    const Eigen::Vector2d xy = p->planar ? Eigen::Vector2d(d.planar.head<2>()) : Eigen::Vector2d(d.translation.head<2>());
    p->horizontal_covariance += xy * xy.transpose();
  };
  const PoseShift hand_eye = ShiftOf(e.hand_from_camera, alt.hand_from_camera, false);
  widen_pose(hand_eye, &out->hand_eye);
  for (size_t k = 0; k < out->stations.size(); ++k)
    widen_pose(ShiftOf(e.world_from_base[k], alt.world_from_base[k], planar), &out->stations[k]);
  return hand_eye;
}

// UncertaintyOptions::ambiguous_alternatives: the other minima the data
// cannot tell from the answer (global_search.h), each difference taken in.
void IncludeAmbiguities(const Dataset& dataset, const CalibrationEstimate& e, const UncertaintyOptions& u,
                        UncertaintySummary* out) {
  if (!out->has_covariance) return;
  for (const UncertaintyOptions::Alternative& alt : u.ambiguous_alternatives) {
    if (alt.estimate.world_from_base.size() != e.world_from_base.size()) continue;
    WidenBy(dataset, e, alt.estimate, out);
    ++out->ambiguities_included;
    out->ambiguity_warnings.push_back(alt.message);
    out->warnings.push_back(alt.message);
  }
}

// UncertaintyOptions::model_alternative: every sigma widened by the
// difference, in quadrature.
void IncludeModelShift(const Dataset& dataset, const CalibrationEstimate& e, const UncertaintyOptions& u,
                       UncertaintySummary* out) {
  if (!u.model_alternative || !out->has_covariance) return;
  const CalibrationEstimate& alt = *u.model_alternative;
  if (alt.world_from_base.size() != e.world_from_base.size()) return;
  const PoseShift hand_eye = WidenBy(dataset, e, alt, out);
  out->model_shift_included = true;
  out->model_alternative_name = u.model_alternative_name;
  out->hand_eye_shift_translation_m = hand_eye.translation;
  out->hand_eye_shift_rotation_rad = hand_eye.rotation;
  char buf[512];
  const Eigen::Vector3d t = 1e3 * hand_eye.translation;
  std::snprintf(buf, sizeof(buf),
                "lens model: the data call for %s too; with them the %s moves %.3g, %.3g, %.3g mm and %.3g deg, and "
                "every sigma includes the difference (the answer keeps the model asked for)",
                u.model_alternative_name.c_str(), out->hand_eye.name.c_str(), t.x(), t.y(), t.z(),
                hand_eye.rotation.norm() * kDegPerRad);
  out->model_shift_message = buf;
  out->warnings.push_back(buf);
}

}  // namespace

Status UncertaintyOptions::Validate() const {
  if (given_sigma_px && !(*given_sigma_px > 0.0)) return Status::Error("the given sigma_px must be positive");
  if (!(outlier_sigmas > 0.0) || !(flag_image_sigmas > 0.0)) return Status::Error("sigma multiples must be positive");
  if (!(flag_floor_px >= 0.0) || !std::isfinite(flag_floor_px))
    return Status::Error("flag_floor_px must be finite and >= 0");
  if (!(resampling_ratio_limit > 1.0) || resampling_min_views < 2 || resampling_min_views_optimistic < 2)
    return Status::Error("resampling_ratio_limit must exceed 1 and the resampling view counts be at least 2");
  if (!(weak_rotation_deg >= 0.0) || !(weak_rotation_deg < 180.0))
    return Status::Error("weak_rotation_deg must be in [0, 180)");
  return robot.Validate();
}

StatusOr<UncertaintySummary> AnalyzeUncertainty(const Dataset& dataset, const RefineResult& result,
                                                const RefineOptions& options, const UncertaintyOptions& u) {
  if (Status s = u.Validate(); !s.ok()) return s;
  auto built = RebuildProblem(dataset, result, options);
  if (!built.ok()) return built.status();
  BundleProblem& bp = **built;
  UncertaintySummary out;
  const double assumed = options.measurement.sigma_px;

  // Residuals: the variance factor and the per-image table.
  std::set<std::pair<int, std::string>> outlier_set;
  for (const OutlierReport& o : result.summary.outliers) outlier_set.insert({o.observation, o.feature});
  const bool robust = options.measurement.AnyRobustLoss();
  double whitened_ss = 0.0;
  int residuals = 0;
  struct PerImage {
    int features = 0, residuals = 0;
    double ss_px = 0.0, worst = 0.0;
    std::string worst_label;
    std::vector<double> rms;
  };
  std::map<int, PerImage> per_image;
  const std::vector<double> feature_rms = bp.FeatureRmsPx();
  for (size_t k = 0; k < bp.features().size(); ++k) {
    const FeatureBlock& f = bp.features()[k];
    const double rms = feature_rms[k];
    if (!std::isfinite(rms)) continue;
    PerImage& pi = per_image[f.observation];
    ++pi.features;
    pi.residuals += f.num_residuals;
    pi.ss_px += rms * rms * f.num_residuals;
    pi.rms.push_back(rms);
    if (rms > pi.worst) {
      pi.worst = rms;
      pi.worst_label = f.label();
    }
    if (robust && outlier_set.count({f.observation, f.label()})) continue;
    whitened_ss += (rms / f.sigma_px) * (rms / f.sigma_px) * f.num_residuals;
    residuals += f.num_residuals;
  }
  NoiseEstimate& noise = out.noise;
  noise.assumed_sigma_px = assumed;
  noise.residuals = residuals;
  noise.parameters = static_cast<int>(bp.columns().size());
  const int redundancy = residuals - noise.parameters;
  if (u.given_sigma_px) {
    noise.a_posteriori = false;
    noise.sigma_px = *u.given_sigma_px;
    noise.variance_factor = (*u.given_sigma_px / assumed) * (*u.given_sigma_px / assumed);
  } else if (redundancy > 0) {
    noise.a_posteriori = true;
    noise.variance_factor = whitened_ss / redundancy;
    noise.sigma_px = assumed * std::sqrt(noise.variance_factor);
  } else {
    noise.a_posteriori = false;
    noise.sigma_px = assumed;
    noise.variance_factor = 1.0;
    out.warnings.push_back("as many parameters as residuals: the noise cannot be measured, sigmas are at sigma_px " +
                           Format("%.3g", assumed));
  }
  noise.residual_sigma_px = noise.sigma_px;

  for (const auto& [i, pi] : per_image) {
    ImageResidual r;
    r.observation = i;
    r.image = dataset.observations[i].image;
    r.station = dataset.observations[i].station;
    r.features = pi.features;
    r.rms_px = pi.residuals > 0 ? std::sqrt(pi.ss_px / pi.residuals) : 0.0;
    r.worst_px = pi.worst;
    r.worst_feature = pi.worst_label;
    const double feature_limit = std::max(u.outlier_sigmas * noise.sigma_px, u.flag_floor_px);
    const double image_limit = std::max(u.flag_image_sigmas * noise.sigma_px, u.flag_floor_px);
    // "4 times the noise (0.3 px)", or "the 0.25 px floor (noise 0.02 px)"
    // where the floor decides.
    const auto above = [&](double sigmas, double limit) {
      return limit > sigmas * noise.sigma_px
                 ? "the " + Format("%.3g", limit) + " px floor (noise " + Format("%.3g", noise.sigma_px) + " px)"
                 : Format("%.3g", sigmas) + " times the noise (" + Format("%.3g", noise.sigma_px) + " px)";
    };
    for (double rms : pi.rms) r.outliers += rms > feature_limit ? 1 : 0;
    if (r.rms_px > image_limit) {
      r.flagged = true;
      r.why = "RMS " + Format("%.3g", r.rms_px) + " px is above " + above(u.flag_image_sigmas, image_limit);
    } else if (r.outliers > 0) {
      r.flagged = true;
      r.why = std::to_string(r.outliers) + (r.outliers == 1 ? " feature" : " features") + " above " +
              above(u.outlier_sigmas, feature_limit) + ", the worst " + r.worst_feature + " at " +
              Format("%.3g", r.worst_px) + " px";
    }
    out.images.push_back(r);
  }

  // Covariance: every global block with every other, each station with itself.
  const std::vector<double*>& blocks = bp.free_blocks();
  std::vector<int> block_offset(blocks.size(), 0), block_size(blocks.size(), 0);
  for (size_t b = 0, offset = 0; b < blocks.size(); ++b) {
    block_offset[b] = static_cast<int>(offset);
    block_size[b] = bp.problem().ParameterBlockTangentSize(blocks[b]);
    offset += static_cast<size_t>(block_size[b]);
  }
  std::vector<int> globals;
  for (size_t b = 0; b < blocks.size(); ++b)
    if (bp.free_block_station()[b] < 0) globals.push_back(static_cast<int>(b));
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < globals.size(); ++i)
    for (size_t j = i; j < globals.size(); ++j) pairs.emplace_back(blocks[globals[i]], blocks[globals[j]]);
  for (size_t b = 0; b < blocks.size(); ++b)
    if (bp.free_block_station()[b] >= 0) pairs.emplace_back(blocks[b], blocks[b]);
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.num_threads = options.solver.threads;
  ceres::Covariance covariance(co);
  const std::vector<ParameterColumn>& columns = bp.columns();
  // The global columns' covariance (intrinsics, hand-eye, offsets,
  // landmark), at the measured noise.
  std::vector<int> global_columns;
  for (int b : globals)
    for (int c = 0; c < block_size[b]; ++c) global_columns.push_back(block_offset[b] + c);
  Eigen::MatrixXd global_cov = Eigen::MatrixXd::Zero(global_columns.size(), global_columns.size());
  std::map<int, Eigen::MatrixXd> station_cov;
  // The normal equations' where they are as exact (covariance.h), else
  // SPARSE_QR's.
  const std::optional<Eigen::MatrixXd> dense = blocks.empty() ? std::nullopt : NormalEquationsCovariance(&bp);
  const auto block_of = [&](int a, int b, Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>* c) {
    if (dense) {
      *c = dense->block(block_offset[a], block_offset[b], block_size[a], block_size[b]);
    } else {
      covariance.GetCovarianceBlockInTangentSpace(blocks[a], blocks[b], c->data());
    }
  };
  if (blocks.empty()) {
    out.covariance_message = "no free parameters";
  } else if (!dense && !covariance.Compute(pairs, &bp.problem())) {
    out.covariance_message = "covariance not computed: the Jacobian is rank deficient at the solution";
  } else {
    out.has_covariance = true;
    std::map<int, int> global_start;  // block -> first row in global_cov
    for (size_t i = 0, row = 0; i < globals.size(); ++i) {
      global_start[globals[i]] = static_cast<int>(row);
      row += static_cast<size_t>(block_size[globals[i]]);
    }
    for (size_t i = 0; i < globals.size(); ++i) {
      for (size_t j = i; j < globals.size(); ++j) {
        const int a = globals[i], b = globals[j];
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(block_size[a], block_size[b]);
        block_of(a, b, &c);
        global_cov.block(global_start[a], global_start[b], block_size[a], block_size[b]) = c;
        global_cov.block(global_start[b], global_start[a], block_size[b], block_size[a]) = c.transpose();
      }
    }
    global_cov *= noise.variance_factor;
    for (size_t b = 0; b < blocks.size(); ++b) {
      const int k = bp.free_block_station()[b];
      if (k < 0) continue;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(block_size[b], block_size[b]);
      block_of(static_cast<int>(b), static_cast<int>(b), &c);
      station_cov[k] = Eigen::MatrixXd(c) * noise.variance_factor;
    }
  }
  // The robot's pose error and the jackknife (robot_noise.h): the sandwich
  // covariance replaces the pixel-only one where robot noise is modelled.
  std::optional<RobotNoiseAnalysis> robot;
  if (out.has_covariance) {
    RobotNoiseOptions ro = u.robot;
    if (u.given_sigma_px) ro.given_pixel_variance_factor = noise.variance_factor;
    // The MINQUE start without the jackknife when REML or the weights may
    // follow: the jackknife is computed once, at the end.
    const std::set<std::pair<int, std::string>> excluded =
        robust ? outlier_set : std::set<std::pair<int, std::string>>{};
    RobotNoiseOptions start_options = ro;
    if (ro.reml || ro.reweight) start_options.jackknife = false;
    auto analysis =
        AnalyzeRobotNoise(&bp, dataset, start_options, excluded);
    if (!analysis.ok()) {
      out.warnings.push_back("robot noise: " + analysis.message());
    } else {
      robot = std::move(*analysis);
      // The robot noise in the weights: weighted Gauss-Newton steps, each
      // relinearised, and after each the variance components again at the
      // weighted solution (Foerstner's iteration, REML at its fixed point;
      // the pixel-weighted MINQUE components start it, a robot component
      // it left at 0 from kComponentFloor), until a step is under
      // kWeightedStepSigmas of every sigma and the components change by
      // under kComponentTolerance; the last analysis' covariance and
      // jackknife are the weighted answer's.
      const bool estimated = robot->modelled && robot->estimated;
      const std::array<bool, 3> update = {!ro.given_pixel_variance_factor.has_value(),
                                          estimated && !ro.given_sigma_rotation_rad.has_value(),
                                          estimated && !ro.given_sigma_translation_m.has_value()};
      // An exact fit (residuals at rounding, the measured factor under
      // kMinVarianceFactor) has no noise to split between the pixels and the
      // robot: the components stay MINQUE's (all near 0).
      const bool exact_fit = noise.a_posteriori && noise.variance_factor < kMinVarianceFactor;
      const bool iterate = !exact_fit && (ro.reweight || ro.reml) && robot->modelled &&
                           (robot->sigma_rotation_rad > 0.0 || robot->sigma_translation_m > 0.0 || update[1] || update[2]);
      if (!iterate && start_options.jackknife != ro.jackknife) {
        auto full = AnalyzeRobotNoise(&bp, dataset, ro, excluded);
        if (full.ok()) robot = std::move(*full);
      }
      if (iterate) {
        Eigen::Vector3d comp(robot->pixel_variance_factor, std::pow(robot->sigma_rotation_rad, 2),
                             std::pow(robot->sigma_translation_m, 2));
        if (update[1]) comp[1] = std::max(comp[1], std::pow(kComponentFloor.first, 2));
        if (update[2]) comp[2] = std::max(comp[2], std::pow(kComponentFloor.second, 2));
        std::vector<double> start;
        for (double* block : blocks) {
          const int size = bp.problem().ParameterBlockSize(block);
          start.insert(start.end(), block, block + size);
        }
        bool taken = true;
        // Each iteration is one dense analysis (p^3 work): fewer of them
        // on large problems, at least kMinWeightedSteps.
        const double p3 = std::pow(static_cast<double>(std::max<size_t>(1, columns.size())), 3);
        const int max_iterations =
            std::clamp(static_cast<int>(kWeightedStepsFlops / p3), kMinWeightedSteps, kMaxWeightedSteps);
        for (int iteration = 0; iteration < max_iterations; ++iteration) {
          RobotNoiseOptions held = HeldAt(ro, comp);
          held.reweight = true;
          held.jackknife = false;  // once, at the end
          auto next = AnalyzeRobotNoise(&bp, dataset, held, excluded);
          if (!next.ok() || !next->reweighted) {
            taken = false;
            break;
          }
          robot = std::move(*next);
          robot->estimated = estimated;
          double largest = 0.0;  // the step in sigmas
          for (int c = 0; c < static_cast<int>(robot->reweight_step.size()); ++c) {
            const double sd = std::sqrt(std::max(0.0, robot->covariance(c, c)));
            if (sd > 0.0) largest = std::max(largest, std::abs(robot->reweight_step[c]) / sd);
          }
          ApplyTangentStep(&bp, robot->reweight_step);
          if (!bp.AllFeaturesEvaluate()) {
            taken = false;
            break;
          }
          double change = 0.0;
          if (robot->updated_components) {
            for (int k = 0; k < 3; ++k) {
              if (!update[k] || !(comp[k] > 0.0)) continue;
              const double c = (*robot->updated_components)[k];
              // A robot component falling towards 0 (REML on the boundary:
              // each step shrinks it by a constant factor) stops counting
              // once its share of the residuals' variance is under
              // kNegligibleComponent of the pixels'.
              const Eigen::Vector3d& traces = robot->variance_traces;
              const bool negligible = k > 0 && c <= comp[k] &&
                                      c * traces[k] < kNegligibleComponent * comp[0] * traces[0];
              if (!negligible) change = std::max(change, std::abs(c - comp[k]) / comp[k]);
              comp[k] = c;
            }
          }
          // REML alone (the answer stays the pixel-weighted one): the
          // components settled are enough, the weighted answer itself is
          // not kept.
          if (change < kComponentTolerance && (largest < kWeightedStepSigmas || (!ro.reweight && iteration > 0))) {
            break;
          }
        }
        if (taken && ro.reweight && ro.jackknife) {  // the jackknife (and covariance) of the weighted answer
          auto last = AnalyzeRobotNoise(&bp, dataset, HeldAt(ro, comp), excluded);
          if (last.ok() && last->reweighted) {
            robot = std::move(*last);
            robot->estimated = estimated;
          }
        }
        if (taken && ro.reweight) {
          out.reweighted_estimate = bp.Estimate();
        } else {
          // The pixel-weighted answer and its sandwich, at the REML
          // components (or, where the weighted problem failed, MINQUE's).
          for (size_t b = 0, at = 0; b < blocks.size(); ++b) {
            const int size = bp.problem().ParameterBlockSize(blocks[b]);
            std::copy(start.begin() + at, start.begin() + at + size, blocks[b]);
            at += size;
          }
          RobotNoiseOptions plain = taken ? HeldAt(ro, comp) : ro;
          plain.reweight = false;
          auto again = AnalyzeRobotNoise(&bp, dataset, plain, excluded);
          if (again.ok()) {
            const std::string message = robot->message;
            robot = std::move(*again);
            robot->estimated = estimated;
            robot->message = message;
          }
          if (!taken) {
            out.warnings.push_back(std::string("robot noise: the weighted problem does not evaluate (a feature behind "
                                               "the camera) or its normal equations are singular; ") +
                                   (ro.reweight ? "kept the pixel-weighted answer" : "the components are MINQUE's"));
          }
        }
      }
      noise.robot_message = robot->message;
      noise.robot_modelled = robot->modelled;
      noise.robot_estimated = robot->modelled && robot->estimated;
      noise.robot_sigma_rotation_rad = robot->sigma_rotation_rad;
      noise.robot_sigma_translation_m = robot->sigma_translation_m;
      if (robot->modelled && (robot->sigma_rotation_rad > 0.0 || robot->sigma_translation_m > 0.0)) {
        noise.variance_factor = robot->pixel_variance_factor;
        noise.sigma_px = assumed * std::sqrt(robot->pixel_variance_factor);
        for (size_t i = 0; i < global_columns.size(); ++i)
          for (size_t k = 0; k < global_columns.size(); ++k)
            global_cov(i, k) = robot->covariance(global_columns[i], global_columns[k]);
        for (size_t b = 0; b < blocks.size(); ++b) {
          const int k = bp.free_block_station()[b];
          if (k < 0) continue;
          station_cov[k] = robot->covariance.block(block_offset[b], block_offset[b], block_size[b], block_size[b]);
        }
      }
      out.has_resampled = robot->has_jackknife;
      out.resampled_views = robot->jackknife_views;
      out.resampling_message = robot->jackknife_message;
    }
  }
  if (out.has_covariance) {
    const auto physical = [&](int column, double variance) {
      const std::string& name = columns[column].name;
      const double factor = name.find(".rotation[") != std::string::npos ? 2.0 : 1.0;
      out.column_sigmas.emplace_back(name, factor * std::sqrt(std::max(0.0, variance)));
    };
    for (size_t b = 0; b < blocks.size(); ++b) {
      const int k = bp.free_block_station()[b];
      for (int c = 0; c < block_size[b]; ++c) {
        const int column = block_offset[b] + c;
        if (k >= 0) {
          physical(column, station_cov[k](c, c));
        } else {
          const auto g = std::find(global_columns.begin(), global_columns.end(), column) - global_columns.begin();
          physical(column, global_cov(g, g));
        }
      }
    }
  }
  const auto resampled_of = [&](int column) {
    if (!robot || !robot->has_jackknife || column < 0) return std::numeric_limits<double>::quiet_NaN();
    const double v = robot->jackknife_covariance(column, column);
    return std::isfinite(v) ? std::sqrt(std::max(0.0, v)) : std::numeric_limits<double>::quiet_NaN();
  };
  // Position of a named column in global_cov, or -1.
  const auto global_index = [&](const std::string& name) {
    for (size_t g = 0; g < global_columns.size(); ++g) {
      if (columns[global_columns[g]].name == name) return static_cast<int>(g);
    }
    return -1;
  };
  const auto sigma_of = [&](const std::string& name) {
    const int g = global_index(name);
    return (out.has_covariance && g >= 0) ? std::sqrt(std::max(0.0, global_cov(g, g))) : 0.0;
  };

  // Intrinsics.
  const CalibrationEstimate& e = out.reweighted_estimate ? *out.reweighted_estimate : result.summary.estimate;
  const Camera& cam = e.camera;
  const std::string f_unit = dataset.camera.has_pixel_pitch ? "m" : "px";
  const auto add = [&](const std::string& name, const std::string& unit, double value) {
    ParameterSigma p{name, unit, value, sigma_of(name), global_index(name) >= 0};
    const int g = global_index(name);
    p.resampled_sigma = g >= 0 ? resampled_of(global_columns[g]) : std::numeric_limits<double>::quiet_NaN();
    out.intrinsics.push_back(p);
  };
  add("focal_length", f_unit, cam.focal_length);
  add("scale_x", "", cam.scale_x);
  add("principal_point.cx", "px", cam.cx);
  add("principal_point.cy", "px", cam.cy);
  for (int k = 0; k < (e.num_distortion == 5 ? 5 : 2); ++k) {
    add(std::string("distortion.") + DistortionCoefficientName(k), "", cam.distortion[k]);
  }
  {
    // fx = S f / dx, fy = f / dy, from the (f, S) covariance.
    const int gf = global_index("focal_length"), gs = global_index("scale_x");
    const double dx = cam.pixel_pitch_x, dy = cam.pixel_pitch_y;
    double vf = 0, vs = 0, cfs = 0;
    if (out.has_covariance && gf >= 0) vf = global_cov(gf, gf);
    if (out.has_covariance && gs >= 0) vs = global_cov(gs, gs);
    if (out.has_covariance && gf >= 0 && gs >= 0) cfs = global_cov(gf, gs);
    const double a = cam.scale_x / dx, b = cam.focal_length / dx;
    out.intrinsics.push_back(
        ParameterSigma{"fx", "px", cam.fx(), std::sqrt(std::max(0.0, a * a * vf + b * b * vs + 2 * a * b * cfs)),
                       gf >= 0 || gs >= 0});
    out.intrinsics.push_back(ParameterSigma{"fy", "px", cam.fy(), std::sqrt(std::max(0.0, vf)) / dy, gf >= 0});
  }

  // Poses: translations straight from the tangent, rotations twice the
  // quaternion tangent (see the header).
  const auto pose_sigma = [&](const Eigen::MatrixXd& c, PoseSigma* p) {
    for (int i = 0; i < 3; ++i) {
      p->rotation_sigma_rad[i] = 2.0 * std::sqrt(std::max(0.0, c(i, i)));
      p->translation_sigma_m[i] = std::sqrt(std::max(0.0, c(3 + i, 3 + i)));
    }
    p->has_sigma = true;
  };
  // Eye-to-hand: the chain's hand_from_camera slot holds base_from_camera.
  out.hand_eye.name = dataset.robot.setup == HandEyeSetup::kEyeToHand ? "base_from_camera" : "hand_from_camera";
  out.hand_eye.pose = e.hand_from_camera;
  // The jackknife's sigmas of a pose whose tangent starts at column c0.
  const auto resampled_pose = [&](int c0, PoseSigma* p) {
    if (c0 < 0 || !robot || !robot->has_jackknife) return;
    bool all = true;
    for (int i = 0; i < (p->planar ? 3 : 6); ++i) all = all && std::isfinite(resampled_of(c0 + i));
    if (!all) return;
    p->has_resampled = true;
    for (int i = 0; i < 3; ++i) {
      if (p->planar) {
        p->resampled_planar_sigma[i] = resampled_of(c0 + i);
      } else {
        p->resampled_rotation_sigma_rad[i] = 2.0 * resampled_of(c0 + i);
        p->resampled_translation_sigma_m[i] = resampled_of(c0 + 3 + i);
      }
    }
  };
  const int h0 = global_index("hand_from_camera.rotation[0]");
  if (out.has_covariance && h0 >= 0) {
    pose_sigma(global_cov.block(h0, h0, 6, 6), &out.hand_eye);
    resampled_pose(global_columns[h0], &out.hand_eye);
  }
  const int ht = global_index("hand_from_camera.translation.x");
  if (ht >= 0) {
    const Eigen::Matrix3d ctt = out.has_covariance ? Eigen::Matrix3d(global_cov.block(ht, ht, 3, 3))
                                                   : Eigen::Matrix3d::Zero();
    WeakMotion(dataset, e, ctt, u, &out);
  }
  for (size_t k = 0; k < e.world_from_base.size(); ++k) {
    PoseSigma s;
    s.name = "stations[" + std::to_string(k) + "]";
    s.pose = e.world_from_base[k];
    s.planar = dataset.robot.model.base == BaseType::kPlanar;
    const auto it = station_cov.find(static_cast<int>(k));
    if (it != station_cov.end()) {
      if (s.planar) {
        for (int i = 0; i < 3; ++i) s.planar_sigma[i] = std::sqrt(std::max(0.0, it->second(i, i)));
        s.has_sigma = true;
        s.horizontal_covariance = it->second.topLeftCorner(2, 2);
      } else {
        pose_sigma(it->second, &s);
        s.horizontal_covariance = it->second.block(3, 3, 2, 2);
      }
      for (size_t b = 0; b < blocks.size(); ++b) {
        if (bp.free_block_station()[b] == static_cast<int>(k)) resampled_pose(block_offset[b], &s);
      }
    }
    out.stations.push_back(s);
  }

  // Correlations.
  if (out.has_covariance) {
    const int gf = global_index("focal_length");
    const int gt = global_index("hand_from_camera.translation.x");
    if (gf >= 0 && gt >= 0) {
      // The hand-eye translation along the camera's optical axis (its z,
      // expressed in the hand frame) against f: both scale a target seen
      // face on.
      const Eigen::Vector3d d = e.hand_from_camera.RotationMatrix().col(2);
      const Eigen::Matrix3d ctt = global_cov.block(gt, gt, 3, 3);
      const Eigen::Vector3d ctf = global_cov.block(gt, gf, 3, 1);
      const double var_d = d.dot(ctt * d), var_f = global_cov(gf, gf);
      if (var_d > 0.0 && var_f > 0.0) {
        out.correlations.push_back(Correlation{
            "hand_from_camera translation along the optical axis", "focal_length", d.dot(ctf) / std::sqrt(var_d * var_f),
            "a camera moved along its axis and a focal length scaled to match give the same image of a target seen "
            "face on: near +-1, the hand-eye's depth is only as good as f"});
      }
    }
    // The strongest other pairs.
    struct Pair {
      int a, b;
      double rho;
    };
    std::vector<Pair> strongest;
    for (size_t i = 0; i < global_columns.size(); ++i) {
      for (size_t j = i + 1; j < global_columns.size(); ++j) {
        const double v = global_cov(i, i) * global_cov(j, j);
        if (!(v > 0.0)) continue;
        strongest.push_back(Pair{static_cast<int>(i), static_cast<int>(j), global_cov(i, j) / std::sqrt(v)});
      }
    }
    std::sort(strongest.begin(), strongest.end(),
              [](const Pair& x, const Pair& y) { return std::abs(x.rho) > std::abs(y.rho); });
    for (size_t k = 0; k < strongest.size() && k < 3; ++k) {
      out.correlations.push_back(Correlation{columns[global_columns[strongest[k].a]].name,
                                             columns[global_columns[strongest[k].b]].name, strongest[k].rho,
                                             "among the strongest correlations of the calibrated parameters"});
    }
  } else {
    out.warnings.push_back(out.covariance_message);
  }
  AddResamplingWarnings(u, dataset, &out);
  IncludeModelShift(dataset, e, u, &out);
  IncludeAmbiguities(dataset, e, u, &out);
  return out;
}

std::string UncertaintyMarkdown(const UncertaintySummary& s, const Dataset& dataset) {
  std::ostringstream md;
  md.setf(std::ios::fixed);
  const NoiseEstimate& n = s.noise;
  md << "## Uncertainty\n\n";
  md.precision(3);
  md << "Pixel noise " << n.sigma_px << " px, "
     << (n.a_posteriori ? "measured from the residuals (a-posteriori variance factor " : "as given (variance factor ")
     << n.variance_factor << ", " << n.residuals << " residuals, " << n.parameters
     << " free parameters); every sigma below holds at this noise.\n\n";
  if (n.robot_modelled) {
    md << "Robot noise " << 1e3 * n.robot_sigma_translation_m << " mm and " << n.robot_sigma_rotation_rad * kDegPerRad
       << " deg per view and axis of the flange pose, "
       << (n.robot_estimated ? "estimated beside the pixel noise (variance components)" : "as given")
       << "; the sigmas below hold at both.\n\n";
  } else if (!n.robot_message.empty()) {
    md << "Robot noise not modelled: " << MarkdownText(n.robot_message) << ".\n\n";
  }
  if (s.has_resampled) {
    md << "Sigmas checked by leaving one of " << s.resampled_views
       << " views out at a time (jackknife, one Gauss-Newton step from the solution).\n\n";
  }
  if (!s.has_covariance) md << "No covariance: " << MarkdownText(s.covariance_message) << "\n\n";
  md << "| intrinsic | value | sigma | unit |\n| --- | --- | --- | --- |\n";
  md.precision(6);
  for (const ParameterSigma& p : s.intrinsics) {
    md << "| " << p.name << " | " << p.value << " | ";
    if (p.free) {
      md << p.sigma;
    } else {
      md << "held";
    }
    md << " | " << p.unit << " |\n";
  }
  const bool eye_to_hand = dataset.robot.setup == HandEyeSetup::kEyeToHand;
  const auto pose_rows = [&](const PoseSigma& p, const std::string& label) {
    const Eigen::Vector3d t = p.pose.translation * 1e3;
    const Eigen::Vector3d rpy = UrdfRpy(p.pose.RotationMatrix()) * kDegPerRad;
    md.precision(2);
    md << "| " << label << " | " << t.x() << ", " << t.y() << ", " << t.z() << " | ";
    if (p.has_sigma && !p.planar) {
      md << p.translation_sigma_m.x() * 1e3 << ", " << p.translation_sigma_m.y() * 1e3 << ", "
         << p.translation_sigma_m.z() * 1e3;
    } else if (p.has_sigma) {
      md << p.planar_sigma.x() * 1e3 << ", " << p.planar_sigma.y() * 1e3 << ", -";
    } else {
      md << "-";
    }
    md.precision(3);
    md << " | " << rpy.x() << ", " << rpy.y() << ", " << rpy.z() << " | ";
    if (p.has_sigma && !p.planar) {
      md << p.rotation_sigma_rad.x() * kDegPerRad << ", " << p.rotation_sigma_rad.y() * kDegPerRad << ", "
         << p.rotation_sigma_rad.z() * kDegPerRad;
    } else if (p.has_sigma) {
      md << "yaw " << p.planar_sigma.z() * kDegPerRad;
    } else {
      md << "-";
    }
    md << " |\n";
  };
  md << "\n| pose | translation (mm) | sigma (mm) | roll, pitch, yaw (deg; R = Rz Ry Rx) | sigma about x, y, z (deg) "
        "|\n| --- | --- | --- | --- | --- |\n";
  pose_rows(s.hand_eye, eye_to_hand ? "base_from_camera (our hand_from_camera, eye-to-hand)" : "hand_from_camera");
  for (const PoseSigma& p : s.stations) pose_rows(p, p.name + " world_from_base");
  if (!s.correlations.empty()) {
    md << "\n| correlation | rho | why it matters |\n| --- | --- | --- |\n";
    md.precision(3);
    for (const Correlation& c : s.correlations) md << "| " << c.a << " / " << c.b << " | " << c.rho << " | " << c.meaning << " |\n";
  }
  md << "\n| observation | image | features | RMS (px) | worst (px) | worst feature | outliers | flagged |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  md.precision(3);
  for (const ImageResidual& r : s.images) {
    md << "| " << r.observation << " | " << (r.image.empty() ? "-" : MarkdownText(r.image)) << " | " << r.features << " | "
       << r.rms_px << " | " << r.worst_px << " | " << r.worst_feature << " | " << r.outliers << " | "
       << (r.flagged ? MarkdownText(r.why) : "") << " |\n";
  }
  return md.str();
}

}  // namespace activecal

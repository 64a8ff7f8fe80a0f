#include "estimation/report/report_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>
#include <tuple>
#include <sstream>

#include <glog/logging.h>

#include "estimation/refine/result.h"
#include "geometry/conic.h"

namespace activecal::report {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;
// Samples of a projected outline; conic edge points drawn per conic.
constexpr int kOutlineSamples = 256;
constexpr int kLineSamples = 64;
constexpr size_t kConicVectorsDrawn = 16;
// Flagged images named in the verdict's headline; the rest are counted.
constexpr size_t kImagesNamed = 8;

std::string Num(double v, int digits) { return FormatFixed(v, digits); }

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// Planar: horizontal distance and heading difference; spatial: distance and
// the rotation angle (as CompareWithTruth in estimation/dataset/estimate.h).
std::pair<double, double> PoseDifference(const Rigid3d& a, const Rigid3d& b, bool planar) {
  if (planar) {
    const Pose2d pa = Rigid3ToPlanar(a), pb = Rigid3ToPlanar(b);
    return {std::hypot(pa.x - pb.x, pa.y - pb.y), std::abs(WrapAngle(pa.theta - pb.theta)) * kDeg};
  }
  return {(a.translation - b.translation).norm(), RotationAngleBetween(a.rotation, b.rotation) * kDeg};
}

StationReadout ReadStation(const ReportInput& in, size_t k) {
  const RefineSummary& s = in.refined->summary;
  StationReadout st;
  st.index = static_cast<int>(k);
  st.free = Estimated(in, RefineParameter::kStations);
  st.planar = in.dataset->robot.model.base == BaseType::kPlanar;
  st.refined = s.estimate.world_from_base[k];
  st.closed = k < in.closed->world_from_base.size() ? in.closed->world_from_base[k] : st.refined;
  if (in.truth && k < in.truth->num_stations()) st.truth = in.truth->WorldFromBase(k);
  for (const Observation& o : in.dataset->observations) st.observations += o.station == static_cast<int>(k);
  const auto describe = [&](const Rigid3d& p, Eigen::Vector3d* position, Eigen::Vector3d* angles) {
    if (st.planar) {
      const Pose2d q = Rigid3ToPlanar(p);
      *position = Eigen::Vector3d(q.x, q.y, kNaN);
      *angles = Eigen::Vector3d(kNaN, kNaN, q.theta * kDeg);
    } else {
      *position = p.translation;
      *angles = RollPitchYawDeg(p.RotationMatrix());
    }
  };
  describe(st.refined, &st.position_m, &st.angles_deg);
  describe(st.closed, &st.closed_position_m, &st.closed_angles_deg);
  if (s.has_covariance && k < s.station_covariance.size()) {
    const Eigen::MatrixXd& c = s.station_covariance[k];
    if (st.planar && c.rows() == 3 && c.cols() == 3) {
      st.sigma_position_mm = Eigen::Vector3d(1e3 * std::sqrt(c(0, 0)), 1e3 * std::sqrt(c(1, 1)), kNaN);
      st.sigma_rotation_deg = Eigen::Vector3d(kNaN, kNaN, std::sqrt(c(2, 2)) * kDeg);
      st.horizontal_covariance = c.topLeftCorner<2, 2>();
      st.position_sigma_m = std::sqrt(c(0, 0) + c(1, 1));
      st.has_covariance = st.horizontal_covariance.allFinite();
    } else if (!st.planar && c.rows() == 6 && c.cols() == 6) {
      // The pose manifold's tangent: rotation first, then translation.
      for (int i = 0; i < 3; ++i) {
        st.sigma_rotation_deg[i] = std::sqrt(c(i, i)) * kDeg;
        st.sigma_position_mm[i] = 1e3 * std::sqrt(c(3 + i, 3 + i));
      }
      st.horizontal_covariance = c.block<2, 2>(3, 3);
      st.position_sigma_m = std::sqrt(c(3, 3) + c(4, 4) + c(5, 5));
      st.has_covariance = st.horizontal_covariance.allFinite();
    }
  }
  std::tie(st.closed_to_refined_m, st.closed_to_refined_deg) = PoseDifference(st.closed, st.refined, st.planar);
  if (st.truth) {
    std::tie(st.refined_error_m, st.refined_error_deg) = PoseDifference(st.refined, *st.truth, st.planar);
    std::tie(st.closed_error_m, st.closed_error_deg) = PoseDifference(st.closed, *st.truth, st.planar);
  }
  return st;
}

// The sigma of a free column by name: the result's uncertainty block when
// the report has it (every sigma the file's), else the refinement's
// covariance.
double SigmaOfColumn(const ReportInput& in, const std::string& name) {
  if (in.uncertainty == nullptr) return ColumnSigma(in.refined->summary, name);
  for (const auto& [column, sigma] : in.uncertainty->column_sigmas)
    if (column == name) return sigma;
  return kNaN;
}

std::vector<Quantity> ReadIntrinsics(const ReportInput& in, double pitch) {
  const RefineSummary& s = in.refined->summary;
  const auto sigma = [&in](const std::string& name) { return SigmaOfColumn(in, name); };
  const Camera &c = in.closed->camera, &r = s.estimate.camera;
  const Camera t = in.truth ? in.truth->camera : Camera();
  const bool truth = in.truth != nullptr;
  const auto tv = [&](double v) { return truth ? v : kNaN; };
  std::vector<Quantity> q;
  const auto add = [&](const std::string& name, const std::string& unit, double closed, double refined, double truth_v,
                       double sigma, int digits, const std::string& note, RefineParameter p) {
    Quantity x{name, unit, closed, refined, tv(truth_v), sigma, digits, note};
    x.free = Estimated(in, p);
    q.push_back(x);
  };
  add("f / dy", "px", c.focal_length / pitch, r.focal_length / pitch, t.focal_length / pitch,
      sigma("focal_length") / pitch, 2, "the focal length in pixels (eq. 5's f / dy)",
      RefineParameter::kFocalLength);
  add("S", "", c.scale_x, r.scale_x, t.scale_x, sigma("scale_x"), 6, "horizontal scale factor (eqs. 1-5)",
      RefineParameter::kScaleX);
  const double dx = in.dataset->camera.camera.pixel_pitch_x;
  add("fx = S f / dx", "px", c.scale_x * c.focal_length / dx, r.scale_x * r.focal_length / dx,
      t.scale_x * t.focal_length / dx, kNaN, 2, "derived from f and S (no sigma of its own)",
      RefineParameter::kFocalLength);
  add("cx", "px", c.cx, r.cx, t.cx, sigma("principal_point.cx"), 2, "principal point",
      RefineParameter::kPrincipalPoint);
  add("cy", "px", c.cy, r.cy, t.cy, sigma("principal_point.cy"), 2, "principal point",
      RefineParameter::kPrincipalPoint);
  const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
  const int n = std::max(in.refined->summary.estimate.num_distortion, 2) == 5 ? 5 : 2;
  for (int k = 0; k < n; ++k) {
    add(names[k], "", c.distortion[k], r.distortion[k], t.distortion[k],
        sigma(std::string("distortion.") + names[k]), 5, "distortion (OpenCV's model)",
        RefineParameter::kDistortion);
  }
  return q;
}

// Every residual component of the refined problem in pixels (the whitened
// residual times its sigma), per feature, without loss.
Status EvaluateResiduals(const ReportInput& in, ReportModel* m) {
  const Dataset& d = *in.dataset;
  const CalibrationEstimate& e = in.refined->summary.estimate;
  RefineOptions plain = *in.options;
  plain.measurement.SetAllLosses(LossType::kNone, 1.0);
  auto problem = BuildProblem(d, e, plain);
  if (!problem.ok()) return problem.status();
  std::set<std::pair<int, std::string>> outliers;
  for (const OutlierReport& o : in.refined->summary.outliers) outliers.insert({o.observation, o.feature});
  std::vector<std::unique_ptr<ModelProjector>> projectors(d.observations.size());
  std::vector<double> square_sums(d.observations.size(), 0.0);
  // Each view's residual block holds several features: evaluated once,
  // split per feature (pixels, no loss).
  std::vector<std::vector<double>> per_feature;
  (*problem)->FeatureResiduals(&per_feature);
  for (size_t fi = 0; fi < (*problem)->features().size(); ++fi) {
    const FeatureBlock& f = (*problem)->features()[fi];
    if (fi >= per_feature.size() || per_feature[fi].empty()) continue;  // did not evaluate
    std::vector<double> r = per_feature[fi];
    for (double& x : r) x /= f.sigma_px;  // whitened, as below
    FeatureResidual fr;
    fr.observation = f.observation;
    fr.kind = f.kind;
    fr.label = f.label();
    fr.outlier = outliers.count({f.observation, fr.label}) > 0;
    double sum = 0.0;
    ImageResidual& image = m->images[f.observation];
    for (double x : r) {
      const double px = x * f.sigma_px;
      m->residuals_by_kind[f.kind].push_back(px);
      sum += px * px;
      square_sums[f.observation] += px * px;
      image.max_px = std::max(image.max_px, std::abs(px));
    }
    fr.rms_px = std::sqrt(sum / std::max<size_t>(1, r.size()));
    image.components += static_cast<int>(r.size());
    image.features += 1;
    image.outliers += fr.outlier;
    // The vectors, from the refined model's own projection.
    const Observation& o = d.observations[f.observation];
    auto& projector = projectors[f.observation];
    if (!projector) projector = std::make_unique<ModelProjector>(d, e, o);
    const auto add = [&](const Eigen::Vector2d& at, const std::vector<Eigen::Vector2d>& poly, bool closed) {
      if (poly.size() < 2) return;
      fr.vectors.push_back({at, NearestOnPolyline(poly, at, closed) - at});
    };
    if (f.kind == "point" && f.index < static_cast<int>(o.points.size())) {
      Eigen::Vector2d uv;
      const PointObservation& p = o.points[f.index];
      if (projector->Point(p.id, &uv)) fr.vectors.push_back({p.uv, uv - p.uv});
    } else if (f.kind == "segment" && f.index < static_cast<int>(o.segments.size())) {
      const SegmentObservation& sg = o.segments[f.index];
      const auto line = projector->SegmentLine(sg.id, 1.0);
      add(sg.uv1, line, false);
      add(sg.uv2, line, false);
    } else if (f.kind == "conic" && f.index < static_cast<int>(o.conics.size())) {
      const ConicObservation& c = o.conics[f.index];
      const auto outline = c.kind == ConicObservation::Kind::kCircle ? projector->CircleOutline(c.id)
                                                                     : projector->SphereOutline(c.id);
      const size_t step = std::max<size_t>(1, c.edge.size() / kConicVectorsDrawn);
      for (size_t k = 0; k < c.edge.size(); k += step) add(c.edge[k], outline, true);
    }
    m->features.push_back(std::move(fr));
    const int index = static_cast<int>(m->features.size()) - 1;
    if (image.worst_feature < 0 || m->features[index].rms_px > m->features[image.worst_feature].rms_px)
      image.worst_feature = index;
    m->num_features += 1;
    m->num_outliers += m->features[index].outlier;
  }
  for (size_t i = 0; i < m->images.size(); ++i) {
    ImageResidual& image = m->images[i];
    if (image.components > 0) image.rms_px = std::sqrt(square_sums[i] / image.components);
  }
  return Status::Ok();
}

std::string ImageName(const ImageResidual& image) {
  std::string s = "#" + std::to_string(image.observation);
  if (!image.image.empty()) {
    const size_t slash = image.image.find_last_of('/');
    s += " (" + image.image.substr(slash == std::string::npos ? 0 : slash + 1) + ")";
  }
  return s;
}

void FlagImages(const ReportInput& in, ReportModel* m) {
  std::vector<double> rms;
  for (const ImageResidual& i : m->images)
    if (std::isfinite(i.rms_px)) rms.push_back(i.rms_px);
  m->image_rms_median_px = Median(rms);
  m->image_flag_threshold_px = std::max(in.report.image_rms_over_median * m->image_rms_median_px,
                                        in.report.image_rms_over_sigma * m->sigma_px);
  for (ImageResidual& i : m->images) {
    std::vector<std::string> why, short_why;
    if (std::isfinite(i.rms_px) && i.rms_px > m->image_flag_threshold_px) {
      why.push_back("RMS " + Num(i.rms_px, 3) + " px, above " + Num(m->image_flag_threshold_px, 3) + " px (" +
                    Num(i.rms_px / m->image_rms_median_px, 1) + " times the median image)");
      short_why.push_back("RMS above " + Num(m->image_flag_threshold_px, 3) + " px");
    }
    if (i.outliers > 0) {
      std::string w = std::to_string(i.outliers) + (i.outliers == 1 ? " outlier feature" : " outlier features");
      if (i.worst_feature >= 0) {
        const FeatureResidual& f = m->features[i.worst_feature];
        w += " (worst " + f.label + ", " + Num(f.rms_px, 2) + " px)";
      }
      why.push_back(w);
      short_why.push_back(std::to_string(i.outliers) + (i.outliers == 1 ? " outlier" : " outliers"));
    }
    if (why.empty()) continue;
    i.flagged = true;
    for (size_t k = 0; k < why.size(); ++k) i.why += (k ? "; " : "") + why[k];
    for (size_t k = 0; k < short_why.size(); ++k) i.why_short += (k ? ", " : "") + short_why[k];
    m->verdict.flagged_images.push_back(i.observation);
  }
}

void JudgeRun(const ReportInput& in, ReportModel* m) {
  const RefineResult& r = *in.refined;
  const RefineSummary& s = r.summary;
  const ReportOptions& o = in.report;
  std::vector<std::string> unusable, check;
  const double ratio = s.reprojection_rms_px / m->sigma_px;
  if (s.interrupted) unusable.push_back("the refinement was interrupted");
  if (!s.converged && !s.interrupted)
    unusable.push_back("the refinement did not converge (" + s.termination +
                       "): the estimate is not a minimum and its sigmas mean nothing");
  if (!std::isfinite(s.reprojection_rms_px) || ratio > o.unusable_rms_over_sigma) {
    unusable.push_back("reprojection RMS " + Num(s.reprojection_rms_px, 3) + " px is " + Num(ratio, 1) +
                       " times sigma_px " + Num(m->sigma_px, 3) + " px: the model does not describe the data");
  }
  if (m->num_features > 0 && m->num_outliers > o.unusable_outlier_fraction * m->num_features) {
    unusable.push_back(std::to_string(m->num_outliers) + " of " + std::to_string(m->num_features) +
                       " features are outliers");
  }
  if (!s.has_covariance) {
    unusable.push_back("no covariance, so no sigma: " +
                       (s.covariance_message.empty() ? std::string("not computed") : s.covariance_message));
  }
  const auto finite_or_fixed = [](const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i)
      if (std::isinf(v[i])) return false;
    return true;
  };
  if (s.has_covariance && (!finite_or_fixed(m->hand_eye.sigma_rotation_deg) ||
                           !finite_or_fixed(m->hand_eye.sigma_translation_mm)))
    unusable.push_back("the hand-eye transform's sigma is infinite: the data do not determine it");
  // A degenerate solution is never "Good": sigmas of the scene's own size
  // (eye-in-hand: the station is the base in the landmark's world; an
  // eye-to-hand station is the hand a few cm from the target it carries).
  if (in.dataset->robot.setup == HandEyeSetup::kEyeInHand) {
    const Eigen::Vector3d landmark = s.estimate.world_from_landmark.translation;
    for (const StationReadout& st : m->stations) {
      if (!(st.position_sigma_m > 0.0)) continue;
      const double distance = (st.refined.translation - landmark).norm();
      if (distance > 1e-6 && st.position_sigma_m > o.unusable_station_sigma_fraction * distance)
        unusable.push_back("station " + std::to_string(st.index) + "'s position sigma " + Num(st.position_sigma_m, 3) +
                           " m is " + Num(100.0 * st.position_sigma_m / distance, 3) + " % of its distance " +
                           Num(distance, 3) + " m to the landmark: the data do not locate it");
    }
  }
  if (r.observability.information.num_columns > 0 && !std::isfinite(r.observability.information.condition))
    unusable.push_back("the Jacobian is rank deficient (condition number infinite)");

  if (ratio > 3.0 && ratio <= o.unusable_rms_over_sigma) {
    check.push_back("reprojection RMS " + Num(s.reprojection_rms_px, 3) + " px is " + Num(ratio, 1) +
                    " times sigma_px " + Num(m->sigma_px, 3) +
                    " px: outliers, robot poses that disagree with the images, or a sigma_px set too low");
  }
  if (!r.fixed_by_observability.empty()) {
    std::string names;
    for (RefineParameter p : r.fixed_by_observability) names += (names.empty() ? "" : ", ") + std::string(RefineParameterName(p));
    check.push_back("the data cannot determine " + names + ": held at the seed's values");
  }
  if (const UncertaintySummary* u = in.uncertainty) {
    // The jackknife disagreeing with the model's sigmas (uncertainty.h).
    for (const std::string& w : u->resampling_warnings) check.push_back("sigmas: " + w);
    // Motion too weak for the hand-eye translation (motion_strength.h).
    for (const std::string& w : u->motion_warnings) check.push_back(w);
    // Other minima as low as the answer's (estimation/refine/global_search.h).
    for (const std::string& w : u->ambiguity_warnings) check.push_back(w);
    // The answer depends on the lens model by more than chance (calibration.h).
    if (u->model_shift_included) check.push_back(u->model_shift_message);
  }
  if (in.images_left_out > 0)
    check.push_back(std::to_string(in.images_left_out) + " of " + std::to_string(in.images_total) +
                    " images left out (the Images section lists each with why)");
  for (const StationReadout& st : m->stations) {
    if (!std::isfinite(st.refined_error_m) || !(st.position_sigma_m > 0.0)) continue;
    const double n = st.refined_error_m / st.position_sigma_m;
    if (n > o.truth_error_over_sigma)
      check.push_back("station " + std::to_string(st.index) + " is " + Num(st.refined_error_m, 4) +
                      " m from the ground truth, " + Num(n, 1) + " times its sigma");
  }
  const auto& flagged = m->verdict.flagged_images;
  std::string images;
  for (size_t k = 0; k < flagged.size() && k < kImagesNamed; ++k)
    images += (k ? ", " : "") + ImageName(m->images[flagged[k]]);
  if (flagged.size() > kImagesNamed) images += " and " + std::to_string(flagged.size() - kImagesNamed) + " more";
  if (!flagged.empty()) {
    bool any_image = false;
    for (const ImageResidual& i : m->images) any_image |= !i.image.empty();
    const std::string what = any_image ? "images" : "observations";
    const bool one = flagged.size() == 1;
    std::string line = std::to_string(flagged.size()) + " of the " + std::to_string(m->images.size()) + " " + what +
                       (one ? " stands out" : " stand out");
    // A few are named with their reasons; many are a sign of a wider
    // problem, listed under Images.
    if (flagged.size() <= kImagesNamed) {
      check.push_back(line + ":");
      for (int k : flagged) check.push_back(ImageName(m->images[k]) + ": " + m->images[k].why);
    } else {
      check.push_back(line + " (the Images section lists them): " + images);
    }
  }
  Verdict& v = m->verdict;
  if (!unusable.empty()) {
    v.level = VerdictLevel::kUnusable;
    v.headline = "Unusable: " + unusable.front();
    v.reasons = unusable;
    v.reasons.insert(v.reasons.end(), check.begin(), check.end());
  } else if (!check.empty()) {
    v.level = VerdictLevel::kCheck;
    // A few images that stand out are the answer; most of them point at the
    // whole set (a misfit, poses that disagree), named first.
    const bool few = !flagged.empty() && flagged.size() <= std::max<size_t>(1, m->images.size() / 4);
    v.headline = few ? "Check these images: " + images : "Check: " + check.front();
    v.reasons = check;
  } else {
    v.level = VerdictLevel::kGood;
    v.headline = "Good: reprojection RMS " + Num(s.reprojection_rms_px, 3) + " px (" + Num(ratio, 2) +
                 " times sigma_px), no image stands out, every estimate has its sigma";
  }
}

}  // namespace

Eigen::Vector3d RollPitchYawDeg(const Eigen::Matrix3d& r) {
  const double sp = std::clamp(-r(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  double roll, yaw;
  if (std::abs(sp) > 1.0 - 1e-12) {
    roll = 0.0;
    yaw = std::atan2(-r(0, 1), r(1, 1));
  } else {
    roll = std::atan2(r(2, 1), r(2, 2));
    yaw = std::atan2(r(1, 0), r(0, 0));
  }
  return Eigen::Vector3d(roll, pitch, yaw) * kDeg;
}

PoseReadout ReadPose(const Rigid3d& a_from_b, const RefineSummary* summary, const std::string& prefix) {
  PoseReadout p;
  p.matrix = a_from_b.Matrix();
  Eigen::Quaterniond q = a_from_b.rotation.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  p.wxyz = QuaternionToWxyz(q);
  p.rpy_deg = RollPitchYawDeg(a_from_b.RotationMatrix());
  p.translation_mm = 1e3 * a_from_b.translation;
  if (summary) {
    static const char* kXyz[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      p.sigma_rotation_deg[i] = ColumnSigma(*summary, prefix + ".rotation[" + std::to_string(i) + "]") * kDeg;
      p.sigma_translation_mm[i] = 1e3 * ColumnSigma(*summary, prefix + ".translation." + kXyz[i]);
    }
  }
  return p;
}

bool Estimated(const ReportInput& in, RefineParameter p) {
  const auto& fixed = in.refined->fixed_by_observability;
  return in.options->parameters.IsFree(p) && std::find(fixed.begin(), fixed.end(), p) == fixed.end();
}

double ColumnSigma(const RefineSummary& s, const std::string& name) {
  if (!s.has_covariance) return kNaN;
  for (size_t i = 0; i < s.column_names.size() && i < static_cast<size_t>(s.column_sigmas.size()); ++i)
    if (s.column_names[i] == name) return s.column_sigmas[static_cast<int>(i)];
  return kNaN;
}

DisplaySigma ToDisplayUnits(const std::string& column, double sigma, double pixel_pitch_y) {
  const auto ends = [&](const std::string& suffix) {
    return column.size() >= suffix.size() && column.compare(column.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (column.find(".rotation[") != std::string::npos || ends(".theta") ||
      column.rfind("joint_offsets", 0) == 0 || column.rfind("joints", 0) == 0)
    return {sigma * kDeg, "deg"};
  if (column.find(".translation.") != std::string::npos || ends(".x") || ends(".y")) {
    if (column.rfind("principal_point", 0) == 0) return {sigma, "px"};
    return {1e3 * sigma, "mm"};
  }
  if (column == "focal_length") return {sigma / pixel_pitch_y, "px"};
  if (column.rfind("principal_point", 0) == 0) return {sigma, "px"};
  return {sigma, ""};
}

const char* VerdictName(VerdictLevel level) {
  switch (level) {
    case VerdictLevel::kGood:
      return "good";
    case VerdictLevel::kCheck:
      return "check";
    case VerdictLevel::kUnusable:
      return "unusable";
  }
  return "unusable";
}

std::string FormatFixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", std::clamp(digits, 0, 17), v);
  if (buf[0] == '-' && std::strspn(buf + 1, "0.") == std::strlen(buf + 1)) return buf + 1;
  return buf;
}

double RoundDown125(double v) {
  if (!(v > 0.0) || !std::isfinite(v)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= v * (1.0 + 1e-12)) return m * p;
  return p;
}

Rigid3d WorldFromCamera(const Dataset& d, const CalibrationEstimate& e, const Observation& o) {
  const Eigen::VectorXd* offsets = e.joint_offsets.size() > 0 ? &e.joint_offsets : nullptr;
  return e.world_from_base[o.station] * ObservationBaseFromHand(d.robot.model, o, offsets) * e.hand_from_camera;
}

ModelProjector::ModelProjector(const Dataset& dataset, const CalibrationEstimate& e, const Observation& o)
    : dataset_(dataset), camera_(e.camera) {
  camera_.width = dataset.camera.width;
  camera_.height = dataset.camera.height;
  camera_from_landmark_ = WorldFromCamera(dataset, e, o).Inverse() * e.world_from_landmark;
}

bool ModelProjector::ProjectCamera(const Eigen::Vector3d& p, Eigen::Vector2d* uv) const {
  return camera_.Project(p, uv) && uv->allFinite();
}

bool ModelProjector::Project(const Eigen::Vector3d& p, Eigen::Vector2d* uv) const {
  return ProjectCamera(camera_from_landmark_ * p, uv);
}

bool ModelProjector::Point(int id, Eigen::Vector2d* uv) const {
  if (id < 0 || id >= static_cast<int>(dataset_.landmark.points.size())) return false;
  return Project(dataset_.landmark.points[id], uv);
}

std::vector<Eigen::Vector2d> ModelProjector::SegmentLine(int id, double extend) const {
  std::vector<Eigen::Vector2d> out;
  if (id < 0 || id >= static_cast<int>(dataset_.landmark.segments.size())) return out;
  const auto& [ia, ib] = dataset_.landmark.segments[id];
  const Eigen::Vector3d a = dataset_.landmark.points[ia], b = dataset_.landmark.points[ib];
  for (int k = 0; k <= kLineSamples; ++k) {
    const double t = -extend + (1.0 + 2.0 * extend) * k / kLineSamples;
    Eigen::Vector2d uv;
    if (Project(a + t * (b - a), &uv)) out.push_back(uv);
  }
  return out;
}

std::vector<Eigen::Vector2d> ModelProjector::CircleOutline(int id) const {
  std::vector<Eigen::Vector2d> out;
  if (id < 0 || id >= static_cast<int>(dataset_.landmark.circles.size())) return out;
  const Circle3d& c = dataset_.landmark.circles[id];
  for (int k = 0; k < kOutlineSamples; ++k) {
    Eigen::Vector2d uv;
    if (Project(PointOnCircle3d(c.center, c.normal.normalized(), c.radius, 2 * kPi * k / kOutlineSamples), &uv))
      out.push_back(uv);
  }
  return out;
}

std::vector<Eigen::Vector2d> ModelProjector::SphereOutline(int id) const {
  std::vector<Eigen::Vector2d> out;
  if (id < 0 || id >= static_cast<int>(dataset_.landmark.spheres.size())) return out;
  const Sphere3d& s = dataset_.landmark.spheres[id];
  const auto contour = SphereOccludingContour(camera_from_landmark_ * s.center, s.radius);
  if (!contour) return out;
  for (int k = 0; k < kOutlineSamples; ++k) {
    Eigen::Vector2d uv;
    if (ProjectCamera(PointOnCircle3d(contour->center, contour->axis, contour->radius, 2 * kPi * k / kOutlineSamples),
                      &uv))
      out.push_back(uv);
  }
  return out;
}

Eigen::Vector2d NearestOnPolyline(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p, bool closed) {
  CHECK(!poly.empty());
  Eigen::Vector2d best = poly.front();
  double best_d2 = (best - p).squaredNorm();
  const size_t n = poly.size(), edges = closed ? n : n - 1;
  for (size_t i = 0; i < edges; ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % n];
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + t * ab;
    const double d2 = (q - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

// Every sigma from the result's uncertainty block (one source of truth:
// the page and the file print the same numbers).
static void ApplyUncertainty(const UncertaintySummary& u, ReportModel* m) {
  m->has_noise = true;
  m->noise_sigma_px = u.noise.sigma_px;
  m->noise_measured = u.noise.a_posteriori;
  m->robot_modelled = u.noise.robot_modelled;
  m->robot_estimated = u.noise.robot_estimated;
  m->robot_sigma_mm = 1e3 * u.noise.robot_sigma_translation_m;
  m->robot_sigma_deg = u.noise.robot_sigma_rotation_rad * kDeg;
  m->robot_message = u.noise.robot_message;
  m->jackknife_views = u.has_resampled ? u.resampled_views : 0;
  const auto pose = [](const PoseSigma& p, PoseReadout* r) {
    r->sigma_rotation_deg = Eigen::Vector3d::Constant(kNaN);
    r->sigma_translation_mm = Eigen::Vector3d::Constant(kNaN);
    if (p.has_sigma && !p.planar) {
      r->sigma_rotation_deg = p.rotation_sigma_rad * kDeg;
      r->sigma_translation_mm = 1e3 * p.translation_sigma_m;
    }
    if (p.has_resampled && !p.planar) {
      r->jackknife_rotation_deg = p.resampled_rotation_sigma_rad * kDeg;
      r->jackknife_translation_mm = 1e3 * p.resampled_translation_sigma_m;
    }
  };
  pose(u.hand_eye, &m->hand_eye);
  for (size_t k = 0; k < m->stations.size() && k < u.stations.size(); ++k) {
    StationReadout& st = m->stations[k];
    const PoseSigma& p = u.stations[k];
    st.sigma_position_mm = Eigen::Vector3d::Constant(kNaN);
    st.sigma_rotation_deg = Eigen::Vector3d::Constant(kNaN);
    st.has_covariance = false;
    st.position_sigma_m = kNaN;
    if (!p.has_sigma) continue;
    if (p.planar) {
      st.sigma_position_mm = Eigen::Vector3d(1e3 * p.planar_sigma.x(), 1e3 * p.planar_sigma.y(), kNaN);
      st.sigma_rotation_deg = Eigen::Vector3d(kNaN, kNaN, p.planar_sigma.z() * kDeg);
      st.position_sigma_m = std::hypot(p.planar_sigma.x(), p.planar_sigma.y());
      if (p.has_resampled)
        st.jackknife_position_mm =
            Eigen::Vector3d(1e3 * p.resampled_planar_sigma.x(), 1e3 * p.resampled_planar_sigma.y(), kNaN);
    } else {
      st.sigma_position_mm = 1e3 * p.translation_sigma_m;
      st.sigma_rotation_deg = p.rotation_sigma_rad * kDeg;
      st.position_sigma_m = p.translation_sigma_m.norm();
      if (p.has_resampled) st.jackknife_position_mm = 1e3 * p.resampled_translation_sigma_m;
    }
    st.horizontal_covariance = p.horizontal_covariance;
    st.has_covariance = st.horizontal_covariance.allFinite();
  }
  m->sigmas.clear();
  for (const auto& [name, value] : u.column_sigmas) {
    // column_sigmas are physical (rotation angles, not the tangent): the
    // display conversion is the same for both.
    m->sigmas.push_back({name, ToDisplayUnits(name, value, m->pixel_pitch_y)});
  }
}

StatusOr<ReportModel> BuildReportModel(const ReportInput& in) {
  CHECK(in.dataset && in.closed && in.refined && in.options) << "report input incomplete";
  if (Status s = in.report.Validate(); !s.ok()) return s;
  const Dataset& d = *in.dataset;
  const RefineSummary& s = in.refined->summary;
  ReportModel m;
  m.name = d.name.empty() ? in.dataset_dir : d.name;
  m.sigma_px = in.options->measurement.sigma_px;
  m.conic_sigma_px =
      in.options->measurement.conic_sigma_px > 0.0 ? in.options->measurement.conic_sigma_px : m.sigma_px;
  m.planar = d.robot.model.base == BaseType::kPlanar;
  m.pixel_pitch_y = d.camera.has_pixel_pitch ? d.camera.camera.pixel_pitch_y : 1.0;
  m.image_width = d.camera.width > 0 ? d.camera.width : static_cast<int>(std::lround(2 * s.estimate.camera.cx));
  m.image_height = d.camera.height > 0 ? d.camera.height : static_cast<int>(std::lround(2 * s.estimate.camera.cy));
  m.hand_eye = ReadPose(s.estimate.hand_from_camera, &s, "hand_from_camera");
  m.hand_eye_free = Estimated(in, RefineParameter::kHandFromCamera);
  m.hand_eye_closed = ReadPose(in.closed->hand_from_camera);
  std::tie(m.hand_eye_closed_to_refined_mm, m.hand_eye_closed_to_refined_deg) =
      PoseDifference(in.closed->hand_from_camera, s.estimate.hand_from_camera, false);
  m.hand_eye_closed_to_refined_mm *= 1e3;
  if (in.truth) {
    m.hand_eye_truth = ReadPose(in.truth->hand_from_camera);
    std::tie(m.hand_eye_error_mm, m.hand_eye_error_deg) =
        PoseDifference(s.estimate.hand_from_camera, in.truth->hand_from_camera, false);
    m.hand_eye_error_mm *= 1e3;
  }
  m.intrinsics = ReadIntrinsics(in, d.camera.has_pixel_pitch ? d.camera.camera.pixel_pitch_y : 1.0);
  for (size_t k = 0; k < s.estimate.world_from_base.size(); ++k) m.stations.push_back(ReadStation(in, k));
  for (size_t i = 0; i < s.column_names.size() && s.has_covariance && i < static_cast<size_t>(s.column_sigmas.size());
       ++i)
    m.sigmas.push_back({s.column_names[i], ToDisplayUnits(s.column_names[i], s.column_sigmas[static_cast<int>(i)],
                                                          m.pixel_pitch_y)});
  if (d.robot.setup == HandEyeSetup::kEyeToHand) {
    m.eye_to_hand = true;
    m.hand_eye_name = "base_from_camera";
    m.hand_eye_meaning =
        "Eye-to-hand: the fixed camera's pose in the robot base frame, p_base = R p_camera + t (the chain's "
        "hand_from_camera slot, read backwards).";
    m.station_name = "landmark_from_hand";
  }
  if (in.uncertainty) ApplyUncertainty(*in.uncertainty, &m);
  m.images.resize(d.observations.size());
  for (size_t i = 0; i < d.observations.size(); ++i) {
    m.images[i].observation = static_cast<int>(i);
    m.images[i].station = d.observations[i].station;
    m.images[i].image = d.observations[i].image;
  }
  if (Status r = EvaluateResiduals(in, &m); !r.ok()) m.residual_message = "residuals not evaluated: " + r.message();
  m.warnings = CalibrationWarnings(d, *in.refined, m.sigma_px);
  FlagImages(in, &m);
  // Residual vectors: one scale for every picture, so that images compare.
  std::vector<double> lengths;
  for (const FeatureResidual& f : m.features)
    for (const ResidualVector& v : f.vectors) lengths.push_back(v.offset.norm());
  const double p95 = Percentile(lengths, 0.95);
  const double diagonal = std::hypot(m.image_width, m.image_height);
  m.vector_scale =
      p95 > 0.0 ? std::max(1.0, RoundDown125(in.report.vector_length_of_diagonal * diagonal / p95)) : 1.0;
  JudgeRun(in, &m);
  return m;
}

Status ReportOptions::Validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(image_rms_over_median)) return Status::Error("report: image_rms_over_median must be positive");
  if (!positive(image_rms_over_sigma)) return Status::Error("report: image_rms_over_sigma must be positive");
  if (!positive(unusable_rms_over_sigma)) return Status::Error("report: unusable_rms_over_sigma must be positive");
  if (!(unusable_outlier_fraction > 0.0 && unusable_outlier_fraction <= 1.0))
    return Status::Error("report: unusable_outlier_fraction must be in (0, 1]");
  if (!positive(truth_error_over_sigma)) return Status::Error("report: truth_error_over_sigma must be positive");
  if (!(vector_length_of_diagonal > 0.0 && vector_length_of_diagonal < 1.0))
    return Status::Error("report: vector_length_of_diagonal must be in (0, 1)");
  return Status::Ok();
}

}  // namespace activecal::report

#include "estimation/refine/result.h"

#include <cmath>
#include <sstream>

#include <opencv2/core.hpp>

#include "estimation/io/json_emit.h"
#include "estimation/io/yaml_writer.h"
#include "estimation/refine/problem.h"
#include "kinematics/urdf_chain.h"

namespace activecal {
namespace {

// A refinement that has the data against it still gives an estimate; the
// warnings say why it should not be trusted (kMisfitFactor,
// kOutlierFractionWarn: refine/calibration.h, the same tests that decide
// whether other seeds are tried).

using yaml::FlowNode;
using yaml::MatrixNode;
using yaml::PoseNode;
using yaml::VectorNode;

YAML::Node CameraNode(const CalibrationEstimate& e) {
  YAML::Node n;
  n["focal_length"] = e.camera.focal_length;
  n["scale_x"] = e.camera.scale_x;
  n["principal_point"] = VectorNode({e.camera.cx, e.camera.cy});
  std::vector<double> d(e.camera.distortion.begin(),
                        e.camera.distortion.begin() + (e.num_distortion == 5 ? 5 : 2));
  n["distortion"] = VectorNode(d);
  return n;
}

// Per station x, y, theta (the floor projection for spatial bases, which
// also get the full world_from_base) and, from a refinement with a
// covariance, its 3x3 of x, y, theta (planar) or the tangent-space one.
YAML::Node StationsNode(const Dataset& dataset, const CalibrationEstimate& e, const RefineSummary* summary) {
  YAML::Node list;
  for (size_t k = 0; k < e.world_from_base.size(); ++k) {
    const Pose2d p = Rigid3ToPlanar(e.world_from_base[k]);
    YAML::Node s;
    s["x"] = p.x;
    s["y"] = p.y;
    s["theta"] = p.theta;
    if (dataset.robot.model.base == BaseType::kSpatial) {
      s["world_from_base"] = PoseNode(e.world_from_base[k]);
    }
    if (summary && summary->has_covariance && k < summary->station_covariance.size() &&
        summary->station_covariance[k].size() > 0) {
      const Eigen::MatrixXd& c = summary->station_covariance[k];
      s[c.rows() == 3 ? "covariance" : "covariance_tangent"] = MatrixNode(c);
    }
    list.push_back(s);
  }
  return list;
}

YAML::Node ErrorsNode(const EstimateErrors& e) {
  YAML::Node n;
  n["station_position_m"] = VectorNode(e.position_m);
  n["station_heading_rad"] = VectorNode(e.heading_rad);
  n["station_position_rms_m"] = e.position_rms_m;
  n["station_heading_rms_rad"] = e.heading_rms_rad;
  n["focal_length"] = e.focal_length;
  n["scale_x"] = e.scale_x;
  return n;
}

YAML::Node ImagesNode(const ResultImages& images) {
  YAML::Node n;
  n["total"] = images.total;
  n["detected"] = images.detected;
  n["left_out"] = images.left_out;
  n["reused_detections"] = images.reused;
  n["detections"] = StringNode(images.detections_path);
  return n;
}

YAML::Node ClosedFormNode(const Dataset& dataset, const CalibrationResult& result) {
  YAML::Node n;
  n["method"] = StringNode(result.closed_method);
  n["stations"] = StationsNode(dataset, *result.closed, nullptr);
  n["camera"] = CameraNode(*result.closed);
  n["hand_from_camera"] = PoseNode(result.closed->hand_from_camera);
  n["reprojection_rms_px"] = result.closed_rms_px;
  return n;
}

// The search for other minima (global_search.h): what ran, whether the
// answer moved to a lower minimum, and each ambiguity with the station as
// the other minimum has it.
YAML::Node SearchNode(const Dataset& dataset, const GlobalSearchSummary& search) {
  YAML::Node n;
  n["ran"] = search.ran;
  n["summary"] = StringNode(search.Describe());
  n["starts"] = search.starts;
  n["full_solves"] = search.full_solves;
  n["seconds"] = search.seconds;
  n["lower_minimum_found"] = search.improved;
  if (search.improved) n["lower_minimum"] = StringNode(search.improvement);
  YAML::Node list(YAML::NodeType::Sequence);
  for (const AlternativeMinimum& a : search.ambiguities) {
    YAML::Node m;
    m["station"] = a.station;
    const Rigid3d& p = a.estimate.world_from_base[a.station];
    const Pose2d q = Rigid3ToPlanar(p);
    m["x"] = q.x;
    m["y"] = q.y;
    m["theta"] = q.theta;
    if (dataset.robot.model.base == BaseType::kSpatial) m["world_from_base"] = PoseNode(p);
    m["hand_from_camera"] = PoseNode(a.estimate.hand_from_camera);
    m["cost_difference"] = a.cost_difference;
    m["likelihood_ratio"] = a.likelihood_ratio;
    m["threshold"] = a.threshold;
    m["distance_sigmas"] = a.distance_sigmas;
    m["message"] = StringNode(a.message);
    list.push_back(m);
  }
  n["ambiguities"] = list;
  return n;
}

YAML::Node RefinedNode(const Dataset& dataset, const RefineResult& result) {
  const RefineSummary& summary = result.summary;
  YAML::Node n;
  n["stations"] = StationsNode(dataset, summary.estimate, &summary);
  n["camera"] = CameraNode(summary.estimate);
  n["hand_from_camera"] = PoseNode(summary.estimate.hand_from_camera);
  n["reprojection_rms_px"] = summary.reprojection_rms_px;
  n["iterations"] = summary.iterations;
  n["solve_seconds"] = summary.solve_seconds;
  n["termination"] = StringNode(summary.termination);
  YAML::Node outliers = YAML::Node(YAML::NodeType::Sequence);
  for (const OutlierReport& o : summary.outliers) {
    YAML::Node outlier;
    outlier["observation"] = o.observation;
    outlier["feature"] = StringNode(o.feature);
    outlier["residual_px"] = o.residual_px;
    outliers.push_back(FlowNode(outlier));
  }
  n["outliers"] = outliers;
  n["final_cost"] = summary.final_cost;
  n["jacobian_rank"] = result.observability.information.rank;
  n["jacobian_columns"] = result.observability.information.num_columns;
  // An infinite condition number (a rank deficiency that was fixed) is
  // left out rather than written as .inf.
  if (std::isfinite(result.observability.information.condition)) {
    n["jacobian_condition"] = result.observability.information.condition;
  }
  YAML::Node fixed = YAML::Node(YAML::NodeType::Sequence);
  for (RefineParameter p : result.fixed_by_observability) fixed.push_back(StringNode(RefineParameterName(p)));
  n["fixed_unobservable"] = FlowNode(fixed);
  if (!summary.covariance_message.empty()) n["covariance_message"] = StringNode(summary.covariance_message);
  return n;
}

constexpr double kDegPerRad = 180.0 / M_PI;

YAML::Node Mm(const Eigen::Vector3d& m) { return VectorNode({1e3 * m.x(), 1e3 * m.y(), 1e3 * m.z()}); }
YAML::Node Deg(const Eigen::Vector3d& r) {
  return VectorNode({kDegPerRad * r.x(), kDegPerRad * r.y(), kDegPerRad * r.z()});
}

// A pose and its sigmas in mm and degrees (uncertainty.h: rotations about
// the parent frame's axes).
YAML::Node PoseSigmaNode(const PoseSigma& p, const std::string& meaning) {
  YAML::Node n;
  if (!meaning.empty()) n["meaning"] = meaning;
  if (p.planar) {
    const Pose2d q = Rigid3ToPlanar(p.pose);
    n["x_mm"] = 1e3 * q.x;
    n["y_mm"] = 1e3 * q.y;
    n["theta_deg"] = kDegPerRad * q.theta;
    if (p.has_sigma) {
      n["x_sigma_mm"] = 1e3 * p.planar_sigma.x();
      n["y_sigma_mm"] = 1e3 * p.planar_sigma.y();
      n["theta_sigma_deg"] = kDegPerRad * p.planar_sigma.z();
    }
    if (p.has_resampled) {
      n["x_sigma_jackknife_mm"] = 1e3 * p.resampled_planar_sigma.x();
      n["y_sigma_jackknife_mm"] = 1e3 * p.resampled_planar_sigma.y();
      n["theta_sigma_jackknife_deg"] = kDegPerRad * p.resampled_planar_sigma.z();
    }
    return n;
  }
  n["translation_mm"] = Mm(p.pose.translation);
  n["rpy_deg"] = Deg(UrdfRpy(p.pose.RotationMatrix()));
  if (p.has_sigma) {
    n["translation_sigma_mm"] = Mm(p.translation_sigma_m);
    n["rotation_sigma_deg"] = Deg(p.rotation_sigma_rad);
  }
  if (p.has_resampled) {
    n["translation_sigma_jackknife_mm"] = Mm(p.resampled_translation_sigma_m);
    n["rotation_sigma_jackknife_deg"] = Deg(p.resampled_rotation_sigma_rad);
  }
  return n;
}

// refined.uncertainty (datasets/FORMAT.md, "Result and plan files").
YAML::Node UncertaintyNode(const Dataset& dataset, const UncertaintySummary& u) {
  YAML::Node n;
  YAML::Node noise;
  noise["sigma_px"] = u.noise.sigma_px;
  noise["source"] = u.noise.a_posteriori ? "a_posteriori" : "given";
  noise["assumed_sigma_px"] = u.noise.assumed_sigma_px;
  noise["variance_factor"] = u.noise.variance_factor;
  noise["residuals"] = u.noise.residuals;
  noise["parameters"] = u.noise.parameters;
  noise["residual_sigma_px"] = u.noise.residual_sigma_px;
  YAML::Node robot;
  robot["modelled"] = u.noise.robot_modelled;
  if (u.noise.robot_modelled) {
    robot["source"] = u.noise.robot_estimated ? "estimated" : "given";
    robot["sigma_translation_mm"] = 1e3 * u.noise.robot_sigma_translation_m;
    robot["sigma_rotation_deg"] = kDegPerRad * u.noise.robot_sigma_rotation_rad;
    // Extension (datasets/FORMAT.md): whether the answer is the weighted one
    // (--robot_weights) or the pixel-weighted refinement's.
    robot["in_weights"] = u.reweighted_estimate.has_value();
  }
  if (!u.noise.robot_message.empty()) robot["message"] = u.noise.robot_message;
  noise["robot"] = robot;
  n["noise"] = noise;
  YAML::Node resampling;
  resampling["method"] = "jackknife_leave_one_view_out_linearised";
  resampling["computed"] = u.has_resampled;
  if (u.has_resampled) resampling["views"] = u.resampled_views;
  if (!u.resampling_message.empty()) resampling["message"] = u.resampling_message;
  n["resampling"] = resampling;
  if (u.model_shift_included) {
    // The lens model's own uncertainty (uncertainty.h, model_alternative).
    YAML::Node lens;
    lens["alternative"] = u.model_alternative_name;
    lens["hand_eye_shift_mm"] = Mm(u.hand_eye_shift_translation_m);
    lens["hand_eye_shift_deg"] = Deg(u.hand_eye_shift_rotation_rad);
    lens["sigmas_include_it"] = true;
    lens["message"] = u.model_shift_message;
    n["lens_model"] = lens;
  }
  if (u.motion.computed) {
    // How well the motion determines the hand-eye translation (motion_strength.h).
    YAML::Node motion;
    motion["pairs"] = u.motion.pairs;
    motion["max_relative_rotation_deg"] = kDegPerRad * u.motion.max_relative_rad;
    motion["median_relative_rotation_deg"] = kDegPerRad * u.motion.median_relative_rad;
    motion["effective_rotation_deg"] = Deg(u.motion.effective_rad);
    YAML::Node directions(YAML::NodeType::Sequence);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d = u.motion.directions.col(k);
      directions.push_back(VectorNode({d.x(), d.y(), d.z()}));
    }
    motion["directions"] = directions;
    motion["weak"] = !u.motion_warnings.empty();
    if (!u.motion_warnings.empty()) motion["message"] = u.motion_warnings.front();
    n["motion"] = motion;
  }
  if (!u.has_covariance) n["covariance_message"] = u.covariance_message;
  YAML::Node camera;
  for (const ParameterSigma& p : u.intrinsics) {
    YAML::Node c;
    c["value"] = p.value;
    if (p.free) {
      c["sigma"] = p.sigma;
      if (std::isfinite(p.resampled_sigma)) c["sigma_jackknife"] = p.resampled_sigma;
    } else {
      c["held"] = true;
    }
    if (!p.unit.empty()) c["unit"] = p.unit;
    camera[p.name] = FlowNode(c);
  }
  n["camera"] = camera;
  const bool eye_to_hand = dataset.robot.setup == HandEyeSetup::kEyeToHand;
  n["hand_from_camera"] = PoseSigmaNode(
      u.hand_eye, eye_to_hand ? "base_from_camera: the camera in the robot base frame (eye-to-hand)"
                              : "hand_from_camera: the camera in the hand (flange) frame (eye-in-hand)");
  YAML::Node stations(YAML::NodeType::Sequence);
  for (const PoseSigma& p : u.stations) stations.push_back(PoseSigmaNode(p, ""));
  n["stations"] = stations;
  YAML::Node correlations(YAML::NodeType::Sequence);
  for (const Correlation& c : u.correlations) {
    YAML::Node k;
    k["a"] = c.a;
    k["b"] = c.b;
    k["rho"] = c.rho;
    k["meaning"] = c.meaning;
    correlations.push_back(k);
  }
  n["correlations"] = correlations;
  return n;
}

YAML::Node PerImageNode(const UncertaintySummary& u) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const ImageResidual& r : u.images) {
    YAML::Node n;
    n["observation"] = r.observation;
    if (!r.image.empty()) n["image"] = r.image;
    n["station"] = r.station;
    n["features"] = r.features;
    n["rms_px"] = r.rms_px;
    n["worst_px"] = r.worst_px;
    n["worst_feature"] = r.worst_feature;
    n["outliers"] = r.outliers;
    n["flagged"] = r.flagged;
    if (r.flagged) n["why"] = r.why;
    list.push_back(FlowNode(n));
  }
  return list;
}

// The closed_form section's estimate, its name and its RMS (see
// CalibrationResult).
Status SelectClosedForm(const Dataset& dataset, const CalibrationRun& run, const RefineOptions& options,
                        CalibrationResult* result) {
  if (run.closed_form_ok) {
    result->closed = &run.closed_form_estimate;
    result->closed_method = "closed form (" + run.closed_form_variant + ")";
    result->closed_rms_px = run.closed_form.reprojection_rms_px;
    return Status::Ok();
  }
  for (const NamedSeed& s : run.seeds) {
    if (s.name == run.refine.seed) result->closed = &s.estimate;
  }
  result->closed_method = run.refine.seed + " (closed form failed: " + run.closed_form_message + ")";
  if (result->closed == nullptr) return Status::Error("internal: the winning seed is missing");
  RefineOptions plain = options;
  plain.measurement.SetAllLosses(LossType::kNone, 1.0);
  auto problem = BuildProblem(dataset, *result->closed, plain);
  result->closed_rms_px = problem.ok() ? (*problem)->ReprojectionRmsPx() : 0.0;
  return Status::Ok();
}

}  // namespace

Status PoorFitOptions::Validate() const {
  if (!(max_rms_px > 0.0)) return Status::Error("--max_rms_px must be positive");
  if (!(max_outlier_fraction > 0.0 && max_outlier_fraction <= 1.0)) {
    return Status::Error("--max_outlier_fraction must be in (0, 1]");
  }
  return Status::Ok();
}

std::vector<std::string> PoorFitReasons(const Dataset& dataset, const RefineResult& result,
                                        const RefineOptions& options, const PoorFitOptions& poor_fit) {
  std::vector<std::string> out;
  const RefineSummary& summary = result.summary;
  // Under a robust loss the RMS holds the outliers the loss discounts: the
  // outlier fraction alone judges the fit then.
  const bool robust = options.measurement.AnyRobustLoss();
  if (!robust && !(summary.reprojection_rms_px <= poor_fit.max_rms_px)) {
    std::ostringstream w;
    w << "the reprojection RMS is " << summary.reprojection_rms_px << " px, above " << poor_fit.max_rms_px
      << " px (--max_rms_px): the images and the robot's poses do not agree";
    out.push_back(w.str());
  }
  size_t features = 0;
  for (const Observation& o : dataset.observations) features += o.points.size() + o.segments.size() + o.conics.size();
  if (features > 0 && summary.outliers.size() > poor_fit.max_outlier_fraction * features) {
    std::ostringstream w;
    w << summary.outliers.size() << " of " << features << " features are off by more than "
      << options.measurement.outlier_threshold_sigmas * options.measurement.sigma_px << " px (more than "
      << std::lround(100.0 * poor_fit.max_outlier_fraction) << "%, --max_outlier_fraction)";
    out.push_back(w.str());
  }
  return out;
}

std::vector<std::string> CalibrationWarnings(const Dataset& dataset, const RefineResult& result,
                                             double sigma_px, bool sigma_given) {
  std::vector<std::string> out;
  const RefineSummary& summary = result.summary;
  if (!result.fixed_distortion_by_observability.empty()) {
    std::string names;
    for (const std::string& k : result.fixed_distortion_by_observability) names += (names.empty() ? "" : ", ") + k;
    out.push_back("the data cannot determine distortion " + names + ": held at the nominal value" +
                  (result.fixed_distortion_by_observability.size() == 1 ? "" : "s") + ", not estimated");
  }
  if (!result.fixed_by_observability.empty()) {
    std::string names;
    for (RefineParameter p : result.fixed_by_observability) {
      names += (names.empty() ? "" : ", ") + std::string(RefineParameterName(p));
    }
    out.push_back("the data cannot determine " + names +
                  ": fixed at the seed's values (--fix_unobservable), so they are not estimated");
  }
  if (!summary.converged) out.push_back("the refinement did not converge: " + summary.termination);
  if (sigma_given && summary.reprojection_rms_px > kMisfitFactor * sigma_px) {
    std::ostringstream w;
    w << "reprojection RMS " << summary.reprojection_rms_px << " px is "
      << summary.reprojection_rms_px / sigma_px << " times --sigma_px=" << sigma_px
      << ": the data do not fit the model (outliers, a wrong --sigma_px or bad features)";
    out.push_back(w.str());
  }
  size_t features = 0;
  for (const Observation& o : dataset.observations) {
    features += o.points.size() + o.segments.size() + o.conics.size();
  }
  // With the noise measured rather than given, outliers are judged
  // against it in the per-image table instead.
  if (sigma_given && features > 0 && summary.outliers.size() > kOutlierFractionWarn * features) {
    std::ostringstream w;
    w << summary.outliers.size() << " of " << features << " features ("
      << std::lround(100.0 * summary.outliers.size() / features)
      << "%) are outliers (residual above 4 sigma)";
    out.push_back(w.str());
  }
  if (result.observability.information.num_columns > 0 &&
      !std::isfinite(result.observability.information.condition)) {
    out.push_back("the Jacobian is rank deficient at the seed (condition number infinite)");
  }
  return out;
}

StatusOr<CalibrationResult> BuildCalibrationResult(const ResultInput& input) {
  CHECK(input.dataset && input.run && input.options) << "result input incomplete";
  const Dataset& dataset = *input.dataset;
  const RefineResult& refined = input.run->refine;
  CalibrationResult result;
  if (Status s = SelectClosedForm(dataset, *input.run, *input.options, &result); !s.ok()) return s;
  // Under a robust loss the user expects outliers and the loss's sigma_px
  // judges them, given or not; otherwise a default sigma_px says nothing.
  const MeasurementModel& m = input.options->measurement;
  const bool robust = m.AnyRobustLoss();
  result.warnings = CalibrationWarnings(dataset, refined, m.sigma_px, input.sigma_given || robust);
  if (input.uncertainty) {
    int flagged = 0;
    for (const ImageResidual& r : input.uncertainty->images) flagged += r.flagged ? 1 : 0;
    if (flagged > 0) {
      result.warnings.push_back(std::to_string(flagged) + " of " + std::to_string(input.uncertainty->images.size()) +
                                " images hold an outlier or fit worse than 3 noise sigmas (refined.per_image, flagged)");
    }
    for (const std::string& w : input.uncertainty->warnings) result.warnings.push_back(w);
  } else {
    for (const AlternativeMinimum& a : input.run->search.ambiguities) result.warnings.push_back(a.message);
  }
  if (input.truth) {
    result.closed_errors = CompareWithTruth(*result.closed, *input.truth);
    result.refined_errors = CompareWithTruth(refined.summary.estimate, *input.truth);
  }

  YAML::Node& doc = result.document;
  doc["format"] = StringNode("activecal-result/1");
  doc["dataset"] = StringNode(input.dataset_path);
  if (input.images) doc["images"] = ImagesNode(*input.images);
  if (!input.dataset->left_out.empty()) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (const LeftOutImage& l : input.dataset->left_out) {
      YAML::Node item;
      item["image"] = StringNode(l.image);
      item["reason"] = StringNode(l.reason);
      list.push_back(item);
    }
    doc["left_out_at_import"] = list;
  }
  doc["closed_form"] = ClosedFormNode(dataset, result);
  if (input.run->closed_form_ok) {
    // Where each part of the closed form came from, and what the data could
    // not determine (datasets/FORMAT.md, the result contract).
    const ChainClosedForm& cf = input.run->closed_form;
    YAML::Node sources;
    sources["intrinsics"] = cf.intrinsics_source;
    sources["hand_eye"] = cf.hand_eye_source;
    sources["stations"] = cf.stations_source;
    doc["closed_form"]["sources"] = sources;
    YAML::Node notes = YAML::Node(YAML::NodeType::Sequence);
    for (const std::string& n : cf.notes) notes.push_back(n);
    doc["closed_form"]["notes"] = notes;
  }
  doc["refined"] = RefinedNode(dataset, refined);
  doc["refined"]["seed"] = refined.seed;
  doc["refined"]["solves"] = input.run->solves;
  if (!input.run->seed_policy.empty()) doc["refined"]["seed_policy"] = input.run->seed_policy;
  if (!input.run->distortion_trial.empty()) doc["refined"]["distortion_trial"] = input.run->distortion_trial;
  doc["refined"]["search"] = SearchNode(dataset, input.run->search);
  if (!refined.fixed_distortion_by_observability.empty()) {
    YAML::Node held(YAML::NodeType::Sequence);
    for (const std::string& k : refined.fixed_distortion_by_observability) held.push_back(k);
    doc["refined"]["fixed_unobservable_distortion"] = FlowNode(held);
  }
  if (input.uncertainty) {
    doc["refined"]["uncertainty"] = UncertaintyNode(dataset, *input.uncertainty);
    doc["refined"]["per_image"] = PerImageNode(*input.uncertainty);
  }
  if (!result.warnings.empty()) {
    YAML::Node w = YAML::Node(YAML::NodeType::Sequence);
    for (const std::string& text : result.warnings) w.push_back(StringNode(text));
    doc["warnings"] = w;
  }
  if (input.truth) {
    YAML::Node errors;
    errors["closed_form"] = ErrorsNode(*result.closed_errors);
    errors["refined"] = ErrorsNode(*result.refined_errors);
    doc["errors"] = errors;
  }
  return result;
}

std::string ResultText(const YAML::Node& document, ResultFormat format) {
  // Strings quoted in both forms (estimation/io/json_emit.h): a
  // dataset folder named 1e5 stays a string.
  if (format == ResultFormat::kJson) return ToJson(document) + "\n";
  return ToYaml(document) + "\n";
}

std::string CameraFileText(const CalibrationEstimate& estimate) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "image_width" << estimate.camera.width;
  fs << "image_height" << estimate.camera.height;
  fs << "camera_matrix" << cv::Mat(ToOpenCvCameraMatrix(estimate.camera));
  const std::vector<double> d = ToOpenCvDistortion(estimate.camera);
  fs << "distortion_coefficients" << cv::Mat(d).reshape(1, 1);
  return fs.releaseAndGetString();
}

}  // namespace activecal

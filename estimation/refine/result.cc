#include "estimation/refine/result.h"

#include <cmath>
#include <sstream>

#include <opencv2/core.hpp>

#include "estimation/dataset/json_emit.h"
#include "estimation/dataset/yaml_writer.h"
#include "estimation/refine/problem.h"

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

std::vector<std::string> CalibrationWarnings(const Dataset& dataset, const RefineResult& result,
                                             double sigma_px) {
  std::vector<std::string> out;
  const RefineSummary& summary = result.summary;
  if (!result.fixed_by_observability.empty()) {
    std::string names;
    for (RefineParameter p : result.fixed_by_observability) {
      names += (names.empty() ? "" : ", ") + std::string(RefineParameterName(p));
    }
    out.push_back("the data cannot determine " + names +
                  ": fixed at the seed's values (--fix_unobservable), so they are not estimated");
  }
  if (!summary.converged) out.push_back("the refinement did not converge: " + summary.termination);
  if (summary.reprojection_rms_px > kMisfitFactor * sigma_px) {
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
  if (features > 0 && summary.outliers.size() > kOutlierFractionWarn * features) {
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
  result.warnings = CalibrationWarnings(dataset, refined, input.options->measurement.sigma_px);
  if (input.truth) {
    result.closed_errors = CompareWithTruth(*result.closed, *input.truth);
    result.refined_errors = CompareWithTruth(refined.summary.estimate, *input.truth);
  }

  YAML::Node& doc = result.document;
  doc["format"] = StringNode("activecal-result/1");
  doc["dataset"] = StringNode(input.dataset_path);
  if (input.images) doc["images"] = ImagesNode(*input.images);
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
  // Strings quoted in both forms (estimation/dataset/json_emit.h): a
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

// activecal_calibrate --dataset=DIR --out=FILE(.json|.yaml)
//
// Runs the seed (the closed form when available, else the best of the
// dataset's nominal values and per-view PnP) and the joint refinement
// (estimation/refine/problem.h) on a dataset and writes the result in the
// format of issue 5 (`format: activecal-result/1`), plus an OpenCV camera
// file (camera_matrix, distortion_coefficients; cv::FileStorage) beside it
// as FILE's stem + "_camera.yml". With DIR/ground_truth.* present, the errors
// of both methods against it are printed and written under `errors`.
// Outputs are written atomically; on any error nothing is written, one line
// goes to stderr and the exit status is 1.
#include <cmath>
#include <filesystem>
#include <optional>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "apps/common/app.h"
#include "apps/common/interrupt.h"
#include "apps/common/options_flags.h"
#include "apps/common/plot.h"
#include "apps/common/report.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/problem.h"
#include "estimation/refine/seeds.h"
#include "estimation/refine/calibration.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/detection/image_detection.h"
#include "estimation/dataset/json_emit.h"

DEFINE_string(dataset, "", "dataset folder (dataset.yaml or dataset.json)");
DEFINE_string(out, "", "result file, .json or .yaml");
DEFINE_string(free, "", "comma-separated parameters to free (focal_length, scale_x, "
                        "principal_point, distortion, hand_from_camera, joint_offsets, stations, "
                        "landmark)");
DEFINE_string(fix, "", "comma-separated parameters to fix (names as for --free)");
DEFINE_string(loss, "none", "robust loss: none, huber, cauchy or tukey");
DEFINE_double(loss_scale_px, 2.0, "robust loss scale, pixels");
DEFINE_double(sigma_px, 1.0, "pixel noise sigma of the features");
DEFINE_double(odometry_sigma_xy_m, 0.0,
              "odometry prior on the stations' x, y (m; planar bases; 0: none). With "
              "--odometry_sigma_theta_rad; both or neither");
DEFINE_double(odometry_sigma_theta_rad, 0.0, "odometry prior on the stations' heading (rad; 0: none)");
DEFINE_int32(threads, 1, "solver threads");
DEFINE_double(floor_sigma_m, 0.0, "base: spatial: prior holding each base's height at --floor_height_m (m); "
                                  "with --floor_sigma_rad, 0 for off");
DEFINE_double(floor_sigma_rad, 0.0, "base: spatial: prior holding each base level (rad)");
DEFINE_double(floor_height_m, 0.0, "base: spatial: the floor's height in the world frame (m)");
DEFINE_int32(max_iterations, 200, "solver iteration limit");
DEFINE_string(report, "", "also write a report into this folder: report.md, 3-D views, residual "
                          "histograms, image overlays, cameras.ply (apps/common/report.h)");
DEFINE_bool(fix_unobservable, false,
            "fix parameters the data cannot determine instead of refusing to solve");

namespace activecal {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

YAML::Node Flow(YAML::Node n) {
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node Vector(const std::vector<double>& v) {
  YAML::Node n;
  for (double x : v) n.push_back(x);
  return Flow(n);
}

YAML::Node Matrix(const Eigen::MatrixXd& m) {
  YAML::Node n;
  for (int i = 0; i < m.rows(); ++i) {
    YAML::Node row;
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    n.push_back(Flow(row));
  }
  return Flow(n);
}

YAML::Node Pose(const Rigid3d& p) {
  YAML::Node n;
  n["rotation"] = Matrix(p.RotationMatrix());
  n["translation"] = Vector({p.translation.x(), p.translation.y(), p.translation.z()});
  return n;
}

YAML::Node CameraNode(const CalibrationEstimate& e) {
  YAML::Node n;
  n["focal_length"] = e.camera.focal_length;
  n["scale_x"] = e.camera.scale_x;
  n["principal_point"] = Vector({e.camera.cx, e.camera.cy});
  std::vector<double> d(e.camera.distortion.begin(),
                        e.camera.distortion.begin() + (e.num_distortion == 5 ? 5 : 2));
  n["distortion"] = Vector(d);
  return n;
}

YAML::Node StationsNode(const Dataset& dataset, const CalibrationEstimate& e,
                        const RefineSummary* summary) {
  YAML::Node list;
  for (size_t k = 0; k < e.world_from_base.size(); ++k) {
    const Pose2d p = Rigid3ToPlanar(e.world_from_base[k]);
    YAML::Node s;
    s["x"] = p.x;
    s["y"] = p.y;
    s["theta"] = p.theta;
    if (dataset.robot.model.base == BaseType::kSpatial) {
      s["world_from_base"] = Pose(e.world_from_base[k]);
    }
    if (summary && summary->has_covariance && k < summary->station_covariance.size() &&
        summary->station_covariance[k].size() > 0) {
      const Eigen::MatrixXd& c = summary->station_covariance[k];
      s[c.rows() == 3 ? "covariance" : "covariance_tangent"] = Matrix(c);
    }
    list.push_back(s);
  }
  return list;
}

YAML::Node ErrorsNode(const EstimateErrors& e) {
  YAML::Node n;
  n["station_position_m"] = Vector(e.position_m);
  n["station_heading_rad"] = Vector(e.heading_rad);
  n["station_position_rms_m"] = e.position_rms_m;
  n["station_heading_rms_rad"] = e.heading_rms_rad;
  n["focal_length"] = e.focal_length;
  n["scale_x"] = e.scale_x;
  return n;
}

std::string CameraFile(const CalibrationEstimate& e) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "image_width" << e.camera.width;
  fs << "image_height" << e.camera.height;
  fs << "camera_matrix" << cv::Mat(ToOpenCvCameraMatrix(e.camera));
  const std::vector<double> d = ToOpenCvDistortion(e.camera);
  fs << "distortion_coefficients" << cv::Mat(d).reshape(1, 1);
  return fs.releaseAndGetString();
}

// A refinement that has the data against it still gives an estimate; these
// say why it should not be trusted (issue 8: degenerate data gets a result
// with a warning, or a refusal). One line each, also written under
// `warnings` in the result.
constexpr double kMisfitFactor = 3.0;          // RMS above this many sigmas: the data do not fit
constexpr double kOutlierFractionWarn = 0.2;   // more outliers than this: say so

std::vector<std::string> Warnings(const Dataset& dataset, const RefineResult& result, double sigma_px) {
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

int Run() {
  if (FLAGS_dataset.empty()) return app::Fail("--dataset: missing (a dataset folder is required)");
  if (FLAGS_out.empty()) return app::Fail("--out: missing (a result file is required)");
  const bool json = EndsWith(FLAGS_out, ".json");
  if (!json && !EndsWith(FLAGS_out, ".yaml") && !EndsWith(FLAGS_out, ".yml")) {
    return app::Fail("--out: '" + FLAGS_out + "' must end in .json or .yaml");
  }
  app::RefineFlags flags;
  flags.free = FLAGS_free;
  flags.fix = FLAGS_fix;
  flags.loss = FLAGS_loss;
  flags.loss_scale_px = FLAGS_loss_scale_px;
  flags.sigma_px = FLAGS_sigma_px;
  flags.priors = {FLAGS_odometry_sigma_xy_m, FLAGS_odometry_sigma_theta_rad, FLAGS_floor_sigma_m,
                  FLAGS_floor_sigma_rad, FLAGS_floor_height_m};
  flags.threads = FLAGS_threads;
  flags.max_iterations = FLAGS_max_iterations;
  flags.fix_unobservable = FLAGS_fix_unobservable;
  RefineOptions options;
  if (Status s = app::ApplyRefineFlags(flags, &options); !s.ok()) return app::Fail(s.message());
  options.driver.should_stop = app::StopRequested();

  auto dataset = ReadDataset(FLAGS_dataset);
  if (!dataset.ok()) return app::Fail(dataset.message());

  // An image dataset: detect the target first (estimation/detection/image_detection.h),
  // caching the detections beside the result.
  ImageDetectionSummary detections;
  const bool detected = NeedsDetection(*dataset);
  const std::string detections_path = (std::filesystem::path(FLAGS_out).parent_path() / "detections.json").string();
  if (detected) {
    ImageDetectionOptions detect;
    detect.cache_path = detections_path;
    auto found = DetectDatasetImages(&*dataset, FLAGS_dataset, detect);
    if (!found.ok()) return app::Fail(FLAGS_dataset + ": " + found.message());
    detections = std::move(*found);
    for (const std::string& w : detections.warnings) std::cerr << "warning: " << w << "\n";
  }

  // The paper's closed form, then the joint refinement seeded from it and
  // from the dataset's own seeds (estimation/refine/calibration.h).
  CalibrationOptions calibration;
  calibration.refine = options;
  calibration.closed_form.ransac.should_stop = app::StopRequested();
  auto run = CalibrateDataset(*dataset, calibration);
  if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
  if (!run.ok()) return app::Fail(FLAGS_dataset + ": " + run.message());
  const RefineResult* result = &run->refine;
  // The closed_form section: the paper's closed form when it succeeded,
  // otherwise the seed the refinement started from (named under `method`).
  const CalibrationEstimate* closed = nullptr;
  std::string closed_method;
  if (run->closed_form_ok) {
    closed = &run->closed_form_estimate;
    closed_method = "closed form (" + run->closed_form_variant + ")";
  } else {
    for (const NamedSeed& s : run->seeds) {
      if (s.name == result->seed) closed = &s.estimate;
    }
    closed_method = result->seed + " (closed form failed: " + run->closed_form_message + ")";
  }
  if (closed == nullptr) return app::Fail(FLAGS_dataset + ": internal: the winning seed is missing");
  // The closed form reports its own RMS through the whole chain; a seed's
  // is evaluated on the refinement's problem.
  double seed_rms = run->closed_form_ok ? run->closed_form.reprojection_rms_px : 0.0;
  if (!run->closed_form_ok) {
    RefineOptions plain = options;
    plain.measurement.SetAllLosses(LossType::kNone, 1.0);
    auto bp = BuildProblem(*dataset, *closed, plain);
    if (bp.ok()) seed_rms = (*bp)->ReprojectionRmsPx();
  }
  const RefineSummary& summary = result->summary;
  // Never write a non-finite estimate as if it were one.
  if (Status s = CheckEstimate(*dataset, summary.estimate); !s.ok()) {
    return app::Fail(FLAGS_dataset + ": the refinement gave no usable estimate: " + s.message());
  }
  const std::vector<std::string> warnings = Warnings(*dataset, *result, FLAGS_sigma_px);

  YAML::Node doc;
  doc["format"] = "activecal-result/1";
  doc["dataset"] = FLAGS_dataset;
  if (detected) {
    YAML::Node images;
    images["total"] = detections.images_total;
    images["detected"] = detections.images_detected;
    images["left_out"] = detections.images_left_out;
    images["reused_detections"] = detections.reused;
    images["detections"] = detections_path;
    doc["images"] = images;
  }
  YAML::Node cf;
  cf["method"] = closed_method;
  cf["stations"] = StationsNode(*dataset, *closed, nullptr);
  cf["camera"] = CameraNode(*closed);
  cf["hand_from_camera"] = Pose(closed->hand_from_camera);
  cf["reprojection_rms_px"] = seed_rms;
  doc["closed_form"] = cf;
  YAML::Node rf;
  rf["stations"] = StationsNode(*dataset, summary.estimate, &summary);
  rf["camera"] = CameraNode(summary.estimate);
  rf["hand_from_camera"] = Pose(summary.estimate.hand_from_camera);
  rf["reprojection_rms_px"] = summary.reprojection_rms_px;
  rf["iterations"] = summary.iterations;
  rf["solve_seconds"] = summary.solve_seconds;
  rf["termination"] = summary.termination;
  YAML::Node outliers = YAML::Node(YAML::NodeType::Sequence);
  for (const OutlierReport& o : summary.outliers) {
    YAML::Node n;
    n["observation"] = o.observation;
    n["feature"] = o.feature;
    n["residual_px"] = o.residual_px;
    outliers.push_back(Flow(n));
  }
  rf["outliers"] = outliers;
  rf["final_cost"] = summary.final_cost;
  rf["jacobian_rank"] = result->observability.information.rank;
  rf["jacobian_columns"] = result->observability.information.num_columns;
  // An infinite condition number (a rank deficiency that was fixed) is
  // left out rather than written as .inf.
  if (std::isfinite(result->observability.information.condition)) {
    rf["jacobian_condition"] = result->observability.information.condition;
  }
  YAML::Node fixed = YAML::Node(YAML::NodeType::Sequence);
  for (RefineParameter p : result->fixed_by_observability) fixed.push_back(RefineParameterName(p));
  rf["fixed_unobservable"] = Flow(fixed);
  if (!summary.covariance_message.empty()) rf["covariance_message"] = summary.covariance_message;
  doc["refined"] = rf;
  if (!warnings.empty()) {
    YAML::Node w = YAML::Node(YAML::NodeType::Sequence);
    for (const std::string& text : warnings) w.push_back(text);
    doc["warnings"] = w;
  }

  std::ostringstream report;
  if (detected) {
    report << "images: " << detections.images_detected << " of " << detections.images_total
           << " with the target found (" << detections.reused << " detections reused, "
           << detections.images_left_out << " left out)\n";
  }
  report << closed_method << ": reprojection RMS " << seed_rms << " px\n"
         << "refinement started from seed '" << result->seed << "'\n"
         << "refined: reprojection RMS " << summary.reprojection_rms_px << " px, "
         << summary.iterations << " iterations, " << summary.solve_seconds << " s, "
         << summary.termination << ", " << summary.outliers.size() << " outliers\n";
  if (FindGroundTruth(FLAGS_dataset)) {
    auto truth = ReadGroundTruth(FLAGS_dataset, *dataset);
    if (!truth.ok()) return app::Fail(truth.message());
    const EstimateErrors a = CompareWithTruth(*closed, *truth), b = CompareWithTruth(summary.estimate, *truth);
    YAML::Node errors;
    errors["closed_form"] = ErrorsNode(a);
    errors["refined"] = ErrorsNode(b);
    doc["errors"] = errors;
    report << "errors vs ground truth (station position RMS m, heading RMS rad, f, S):\n"
           << "  closed form: " << a.position_rms_m << " " << a.heading_rms_rad << " "
           << a.focal_length << " " << a.scale_x << "\n"
           << "  refined: " << b.position_rms_m << " " << b.heading_rms_rad << " "
           << b.focal_length << " " << b.scale_x << "\n";
  }

  std::string text;
  if (json) {
    text = ToJson(doc) + "\n";
  } else {
    YAML::Emitter e;
    e.SetDoublePrecision(17);
    e << doc;
    text = std::string(e.c_str()) + "\n";
  }
  // A signal stops the run here at the latest: once the result files are
  // being written, both are.
  if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
  // The report before the result: a result file on disk means the whole run
  // finished.
  if (!FLAGS_report.empty()) {
    app::ReportInput in;
    in.dataset = &*dataset;
    in.dataset_dir = FLAGS_dataset;
    in.closed_method = closed_method;
    in.closed = closed;
    in.closed_rms_px = seed_rms;
    in.refined = result;
    in.options = &options;
    std::optional<GroundTruth> truth;
    if (FindGroundTruth(FLAGS_dataset)) {
      auto t = ReadGroundTruth(FLAGS_dataset, *dataset);
      if (t.ok()) truth = std::move(*t);
    }
    in.truth = truth ? &*truth : nullptr;
    in.images_total = detections.images_total;
    in.images_left_out = detections.images_left_out;
    in.gnuplot = app::FindGnuplot();
    auto written = app::WriteCalibrationReport(in, FLAGS_report);
    if (!written.ok()) return app::Fail("--report: " + written.message());
    for (const std::string& w : written->warnings) std::cerr << "warning: " << w << "\n";
    report << "report: " << FLAGS_report << "/report.md (" << written->files.size() << " files)\n";
    if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
  }
  const std::string stem = FLAGS_out.substr(0, FLAGS_out.find_last_of('.'));
  const std::string camera_path = stem + "_camera.yml";
  if (Status s = WriteFileAtomically(camera_path, CameraFile(summary.estimate)); !s.ok()) {
    return app::Fail(s.message());
  }
  if (Status s = WriteFileAtomically(FLAGS_out, text); !s.ok()) return app::Fail(s.message());
  for (const std::string& w : warnings) std::cerr << app::ProgramName() << ": warning: " << w << "\n";
  std::cout << report.str() << "wrote " << FLAGS_out << " and " << camera_path << "\n";
  return 0;
}

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  activecal::app::Init(&argc, &argv,
                       "Joint calibration of camera, hand-eye and station poses.\n"
                       "Usage: activecal_calibrate --dataset=DIR --out=FILE(.json|.yaml)");
  activecal::app::InstallInterruptHandler();
  return activecal::Run();
}

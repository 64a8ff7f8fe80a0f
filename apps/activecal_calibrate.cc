// activecal_calibrate --dataset=DIR --out=FILE(.json|.yaml)
//
// Runs the seed (the closed form when available, else the best of the
// dataset's nominal values and per-view PnP) and the joint refinement
// (estimation/refine/problem.h) on a dataset and writes the result
// (`format: activecal-result/1`, datasets/FORMAT.md "Result and plan files";
// built by estimation/refine/result.h), plus an OpenCV camera file
// (camera_matrix, distortion_coefficients; cv::FileStorage) beside it as
// FILE's stem + "_camera.yml". With DIR/ground_truth.* present, the errors
// of both methods against it are printed and written under `errors`.
// Outputs are written together at the end (apps/common/output_transaction.h),
// never over an input of the run; on any error nothing is written, one line
// goes to stderr and the exit status is 1.
#include <algorithm>
#include <cmath>
#include <atomic>
#include <filesystem>
#include <functional>
#include <future>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>

#include <gflags/gflags.h>

#include "apps/common/app.h"
#include "apps/common/convention_advice.h"
#include "apps/common/exit_codes.h"
#include "apps/common/interrupt.h"
#include "apps/common/options_flags.h"
#include "apps/common/output_transaction.h"
#include "apps/common/plot.h"
#include "apps/common/report.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/dataset/pose_formats.h"
#include "estimation/dataset/strict_number.h"
#include "estimation/detection/image_detection.h"
#include "estimation/refine/calibration.h"
#include "estimation/refine/convention_check.h"
#include "estimation/refine/exports.h"
#include "estimation/refine/result.h"
#include "estimation/refine/uncertainty.h"

DEFINE_string(dataset, "", "dataset folder (dataset.yaml or dataset.json)");
DEFINE_string(out, "", "result file, .json or .yaml");
DEFINE_string(free, "", "comma-separated parameters to free (focal_length, scale_x, "
                        "principal_point, distortion, hand_from_camera, joint_offsets, stations, "
                        "landmark, or one distortion coefficient k1, k2, p1, p2, k3). Free by default: "
                        "focal_length, scale_x, principal_point, hand_from_camera, stations and distortion k1, k2 "
                        "(held by name where the data cannot determine them)");
DEFINE_string(fix, "", "comma-separated parameters to fix (names as for --free; --fix=distortion holds k1, k2 too)");
DEFINE_string(loss, "none", "robust loss: none, huber, cauchy or tukey");
DEFINE_double(loss_scale_px, 2.0, "robust loss scale, pixels");
DEFINE_double(sigma_px, 1.0, "pixel noise sigma of the features. Not given: the result's sigmas come from the "
                              "measured residual (a-posteriori variance factor); given: they hold at this sigma");
DEFINE_double(odometry_sigma_xy_m, 0.0,
              "odometry prior on the stations' x, y (m; planar bases; 0: none). With "
              "--odometry_sigma_theta_rad; both or neither");
DEFINE_double(odometry_sigma_theta_rad, 0.0, "odometry prior on the stations' heading (rad; 0: none)");
DEFINE_int32(threads, 0, "threads for images detected side by side, seeds solved side by side and Jacobian "
                         "evaluations; 0: the machine's cores (results do not depend on it)");
DEFINE_double(floor_sigma_m, 0.0, "base: spatial: prior holding each base's height at --floor_height_m (m); "
                                  "with --floor_sigma_rad, 0 for off");
DEFINE_double(floor_sigma_rad, 0.0, "base: spatial: prior holding each base level (rad)");
DEFINE_double(floor_height_m, 0.0, "base: spatial: the floor's height in the world frame (m)");
DEFINE_int32(max_iterations, 200, "solver iteration limit");
DEFINE_string(report, "", "also write a report into this folder: report.html (open it in any browser), "
                          "report.md, 3-D views, residual plots, image overlays, cameras.ply "
                          "(apps/common/report.h)");
DEFINE_bool(fix_unobservable, false,
            "fix parameters the data cannot determine instead of refusing to solve");
DEFINE_bool(allow_poor_fit, false,
            "write a result whose reprojection RMS or outlier fraction says it is unusable (otherwise exit 3, "
            "nothing written)");
DEFINE_double(max_rms_px, 10.0, "a refined reprojection RMS above this (px) makes the result unusable");
DEFINE_double(max_outlier_fraction, 0.5,
              "more features than this fraction off by over 4 --sigma_px makes the result unusable");
DEFINE_double(robot_sigma_mm, -1.0,
              "the robot's flange position error per view and axis (mm, e.g. a datasheet's repeatability); "
              "not given: estimated from the data beside the pixel noise (estimation/refine/robot_noise.h)");
DEFINE_double(robot_sigma_deg, -1.0,
              "the robot's flange orientation error per view and axis (deg); not given: estimated");
DEFINE_bool(robot_noise, true, "model the robot's pose error in the sigmas (false: pixel noise only)");
DEFINE_bool(robot_weights, false,
            "put the estimated robot noise into the weights too: the answer becomes the weighted one, each view's "
            "features correlated through its flange error (closer to pose-based methods' answers; its sigmas "
            "are too small on few views, docs/uncertainty.md)");
DEFINE_bool(jackknife, true, "check the sigmas by leaving one view out at a time (linearised refits)");
DEFINE_bool(search, true,
            "after the refinement, search for other minima along the stations' weakest axes: a lower one "
            "replaces the answer, one as likely is reported as an ambiguity and widens the sigmas "
            "(estimation/refine/global_search.h)");
DEFINE_bool(distortion_trial, true,
            "after the refinement, free the lens's p1, p2, k3 in one more refinement and keep them when the data "
            "call for them (likelihood-ratio test at 99.9 %); off, or when --free or --fix names distortion or a "
            "coefficient, the model is k1, k2");
DEFINE_bool(check_conventions, true,
            "before solving, when the robot's poses fit the images badly, try the usual mistakes (inverted, "
            "transposed, mm/m, the other setup) and refuse (exit 4) naming the one that fits");
DEFINE_string(camera_link, "", "exports: also the hand-eye to this parent of the optical frame (camera_link, as a "
                               "camera driver's URDF publishes it), with --camera_link_from_optical");
DEFINE_string(camera_link_from_optical, "rep103",
              "the driver's link_from_optical: rep103 (x forward, y left, z up to x right, y down, z forward; no "
              "offset) or 'x y z qx qy qz qw' in m, as `tf2_echo LINK OPTICAL` prints it");

namespace activecal {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// What the flags ask for.
struct Settings {
  RefineOptions refine;
  ResultFormat format = ResultFormat::kYaml;
  bool sigma_given = false;  // --sigma_px on the command line
  PoorFitOptions poor_fit;
  RobotNoiseOptions robot;
  CameraLinkExport camera_link;
};

// --camera_link_from_optical: rep103, or 7 numbers x y z qx qy qz qw.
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

// Whether the user named distortion or one of its coefficients in --free.
bool NamesDistortion(const std::string& list) {
  for (const char* name : {"distortion", "k1", "k2", "p1", "p2", "k3"}) {
    std::string padded = "," + list + ",";
    padded.erase(std::remove(padded.begin(), padded.end(), ' '), padded.end());
    if (padded.find("," + std::string(name) + ",") != std::string::npos ||
        padded.find(",distortion." + std::string(name) + ",") != std::string::npos)
      return true;
  }
  return false;
}

// Errors name the flag.
StatusOr<Settings> ParseOptions() {
  if (FLAGS_dataset.empty()) return Status::Error("--dataset: missing (a dataset folder is required)");
  if (FLAGS_out.empty()) return Status::Error("--out: missing (a result file is required)");
  Settings settings;
  if (EndsWith(FLAGS_out, ".json")) {
    settings.format = ResultFormat::kJson;
  } else if (!EndsWith(FLAGS_out, ".yaml") && !EndsWith(FLAGS_out, ".yml")) {
    return Status::Error("--out: '" + FLAGS_out + "' must end in .json or .yaml");
  }
  // Distortion k1, k2 free by default (ProgramDefaultOptions); the
  // observability check holds by name the coefficients the data cannot
  // determine, without refusing since the user did not ask for them, unless
  // --free names distortion.
  settings.refine = ProgramDefaultOptions();
  settings.refine.observability.fix_undetermined_distortion = !NamesDistortion(FLAGS_free);
  settings.sigma_given = !gflags::GetCommandLineFlagInfoOrDie("sigma_px").is_default;
  settings.robot.model = FLAGS_robot_noise;
  settings.robot.jackknife = FLAGS_jackknife;
  settings.robot.reweight = FLAGS_robot_weights;
  // A robot sigma given on the command line, in SI units (scale: per flag unit).
  const auto given_sigma = [](const char* flag, double value, double scale,
                              std::optional<double>* out) -> Status {
    if (gflags::GetCommandLineFlagInfoOrDie(flag).is_default) return Status::Ok();
    if (!(value >= 0.0) || !std::isfinite(value))
      return Status::Error(std::string("--") + flag + ": must be a finite number >= 0, got " + std::to_string(value));
    *out = scale * value;
    return Status::Ok();
  };
  if (Status s = given_sigma("robot_sigma_mm", FLAGS_robot_sigma_mm, 1e-3, &settings.robot.given_sigma_translation_m);
      !s.ok())
    return s;
  if (Status s = given_sigma("robot_sigma_deg", FLAGS_robot_sigma_deg, M_PI / 180.0,
                             &settings.robot.given_sigma_rotation_rad);
      !s.ok())
    return s;
  const bool robot_mm_given = settings.robot.given_sigma_translation_m.has_value();
  const bool robot_deg_given = settings.robot.given_sigma_rotation_rad.has_value();
  if ((robot_mm_given || robot_deg_given) && !FLAGS_robot_noise)
    return Status::Error("--robot_sigma_mm / --robot_sigma_deg: given with --robot_noise=false");
  if (FLAGS_robot_weights && !FLAGS_robot_noise)
    return Status::Error("--robot_weights: given with --robot_noise=false");
  settings.poor_fit.max_rms_px = FLAGS_max_rms_px;
  settings.poor_fit.max_outlier_fraction = FLAGS_max_outlier_fraction;
  if (Status s = settings.poor_fit.Validate(); !s.ok()) return s;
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
  if (Status s = app::ApplyRefineFlags(flags, &settings.refine); !s.ok()) return s;
  settings.refine.driver.should_stop = app::StopRequested();
  if (!FLAGS_camera_link.empty()) {
    if (!ValidFrameName(FLAGS_camera_link))
      return Status::Error("--camera_link: '" + FLAGS_camera_link + "' is not a ROS frame name");
    auto link = LinkFromOptical(FLAGS_camera_link_from_optical);
    if (!link.ok()) return Status::Error("--camera_link_from_optical: " + link.message());
    settings.camera_link.name = FLAGS_camera_link;
    settings.camera_link.link_from_optical = *link;
  }
  return settings;
}

// An image dataset: detects the target first (estimation/detection/
// image_detection.h), reading the detection cache at `detections_path`
// (its new contents are written with the other outputs), and prints a
// warning per image left out. None for a dataset that gives its features.
StatusOr<std::optional<ImageDetectionSummary>> DetectImages(Dataset* dataset,
                                                            const std::string& detections_path) {
  if (!NeedsDetection(*dataset)) return std::optional<ImageDetectionSummary>();
  ImageDetectionOptions detect;
  detect.cache_path = detections_path;
  detect.write_cache = false;
  detect.should_stop = app::StopRequested();
  detect.threads = app::ThreadsFromFlag(FLAGS_threads);
  auto found = DetectDatasetImages(dataset, FLAGS_dataset, detect);
  if (!found.ok()) return Status::Error(FLAGS_dataset + ": " + found.message());
  for (const std::string& w : found->warnings) std::cerr << "warning: " << w << "\n";
  return std::optional<ImageDetectionSummary>(std::move(*found));
}

// The paper's closed form, then the joint refinement seeded from it and
// from the dataset's own seeds (estimation/refine/calibration.h), stopped
// by a signal or once `refused` (the convention check's) is true. Never
// passes on a non-finite estimate as if it were one.
StatusOr<CalibrationRun> Calibrate(const Dataset& dataset, const RefineOptions& options,
                                   const std::function<bool()>& refused) {
  CalibrationOptions calibration;
  calibration.refine = options;
  calibration.search.enabled = FLAGS_search;
  // The lens model by the data (calibration.h), unless the user chose it.
  if (FLAGS_distortion_trial && !NamesDistortion(FLAGS_free) && !NamesDistortion(FLAGS_fix))
    calibration.distortion_trial = {false, false, true, true, true};
  calibration.closed_form.per_view.ransac.should_stop = [stop = app::StopRequested(), refused] {
    return refused() || stop();
  };
  auto run = CalibrateDataset(dataset, calibration);
  if (!run.ok()) return Status::Error(FLAGS_dataset + ": " + run.message());
  if (Status s = CheckEstimate(dataset, run->refine.summary.estimate); !s.ok()) {
    return Status::Error(FLAGS_dataset + ": the refinement gave no usable estimate: " + s.message());
  }
  return run;
}

// DIR/ground_truth.*, when there is one: read once, for the result's
// `errors` and for the report.
StatusOr<std::optional<GroundTruth>> ReadTruth(const Dataset& dataset) {
  if (!FindGroundTruth(FLAGS_dataset)) return std::optional<GroundTruth>();
  auto truth = ReadGroundTruth(FLAGS_dataset, dataset);
  if (!truth.ok()) return truth.status();
  return std::optional<GroundTruth>(std::move(*truth));
}

// What stdout says about the run, before the report's and the files' lines.
std::string RunSummary(const Dataset& dataset, const std::optional<ImageDetectionSummary>& detections,
                       const CalibrationRun& run, const CalibrationResult& result) {
  const RefineSummary& summary = run.refine.summary;
  std::ostringstream out;
  if (detections) {
    out << "images: " << detections->images_detected << " of " << detections->images_total
        << " with the target found (" << detections->reused << " detections reused, "
        << detections->images_left_out << " left out)\n";
  }
  if (!dataset.left_out.empty())
    out << "images left out at import: " << dataset.left_out.size()
        << " (the dataset's left_out; the report lists them)\n";
  out << result.closed_method << ": reprojection RMS " << result.closed_rms_px << " px\n"
      << "refinement started from seed '" << run.refine.seed << "'\n";
  if (!run.distortion_trial.empty()) out << "lens distortion: " << run.distortion_trial << "\n";
  out << "other minima: " << run.search.Describe() << "\n";
  out << "refined: reprojection RMS " << summary.reprojection_rms_px << " px, " << summary.iterations
      << " iterations, " << summary.solve_seconds << " s, " << summary.termination << ", "
      << summary.outliers.size() << " outliers\n";
  if (result.closed_errors && result.refined_errors) {
    const EstimateErrors &a = *result.closed_errors, &b = *result.refined_errors;
    out << "errors vs ground truth (station position RMS m, heading RMS rad, f, S):\n"
        << "  closed form: " << a.position_rms_m << " " << a.heading_rms_rad << " " << a.focal_length << " "
        << a.scale_x << "\n"
        << "  refined: " << b.position_rms_m << " " << b.heading_rms_rad << " " << b.focal_length << " "
        << b.scale_x << "\n";
  }
  return out.str();
}

// --report=DIR (apps/common/report.h), written into its staged folder;
// prints its warnings and returns the line stdout gives it.
StatusOr<std::string> WriteReport(const Dataset& dataset, const CalibrationRun& run,
                                  const CalibrationResult& result, const RefineOptions& options,
                                  const std::optional<GroundTruth>& truth,
                                  const std::optional<ImageDetectionSummary>& detections,
                                  const std::string& extra_markdown, const UncertaintySummary* uncertainty,
                                  app::OutputTransaction* outputs) {
  app::ReportInput in;
  in.uncertainty = uncertainty;
  in.dataset = &dataset;
  in.dataset_dir = FLAGS_dataset;
  in.closed_method = result.closed_method;
  in.closed = result.closed;
  in.closed_rms_px = result.closed_rms_px;
  in.refined = &run.refine;
  in.options = &options;
  in.truth = truth ? &*truth : nullptr;
  in.images_total = detections ? detections->images_total : 0;
  in.images_left_out = detections ? detections->images_left_out : 0;
  if (detections) in.left_out = detections->warnings;
  // The images an importer left out (dataset.yaml left_out) count too.
  if (!dataset.left_out.empty()) {
    if (!detections)
      for (const Observation& o : dataset.observations) in.images_total += !o.image.empty();
    in.images_total += static_cast<int>(dataset.left_out.size());
    in.images_left_out += static_cast<int>(dataset.left_out.size());
    for (const LeftOutImage& l : dataset.left_out)
      in.left_out.push_back(l.image + ": " + l.reason + " (left out at import)");
  }
  in.gnuplot = app::FindGnuplot();
  in.extra_markdown = extra_markdown;
  const auto staged = outputs->StageFolder(FLAGS_report);
  if (!staged.ok()) return Status::Error("--report: " + staged.message());
  auto written = app::WriteCalibrationReport(in, *staged);
  if (!written.ok()) return Status::Error("--report: " + outputs->Describe(written.message()));
  for (const std::string& w : written->warnings) std::cerr << "warning: " << outputs->Describe(w) << "\n";
  std::ostringstream line;
  line.setf(std::ios::fixed);
  line.precision(2);
  line << "report: " << FLAGS_report << "/report.html (" << written->files.size() << " files, " << written->seconds
       << " s)\nverdict: " << written->verdict << "\n";
  return line.str();
}

// The file paths beside the result (FILE's stem + "_camera.yml", the
// exports' "_exports.yaml" and "_exports.urdf"; estimation/refine/exports.h).
std::string Stem() { return FLAGS_out.substr(0, FLAGS_out.find_last_of('.')); }
std::string CameraPath() { return Stem() + "_camera.yml"; }
std::string ExportsYamlPath() { return Stem() + "_exports.yaml"; }
std::string ExportsUrdfPath() { return Stem() + "_exports.urdf"; }
std::string CameraInfoPath() { return Stem() + "_caminfo.yaml"; }
std::string EasyHandeyePath() { return Stem() + "_handeye.yaml"; }

// The convention check (estimation/refine/convention_check.h), computed
// beside the calibration: they only read the dataset, and the check is a
// tenth of a 28-view run. A named mistake sets *refused, which stops the
// calibration at its next poll.
std::future<StatusOr<ConventionCheckSummary>> StartConventionCheck(const Dataset& dataset,
                                                                   std::atomic<bool>* refused) {
  const auto check = [&dataset, refused] {
    auto c = CheckConventions(dataset);
    if (c.ok() && c->mistake_found()) *refused = true;
    return c;
  };
  try {
    return std::async(std::launch::async, check);
  } catch (const std::system_error&) {
    // No thread to be had: the check runs here, before the calibration.
    return std::async(std::launch::deferred, check);
  }
}

// Its outcome: a named mistake refuses (exit 4) with the fix; a bad fit
// with none named is a warning. Returns 0 to go on.
int ConventionsOrRefuse(const Dataset& dataset, const StatusOr<ConventionCheckSummary>& check) {
  if (!check.ok()) {
    std::cerr << app::ProgramName() << ": warning: convention check not run: " << check.message() << "\n";
    return 0;
  }
  if (check->mistake_found()) {
    std::cerr << app::ProgramName() << ": error: " << FLAGS_dataset << ": " << app::DatasetAdvice(*check, dataset)
              << ": " << check->finding << "; nothing written (--check_conventions=false solves as given)"
              << std::endl;
    return app::kExitPoseConvention;
  }
  if (!check->finding.empty()) std::cerr << app::ProgramName() << ": warning: " << check->finding << "\n";
  return 0;
}

// The noise line of stdout: what the sigmas hold at.
std::string NoiseLine(const UncertaintySummary& u) {
  std::ostringstream out;
  out << "pixel noise: " << u.noise.sigma_px << " px ("
      << (u.noise.a_posteriori ? "measured from the residuals; --sigma_px gives it instead"
                               : "as given by --sigma_px")
      << ")";
  if (u.noise.robot_modelled) {
    out << "; robot noise: " << 1e3 * u.noise.robot_sigma_translation_m << " mm, "
        << u.noise.robot_sigma_rotation_rad * 180.0 / M_PI << " deg per view ("
        << (u.noise.robot_estimated ? "estimated beside the pixel noise; --robot_sigma_mm, --robot_sigma_deg give it"
                                    : "as given")
        << ")";
    if (!u.noise.robot_message.empty()) out << " (" << u.noise.robot_message << ")";
    if (u.reweighted_estimate) out << "; the answer is weighted by both (--robot_weights)";
  } else if (!u.noise.robot_message.empty()) {
    out << "; robot noise not modelled: " << u.noise.robot_message;
  }
  out << "; every sigma below holds at " << (u.noise.robot_modelled ? "them" : "it") << "\n";
  if (u.has_resampled) {
    out << "sigmas checked by leaving one of " << u.resampled_views << " views out at a time (jackknife)";
    const PoseSigma& h = u.hand_eye;
    if (h.has_sigma && h.has_resampled) {
      out << ": hand-eye translation sigma (mm) model " << 1e3 * h.translation_sigma_m.x() << ", "
          << 1e3 * h.translation_sigma_m.y() << ", " << 1e3 * h.translation_sigma_m.z() << ", jackknife "
          << 1e3 * h.resampled_translation_sigma_m.x() << ", " << 1e3 * h.resampled_translation_sigma_m.y() << ", "
          << 1e3 * h.resampled_translation_sigma_m.z();
    }
    out << "\n";
  }
  return out.str();
}

// The detection cache beside the result.
std::string DetectionsPath() {
  return (std::filesystem::path(FLAGS_out).parent_path() / "detections.json").string();
}

// Every output is staged, then renamed into place in this order: the
// detection cache, the report, the camera file, the exports, the result (apps/common/
// output_transaction.h); a result on disk means the whole run finished.
int Run() {
  auto settings = ParseOptions();
  if (!settings.ok()) return app::Fail(settings.message());
  const std::string camera_path = CameraPath(), detections_path = DetectionsPath();
  const std::string exports_yaml = ExportsYamlPath(), exports_urdf = ExportsUrdfPath();
  const std::string what = FLAGS_out + " and " + camera_path;
  app::SetInterruptedOutputs(what);
  std::vector<std::string> read_warnings;
  auto dataset = ReadDataset(FLAGS_dataset, {}, &read_warnings);
  if (!dataset.ok()) return app::Fail(dataset.message());
  for (const std::string& w : read_warnings) std::cerr << app::ProgramName() << ": warning: " << w << "\n";
  const bool detects = NeedsDetection(*dataset);

  app::OutputTransaction outputs;
  std::vector<std::string> images;
  for (const Observation& o : dataset->observations) images.push_back(o.image);
  outputs.AddDatasetInputs(FLAGS_dataset, images);
  if (Status s = outputs.Declare(FLAGS_out, "the result"); !s.ok()) return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(camera_path, "the camera file"); !s.ok()) return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(exports_yaml, "the exports"); !s.ok()) return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(exports_urdf, "the exports' URDF"); !s.ok()) return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(CameraInfoPath(), "the camera_info file"); !s.ok())
    return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(EasyHandeyePath(), "the easy_handeye file"); !s.ok())
    return app::Fail("--out: " + s.message());
  if (detects) {
    if (Status s = outputs.Declare(detections_path, "the detection cache"); !s.ok()) {
      return app::Fail("--out: " + s.message());
    }
  }
  if (!FLAGS_report.empty()) {
    if (Status s = outputs.DeclareFolder(FLAGS_report, "the report"); !s.ok()) {
      return app::Fail("--report: " + s.message());
    }
  }

  const auto detections = DetectImages(&*dataset, detections_path);
  if (app::Interrupted()) return app::FailInterrupted(what);
  if (!detections.ok()) return app::Fail(detections.message());

  // The truth before the work, so that a bad ground-truth file is refused
  // at once.
  const auto truth = ReadTruth(*dataset);
  if (!truth.ok()) return app::Fail(truth.message());
  std::atomic<bool> refused{false};
  std::optional<std::future<StatusOr<ConventionCheckSummary>>> conventions;
  if (FLAGS_check_conventions) conventions = StartConventionCheck(*dataset, &refused);
  RefineOptions refine = settings->refine;
  refine.driver.should_stop = [stop = refine.driver.should_stop, &refused] { return refused || (stop && stop()); };
  const auto calibrated = Calibrate(*dataset, refine, [&refused] { return refused.load(); });
  if (conventions) {
    // Joined before any return: the check reads the dataset.
    const StatusOr<ConventionCheckSummary> check = conventions->get();
    if (app::Interrupted()) return app::FailInterrupted(what);
    if (const int code = ConventionsOrRefuse(*dataset, check); code != 0) return code;
  }
  if (app::Interrupted()) return app::FailInterrupted(what);
  if (!calibrated.ok()) return app::Fail(calibrated.message());
  // The sigmas at the measured noise (or the given one), in mm and degrees.
  UncertaintyOptions uncertainty_options;
  if (settings->sigma_given) uncertainty_options.given_sigma_px = FLAGS_sigma_px;
  uncertainty_options.robot = settings->robot;
  // The lens model's own uncertainty, when the data call for a richer one.
  uncertainty_options.model_alternative = calibrated->lens_alternative;
  uncertainty_options.model_alternative_name = calibrated->lens_alternative_name;
  // Other minima the data cannot tell from the answer widen its sigmas.
  for (const AlternativeMinimum& a : calibrated->search.ambiguities)
    uncertainty_options.ambiguous_alternatives.push_back({a.estimate, a.message});
  auto uncertainty = AnalyzeUncertainty(*dataset, calibrated->refine, settings->refine, uncertainty_options);
  if (!uncertainty.ok()) {
    std::cerr << app::ProgramName() << ": warning: no uncertainty: " << uncertainty.message() << "\n";
  }
  // The robot noise in the weights: the weighted answer is the answer
  // (estimation/refine/robot_noise.h), everything below writes it.
  std::optional<CalibrationRun> weighted;
  if (uncertainty.ok() && uncertainty->reweighted_estimate) {
    weighted = *calibrated;
    weighted->refine.summary.estimate = *uncertainty->reweighted_estimate;
  }
  const CalibrationRun* run = weighted ? &*weighted : &*calibrated;
  // An unusable result exits 3 and writes nothing, unless asked for.
  const std::vector<std::string> poor_fit =
      PoorFitReasons(*dataset, run->refine, settings->refine, settings->poor_fit);
  if (!poor_fit.empty() && !FLAGS_allow_poor_fit) {
    std::string why;
    for (const std::string& w : poor_fit) why += (why.empty() ? "" : "; ") + w;
    std::cerr << app::ProgramName() << ": error: " << FLAGS_dataset << ": unusable result: " << why
              << "; nothing written (--allow_poor_fit writes it anyway)" << std::endl;
    return app::kExitPoorFit;
  }

  ResultInput input;
  input.dataset = &*dataset;
  input.dataset_path = FLAGS_dataset;
  input.run = run;
  input.options = &settings->refine;
  input.truth = *truth ? &**truth : nullptr;
  input.uncertainty = uncertainty.ok() ? &*uncertainty : nullptr;
  input.sigma_given = settings->sigma_given;
  if (*detections) {
    const ImageDetectionSummary& d = **detections;
    input.images = ResultImages{d.images_total, d.images_detected, d.images_left_out, d.reused, detections_path};
  }
  auto result = BuildCalibrationResult(input);
  if (!result.ok()) return app::Fail(FLAGS_dataset + ": " + result.message());
  for (const std::string& why : poor_fit) {
    result->warnings.push_back("unusable result (--allow_poor_fit): " + why);
    result->document["warnings"].push_back(result->warnings.back());
  }
  const std::vector<ExportedTransform> exports =
      ExportedTransforms(*dataset, run->refine.summary.estimate, uncertainty.ok() ? &*uncertainty : nullptr,
                         settings->camera_link);
  std::string summary = RunSummary(*dataset, *detections, *run, *result);
  if (uncertainty.ok()) summary += NoiseLine(*uncertainty);
  summary += ExportsSummaryText(exports);

  const auto fail = [&](const std::string& message) {
    if (app::Interrupted()) return app::FailInterrupted(what);
    return app::Fail(outputs.Describe(message));
  };
  if (*detections) {
    if (Status s = outputs.WriteFile(detections_path, (*detections)->cache_json); !s.ok()) return fail(s.message());
  }
  if (!FLAGS_report.empty()) {
    const std::string extra =
        uncertainty.ok() ? UncertaintyMarkdown(*uncertainty, *dataset) + "\n## Exports\n\n```\n" +
                               ExportsSummaryText(exports) + "```\n"
                         : std::string();
    const auto report = WriteReport(*dataset, *run, *result, settings->refine, *truth, *detections, extra,
                                    uncertainty.ok() ? &*uncertainty : nullptr, &outputs);
    if (!report.ok()) return fail(report.message());
    summary += *report;
  }
  if (app::Interrupted()) return app::FailInterrupted(what);
  if (Status s = outputs.WriteFile(camera_path, CameraFileText(run->refine.summary.estimate)); !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.WriteFile(exports_yaml, ResultText(ExportsDocument(exports), ResultFormat::kYaml)); !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.WriteFile(exports_urdf, ExportsUrdf(exports)); !s.ok()) return fail(s.message());
  if (Status s = outputs.WriteFile(CameraInfoPath(), CameraInfoYaml(run->refine.summary.estimate.camera,
                                                                    dataset->robot.frames.camera));
      !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.WriteFile(EasyHandeyePath(),
                                   ResultText(EasyHandeyeDocument(*dataset, exports), ResultFormat::kYaml));
      !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.WriteFile(FLAGS_out, ResultText(result->document, settings->format)); !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.Commit(); !s.ok()) return fail(s.message());
  for (const std::string& w : result->warnings) std::cerr << app::ProgramName() << ": warning: " << w << "\n";
  std::cout << summary << "wrote " << FLAGS_out << ", " << camera_path << ", " << exports_yaml << ", " << exports_urdf
            << ", " << CameraInfoPath() << ", " << EasyHandeyePath() << "\n";
  return 0;
}

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  activecal::app::Init(&argc, &argv,
                       "Joint calibration of camera, hand-eye and station poses.\n"
                       "Usage: activecal_calibrate --dataset=DIR --out=FILE(.json|.yaml)");
  return activecal::Run();
}

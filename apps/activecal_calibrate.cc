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
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include <gflags/gflags.h>

#include "activecal/calibrate_job.h"
#include "activecal/calibrate_settings.h"
#include "apps/common/app.h"
#include "apps/common/convention_advice.h"
#include "apps/common/exit_codes.h"
#include "apps/common/interrupt.h"
#include "apps/common/output_transaction.h"
#include "apps/common/progress.h"
#include "apps/common/user_stderr.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/detection/image_detection.h"
#include "estimation/refine/calibration.h"
#include "estimation/refine/convention_check.h"
#include "estimation/refine/exports.h"
#include "estimation/refine/result.h"
#include "estimation/refine/uncertainty.h"
#include "estimation/report/plot.h"
#include "estimation/report/report.h"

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
                          "(estimation/report/report.h)");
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

// What the flags ask for: the result's format and the job
// (activecal/calibrate_job.h), through the public API's options, which hold
// the same values (activecal/calibrate_settings.h).
struct Settings {
  ResultPaths paths;  // --out and the files beside it
  CalibrateJobOptions job;
};

// Errors name the flag.
StatusOr<Settings> ParseOptions(const std::string& detections_path) {
  if (FLAGS_dataset.empty()) return Status::Error("--dataset: missing (a dataset folder is required)");
  if (FLAGS_out.empty()) return Status::Error("--out: missing (a result file is required)");
  Settings settings;
  const auto paths = ResultPathsFor(FLAGS_out);
  if (!paths.ok()) return Status::Error("--out: '" + FLAGS_out + "' " + paths.message());
  settings.paths = *paths;
  const auto given = [](const char* flag) { return !gflags::GetCommandLineFlagInfoOrDie(flag).is_default; };
  api::CalibrateOptions o;
  // Given: the sigmas hold at it (0 is not "measured" on the command line).
  if (given("sigma_px")) {
    if (!(FLAGS_sigma_px > 0.0)) return Status::Error("sigma_px must be a positive number");
    o.sigma_px = FLAGS_sigma_px;
  }
  o.free = FLAGS_free;
  o.fix = FLAGS_fix;
  o.loss = FLAGS_loss;
  o.loss_scale_px = FLAGS_loss_scale_px;
  o.robot_noise = FLAGS_robot_noise;
  // A robot sigma given on the command line must be a number >= 0 (the
  // API reads a negative one as "estimate").
  const auto robot_sigma = [&given](const char* flag, double value, double* field) -> Status {
    if (!given(flag)) return Status::Ok();
    if (!(value >= 0.0) || !std::isfinite(value))
      return Status::Error(std::string("--") + flag + ": must be a finite number >= 0, got " + std::to_string(value));
    *field = value;
    return Status::Ok();
  };
  if (Status s = robot_sigma("robot_sigma_mm", FLAGS_robot_sigma_mm, &o.robot_sigma_mm); !s.ok()) return s;
  if (Status s = robot_sigma("robot_sigma_deg", FLAGS_robot_sigma_deg, &o.robot_sigma_deg); !s.ok()) return s;
  o.robot_weights = FLAGS_robot_weights;
  o.jackknife = FLAGS_jackknife;
  o.search = FLAGS_search;
  o.distortion_trial = FLAGS_distortion_trial;
  o.check_conventions = FLAGS_check_conventions;
  o.fix_unobservable = FLAGS_fix_unobservable;
  o.allow_poor_fit = FLAGS_allow_poor_fit;
  o.max_rms_px = FLAGS_max_rms_px;
  o.max_outlier_fraction = FLAGS_max_outlier_fraction;
  o.max_iterations = FLAGS_max_iterations;
  o.threads = FLAGS_threads;
  o.odometry_sigma_xy_m = FLAGS_odometry_sigma_xy_m;
  o.odometry_sigma_theta_rad = FLAGS_odometry_sigma_theta_rad;
  o.floor_sigma_m = FLAGS_floor_sigma_m;
  o.floor_sigma_rad = FLAGS_floor_sigma_rad;
  o.floor_height_m = FLAGS_floor_height_m;
  o.camera_link = FLAGS_camera_link;
  o.camera_link_from_optical = FLAGS_camera_link_from_optical;
  o.should_stop = app::StopRequested();
  auto job = JobOptionsFrom(o, "--");
  if (!job.ok()) return job.status();
  settings.job = std::move(*job);
  settings.job.detections_cache_path = detections_path;
  settings.job.label = FLAGS_dataset;
  return settings;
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

// --report=DIR (estimation/report/report.h), written into its staged folder;
// prints its warnings and returns the line stdout gives it.
StatusOr<std::string> WriteReport(const CalibrateJob& job, const GroundTruth* truth,
                                  app::OutputTransaction* outputs) {
  report::ReportInput in = JobReportInput(job, FLAGS_dataset, truth);
  in.gnuplot = report::FindGnuplot();
  in.should_stop = app::StopRequested();
  const auto staged = outputs->StageFolder(FLAGS_report);
  if (!staged.ok()) return Status::Error("--report: " + staged.message());
  auto written = report::WriteCalibrationReport(in, *staged);
  if (!written.ok()) return Status::Error("--report: " + outputs->Describe(written.message()));
  for (const std::string& w : written->warnings) std::cerr << "warning: " << outputs->Describe(w) << "\n";
  std::ostringstream line;
  line.setf(std::ios::fixed);
  line.precision(2);
  line << "report: " << FLAGS_report << "/report.html (" << written->files.size() << " files, " << written->seconds
       << " s)\nverdict: " << written->verdict << "\n";
  return line.str();
}

// Its outcome: a named mistake refuses (exit 4) with the fix; a bad fit
// with none named is a warning. Returns 0 to go on.
int ConventionsOrRefuse(const Dataset& dataset, const CalibrateJob& job) {
  const ConventionsOutcome outcome = DescribeConventions(job);
  if (!outcome.refusal.empty()) {
    std::cerr << app::ProgramName() << ": error: " << FLAGS_dataset << ": " << app::DatasetAdvice(*job.conventions, dataset)
              << ": " << outcome.refusal << "; nothing written (--check_conventions=false solves as given)"
              << std::endl;
    return app::kExitPoseConvention;
  }
  if (!outcome.warning.empty()) std::cerr << app::ProgramName() << ": warning: " << outcome.warning << "\n";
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
  const std::string detections_path = DetectionsPath();
  auto settings = ParseOptions(detections_path);
  if (!settings.ok()) return app::Fail(settings.message());
  const ResultPaths& paths = settings->paths;
  const std::string what = paths.result + " and " + paths.camera;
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
  if (Status s = outputs.Declare(paths.result, "the result"); !s.ok()) return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(paths.camera, "the camera file"); !s.ok()) return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(paths.exports_yaml, "the exports"); !s.ok()) return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(paths.exports_urdf, "the exports' URDF"); !s.ok()) return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(paths.camera_info, "the camera_info file"); !s.ok())
    return app::Fail("--out: " + s.message());
  if (Status s = outputs.Declare(paths.easy_handeye, "the easy_handeye file"); !s.ok())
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

  CalibrateJobOptions& job_options = settings->job;
  // Images n / N and the time, on a terminal only.
  app::Progress progress("activecal_calibrate", isatty(app::UserStderrFd()) != 1, "images");
  job_options.detection_progress = [&progress](int done, int total) { progress.Update(done, total); };
  auto detections = DetectJobImages(&*dataset, FLAGS_dataset, job_options);
  job_options.detection_progress = nullptr;
  if (detections.ok() && *detections && (*detections)->images_total > 0)
    progress.Finish((*detections)->images_total, (*detections)->images_total);
  if (app::Interrupted()) return app::FailInterrupted(what);
  if (!detections.ok()) return app::Fail(detections.message());
  if (*detections)
    for (const std::string& w : (*detections)->warnings) std::cerr << "warning: " << w << "\n";

  // The truth before the work, so that a bad ground-truth file is refused
  // at once.
  const auto truth = ReadTruth(*dataset);
  if (!truth.ok()) return app::Fail(truth.message());
  auto solved = SolveJob(std::move(*dataset), std::move(*detections), FLAGS_dataset, job_options,
                         *truth ? &**truth : nullptr);
  if (app::Interrupted()) return app::FailInterrupted(what);
  if (solved.ok()) {
    if (const int code = ConventionsOrRefuse((*solved)->dataset, **solved); code != 0) return code;
  }
  if (!solved.ok()) return app::Fail(solved.message());
  const CalibrateJob& job = **solved;
  if (!job.error.empty()) return app::Fail(job.error);
  if (!job.uncertainty)
    std::cerr << app::ProgramName() << ": warning: no uncertainty: " << job.uncertainty_message << "\n";
  const CalibrationRun* run = &job.run;
  const std::optional<UncertaintySummary>& uncertainty = job.uncertainty;
  // An unusable result exits 3 and writes nothing, unless asked for.
  if (!job.poor_fit.empty() && !FLAGS_allow_poor_fit) {
    std::string why;
    for (const std::string& w : job.poor_fit) why += (why.empty() ? "" : "; ") + w;
    std::cerr << app::ProgramName() << ": error: " << FLAGS_dataset << ": unusable result: " << why
              << "; nothing written (--allow_poor_fit writes it anyway)" << std::endl;
    return app::kExitPoorFit;
  }
  if (!job.result)
    return app::Fail(job.result_message.empty() ? FLAGS_dataset + ": the result could not be built"
                                                : job.result_message);
  const CalibrationResult* result = &*job.result;
  const Dataset* dataset_used = &job.dataset;
  const std::optional<ImageDetectionSummary>& found = job.detections;
  const std::vector<ExportedTransform>& exports = job.exports;
  std::string summary = RunSummary(*dataset_used, found, *run, *result);
  if (uncertainty) summary += NoiseLine(*uncertainty);
  summary += ExportsSummaryText(exports);

  const auto fail = [&](const std::string& message) {
    if (app::Interrupted()) return app::FailInterrupted(what);
    return app::Fail(outputs.Describe(message));
  };
  if (found) {
    if (Status s = outputs.WriteFile(detections_path, found->cache_json); !s.ok()) return fail(s.message());
  }
  if (!FLAGS_report.empty()) {
    const auto report = WriteReport(job, *truth ? &**truth : nullptr, &outputs);
    if (!report.ok()) return fail(report.message());
    summary += *report;
  }
  if (app::Interrupted()) return app::FailInterrupted(what);
  if (Status s = outputs.WriteFile(paths.camera, CameraFileText(run->refine.summary.estimate)); !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.WriteFile(paths.exports_yaml, ResultText(ExportsDocument(exports), ResultFormat::kYaml)); !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.WriteFile(paths.exports_urdf, ExportsUrdf(exports)); !s.ok()) return fail(s.message());
  if (Status s = outputs.WriteFile(paths.camera_info, CameraInfoYaml(run->refine.summary.estimate.camera,
                                                                    dataset_used->robot.frames.camera));
      !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.WriteFile(paths.easy_handeye,
                                   ResultText(EasyHandeyeDocument(*dataset_used, exports), ResultFormat::kYaml));
      !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.WriteFile(paths.result, ResultText(result->document, paths.format)); !s.ok()) {
    return fail(s.message());
  }
  if (Status s = outputs.Commit(); !s.ok()) return fail(s.message());
  for (const std::string& w : result->warnings) std::cerr << app::ProgramName() << ": warning: " << w << "\n";
  std::cout << summary << "wrote " << paths.result << ", " << paths.camera << ", " << paths.exports_yaml << ", "
            << paths.exports_urdf << ", " << paths.camera_info << ", " << paths.easy_handeye << "\n";
  return 0;
}

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  activecal::app::Help help;
  help.usage =
      "Joint calibration of camera, hand-eye and station poses: the closed form of the whole chain, one\n"
      "refinement from it, the search for other minima, the uncertainty (pixel and robot noise, checked by a\n"
      "jackknife), the report and the exports.\n"
      "Usage: activecal_calibrate --dataset=DIR --out=FILE(.json|.yaml)";
  help.groups = {
      {"input and output", {"dataset", "out", "report", "camera_link", "camera_link_from_optical"}},
      {"what is estimated", {"free", "fix", "fix_unobservable", "distortion_trial", "search"}},
      {"noise and uncertainty",
       {"sigma_px", "robot_noise", "robot_sigma_mm", "robot_sigma_deg", "robot_weights", "jackknife"}},
      {"robust fitting and checks",
       {"loss", "loss_scale_px", "check_conventions", "allow_poor_fit", "max_rms_px", "max_outlier_fraction"}},
      {"priors (mobile bases)",
       {"odometry_sigma_xy_m", "odometry_sigma_theta_rad", "floor_sigma_m", "floor_sigma_rad", "floor_height_m"}},
      {"solver", {"max_iterations", "threads"}},
  };
  help.examples = {
      "# the bundled corridor (the paper's mobile base), with a report to open in a browser",
      "activecal_calibrate --dataset=datasets/corridor --out=/tmp/corridor/result.yaml --report=/tmp/corridor/report",
      "# a user's imported robot, the pixel noise stated, the hand-eye also to the driver's camera_link",
      "activecal_calibrate --dataset=my_robot --out=my_robot/result.json --sigma_px=0.3 --camera_link=camera_link",
  };
  help.exit_codes = {
      "3  the refined fit is unusable (RMS above --max_rms_px, or too many outliers); --allow_poor_fit writes it",
      "4  the robot's poses fit the images only read another way (inverted, transposed, mm, the other setup): "
      "the message names the flag",
  };
  activecal::app::Init(&argc, &argv, help);
  return activecal::Run();
}

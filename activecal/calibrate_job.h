// The main job on one dataset, as activecal_calibrate runs it and as the
// public API (activecal/activecal.h) and the Python module run it: the same
// code, so that a calibration from arrays and the program on the same data
// agree to the last digit.
//
//   1. DetectJobImages: an image dataset's target detected
//      (estimation/detection/image_detection.h), the cache read when given.
//   2. SolveJob: the convention check (estimation/refine/convention_check.h)
//      beside the calibration (estimation/refine/calibration.h: the closed
//      form of the whole chain, then one refinement from it), the
//      uncertainty (estimation/refine/uncertainty.h), the unusable-result
//      test (PoorFitReasons), the activecal-result/1 document
//      (estimation/refine/result.h) and the exports
//      (estimation/refine/exports.h).
//
// Nothing here writes a file or reads a flag: the program stages and writes
// the outputs (apps/common/output_transaction.h), the API hands them back.
#ifndef ACTIVECAL_ACTIVECAL_CALIBRATE_JOB_H_
#define ACTIVECAL_ACTIVECAL_CALIBRATE_JOB_H_

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/detection/image_detection.h"
#include "estimation/refine/calibration.h"
#include "estimation/refine/convention_check.h"
#include "estimation/refine/exports.h"
#include "estimation/refine/options.h"
#include "estimation/refine/result.h"
#include "estimation/refine/robot_noise.h"
#include "estimation/refine/uncertainty.h"
#include "estimation/report/report.h"
#include "geometry/status.h"

namespace activecal {

struct CalibrateJobOptions {
  // The refinement (activecal_calibrate: ProgramDefaultOptions with its
  // flags applied).
  RefineOptions refine = ProgramDefaultOptions();
  // The pixel noise the sigmas hold at; absent: measured from the residuals.
  std::optional<double> given_sigma_px;
  // The robot's pose error in the sigmas (robot_noise.h): modelled and
  // estimated by default, checked by the jackknife.
  RobotNoiseOptions robot;
  // Thresholds past which the result is unusable (exit 3 in the program).
  PoorFitOptions poor_fit;
  // The search for other minima along the stations' weakest axes
  // (global_search.h).
  bool search = true;
  // The distortion coefficients (k1, k2, p1, p2, k3) the lens trial frees
  // after the refinement (CalibrationOptions::distortion_trial); none: off.
  // activecal_calibrate frees p1, p2, k3 unless the user names distortion.
  std::array<bool, 5> distortion_trial = {false, false, false, false, false};
  // The convention check before solving: a named mistake refuses.
  bool check_conventions = true;
  // The optional camera_link export (exports.h).
  CameraLinkExport camera_link;
  // Detection: the cache to read (empty: none), threads (0: every core,
  // app::ThreadsFromFlag).
  std::string detections_cache_path;
  int detection_threads = 0;
  // After each image detected: images done, total (a progress bar).
  std::function<void(int done, int total)> detection_progress;
  // Polled by every long step; true ends the job early (an error).
  std::function<bool()> should_stop;
  // How an unusable result's warning names the way to keep it anyway.
  std::string allow_poor_fit_name = "--allow_poor_fit";
  // Names the dataset at the front of error messages (its folder).
  std::string label;

  Status Validate() const;
};

enum class JobOutcome {
  kDone,                // a usable result
  kPoorFit,             // ran, but the fit says the result is unusable (poor_fit)
  kConventionRefused,   // the robot's poses fit only read another way (conventions)
};

struct CalibrateJob {
  CalibrateJob() = default;
  CalibrateJob(const CalibrateJob&) = delete;  // `result` points into `run`
  CalibrateJob& operator=(const CalibrateJob&) = delete;

  JobOutcome outcome = JobOutcome::kDone;
  // Set when the calibration itself failed (the refinement could not run
  // or gave no usable estimate): the error, prefixed with the label. The
  // convention check's outcome is kept beside it, for the user.
  std::string error;
  // Why the result could not be built, when it could not (an unusable fit
  // whose document failed too).
  std::string result_message;
  RefineOptions options;  // the refinement's, as run (its stop predicate cleared)
  Dataset dataset;  // as calibrated (detections filled in)
  std::optional<ImageDetectionSummary> detections;
  // The convention check, when it ran (conventions_message says why not).
  std::optional<ConventionCheckSummary> conventions;
  std::string conventions_message;
  // The answer: the refinement from the closed form (or the weighted one,
  // RobotNoiseOptions::reweight).
  CalibrationRun run;
  std::optional<UncertaintySummary> uncertainty;
  std::string uncertainty_message;  // why none, when none
  std::vector<std::string> poor_fit;  // why unusable; empty when usable
  // Built unless the convention check refused; with the poor-fit reasons
  // among its warnings when outcome is kPoorFit.
  std::optional<CalibrationResult> result;
  std::vector<ExportedTransform> exports;
};

// Step 1: detects an image dataset's target (a no-op, returning none, for a
// dataset that gives its features). Prefixes errors with options.label.
StatusOr<std::optional<ImageDetectionSummary>> DetectJobImages(Dataset* dataset, const std::string& dataset_dir,
                                                               const CalibrateJobOptions& options);

// Step 2, on the detected dataset: `truth` optional (the result's errors).
// Errors: invalid options, a result that cannot be built. A calibration
// that fails comes back as a job with `error` set, so that the convention
// check's findings still reach the user.
StatusOr<std::unique_ptr<CalibrateJob>> SolveJob(Dataset dataset, std::optional<ImageDetectionSummary> detections,
                                                 const std::string& dataset_dir, const CalibrateJobOptions& options,
                                                 const GroundTruth* truth = nullptr);

// The report's input for a job with a result (estimation/report/
// report.h): the images left out at detection and at import, the
// uncertainty's Markdown and the exports as its extra sections. Points into
// `job` (and `truth`, may be null); gnuplot and the stop predicate are the
// caller's.
report::ReportInput JobReportInput(const CalibrateJob& job, const std::string& dataset_dir,
                                   const GroundTruth* truth);

// The convention check's outcome in the words the program and the API both
// print. `refusal`: set when it named a mistake (its finding; each caller
// adds its own advice). `warning`: else, a bad fit's finding with no mistake
// named, or why the check did not run; empty when all was well.
struct ConventionsOutcome {
  std::string refusal, warning;
};
ConventionsOutcome DescribeConventions(const CalibrateJob& job);

// The files one calibration writes, named from the result's path: the
// result (.json: JSON, .yaml or .yml: YAML) and beside it the result's stem
// + "_camera.yml" (OpenCV FileStorage), "_exports.yaml" and "_exports.urdf"
// (exports.h), "_caminfo.yaml" (ROS camera_info) and "_handeye.yaml"
// (easy_handeye). activecal_calibrate's --out and the API's WriteResult.
struct ResultPaths {
  ResultFormat format = ResultFormat::kYaml;
  std::string result, camera, exports_yaml, exports_urdf, camera_info, easy_handeye;
};
// Error ("must end in .json or .yaml", the caller names the path): a path
// that ends in none of .json, .yaml, .yml.
StatusOr<ResultPaths> ResultPathsFor(const std::string& result_path);

// Both steps.
StatusOr<std::unique_ptr<CalibrateJob>> RunCalibrateJob(Dataset dataset, const std::string& dataset_dir,
                                                        const CalibrateJobOptions& options,
                                                        const GroundTruth* truth = nullptr);

}  // namespace activecal

#endif  // ACTIVECAL_ACTIVECAL_CALIBRATE_JOB_H_

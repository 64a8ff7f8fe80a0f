#include "activecal/calibrate_job.h"

#include <atomic>
#include <future>
#include <system_error>
#include <utility>

#include <glog/logging.h>

#include "activecal/options_flags.h"
#include "estimation/dataset/estimate.h"

namespace activecal {
namespace {

std::string Prefixed(const CalibrateJobOptions& options, const std::string& message) {
  return options.label.empty() ? message : options.label + ": " + message;
}

// The convention check, computed beside the calibration: both only read the
// dataset, and the check is a tenth of a 28-view run. A named mistake sets
// *refused, which stops the calibration at its next poll.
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
    // No thread to be had: the check runs when it is joined, after the
    // calibration (which it then cannot stop early).
    return std::async(std::launch::deferred, check);
  }
}

// The closed form, then the refinement from it (calibration.h), stopped by
// the caller or once `refused` is true. Never passes on a non-finite
// estimate as if it were one.
StatusOr<CalibrationRun> Calibrate(const Dataset& dataset, const CalibrateJobOptions& options,
                                   const std::atomic<bool>& refused) {
  CalibrationOptions calibration;
  calibration.refine = options.refine;
  const std::function<bool()> stop = options.refine.driver.should_stop;
  calibration.refine.driver.should_stop = [stop, &refused] { return refused.load() || (stop && stop()); };
  calibration.search.enabled = options.search;
  calibration.distortion_trial = options.distortion_trial;
  calibration.closed_form.per_view.ransac.should_stop = [stop = options.should_stop, &refused] {
    return refused.load() || (stop && stop());
  };
  auto run = CalibrateDataset(dataset, calibration);
  if (!run.ok()) return Status::Error(Prefixed(options, run.message()));
  if (Status s = CheckEstimate(dataset, run->refine.summary.estimate); !s.ok())
    return Status::Error(Prefixed(options, "the refinement gave no usable estimate: " + s.message()));
  return run;
}

}  // namespace

Status CalibrateJobOptions::Validate() const {
  if (given_sigma_px && !(*given_sigma_px > 0.0 && *given_sigma_px <= 1e6))
    return Status::Error("sigma_px: must be a positive number of pixels");
  if (Status s = poor_fit.Validate(); !s.ok()) return s;
  if (detection_threads < 0 || detection_threads > 256)
    return Status::Error("threads: must be in [0, 256] (0: every core)");
  return refine.Validate();
}

StatusOr<std::optional<ImageDetectionSummary>> DetectJobImages(Dataset* dataset, const std::string& dataset_dir,
                                                               const CalibrateJobOptions& options) {
  if (!NeedsDetection(*dataset)) return std::optional<ImageDetectionSummary>();
  ImageDetectionOptions detect;
  detect.cache_path = options.detections_cache_path;
  detect.write_cache = false;
  detect.should_stop = options.should_stop;
  detect.threads = app::ThreadsFromFlag(options.detection_threads);
  detect.progress = options.detection_progress;
  auto found = DetectDatasetImages(dataset, dataset_dir, detect);
  if (!found.ok()) return Status::Error(Prefixed(options, found.message()));
  return std::optional<ImageDetectionSummary>(std::move(*found));
}

StatusOr<std::unique_ptr<CalibrateJob>> SolveJob(Dataset dataset, std::optional<ImageDetectionSummary> detections,
                                                 const std::string& dataset_dir, const CalibrateJobOptions& options,
                                                 const GroundTruth* truth) {
  if (Status s = options.Validate(); !s.ok()) return s;
  auto job = std::make_unique<CalibrateJob>();
  job->options = options.refine;
  // The caller's predicate may capture what does not outlive this call.
  job->options.driver.should_stop = nullptr;
  job->dataset = std::move(dataset);
  job->detections = std::move(detections);
  const Dataset& d = job->dataset;

  std::atomic<bool> refused{false};
  std::optional<std::future<StatusOr<ConventionCheckSummary>>> conventions;
  if (options.check_conventions) conventions = StartConventionCheck(d, &refused);
  auto calibrated = Calibrate(d, options, refused);
  if (conventions) {
    // Joined before any return: the check reads the dataset.
    StatusOr<ConventionCheckSummary> check = conventions->get();
    if (!check.ok()) {
      job->conventions_message = check.message();
    } else {
      job->conventions = std::move(*check);
      if (job->conventions->mistake_found()) {
        job->outcome = JobOutcome::kConventionRefused;
        return job;
      }
    }
  }
  if (!calibrated.ok()) {
    job->error = calibrated.message();
    return job;
  }

  // The sigmas at the measured noise (or the given one).
  UncertaintyOptions uncertainty_options;
  uncertainty_options.given_sigma_px = options.given_sigma_px;
  uncertainty_options.robot = options.robot;
  // The lens model's own uncertainty, when the data call for a richer one.
  uncertainty_options.model_alternative = calibrated->lens_alternative;
  uncertainty_options.model_alternative_name = calibrated->lens_alternative_name;
  // Other minima the data cannot tell from the answer widen its sigmas.
  for (const AlternativeMinimum& a : calibrated->search.ambiguities)
    uncertainty_options.ambiguous_alternatives.push_back({a.estimate, a.message});
  auto uncertainty = AnalyzeUncertainty(d, calibrated->refine, options.refine, uncertainty_options);
  if (uncertainty.ok()) {
    job->uncertainty = std::move(*uncertainty);
  } else {
    job->uncertainty_message = uncertainty.message();
  }
  job->run = std::move(*calibrated);
  // The robot noise in the weights: the weighted answer is the answer
  // (estimation/refine/robot_noise.h).
  if (job->uncertainty && job->uncertainty->reweighted_estimate)
    job->run.refine.summary.estimate = *job->uncertainty->reweighted_estimate;

  job->poor_fit = PoorFitReasons(d, job->run.refine, options.refine, options.poor_fit);
  if (!job->poor_fit.empty()) job->outcome = JobOutcome::kPoorFit;

  ResultInput input;
  input.dataset = &d;
  input.dataset_path = dataset_dir;
  input.run = &job->run;
  input.options = &job->options;
  input.truth = truth;
  input.uncertainty = job->uncertainty ? &*job->uncertainty : nullptr;
  input.sigma_given = options.given_sigma_px.has_value();
  if (job->detections) {
    const ImageDetectionSummary& s = *job->detections;
    input.images = ResultImages{s.images_total, s.images_detected, s.images_left_out, s.reused,
                                options.detections_cache_path};
  }
  auto result = BuildCalibrationResult(input);
  if (!result.ok()) {
    // An unusable fit is reported as such before anything else.
    job->result_message = Prefixed(options, result.message());
    if (job->outcome == JobOutcome::kPoorFit) return job;
    return Status::Error(job->result_message);
  }
  job->result = std::move(*result);
  for (const std::string& why : job->poor_fit) {
    job->result->warnings.push_back("unusable result (" + options.allow_poor_fit_name + "): " + why);
    job->result->document["warnings"].push_back(job->result->warnings.back());
  }
  job->exports = ExportedTransforms(d, job->run.refine.summary.estimate,
                                    job->uncertainty ? &*job->uncertainty : nullptr, options.camera_link);
  return job;
}

report::ReportInput JobReportInput(const CalibrateJob& job, const std::string& dataset_dir,
                                   const GroundTruth* truth) {
  CHECK(job.result) << "JobReportInput: a job without a result";
  const Dataset& dataset = job.dataset;
  const std::optional<ImageDetectionSummary>& detections = job.detections;
  report::ReportInput in;
  in.uncertainty = job.uncertainty ? &*job.uncertainty : nullptr;
  in.dataset = &dataset;
  in.dataset_dir = dataset_dir;
  in.closed_method = job.result->closed_method;
  in.closed = job.result->closed;
  in.closed_rms_px = job.result->closed_rms_px;
  in.refined = &job.run.refine;
  in.options = &job.options;
  in.truth = truth;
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
  if (job.uncertainty)
    in.extra_markdown = UncertaintyMarkdown(*job.uncertainty, dataset) + "\n## Exports\n\n```\n" +
                        ExportsSummaryText(job.exports) + "```\n";
  return in;
}

ConventionsOutcome DescribeConventions(const CalibrateJob& job) {
  ConventionsOutcome out;
  if (!job.conventions) {
    if (!job.conventions_message.empty()) out.warning = "convention check not run: " + job.conventions_message;
  } else if (job.conventions->mistake_found()) {
    out.refusal = job.conventions->finding;
  } else {
    out.warning = job.conventions->finding;
  }
  return out;
}

StatusOr<ResultPaths> ResultPathsFor(const std::string& result_path) {
  const auto ends_with = [&](const std::string& suffix) {
    return result_path.size() >= suffix.size() &&
           result_path.compare(result_path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  ResultPaths paths;
  if (ends_with(".json")) {
    paths.format = ResultFormat::kJson;
  } else if (!ends_with(".yaml") && !ends_with(".yml")) {
    return Status::Error("must end in .json or .yaml");
  }
  const std::string stem = result_path.substr(0, result_path.find_last_of('.'));
  paths.result = result_path;
  paths.camera = stem + "_camera.yml";
  paths.exports_yaml = stem + "_exports.yaml";
  paths.exports_urdf = stem + "_exports.urdf";
  paths.camera_info = stem + "_caminfo.yaml";
  paths.easy_handeye = stem + "_handeye.yaml";
  return paths;
}

StatusOr<std::unique_ptr<CalibrateJob>> RunCalibrateJob(Dataset dataset, const std::string& dataset_dir,
                                                        const CalibrateJobOptions& options,
                                                        const GroundTruth* truth) {
  auto detections = DetectJobImages(&dataset, dataset_dir, options);
  if (!detections.ok()) return detections.status();
  return SolveJob(std::move(dataset), std::move(*detections), dataset_dir, options, truth);
}

}  // namespace activecal

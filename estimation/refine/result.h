// The result of a calibration as activecal_calibrate writes it: the
// `format: activecal-result/1` document (datasets/FORMAT.md, "Result and plan
// files"), the warnings that go into it, and the OpenCV camera file
// (camera_matrix, distortion_coefficients; cv::FileStorage) written beside
// it. The program reads the inputs and writes the files; what they hold is
// decided here.
#ifndef ACTIVECAL_ESTIMATION_REFINE_RESULT_H_
#define ACTIVECAL_ESTIMATION_REFINE_RESULT_H_

#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "estimation/refine/calibration.h"
#include "estimation/refine/options.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/uncertainty.h"
#include "geometry/status.h"

namespace activecal {

// An image dataset's detection counts, the `images` block. Plain numbers
// (estimation/detection/image_detection.h ImageDetectionSummary's), since
// the refinement does not depend on the detectors.
struct ResultImages {
  int total = 0;     // observations that asked for detection
  int detected = 0;  // of which the target was found
  int left_out = 0;  // of which it was not
  int reused = 0;    // detections taken from the cache
  std::string detections_path;  // the detections.json cache
};

struct ResultInput {
  const Dataset* dataset = nullptr;  // as calibrated (detections filled in)
  std::string dataset_path;          // written under `dataset`, as given
  const CalibrationRun* run = nullptr;
  // The refinement's options: sigma_px for the misfit warning, and the
  // problem on which a seed's reprojection RMS is evaluated.
  const RefineOptions* options = nullptr;
  const GroundTruth* truth = nullptr;  // optional: `errors`
  std::optional<ResultImages> images;  // image datasets: `images`
  // Optional: the a-posteriori sigmas in mm and degrees, the per-image
  // table and the correlations (`refined.uncertainty`, `refined.per_image`).
  const UncertaintySummary* uncertainty = nullptr;
  // Whether the noise was given (--sigma_px): only then is a reprojection
  // RMS far above it a warning.
  bool sigma_given = true;
};

// When a refined result is unusable: the thresholds a result must meet to
// be written without --allow_poor_fit (activecal_calibrate's exit code 3,
// README "Reading the result").
struct PoorFitOptions {
  double max_rms_px = 10.0;            // reprojection RMS above this: unusable
  double max_outlier_fraction = 0.5;   // more features than this above 4 sigma_px: unusable

  Status Validate() const;
};
// Why the result is unusable, one line per reason; empty when it is not.
// Under a robust loss only the outlier fraction counts (the RMS then holds
// the outliers the loss discounted).
std::vector<std::string> PoorFitReasons(const Dataset& dataset, const RefineResult& result,
                                        const RefineOptions& options, const PoorFitOptions& poor_fit);

struct CalibrationResult {
  // What the `closed_form` section holds: the paper's closed form when it
  // succeeded, otherwise the seed the refinement started from (`method`
  // says which). Points into the input's run.
  const CalibrationEstimate* closed = nullptr;
  std::string closed_method;
  // The closed form's own RMS through the whole chain, or a seed's on the
  // refinement's problem without robust losses, px.
  double closed_rms_px = 0.0;
  // Both methods against the ground truth, when one was given.
  std::optional<EstimateErrors> closed_errors, refined_errors;
  std::vector<std::string> warnings;  // CalibrationWarnings, also under `warnings`
  YAML::Node document;                // activecal-result/1
};

// The document and what goes into it. Errors: an incomplete input (the
// refinement's winning seed not among the run's seeds).
StatusOr<CalibrationResult> BuildCalibrationResult(const ResultInput& input);

// Why a refinement that has the data against it should not be trusted
// (degenerate data gets a result with a warning, or a refusal): parameters
// fixed as unobservable, no convergence, a reprojection RMS far above
// sigma_px, many outliers, a rank-deficient Jacobian. One line each.
// `sigma_given`: whether sigma_px was the user's (a reprojection RMS far
// above a default sigma says nothing).
std::vector<std::string> CalibrationWarnings(const Dataset& dataset, const RefineResult& result,
                                             double sigma_px, bool sigma_given = true);

enum class ResultFormat { kYaml, kJson };
// The document as file text: YAML with 17 significant digits, or JSON
// (estimation/io/json_emit.h); ends in a newline.
std::string ResultText(const YAML::Node& document, ResultFormat format);

// The OpenCV camera file of an estimate: image_width, image_height,
// camera_matrix and distortion_coefficients (5, OpenCV's order), as
// cv::FileStorage writes YAML.
std::string CameraFileText(const CalibrationEstimate& estimate);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_RESULT_H_

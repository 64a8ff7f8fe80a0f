// activecal_calibrate --report=DIR: a report a person reads instead of the
// result file (datasets/FORMAT.md, "Result and plan files").
//
//   DIR/report.html          the page to open: at the top the verdict (good /
//                            check these images / unusable, and why) and the
//                            answer (hand-eye as 4x4, quaternion, roll-pitch-
//                            yaw and mm, intrinsics, stations, each with its
//                            sigma in mm / deg / px), then every figure below,
//                            the images that stand out, every sigma. One
//                            self-contained page: CSS inline, no script, no
//                            network; the figures are the PNGs beside it
//                            (estimation/report/report_html.h)
//   DIR/report.md            the same numbers as Markdown
//   DIR/scene_oblique.png    the landmark, the world axes, every station (3-sigma
//   DIR/scene_top.png        ellipses) and camera pose, closed form, refined and
//                            truth in their own colours (the paper's Figs. 8-9)
//   DIR/residual_vectors.png every feature's residual over the image, scaled
//   DIR/image_rms.png        per-image RMS, flagged images marked
//   DIR/residuals_<kind>.png histogram of the residuals per feature type
//                            (point, segment, conic), px
//   DIR/stations.png         closed form against refined per station
//   DIR/overlays/obs_NNN.png for observations with an image: the image with
//                            the detected features (green), the refined
//                            model (red), the residuals scaled (yellow, with a
//                            scale bar) and magnified insets of the worst
//                            feature and of the landmark
//   DIR/cameras.ply          the same scene as the 3-D views, for any viewer
//
// Every file is written atomically (WriteFileAtomically), and the pages link
// only files that were written whole. A missing gnuplot leaves the figures
// out with a warning, as for the experiment plots; everything else is still
// written.
#ifndef ACTIVECAL_ESTIMATION_REPORT_REPORT_H_
#define ACTIVECAL_ESTIMATION_REPORT_REPORT_H_

#include <functional>
#include <string>
#include <vector>

#include "estimation/refine/refine.h"
#include "estimation/refine/problem.h"
#include "estimation/refine/uncertainty.h"
#include "estimation/dataset/dataset.h"
#include "geometry/status.h"

namespace activecal::report {

// How the report judges the run (estimation/report/report_model.h: the verdict).
struct ReportOptions {
  // An image stands out when its reprojection RMS is above this many times
  // the median image's...
  double image_rms_over_median = 2.5;
  // ...and above this many sigma_px (an image within the assumed noise never
  // does), or when it holds an outlier feature.
  double image_rms_over_sigma = 2.0;
  // Unusable: a reprojection RMS above this many sigma_px (the model does not
  // describe the data; result.h warns from 3)...
  double unusable_rms_over_sigma = 10.0;
  // ...or more than this fraction of the features outliers.
  double unusable_outlier_fraction = 0.5;
  // ...or a station whose position sigma exceeds this fraction of its
  // distance to the landmark (a degenerate solution: every feature on one
  // pixel gives sigmas of metres; CredibleResult already doubts from 3 %).
  double unusable_station_sigma_fraction = 0.5;
  // A refined station farther than this many of its own sigmas from the
  // ground truth (when there is one) is named.
  double truth_error_over_sigma = 5.0;
  // Residual vectors are drawn this long (px on the picture) at the 95th
  // percentile residual, as a fraction of the image diagonal.
  double vector_length_of_diagonal = 0.02;

  Status Validate() const;
};

struct ReportInput {
  const Dataset* dataset = nullptr;  // as calibrated (detections filled in)
  std::string dataset_dir;           // images are relative to it
  std::string closed_method;         // what the closed_form section holds
  const CalibrationEstimate* closed = nullptr;
  double closed_rms_px = 0.0;
  const RefineResult* refined = nullptr;
  const RefineOptions* options = nullptr;  // the refinement's (sigmas)
  const GroundTruth* truth = nullptr;      // optional
  // The result file's uncertainty block (refined.uncertainty): when given,
  // every sigma on the page, report.md and the figures is read from it,
  // never recomputed, so that the page and the file agree to the digit.
  const UncertaintySummary* uncertainty = nullptr;
  int images_total = 0, images_left_out = 0;  // image datasets
  std::vector<std::string> left_out;          // one line per image left out, with why
  std::string gnuplot;                     // FindGnuplot(); empty: no figures
  std::function<bool()> should_stop;       // ends gnuplot when true (may be empty)
  ReportOptions report;
  // Sections the program adds after the camera table, Markdown (the
  // a-posteriori uncertainty in mm and degrees, estimation/refine/uncertainty.h).
  std::string extra_markdown;
};

struct ReportSummary {
  std::vector<std::string> files;     // written, relative to the report folder
  std::vector<std::string> warnings;  // figures not drawn, images not readable
  std::string verdict;                // the page's verdict line
  double seconds = 0.0;               // wall time spent writing the report
};

// Writes the report into `dir` (created). Errors: invalid options, the folder
// cannot be made or report.html / report.md / cameras.ply cannot be written.
StatusOr<ReportSummary> WriteCalibrationReport(const ReportInput& input, const std::string& dir);

}  // namespace activecal::report

#endif  // ACTIVECAL_ESTIMATION_REPORT_REPORT_H_

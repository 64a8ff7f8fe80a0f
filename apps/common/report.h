// activecal_calibrate --report=DIR: a report a person reads instead of the
// result file (datasets/FORMAT.md, "Result and plan files").
//
//   DIR/report.md           what was calibrated; the closed form against the
//                           refinement per station and for the camera and the
//                           hand-eye transform, with the refinement's sigmas
//                           (and the errors against ground truth when known)
//   DIR/scene_oblique.png   the landmark, the world frame, every station's base
//   DIR/scene_top.png       and every camera pose as a pyramid (the paper's
//                           Figs. 8-9), from two viewpoints
//   DIR/residuals_<kind>.png histogram of the refined residuals per feature
//                           type (point, segment, conic), px
//   DIR/overlays/obs_NNN.png for observations with an image: the image with
//                           the detected features (green) and the refined
//                           model's reprojection (red), and a magnified inset
//   DIR/cameras.ply         the same scene as the 3-D views, for any viewer
//
// A missing gnuplot leaves the PNG figures out with a warning, as for the
// experiment plots; everything else is still written.
#ifndef ACTIVECAL_APPS_COMMON_REPORT_H_
#define ACTIVECAL_APPS_COMMON_REPORT_H_

#include <string>
#include <vector>

#include "estimation/refine/refine.h"
#include "estimation/refine/problem.h"
#include "estimation/dataset/dataset.h"
#include "geometry/status.h"

namespace activecal::app {

struct ReportInput {
  const Dataset* dataset = nullptr;  // as calibrated (detections filled in)
  std::string dataset_dir;           // images are relative to it
  std::string closed_method;         // what the closed_form section holds
  const CalibrationEstimate* closed = nullptr;
  double closed_rms_px = 0.0;
  const RefineResult* refined = nullptr;
  const RefineOptions* options = nullptr;  // the refinement's (sigmas)
  const GroundTruth* truth = nullptr;      // optional
  int images_total = 0, images_left_out = 0;  // image datasets
  std::string gnuplot;                     // FindGnuplot(); empty: no figures
  // Sections the program adds after the camera table, Markdown (the
  // a-posteriori uncertainty in mm and degrees, estimation/refine/uncertainty.h).
  std::string extra_markdown;
};

struct ReportSummary {
  std::vector<std::string> files;     // written, relative to the report folder
  std::vector<std::string> warnings;  // figures not drawn, images not readable
};

// Writes the report into `dir` (created). Errors: the folder cannot be made
// or report.md / cameras.ply cannot be written.
StatusOr<ReportSummary> WriteCalibrationReport(const ReportInput& input, const std::string& dir);

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_REPORT_H_

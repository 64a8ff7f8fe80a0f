// The calibration report's figures (estimation/report/report.h) as gnuplot
// programs (estimation/report/plot.h FigureSpec): each with a title, axes labelled
// with their units and a legend entry for every colour that means something.
//
//   scene_oblique.png     the 3-D scene (estimation/report/report_scene.h) seen from
//                         above and aside, equal axes, the view fitted to it
//   scene_top.png         the same from above, equal axes
//   residual_vectors.png  every feature's residual over the image frame,
//                         magnified by one factor, with a scale bar
//   image_rms.png         reprojection RMS per image, flagged images marked
//   residuals_<kind>.png  histogram per feature type beside the normal
//                         density of the assumed sigma_px
//   stations_position.png closed form against refined per station (distance,
//   stations_rotation.png and rotation), with the refined sigma and the
//                         truth's errors when known
#ifndef ACTIVECAL_ESTIMATION_REPORT_REPORT_FIGURES_H_
#define ACTIVECAL_ESTIMATION_REPORT_REPORT_FIGURES_H_

#include <vector>

#include "estimation/report/plot.h"
#include "estimation/report/report_model.h"
#include "estimation/report/report_scene.h"

namespace activecal::report {

std::vector<FigureSpec> ReportFigures(const ReportModel& model, const Scene& scene);

}  // namespace activecal::report

#endif  // ACTIVECAL_ESTIMATION_REPORT_REPORT_FIGURES_H_

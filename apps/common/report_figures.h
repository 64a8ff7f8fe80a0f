// The calibration report's figures (apps/common/report.h) as gnuplot
// programs (apps/common/plot.h FigureSpec): each with a title, axes labelled
// with their units and a legend entry for every colour that means something.
//
//   scene_oblique.png     the 3-D scene (apps/common/report_scene.h) seen from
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
#ifndef ACTIVECAL_APPS_COMMON_REPORT_FIGURES_H_
#define ACTIVECAL_APPS_COMMON_REPORT_FIGURES_H_

#include <vector>

#include "apps/common/plot.h"
#include "apps/common/report_model.h"
#include "apps/common/report_scene.h"

namespace activecal::app {

std::vector<FigureSpec> ReportFigures(const ReportModel& model, const Scene& scene);

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_REPORT_FIGURES_H_

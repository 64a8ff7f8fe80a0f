// One observation's image as the report shows it (estimation/report/report.h,
// overlays/obs_NNN.png): the detected features (green), the refined model
// projected with the full camera model (red), every residual magnified by
// the report's one factor (yellow arrows, with a scale bar), outlier features
// ringed, and magnified insets of the worst feature and, when it is small in
// the image, of the whole landmark. A strip below the image names the image,
// its RMS and why it stands out, and says what each colour is.
#ifndef ACTIVECAL_ESTIMATION_REPORT_REPORT_OVERLAY_H_
#define ACTIVECAL_ESTIMATION_REPORT_REPORT_OVERLAY_H_

#include <string>
#include <vector>

#include "estimation/report/report.h"
#include "estimation/report/report_model.h"
#include "geometry/status.h"

namespace activecal::report {

// The overlay of observation `observation` as PNG file bytes. `features`
// indexes the model's features of that observation. Errors: the image cannot
// be read (the message names the file).
StatusOr<std::string> RenderOverlay(const ReportInput& input, const ReportModel& model, size_t observation,
                                    const std::vector<int>& features);

}  // namespace activecal::report

#endif  // ACTIVECAL_ESTIMATION_REPORT_REPORT_OVERLAY_H_

// The public API's CalibrateOptions (activecal/activecal.h: the values of
// activecal_calibrate's flags, with its defaults) as the job's options
// (activecal/calibrate_job.h). The program and the API both go through
// JobOptionsFrom, so that the same values mean the same calibration.
#ifndef ACTIVECAL_ACTIVECAL_CALIBRATE_SETTINGS_H_
#define ACTIVECAL_ACTIVECAL_CALIBRATE_SETTINGS_H_

#include <string>

#include "activecal/activecal.h"
#include "activecal/calibrate_job.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

// `prefix` goes before a field's name in an error: "--" in the program
// (the field names are its flags' names), "" in the API.
StatusOr<CalibrateJobOptions> JobOptionsFrom(const api::CalibrateOptions& options, const std::string& prefix);

// camera_link_from_optical: "rep103" (REP 103's link_from_optical), or
// seven numbers x y z qx qy qz qw (m), as `tf2_echo LINK OPTICAL` prints.
StatusOr<Rigid3d> LinkFromOptical(const std::string& text);

// Whether a --free / --fix list names distortion or one coefficient.
bool NamesDistortion(const std::string& list);

}  // namespace activecal

#endif  // ACTIVECAL_ACTIVECAL_CALIBRATE_SETTINGS_H_

// The programs' exit codes beyond 0 (success) and 1 (an error: bad input,
// one line on stderr, nothing written), documented in the README
// ("Reading the result"), so that scripts can tell a result that ran but must not be
// used from a failure. 130 and 143 (interrupted) are apps/common/interrupt.h's.
#ifndef ACTIVECAL_APPS_COMMON_EXIT_CODES_H_
#define ACTIVECAL_APPS_COMMON_EXIT_CODES_H_

namespace activecal::app {

// activecal_calibrate: the refinement ran but its reprojection RMS or
// outlier fraction says the result is unusable (estimation/refine/result.h
// PoorFitReasons); nothing is written unless --allow_poor_fit.
inline constexpr int kExitPoorFit = 3;

// activecal_import, activecal_calibrate: the robot's poses fit the images
// only when read another way (inverted, transposed, in mm, the other setup;
// estimation/refine/convention_check.h); the message names the flag that
// fixes it; nothing is written (--check_conventions=false skips the check).
// activecal_import also when the target reads clearly better described
// otherwise (rows and cols swapped, squares counted, another ChArUco
// dictionary; estimation/detection/folder_import.h check_target).
inline constexpr int kExitPoseConvention = 4;

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_EXIT_CODES_H_

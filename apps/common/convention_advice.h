// What to tell a user when the convention check (estimation/refine/
// convention_check.h) names a mistake: the activecal_import flag that reads
// the poses the way they fit, or, for a dataset already written, what to
// change in it.
#ifndef ACTIVECAL_APPS_COMMON_CONVENTION_ADVICE_H_
#define ACTIVECAL_APPS_COMMON_CONVENTION_ADVICE_H_

#include <string>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/pose_formats.h"
#include "estimation/refine/convention_check.h"

namespace activecal::app {

// How activecal_import read the poses, to name the flags that change it.
struct ImportReading {
  PoseDirection poses_are = PoseDirection::kBaseFromHand;
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  bool millimetres = false;
  bool transposed = false;
  // The poses are joint angles (the arm's forward kinematics): the flags for
  // written poses do not apply, the arm's description and the angle unit do.
  bool from_joints = false;
};

// "poses look like hand_from_base: pass --poses_are=hand_from_base".
std::string ImportAdvice(const ConventionCheckSummary& check, const ImportReading& reading);

// For activecal_calibrate on a written dataset: the import flag, or the
// change to make in the dataset's observations.
std::string DatasetAdvice(const ConventionCheckSummary& check, const Dataset& dataset);

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_CONVENTION_ADVICE_H_

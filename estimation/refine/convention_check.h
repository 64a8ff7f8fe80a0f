// The convention check run before solving: when the robot's poses and the
// images do not fit through the chain (eqs. 6-8), try the usual mistakes and
// name the one that fits. The mistakes, as readings of every observation's
// base_from_hand B = (R, t):
//
//   inverted            B^-1: the poses are hand_from_base (or the setup is
//                       the other one: eye-to-hand data read as eye-in-hand
//                       give the same chain, see below)
//   transposed          (R^T, t): rotations written column by column; and
//   transposed_inverse  the same on B^-1 (B' = (transposed B^-1)^-1), for
//                       poses written the other way round (hand_from_base, or
//                       an eye-to-hand dataset's chain read backwards)
//   millimetres         (R, t / 1000): poses in mm read as metres
//   metres              (R, 1000 t): poses in metres read as mm
//   inverted_millimetres B^-1 in mm
//   joints_in_degrees   joint angles q * pi / 180 (datasets with joints whose
//                       angles exceed 2 pi)
//   reread              the importer's numbers read another way: angles in
//                       another order or unit, a rotation vector for angles,
//                       the quaternion's other order (PoseReread)
//
// Each reading is judged by the closed form's whole-chain reprojection RMS
// (BestClosedForm, estimation/refine/calibration.h) with a fair hand-eye
// for that reading: the views' target poses come from one
// cv::calibrateCamera, and each reading's hand-eye and base pose from
// cv::calibrateRobotWorldHandEye (Shah) on its poses, so that a wrong
// nominal hand-eye does not make the right reading look wrong. A reading is
// named when it fits `improvement` times better than the poses as given
// and under `good_fit_px`. All of it runs on every view's points thinned to
// 24 spread over the image (convention_check.cc): the readings differ by
// hundreds of pixels, so the RMS it reports is the thinned points'.
//
// Inverted poses and a swapped setup are one chain (eye-to-hand's chain is
// the eye-in-hand one read backwards, estimation/detection/folder_import.h),
// told apart by what the fitted chain says physically: a camera on the hand
// sits closer to the hand than the target does to the base; a fixed camera
// sits farther from the base than the target (on the hand) from the hand.
#ifndef ACTIVECAL_ESTIMATION_REFINE_CONVENTION_CHECK_H_
#define ACTIVECAL_ESTIMATION_REFINE_CONVENTION_CHECK_H_

#include <limits>
#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/pose_formats.h"
#include "geometry/status.h"

namespace activecal {

enum class PoseReading {
  kAsGiven,
  kInverted,
  kTransposed,
  kTransposedInverse,
  kMillimetres,
  kMetres,
  kInvertedMillimetres,
  kJointsInDegrees,
  kReread,  // the importer's numbers read another way (PoseReread, pose_formats.h)
};
const char* PoseReadingName(PoseReading reading);  // "as_given", "inverted", ...

// The dataset with every observation's pose (or joint angles) read as
// `reading` says.
Dataset WithPoseReading(const Dataset& dataset, PoseReading reading);

// What the named reading means for the user.
enum class ConventionFix {
  kNone,
  kPoseDirection,     // the poses are the other direction (hand_from_base <-> base_from_hand)
  kSetup,             // the setup is the other one (eye_in_hand <-> eye_to_hand)
  kTransposed,        // the rotations are transposed
  kMillimetres,       // the translations are in mm, not m
  kMetres,            // the translations are in m, not mm
  kDirectionAndMillimetres,
  kJointsInDegrees,
  kReread,            // the numbers read another way (ConventionCheckSummary::reread_flags)
};

struct ConventionCheckOptions {
  // Below this closed-form RMS (px) the poses as given fit: nothing is tried.
  double bad_fit_px = 5.0;
  // A reading is named when its RMS is this many times lower than as given
  // and below good_fit_px.
  double improvement = 4.0;
  double good_fit_px = 20.0;
  // Try every reading even when the poses fit (reports, tests).
  bool always_try = false;
  // Views given to cv::calibrateCamera for the target poses (evenly picked;
  // its cost grows with the cube of the views).
  int max_calibration_views = 20;

  Status Validate() const;
};

struct ConventionTrial {
  PoseReading reading = PoseReading::kAsGiven;
  bool ok = false;  // the closed form ran
  double rms_px = std::numeric_limits<double>::infinity();
  std::string message;  // why it did not run
  int reread = -1;      // kReread: the index of the PoseReread tried
  // The reading's hand-eye (our hand_from_camera) and first station, as
  // the robot-world hand-eye gave them.
  Rigid3d hand_from_camera;
  Rigid3d world_from_base;
};

struct ConventionCheckSummary {
  // Whether the check applies: observations give base_from_hand poses (a
  // station with at least 3 of them), or joints.
  bool applicable = false;
  std::string not_applicable;  // why not
  bool tried = false;          // the poses as given fit badly (or always_try)
  std::vector<ConventionTrial> trials;  // the poses as given first
  ConventionFix fix = ConventionFix::kNone;
  PoseReading reading = PoseReading::kAsGiven;  // the reading that fits, when fix != kNone
  // In words: what fits and how well, e.g. "the poses fit when inverted
  // (closed-form RMS 0.9 px, as given 455 px); the camera is then 0.08 m
  // from the hand and the target 0.6 m from the base: ...".
  std::string finding;
  // kReread: the flags that read the numbers the way that fits.
  std::string reread_flags;

  double as_given_rms_px() const { return trials.empty() ? 0.0 : trials.front().rms_px; }
  bool mistake_found() const { return fix != ConventionFix::kNone; }
};

// `rereads` are further readings of the importer's numbers (another angle
// order or unit, rotation kind, quaternion order), tried beside the usual
// mistakes when the poses fit badly as given; each holds one base_from_hand
// per observation.
StatusOr<ConventionCheckSummary> CheckConventions(const Dataset& dataset,
                                                  const ConventionCheckOptions& options = {},
                                                  const std::vector<PoseReread>& rereads = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_CONVENTION_CHECK_H_

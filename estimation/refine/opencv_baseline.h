// The OpenCV baseline: what a user would do today with OpenCV alone on the
// same observations, reported beside the closed form and the refinement.
//
//  1. cv::calibrateCamera over all views (point features only: OpenCV has no
//     line correspondences), starting from the dataset's nominal camera;
//  2. the per-view target poses it returns (camera_from_landmark);
//  3. per station, cv::calibrateRobotWorldHandEye (Shah or Li) with those
//     poses and the arm's base_from_hand, giving landmark_from_base and
//     camera_from_hand for that station;
//  4. hand_from_camera = chordal mean over stations; each station's base
//     pose recomputed from its views with that mean (eq. 6), averaged and,
//     for planar bases, projected onto the floor.
// A station with fewer than 3 usable views, or views with fewer than 4
// points, is reported in the Summary and left out.
#ifndef ACTIVECAL_ESTIMATION_REFINE_OPENCV_BASELINE_H_
#define ACTIVECAL_ESTIMATION_REFINE_OPENCV_BASELINE_H_

#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "geometry/status.h"

namespace activecal {

struct OpenCvBaselineOptions {
  // Hold the distortion at its nominal value (the refinement's default too).
  bool fix_distortion = true;
  // Hold the principal point at its nominal value.
  bool fix_principal_point = false;
  // Robot-world hand-eye method: false = Shah (Kronecker), true = Li (dual quaternions).
  bool use_li_method = false;
  // calibrateCamera's termination: iterations and epsilon (OpenCV's
  // defaults are 30 and DBL_EPSILON).
  int max_iterations = 30;
  double epsilon = 1e-10;

  Status Validate() const {
    if (max_iterations < 1) return Status::Error("max_iterations must be at least 1");
    if (!(epsilon > 0.0)) return Status::Error("epsilon must be positive");
    return Status::Ok();
  }
};

struct OpenCvBaselineSummary {
  Camera camera;
  double reprojection_rms_px = 0.0;  // calibrateCamera's RMS
  Rigid3d hand_from_camera;
  std::vector<Rigid3d> world_from_base;  // per station (identity when left out)
  std::vector<Pose2d> stations;          // planar projection of world_from_base
  std::vector<bool> station_ok;          // false: too few usable views
  std::vector<int> views_used;           // observation indices given to OpenCV
  double seconds = 0.0;
  std::vector<std::string> warnings;
};

// Runs the pipeline above. Fails with a message when fewer than 3 views are
// usable overall or OpenCV throws (the message carries OpenCV's reason).
StatusOr<OpenCvBaselineSummary> RunOpenCvBaseline(const Dataset& dataset,
                                                  const OpenCvBaselineOptions& options = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_OPENCV_BASELINE_H_

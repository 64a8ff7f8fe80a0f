// Closed-form seeds for a whole dataset (Jin, Park and Lee, section 4 and
// eq. 6): the starting point of the joint refinement.
//
//  1. Every observation alone: camera pose (and f, S) from its segments and
//     points by the line solver (estimation/closed_form/line_solver.h, eqs. 16-26),
//     optionally inside RANSAC; world_from_camera = world_from_landmark *
//     inverse(camera_from_landmark).
//  2. f and S: medians over the views that gave them (robust means). With
//     `resolve_with_median_intrinsics` every view is solved again with f and
//     S known, so that all poses share one camera.
//  3. Every station: world_from_base = world_from_camera *
//     inverse(base_from_hand * hand_from_camera) (eq. 6 inverted, with the
//     NOMINAL hand_from_camera of the dataset), averaged over the station's
//     views (chordal mean, estimation via MeanPose); a planar base is
//     projected to (x, y, theta) on the floor. Beyond the paper, a robust
//     pick per station (robust_station_choice) is offered as a second seed.
//
// Pixels are undistorted with the dataset's nominal camera before solving.
// The seed never reads ground truth.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_CLOSED_FORM_SEED_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_CLOSED_FORM_SEED_H_

#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "estimation/closed_form/line_solver.h"
#include "estimation/closed_form/ransac.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct ClosedFormOptions {
  LineSolverOptions solver;    // estimate_intrinsics = true: f and S from every view
  bool use_ransac = true;      // per-view RANSAC over segments and points
  RansacOptions ransac = [] {  // 3 px inlier threshold, fixed seed
    RansacOptions o;
    o.inlier_threshold_px = 3.0;
    return o;
  }();
  // Add the line through every pair of observed points (eqs. 16-17) when
  // solving without RANSAC (RANSAC makes them from its samples itself).
  bool lines_from_points = true;
  // Solve every view again with the median f and S as known intrinsics.
  bool resolve_with_median_intrinsics = true;
  // Beyond the paper, a second set of stations for seeding
  // (ClosedFormSeed::robust_world_from_base; the stations themselves stay
  // the paper's mean): per station the candidate that predicts the most of
  // the station's views (landmark in front of the camera) and then has the
  // least median, over them, of the view's reprojection RMS through the
  // chain, among the means of its m best views (ranked by that same score
  // of each view's own eq. (6) pose), m = 1 .. all, when it predicts more
  // views or its median is under half the plain mean's (otherwise the mean
  // of all). At range a single view's rotation can be far off (a small
  // planar landmark barely constrains it, and the two mirror poses of a
  // planar target are near-equal), and one such view drags the mean with
  // it, often until the landmark is behind the camera in the others, and
  // the refinement must refuse the seed. false: not computed.
  bool robust_station_choice = true;
  // A station with no successful view takes its odometry when allowed;
  // otherwise the seed fails naming the station.
  bool allow_odometry_fallback = true;

  Status Validate() const;
};

// One observation's closed form.
struct ViewSeed {
  int observation = 0;
  int station = 0;
  LineSolverStatus status = LineSolverStatus::kOk;
  std::string message;               // why it failed, empty when ok
  Rigid3d world_from_camera;         // valid when ok()
  double focal_length = 0.0;         // this view's own f (0 when not estimated)
  double scale_x = 0.0;              // this view's own S (0 when not estimated)
  double reprojection_rms_px = 0.0;  // of the view's own solution, px
  int num_lines = 0;                 // segments used
  int num_points = 0;                // points used
  int num_inliers = 0;               // lines + points kept (RANSAC)
  bool ok() const { return status == LineSolverStatus::kOk; }
};

struct StationSeed {
  Rigid3d world_from_base;  // the paper's mean over the station's views (eq. 6)
  Pose2d pose;            // planar projection of world_from_base (planar bases)
  // ClosedFormOptions::robust_station_choice's pick (= world_from_base when
  // not asked for or when the mean was kept).
  Rigid3d robust_world_from_base;
  bool robust_differs = false;
  int num_views = 0;      // views averaged
  bool from_odometry = false;  // no view succeeded: the odometry guess
};

struct ClosedFormSeed {
  Camera camera;              // nominal camera with f and S replaced by the view medians
  bool intrinsics_estimated = false;  // false: no view gave f, S; nominal kept
  Rigid3d hand_from_camera;   // nominal (the dataset's), used in eq. 6
  std::vector<StationSeed> stations;      // one per dataset station
  std::vector<Rigid3d> world_from_base;   // = stations[k].world_from_base
  std::vector<Pose2d> planar_stations;    // = stations[k].pose
  std::vector<Rigid3d> robust_world_from_base;  // = stations[k].robust_world_from_base
  bool robust_differs = false;                  // some station's robust pick is not its mean
  std::vector<Rigid3d> world_from_camera; // per observation (identity where the view failed)
  std::vector<ViewSeed> views;            // per observation
  std::vector<int> failed_views;          // observation indices whose view failed
  // RMS over every point and segment end of the dataset, predicted through
  // the chain world_from_base * base_from_hand * hand_from_camera, px.
  double reprojection_rms_px = 0.0;
};

// Steps 1 and 2 alone: every view's closed form (f and S per view unless the
// options say known, their medians, every view again with them known), no
// stations (seed.stations and world_from_base stay empty). Fails for invalid
// options or a dataset without observations; views that fail are listed.
StatusOr<ClosedFormSeed> SolveViewsClosedForm(const Dataset& dataset, const ClosedFormOptions& options = {});

// Fails (with a message) for invalid options, when no view can be solved, or
// when a station has no solvable view and no usable odometry.
StatusOr<ClosedFormSeed> SeedFromClosedForm(const Dataset& dataset, const ClosedFormOptions& options = {});

// The closed form as a full estimate: its camera and stations, the dataset's
// nominal hand_from_camera, landmark and zero joint offsets.
CalibrationEstimate EstimateFromClosedForm(const Dataset& dataset, const ClosedFormSeed& seed);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_CLOSED_FORM_SEED_H_

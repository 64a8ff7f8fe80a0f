// The closed form of the whole chain: every quantity the refinement
// estimates (intrinsics, hand_from_camera, every station's base pose), from
// all views together, with no iteration on the full problem.
//
//  1. Every view alone: the paper's line/point solution (eqs. 9-26,
//     closed_form_seed.h) and, for round objects, the conic solution
//     (eqs. 27-29, conic_views.h), whose circle candidates the view's other
//     objects disambiguate.
//  2. Intrinsics candidates: the nominal camera; the medians of the views'
//     own f and S (the paper's); for planar landmarks the multi-homography
//     solution (Zhang 2000, planar_intrinsics.h) where the views determine it.
//  3. For each candidate, every view's pose with those intrinsics known; the
//     hand-eye transform from the relative motions within each station,
//     pooled over stations (AX = XB, hand_eye.h), or the nominal one where
//     the motions do not determine it (named in `notes`).
//  4. Every station: the paper's mean of the views' eq. (6) poses, and the
//     pose solved linearly from ALL its postures at once (station_pose.h:
//     the postures form one generalized camera through the arm).
//  5. Every combination is a full estimate with the same parameters; the one
//     whose whole chain reprojects best over all views wins
//     (chain_residuals.h). Where no candidate's f is determined by the views
//     (far from a small landmark every view is nearly affine), f is then
//     searched along one dimension, each step closed form: the generalized
//     stations re-solved and the chain re-evaluated.
//     Steps 2-5 run a second time from the first pass's intrinsics, so
//     that the views' poses and the hand-eye follow the f found.
//     Cost: the combinations are scored, and f searched, on each view's
//     points thinned to 24 spread over the image (point_thinning.h; a pose
//     has 6 degrees of freedom), and the best four scored again on every
//     feature before the choice, so a 400-corner board costs little more
//     than a 24-corner one; the searches from the best two run on
//     `threads` threads with the same result for any count.
//  6. Optionally the radial distortion k1, k2 by linear least squares at the
//     chain's predictions (Zhang 2000, sec. 3.3), then steps 3-5 once more
//     on the pixels undistorted with it.
// Pixels are undistorted with the dataset's nominal camera until step 6.
// Never reads ground truth.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_CHAIN_CLOSED_FORM_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_CHAIN_CLOSED_FORM_H_

#include <string>
#include <vector>

#include "estimation/closed_form/closed_form_seed.h"
#include "estimation/closed_form/hand_eye.h"
#include "estimation/closed_form/planar_intrinsics.h"
#include "estimation/closed_form/station_pose.h"
#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "geometry/status.h"

namespace activecal {

struct ChainClosedFormOptions {
  ClosedFormOptions per_view;  // the paper's per-view solution (RANSAC etc.)
  HandEyeOptions hand_eye;
  PlanarIntrinsicsOptions planar_intrinsics;
  StationPoseOptions station;
  // Step 5's one-dimensional search of f: over [nominal / r, nominal * r],
  // by Brent's method (minimize_1d.h) from the current f, at most
  // focal_search_evaluations evaluations (each solves the views, hand-eye and
  // stations again), stopping once the minimum is bracketed to about
  // 4 x search_tolerance x the range (the range: log r for f,
  // center_search_px for the centre). 1e-5: the last bracket of the 25-step
  // golden section this replaced (3.2e-5 of the range).
  bool search_focal_length = true;
  double focal_search_range = 1.5;
  int focal_search_evaluations = 25;
  double search_tolerance = 1e-5;
  // Then cx and cy the same way (within +- center_search_px), and f again.
  bool search_principal_point = true;
  double center_search_px = 15.0;
  // Steps 2-5 run this many times, each pass from the previous pass's
  // intrinsics (a fixed count: the views' poses and the hand-eye then follow
  // the f the search found).
  int passes = 2;
  // No later pass where the first pass's winner is the planar homographies'
  // intrinsics unmoved by step 5's search, on views of more points than the
  // search uses (kSearchPointsPerView, 24): a later pass exists to let the
  // views, hand-eye and stations follow a searched f or centre, and Zhang's
  // f, S and centre from every point of every view are what the search's
  // thinned profiles could not improve. On the 28-view 24 x 17 chessboard
  // the later pass never improved and cost a quarter of the calibration.
  // Every other winner keeps its later passes (on the round scenario's
  // 4-point views the homographies' intrinsics win unmoved and a later pass
  // does improve them).
  bool later_pass_only_after_search = true;
  // No search of step 5 either where the best combination (rescored on
  // every feature) takes the planar homographies' intrinsics (Zhang's, or
  // their principal point with another candidate's f) and the views
  // were thinned for the searches (more than 24 points a view): for the
  // same reason, the searches' thinned profiles do not improve Zhang's
  // intrinsics from every point, and the refinement starts from the
  // combination either way. On the 28-view 24 x 17 chessboard the searches
  // were half of the closed form and its result is the same without them,
  // with and without the distortion pass. Off: every pass searches.
  bool search_only_off_homographies = true;
  // Step 6 (k1, k2); off by default because the refinement keeps the
  // distortion fixed by default, at the seed's value.
  bool estimate_distortion = false;
  // Parameters held at the dataset's nominal values (the refinement keeps
  // them fixed, so its start must carry the nominal values, not estimates):
  // no candidate or search changes them.
  bool hold_focal_length = false;
  bool hold_scale_x = false;
  bool hold_principal_point = false;
  bool hold_hand_from_camera = false;
  // Also fill ChainClosedForm::views with the paper's per-view solution at
  // the winner's intrinsics (RANSAC over every feature of every view: on a
  // 400-corner board as costly as the rest of the closed form). The chain
  // itself never needs it: views with points are posed by PnP.
  bool paper_views = false;
  // Threads for step 5's searches from the best few combinations (each on
  // its own thread; results identical for any count).
  int threads = 1;
  Status Validate() const;
};

// One combination of step 5 and its whole-chain RMS.
struct ChainVariant {
  std::string intrinsics;  // "nominal", "view medians", "planar homographies (fx, fy, cx, cy)", ...
  std::string hand_eye;    // "nominal", "AX = XB"
  std::string stations;    // "view mean", "all postures"
  bool ok = false;
  std::string message;     // why it failed
  double rms_px = 0.0;
  int unpredictable = 0;
  // rms_px and unpredictable over each view's points thinned to a few
  // spread over the image (the candidates not among the best few); false:
  // over every feature.
  bool thinned = false;
};

struct ChainClosedForm {
  CalibrationEstimate estimate;  // intrinsics, hand_from_camera, stations (dataset's landmark)
  double reprojection_rms_px = 0.0;  // the whole chain over every feature
  int unpredictable_features = 0;
  std::string intrinsics_source, hand_eye_source, stations_source;  // the winner's
  // Whether step 5's search moved the winner's intrinsics (the pass's
  // winner is a searched combination, not one of its candidates).
  bool intrinsics_searched = false;
  // Whether a pass of the winner's left step 5's searches out
  // (ChainClosedFormOptions::search_only_off_homographies).
  bool search_skipped = false;
  // Whether the candidates were scored and searched on each view's points
  // thinned to kSearchPointsPerView (views with more points).
  bool views_thinned = false;
  // Passes of steps 2-5 run (ChainClosedFormOptions::passes, fewer where a
  // later pass was skipped; step 6's pass not counted).
  int passes_run = 1;
  // What the data could not determine and kept its nominal value, in words.
  std::vector<std::string> notes;
  std::vector<ChainVariant> variants;  // every combination tried
  HandEyeSolution hand_eye;            // the winner's AX = XB solution, when used
  // The paper's per-view solution with the winner's intrinsics: each view's
  // status and pose, the failed views (line/point views; stations empty).
  // Solved for every view only with options.paper_views; otherwise it holds
  // the views the chain itself needed the paper's solution for (no PnP
  // pose), if any.
  ClosedFormSeed views;
};

// Fails (with a message) for invalid options or when no view can be solved.
StatusOr<ChainClosedForm> SolveChainClosedForm(const Dataset& dataset, const ChainClosedFormOptions& options = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_CHAIN_CLOSED_FORM_H_

// Closed-form camera pose and intrinsics from 2-D/3-D line and point
// correspondences: Jin, Park and Lee, "Pose Determination of a Mobile-Task
// Robot Using an Active Calibration of the Landmark", section 4, eqs. (9)-(26).
//
// Model. R, t = camera_from_landmark (p_camera = R p_landmark + t). With the
// image centre (cx, cy) and pixel pitch (dx, dy) known (nominal), the metric
// image coordinates relative to the centre are
//
//   x' = (u - cx) dx = S f X/Z,    y' = (v - cy) dy = f Y/Z          (eqs. 1-5)
//
// so (x', y', 1) ~ K~ (R p + t) with K~ = diag(S, 1, 1/f) (up to the factor
// f). An image line n (n . (x', y', 1) = 0 on the line, eqs. 10, 16) is the
// image of a 3-D line with point p0 and direction d (eqs. 9, 17) when
//
//   n^T K~ R d = 0                  (the direction constraint, eqs. 18-20)
//   n^T K~ (R p0 + t) = 0           (the point constraint, used for t)
//
// Mapping to the paper. Let M = K~ R = diag(S, 1, 1/f) R. The paper's
// 9-vector (S r1, r2, r3/f, S r4, r5, r6/f, S r7, r8, r9/f) of eq. (20) is
// M stored column-major (Eigen's default), i.e. the paper's r1..r9 are the
// entries of our R read column by column: r1 = R(0,0), r2 = R(1,0),
// r3 = R(2,0), r4 = R(0,1), r5 = R(1,1), ..., r9 = R(2,2). (The paper's R is
// our R transposed, landmark_from_camera, written row by row.) The direction
// constraint of one line is then kron(d, n)^T vec(M) = 0: one row of eq. (20).
// The paper's "columns" of R are our rows: |r5| comes from the unit second
// row of R, S and f from the norms of the first and third rows.
//
// Solvers (all pick the case from the data):
//   * General landmark (3-D directions span R^3): vec(M) as the null vector
//     of the N x 9 system by SVD (homogeneous form, the default: no pivot),
//     or, selectable, the paper's N x 8 form of eqs. (20)-(22), which divides
//     by r5 and so fails when the landmark's y axis is nearly perpendicular
//     to the camera's. Needs >= 8 lines in >= 4 non-coplanar directions.
//   * Planar landmark (all directions in one plane, detected from the
//     directions themselves): in the plane's own frame the terms with the
//     third landmark axis vanish, leaving the first two columns of M (6
//     unknowns, null vector of N x 6); orthonormality of those two columns of
//     R is linear in 1/S^2 and f^2 (the paper's first two rows), the third
//     column is their cross product. Needs >= 3 distinct directions: a
//     square's edges alone (2 directions) leave f and S undetermined.
//   * Known intrinsics (camera already calibrated): rotation only from the
//     same constraints in normalised coordinates; linear when the directions
//     allow (>= 8 lines general, >= 5 lines in >= 3 directions planar),
//     otherwise from a vanishing point and one more line (>= 3 lines in >= 2
//     directions, two of them parallel), then Gauss-Newton on the direction
//     constraints. 3-7 lines in as many distinct directions (the P3L
//     polynomial case) are not solved: kTooFewCorrespondences.
// Then the translation from points (eqs. 23-26: two linear equations a point)
// and from the point constraint of each line, by least squares. The sign of M
// is fixed by det R = +1 (general case) and by the points lying in front of
// the camera (planar and known-intrinsics cases). R is projected onto SO(3).
//
// Conditioning (Hartley-style): the metric image coordinates are scaled
// isotropically about the known image centre to unit RMS (a translation would
// break the diagonal form of K~), which turns f into f / scale; the scale is
// undone on f at the end. Translations are solved about the centroid of the
// 3-D points.
//
// Pixels are taken as undistorted: callers with a distorted camera undistort
// first (closed_form_seed.cc does it with the nominal camera). Only cx, cy,
// dx, dy of the camera are used, plus f and S for known intrinsics.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_LINE_SOLVER_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_LINE_SOLVER_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/closed_form/ransac.h"
#include "geometry/status.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"

namespace activecal {

// One 3-D line of the landmark and its image (two image points on it).
struct LineCorrespondence {
  Eigen::Vector2d uv1 = Eigen::Vector2d::Zero();  // pixels, any two distinct
  Eigen::Vector2d uv2 = Eigen::Vector2d::Zero();  // image points on the line
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       // landmark frame
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // landmark frame, any length > 0
};

// One 3-D landmark point and its image.
struct PointCorrespondence {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();     // pixels
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // landmark frame
};

// Lines from points (eqs. 16-17): a pair of point correspondences with
// distinct 3-D points and distinct image points gives the line through them.
// Up to 2 kLineAnchors + 1 points every pair is used (no more than
// kLineAnchors lines a point); beyond, every point is paired with each of
// kLineAnchors anchors spread over the landmark (farthest-point sampling on
// the 3-D points), so the line set grows linearly with the points (a 408-
// corner chessboard: 3,228 lines instead of 83,028) and still holds long
// lines in many directions, spanning every direction the points do.
inline constexpr int kLineAnchors = 8;
std::vector<LineCorrespondence> LinesFromPoints(const std::vector<PointCorrespondence>& points);

enum class LineSolverStatus {
  kOk = 0,
  kInvalidOptions,
  kInvalidInput,            // non-finite numbers, zero direction
  kDuplicatedPoints,        // two correspondences with the same 3-D or image point
  kTooFewCorrespondences,   // fewer lines / points than the case needs
  kAllDirectionsParallel,   // the 3-D lines share one direction
  kRankDeficient,           // the linear system has a null space of dimension > 1
  kIllConditioned,          // condition number over options.max_condition_number
  kIntrinsicsUndetermined,  // f and S not determined (planar: <3 directions, fronto-parallel)
  kBehindCamera,            // no candidate puts the points in front of the camera
};
const char* ToString(LineSolverStatus status);

enum class LandmarkShape { kUnknown, kGeneral, kPlanar };

struct LineSolverOptions {
  // Estimate f and S (the paper's case), or take them from the camera.
  bool estimate_intrinsics = true;
  // General landmark: false = homogeneous N x 9 null vector (no pivot);
  // true = the paper's N x 8 system of eqs. (20)-(22), dividing by r5.
  bool use_paper_r5_form = false;
  // Two directions closer than this (rad, sign ignored) count as one.
  double parallel_tolerance_rad = 1e-6;
  // Directions whose smallest singular value (of the stacked distinct unit
  // directions, relative to the largest) is below this are one plane.
  double planar_tolerance = 1e-6;
  // A singular value below rank_tolerance times the largest counts as zero.
  double rank_tolerance = 1e-9;
  // Largest accepted ratio of largest to smallest used singular value of the
  // (normalised) linear system.
  double max_condition_number = 1e7;
  // Points closer than this (m) to the camera plane count as behind it.
  double min_depth = 1e-9;
  // Scale image coordinates to unit RMS before solving (Hartley-style).
  bool normalize = true;
  // Weight each line's row by its image length (its normal's error falls as
  // 1 / length), a cheap step from algebraic towards geometric error.
  bool weight_by_length = true;
  // Gauss-Newton iterations on the rotation (known intrinsics only).
  int refine_iterations = 5;

  Status Validate() const;
};

struct LineSolution {
  Rigid3d camera_from_landmark;
  double focal_length = 0.0;  // f, same unit as the camera's (m, or px when pitch 1)
  double scale_x = 1.0;       // S
  Camera camera;              // the input camera with f and S replaced, no distortion
  double reprojection_rms_px = 0.0;  // over point residuals and line end-point distances
};

struct LineSolverSummary {
  LineSolverStatus status = LineSolverStatus::kOk;
  std::string message;                 // empty when ok
  std::vector<LineSolution> solutions;  // best (lowest reprojection error) first
  LandmarkShape shape = LandmarkShape::kUnknown;
  int num_distinct_directions = 0;
  double condition_number = 0.0;  // of the direction system actually solved
  bool ok() const { return status == LineSolverStatus::kOk && !solutions.empty(); }
};

// Pose (and f, S unless options.estimate_intrinsics is false) from line
// correspondences, translation from the points and lines. `points` may be
// empty when the lines fix t (>= 3 lines in general position).
LineSolverSummary SolveLandmarkPose(const std::vector<LineCorrespondence>& lines,
                                    const std::vector<PointCorrespondence>& points,
                                    const Camera& camera, const LineSolverOptions& options = {});

// Points only: lines from point pairs (eqs. 16-17), then SolveLandmarkPose.
// Duplicated 3-D or image points are reported (kDuplicatedPoints).
LineSolverSummary SolveLandmarkPoseFromPoints(const std::vector<PointCorrespondence>& points,
                                              const Camera& camera,
                                              const LineSolverOptions& options = {});

// Translation from points (eqs. 23-26) and lines (n^T K~ (R p0 + t) = 0), for
// a known rotation and camera; least squares on the stacked equations. Fails
// with kTooFewCorrespondences / kRankDeficient. Exposed for the seeds.
struct TranslationResult {
  LineSolverStatus status = LineSolverStatus::kOk;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};
TranslationResult SolveTranslation(const Eigen::Matrix3d& camera_from_landmark_rotation,
                                   const Camera& camera,
                                   const std::vector<LineCorrespondence>& lines,
                                   const std::vector<PointCorrespondence>& points,
                                   double rank_tolerance = 1e-9);

// Reprojection residuals (px) of one line (largest of its two end-point
// distances to the projected 3-D line) and one point, for RANSAC and reports.
// Infinite when the feature is behind the camera or images to a point.
double LineResidualPx(const Camera& camera, const Rigid3d& camera_from_landmark,
                      const LineCorrespondence& line);
double PointResidualPx(const Camera& camera, const Rigid3d& camera_from_landmark,
                       const PointCorrespondence& point);
// RMS over all point residuals and both end-point distances of every line.
double ReprojectionRmsPx(const Camera& camera, const Rigid3d& camera_from_landmark,
                         const std::vector<LineCorrespondence>& lines,
                         const std::vector<PointCorrespondence>& points);

// The landmark's shape from its 3-D line directions (and point pairs).
LandmarkShape DetectLandmarkShape(const std::vector<LineCorrespondence>& lines,
                                  const std::vector<PointCorrespondence>& points,
                                  const LineSolverOptions& options = {});

// RANSAC (estimation/closed_form/ransac.h) over the lines and points together: datum i <
// lines.size() is line i (residual: LineResidualPx), the rest are points
// (PointResidualPx). A sample's sampled points also give lines pairwise
// (eqs. 16-17). sample_size 0 picks one: general 9 (6 for points only),
// planar 6 (4 for points only): lines from n points fix no more than the n
// points do (a 3 x 4 projection, as in the DLT), so a general landmark needs
// >= 6 points, a planar one >= 4 (a homography). The result is the solve on
// all inliers.
struct RobustLineSolverSummary {
  LineSolverSummary solve;         // the final (refit) solve; status says why none
  std::vector<int> line_inliers;   // indices into lines
  std::vector<int> point_inliers;  // indices into points
  int iterations = 0;
  bool ok() const { return solve.ok(); }
};
RobustLineSolverSummary SolveLandmarkPoseRansac(const std::vector<LineCorrespondence>& lines,
                                                const std::vector<PointCorrespondence>& points,
                                                const Camera& camera, const LineSolverOptions& options,
                                                const RansacOptions& ransac_options, int sample_size = 0);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_LINE_SOLVER_H_

// Pose of round objects from their image conics (Jin, Park and Lee, "Pose
// Determination of a Mobile-Task Robot Using an Active Calibration of the
// Landmark", section 5, eqs. 27-30).
//
// Circle of known radius r from one image conic Q (eq. 28) and the pinhole
// K: the rays x (normalised camera coordinates) through the conic form the
// cone x^T C x = 0, C = K^T Q K. Order its eigenvalues so that
// l1 >= l2 > 0 > l3 (C scaled by -1 if needed), eigenvectors e1, e2, e3
// (e3 pointing forward). Since
//   C - l2 I = (l1 - l2) e1 e1^T + (l3 - l2) e3 e3^T
// factors into the two planes sqrt(l1 - l2) x1 = +-sqrt(l2 - l3) x3, every
// plane parallel to one of them cuts the cone in a circle. With
// a = sqrt(l1 - l2), b = sqrt(l2 - l3), w = sqrt(l1 - l3) and s = +-1:
//   normal  n = (a e1 + s b e3) / w,
//   centre  c = r / (w sqrt(-l1 l3)) (s a l3 e1 + b l1 e3),
//   plane   n . x = s r l2 / sqrt(-l1 l3),
// the two candidates of a circle seen in one view (closed form; the sign of
// the plane offset is the one putting the centre in front of the camera).
// The image of the centre K c is not the centre of the image ellipse: it is
// taken from the 3-D solution, so the perspective shift is exact.
//
// Sphere of known radius r: C is proportional to (|c|^2 - r^2) I - c c^T, so
// l1 = l2 = |c|^2 - r^2, l3 = -r^2 (up to scale), e3 is the direction of the
// centre and |c| = r sqrt((l - l3) / -l3), l = (l1 + l2) / 2: unique.
//
// Two views (eq. 30): with camera1_from_camera2 (the paper's 1R2, 1t2, from
// the arm's forward kinematics between the two postures) the true circle
// maps onto one of the second view's candidates, c1 = 1R2 c2 + 1t2 and
// n1 = +-1R2 n2, the false ones generally onto neither.
//
// Base pose from round objects of known world position (the dataset's
// landmark), with the camera-to-base chain of eqs. 6-8 known: each centre
// gives its horizontal position in the base frame (2 equations in x, y,
// theta of a planar base), each circle whose normal is not vertical gives the
// heading. So a vertical (or tilted) circle fixes x, y and theta; a
// horizontal circle or a sphere fixes only 2 of the 3 (the base may rotate
// about the vertical axis through the centre), and two or more such objects
// at different horizontal positions fix all 3.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_POSE_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_POSE_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "geometry/camera.h"
#include "geometry/conic.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct CirclePoseOptions {
  // The cone is degenerate (a line pair or a point: the circle's plane
  // passes near the optical centre) when l2 or -l3 is below this fraction of l1.
  double degenerate_tolerance = 1e-12;
  // The two candidates coincide (a fronto-parallel view) when (l1 - l2) is
  // below this fraction of (l1 - l3); then one candidate is returned.
  double coincident_tolerance = 1e-14;
  Status Validate() const {
    if (!(degenerate_tolerance >= 0.0 && coincident_tolerance >= 0.0)) {
      return Status::Error("degenerate_tolerance and coincident_tolerance must be >= 0");
    }
    return Status::Ok();
  }
};

struct CircleCandidate {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // camera frame, m
  // Unit normal pointing from the circle towards the camera (normal . center < 0).
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  // The image of the 3-D centre, pixels (not the image ellipse's centre).
  Eigen::Vector2d projected_center = Eigen::Vector2d::Zero();
  // ConicDistance between this circle's image conic and the input conic
  // (normalised coefficients): a numerical check, ~1e-15 for a valid cone.
  double residual = 0.0;
};

// Both candidates (one for a fronto-parallel view) of a circle of radius
// `radius` imaged as `conic` (pixels of the pinhole K; undistort edge points
// first). Fails when the conic is not a real ellipse or the cone degenerates.
StatusOr<std::vector<CircleCandidate>> CirclePoseFromConic(const Conic& conic,
                                                           const Eigen::Matrix3d& K,
                                                           double radius,
                                                           const CirclePoseOptions& options = {});

struct SpherePoseSummary {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // camera frame, m
  Eigen::Vector2d projected_center = Eigen::Vector2d::Zero();  // image of the centre, px
  // (l1 - l2) / (l1 - l3): zero for the exact image of a sphere; grows
  // with noise or when the conic is not a sphere's contour.
  double eigenvalue_mismatch = 0.0;
  double residual = 0.0;  // ConicDistance of the sphere's image conic to the input
};

// The centre of a sphere of known radius from its image conic: unique.
StatusOr<SpherePoseSummary> SpherePositionFromConic(const Conic& conic, const Eigen::Matrix3d& K,
                                                    double radius,
                                                    const CirclePoseOptions& options = {});

struct TwoViewCircleOptions {
  // Choosing is refused as ambiguous when the best pair's score is not
  // smaller than the best pair with the other first-view candidate by this
  // factor, and by at least min_margin (scores are centre distance / radius
  // plus normal angle in rad).
  double ambiguity_factor = 2.0;
  double min_margin = 1e-9;
  Status Validate() const {
    if (!(ambiguity_factor >= 1.0 && min_margin >= 0.0)) {
      return Status::Error("ambiguity_factor must be >= 1 and min_margin >= 0");
    }
    return Status::Ok();
  }
};

struct TwoViewCircleSummary {
  int index1 = -1;  // chosen candidate of view 1
  int index2 = -1;  // and of view 2
  double score = 0.0;            // consistency of the chosen pair
  double runner_up_score = 0.0;  // best pair with another view-1 candidate (inf if none)
  // Least-squares combination of the chosen pair, camera-1 frame: centres
  // weighted by each view's approximate information (a monocular circle is
  // (d/r) times less certain along its ray than across it), normals by 1/d^2.
  Circle3d combined;
};

// Picks the circle consistent in both views (eq. 30); candidates as returned
// by CirclePoseFromConic in each camera's frame.
StatusOr<TwoViewCircleSummary> DisambiguateCircleTwoViews(
    const std::vector<CircleCandidate>& view1, const std::vector<CircleCandidate>& view2,
    const Rigid3d& camera1_from_camera2, double radius, const TwoViewCircleOptions& options = {});

// The least-squares combination alone, for two (or more) estimates of one
// circle already expressed in a common frame together with the position of
// each camera in that frame.
Circle3d CombineCircleEstimates(const std::vector<Circle3d>& estimates,
                                const std::vector<Eigen::Vector3d>& camera_positions);

// One round object seen from one posture, for the base pose.
struct RoundObjectObservation {
  ConicObservation::Kind kind = ConicObservation::Kind::kCircle;
  // Known a priori, world frame (e.g. world_from_landmark * landmark circle).
  Eigen::Vector3d world_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d world_normal = Eigen::Vector3d::UnitZ();  // circles only
  // Estimated in the camera frame (CirclePoseFromConic after disambiguation,
  // or SpherePositionFromConic); the normal points towards the camera.
  Eigen::Vector3d camera_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d camera_normal = Eigen::Vector3d::UnitZ();
  // From the frame chain (eqs. 6-8): base_from_hand(q) * hand_from_camera.
  Rigid3d base_from_camera;
};

struct PlanarBaseFromRoundOptions {
  // Used as theta when the objects leave the heading unobservable; without
  // it that case is an error.
  std::optional<double> heading_prior;
  // A circle's normal gives the heading when its horizontal part |n_xy| is
  // at least this in both frames (a horizontal circle has |n_xy| = 0).
  double min_horizontal_normal = 1e-3;
  // Centres give the heading when their horizontal spread is at least this (m).
  double min_center_spread_m = 1e-6;
  // Weight of a normal's direction against centre offsets (m): a normal
  // counts like a pair of centres this far apart.
  double normal_weight_m = 1.0;
  // The world normals point to the side the circles are seen from. With
  // false the normal's sign is unknown: each sign combination is solved and
  // all are returned, best first (a single vertical circle then gives two
  // poses, mirror images through the circle's plane).
  bool normal_faces_viewer = true;
  Status Validate() const {
    if (!(min_horizontal_normal >= 0.0 && min_center_spread_m >= 0.0 && normal_weight_m > 0.0)) {
      return Status::Error("min_horizontal_normal and min_center_spread_m must be >= 0, normal_weight_m > 0");
    }
    return Status::Ok();
  }
};

struct PlanarBaseFromRoundSummary {
  Pose2d world_from_base;
  bool theta_observed = false;  // false: theta is the heading prior, x, y follow from it
  // What the objects fix, e.g. "x, y, theta" or "x, y given the heading prior".
  std::string observable;
  double rms_center_m = 0.0;    // horizontal residual of the centres
  double max_height_error_m = 0.0;  // |z_world - z_base| of the centres (a planar base keeps z)
  // Other solutions (normal sign ambiguity when !normal_faces_viewer), each
  // with its rms_center_m; empty when the solution is unique.
  std::vector<std::pair<Pose2d, double>> alternatives;
};

// The observable part of a planar base pose (x, y, theta on z = 0) from
// round objects. Fails with a Status naming what is missing when the
// objects leave the base unobservable (no objects; a sphere or horizontal
// circles all on one vertical axis without a heading prior).
StatusOr<PlanarBaseFromRoundSummary> PlanarBaseFromRoundObjects(
    const std::vector<RoundObjectObservation>& objects,
    const PlanarBaseFromRoundOptions& options = {});

// Edge points of a distorted camera mapped to the pixels of its pinhole
// K = CalibrationMatrix(camera), the frame the conic fits and
// CirclePoseFromConic work in. Fails when a point cannot be undistorted.
StatusOr<std::vector<Eigen::Vector2d>> UndistortEdgePoints(
    const Camera& camera, const std::vector<Eigen::Vector2d>& edge);

// World-frame circle / sphere of the landmark (world_from_landmark applied).
Circle3d WorldCircle(const LandmarkSection& landmark, int id);
Sphere3d WorldSphere(const LandmarkSection& landmark, int id);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_POSE_H_

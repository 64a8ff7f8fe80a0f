// The numbers of the calibration report (estimation/report/report.h), computed once
// and shown by the page, report.md, the figures and the overlays: the answer
// in the units a person reads (mm, deg, px), each estimate's sigma, the
// residuals per feature and per image, which images stand out, and the
// verdict.
//
// Sigmas come from the refinement's covariance (RefineSummary::column_names,
// column_sigmas; station_covariance). Rotations live on Ceres' quaternion
// manifold, whose tangent perturbs on the left (q' = exp(delta) q): the three
// rotation columns of a_from_b are small rotations about frame a's x, y and z
// axes, in rad; the page shows them in deg. Translations are in m, shown in
// mm. A fixed parameter, or a run without covariance, has no sigma (NaN).
#ifndef ACTIVECAL_ESTIMATION_REPORT_REPORT_MODEL_H_
#define ACTIVECAL_ESTIMATION_REPORT_REPORT_MODEL_H_

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/report/report.h"
#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "estimation/refine/problem.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal::report {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Roll, pitch and yaw in degrees of R = Rz(yaw) Ry(pitch) Rx(roll) (rotations
// about the fixed x, y, z axes, in that order), pitch in [-90, 90]; at
// pitch +-90 the roll is 0.
Eigen::Vector3d RollPitchYawDeg(const Eigen::Matrix3d& r);

// A transform a_from_b (p_a = R p_b + t) as a person reads it, with the
// refinement's sigmas when given.
struct PoseReadout {
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();  // translation in m
  Eigen::Vector4d wxyz = Eigen::Vector4d(1, 0, 0, 0);     // quaternion, w first, w >= 0
  Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  // About a's x, y, z axes (deg), and of t's x, y, z (mm); NaN: none.
  Eigen::Vector3d sigma_rotation_deg = Eigen::Vector3d::Constant(kNaN);
  Eigen::Vector3d sigma_translation_mm = Eigen::Vector3d::Constant(kNaN);
  // The leave-one-view-out jackknife's sigmas, the same axes; NaN: none.
  Eigen::Vector3d jackknife_rotation_deg = Eigen::Vector3d::Constant(kNaN);
  Eigen::Vector3d jackknife_translation_mm = Eigen::Vector3d::Constant(kNaN);
};
// `prefix` names the pose's columns (e.g. "hand_from_camera"); with a null
// summary the sigmas stay NaN.
PoseReadout ReadPose(const Rigid3d& a_from_b, const RefineSummary* summary = nullptr,
                     const std::string& prefix = "");

// The sigma of the column named `name`, NaN when it is not a free column or
// there is no covariance.
double ColumnSigma(const RefineSummary& summary, const std::string& name);

// A column's sigma in the unit the page shows: rotations and angles in deg,
// lengths in mm, the focal length in px (f / dy), the rest as they are.
struct DisplaySigma {
  double value = kNaN;
  std::string unit;  // "deg", "mm", "px" or "" (unitless)
};
DisplaySigma ToDisplayUnits(const std::string& column, double sigma, double pixel_pitch_y);

// One scalar of the answer: closed form, refined (with its sigma) and truth.
struct Quantity {
  std::string name;            // e.g. "cx"
  std::string unit;            // of the three values, e.g. "px"; "" unitless
  double closed = kNaN, refined = kNaN, truth = kNaN;
  double sigma = kNaN;         // in `unit`; NaN: fixed, derived or no covariance
  int digits = 3;              // decimals shown
  std::string note;            // e.g. "derived: S f / dx"
  bool free = false;           // estimated (else held fixed)
};

// Whether the refinement estimated `p`: free in its options and not fixed as
// unobservable.
bool Estimated(const ReportInput& input, RefineParameter p);

// One station's pose (world_from_base) for the page.
struct StationReadout {
  int index = 0;
  bool planar = true;
  bool free = true;  // estimated (else held at the seed)
  int observations = 0;
  Rigid3d closed, refined;
  std::optional<Rigid3d> truth;
  // Planar: x, y (m), heading theta (deg, about z); spatial: x, y, z (m),
  // roll, pitch, yaw (deg).
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero(), angles_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d closed_position_m = Eigen::Vector3d::Zero(), closed_angles_deg = Eigen::Vector3d::Zero();
  // Planar: sigma of x, y (mm) and of the heading (deg, in angles' z);
  // spatial: of x, y, z (mm) and of the small rotation about the world's x,
  // y, z axes (deg). NaN where none.
  Eigen::Vector3d sigma_position_mm = Eigen::Vector3d::Constant(kNaN);
  Eigen::Vector3d sigma_rotation_deg = Eigen::Vector3d::Constant(kNaN);
  Eigen::Vector3d jackknife_position_mm = Eigen::Vector3d::Constant(kNaN);  // the jackknife's, same axes
  // The horizontal (x, y) position covariance, m^2, for the ellipses.
  bool has_covariance = false;
  Eigen::Matrix2d horizontal_covariance = Eigen::Matrix2d::Zero();
  double position_sigma_m = kNaN;  // sqrt of the position covariance's trace
  // Closed form against refined, and (with a truth) both against it: planar
  // horizontal distance and heading, spatial distance and rotation angle.
  double closed_to_refined_m = kNaN, closed_to_refined_deg = kNaN;
  double refined_error_m = kNaN, refined_error_deg = kNaN;
  double closed_error_m = kNaN, closed_error_deg = kNaN;
};

// A feature's residual as drawn: at the detected position, the offset to the
// refined model's nearest image point (model minus detected, px).
struct ResidualVector {
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
};

struct FeatureResidual {
  int observation = 0;
  std::string kind;   // "point", "segment", "conic"
  std::string label;  // FeatureBlock::label(), e.g. "point 3"
  double rms_px = 0.0;  // of the refinement's own residuals (no loss)
  bool outlier = false;  // among RefineSummary::outliers
  std::vector<ResidualVector> vectors;  // conics: every edge point up to 16
};

struct ImageResidual {
  int observation = 0;
  int station = 0;
  std::string image;     // as in the dataset; empty when none
  int features = 0;
  int components = 0;    // residual components
  double rms_px = kNaN;  // NaN: no feature
  double max_px = 0.0;   // the largest |component|
  int outliers = 0;
  int worst_feature = -1;  // index into ReportModel::features
  bool flagged = false;
  std::string why;       // when flagged
  std::string why_short;  // the same in a few words, for the overlay's strip
};

enum class VerdictLevel { kGood, kCheck, kUnusable };
const char* VerdictName(VerdictLevel level);  // "good", "check", "unusable"

struct Verdict {
  VerdictLevel level = VerdictLevel::kGood;
  std::string headline;              // one line, in words
  std::vector<std::string> reasons;  // why, one line each (empty when good)
  std::vector<int> flagged_images;   // observation indices
};

struct ReportModel {
  std::string name;      // the dataset's name, or its folder
  double sigma_px = 1.0;  // the refinement's assumed sigma_px (whitening; the verdict's ratios)
  // The noise the sigmas hold at (the result's refined.uncertainty.noise):
  // the measured or given pixel noise and the robot's pose error.
  bool has_noise = false;
  double noise_sigma_px = kNaN;
  bool noise_measured = true;
  bool robot_modelled = false, robot_estimated = false;
  double robot_sigma_mm = kNaN, robot_sigma_deg = kNaN;
  std::string robot_message;
  int jackknife_views = 0;  // 0: no jackknife
  // The hand-eye's and the stations' names for this setup (eye-to-hand:
  // base_from_camera and landmark_from_hand).
  bool eye_to_hand = false;
  std::string hand_eye_name = "hand_from_camera";
  std::string hand_eye_meaning = "The camera's pose in the hand (flange) frame: p_hand = R p_camera + t.";
  std::string station_name = "world_from_base";
  double conic_sigma_px = 1.0;  // of conic edge points
  bool planar = true;
  double pixel_pitch_y = 1.0;
  int image_width = 0, image_height = 0;
  PoseReadout hand_eye, hand_eye_closed;
  std::optional<PoseReadout> hand_eye_truth;
  double hand_eye_closed_to_refined_deg = kNaN, hand_eye_closed_to_refined_mm = kNaN;
  double hand_eye_error_deg = kNaN, hand_eye_error_mm = kNaN;  // refined against the truth
  bool hand_eye_free = false;
  std::vector<Quantity> intrinsics;
  std::vector<StationReadout> stations;
  // Every free column's sigma, in display units.
  std::vector<std::pair<std::string, DisplaySigma>> sigmas;
  std::map<std::string, std::vector<double>> residuals_by_kind;  // every component, px
  std::vector<FeatureResidual> features;
  std::vector<ImageResidual> images;  // one per observation
  double image_rms_median_px = kNaN;
  double image_flag_threshold_px = kNaN;  // above it (and above sigma) an image stands out
  // Residual vectors are drawn `vector_scale` times their length (1-2-5).
  double vector_scale = 1.0;
  int num_features = 0, num_outliers = 0;
  std::vector<std::string> warnings;  // CalibrationWarnings (estimation/refine/result.h)
  std::string residual_message;       // why the residuals are missing, when they are
  Verdict verdict;
};

StatusOr<ReportModel> BuildReportModel(const ReportInput& input);

// world_from_camera of an observation under an estimate (eqs. 6-8).
Rigid3d WorldFromCamera(const Dataset& dataset, const CalibrationEstimate& estimate, const Observation& observation);

// The refined model of one observation in its image: each landmark feature
// projected with the full camera model (eqs. 1-5). False / empty where it
// falls behind the camera.
class ModelProjector {
 public:
  ModelProjector(const Dataset& dataset, const CalibrationEstimate& estimate, const Observation& observation);
  bool Point(int id, Eigen::Vector2d* uv) const;
  // The segment's line, `extend` segment lengths beyond each end, as a
  // polyline (curved by the distortion).
  std::vector<Eigen::Vector2d> SegmentLine(int id, double extend) const;
  std::vector<Eigen::Vector2d> CircleOutline(int id) const;  // closed
  std::vector<Eigen::Vector2d> SphereOutline(int id) const;  // closed: the occluding contour

 private:
  bool Project(const Eigen::Vector3d& p_landmark, Eigen::Vector2d* uv) const;
  bool ProjectCamera(const Eigen::Vector3d& p_camera, Eigen::Vector2d* uv) const;
  const Dataset& dataset_;
  Camera camera_;
  Rigid3d camera_from_landmark_;
};

// The point of `polyline` nearest to `p` (closed: its last point joins the first).
Eigen::Vector2d NearestOnPolyline(const std::vector<Eigen::Vector2d>& polyline, const Eigen::Vector2d& p,
                                  bool closed);

// `v` with `digits` decimals, "-" when it is not finite, and never "-0.00"
// (a value that rounds to zero is zero).
std::string FormatFixed(double v, int digits);

// The largest 1, 2 or 5 times a power of ten not above v (v > 0).
double RoundDown125(double v);

}  // namespace activecal::report

#endif  // ACTIVECAL_ESTIMATION_REPORT_REPORT_MODEL_H_

// How far a refined estimate can be trusted, in the units a user works in
// (datasets/FORMAT.md, "Result and plan files"): the pixel noise measured
// from the residuals, the sigmas of the intrinsics, the hand-eye and every
// station in mm and degrees, a per-image residual table and the
// correlations that limit the result.
//
// A-posteriori sigmas. The refinement whitens residuals with an assumed
// sigma_px; its covariance (J^T J)^-1 holds at that sigma only. Unless the
// user gives the noise (--sigma_px), it is measured: the variance factor
//   s^2 = sum of squared whitened residuals / (residuals - free parameters)
// scales the covariance by s^2 (the noise sigma by s), the standard
// least-squares estimate of the unit weight's variance. With a robust loss
// the features flagged as outliers are left out of the sum.
//
// Rotations' sigmas are about the parent frame's axes (ceres'
// QuaternionManifold perturbs q by [cos|d|, sin|d| d/|d|] * q, a rotation by
// 2|d| about d in the parent frame; the reported sigmas are of that angle),
// translations' along the parent frame's axes.
#ifndef ACTIVECAL_ESTIMATION_REFINE_UNCERTAINTY_H_
#define ACTIVECAL_ESTIMATION_REFINE_UNCERTAINTY_H_

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "estimation/refine/motion_strength.h"
#include "estimation/refine/options.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/robot_noise.h"
#include "geometry/status.h"

namespace activecal {

struct UncertaintyOptions {
  // The pixel noise the user gives (--sigma_px); absent: measured from the
  // residuals (a-posteriori variance factor).
  std::optional<double> given_sigma_px;
  // A feature whose RMS residual exceeds this many noise sigmas is an outlier
  // in the per-image table.
  double outlier_sigmas = 4.0;
  // An image is flagged when its RMS residual exceeds this many noise sigmas
  // or it has an outlier.
  double flag_image_sigmas = 3.0;
  // Neither a feature nor an image is flagged at or below this RMS (px),
  // however small the measured noise: within a sub-pixel corner detector's
  // own precision. On clean renders OpenCV's classic chessboard detector
  // leaves 0.02 px of noise and a few corners at 0.13-0.15 px, which the
  // relative tests alone flagged in half the images.
  double flag_floor_px = 0.25;
  // The robot's pose error in the model and the jackknife beside it
  // (estimation/refine/robot_noise.h). given_pixel_variance_factor is set
  // from given_sigma_px.
  RobotNoiseOptions robot;
  // A jackknife sigma more than this many times the model's, or less than
  // its inverse, is a warning (with at least resampling_min_views views
  // left out: below, the jackknife's own spread is too wide to judge).
  double resampling_ratio_limit = 2.0;
  int resampling_min_views = 10;
  // A hand-eye sigma the jackknife finds too small (the model claiming
  // more certainty than the views give) is named from this many views: an
  // over-confident sigma is the costlier mistake, so fewer views are
  // enough to say so (the message says how few).
  int resampling_min_views_optimistic = 6;
  // The robot's motion too weak for the hand-eye translation
  // (motion_strength.h): an effective rotation under this many degrees
  // along some direction is a warning naming the component and the motion
  // that would fix it, and the report's verdict is "Check". Hand-eye
  // calibration wants relative rotations of 30 deg or more about two
  // different axes; under 10 deg the translation rests on the images'
  // depth and the intrinsics alone.
  double weak_rotation_deg = 10.0;
  // The lens model's own uncertainty (CalibrationRun::lens_alternative):
  // another fit the data call for, e.g. with p1, p2, k3 free. Every sigma
  // then includes the difference d between it and the answer, in
  // quadrature (sigma' = sqrt(sigma^2 + d^2), the usual treatment of a
  // systematic error of known size but unknown sign); the jackknife's
  // checks compare against the model's sigma before this.
  std::optional<CalibrationEstimate> model_alternative;
  std::string model_alternative_name;  // "p1, p2, k3"
  // Other minima the data cannot tell from the answer (global_search.h,
  // CalibrationRun::search): every sigma includes each one's difference
  // from the answer in quadrature, as for the lens model. A sigma of one
  // minimum only would claim a certainty the data do not give.
  struct Alternative {
    CalibrationEstimate estimate;
    std::string message;  // AlternativeMinimum::message
  };
  std::vector<Alternative> ambiguous_alternatives;

  Status Validate() const;
};

struct NoiseEstimate {
  double sigma_px = 1.0;          // the noise the sigmas hold at
  bool a_posteriori = true;       // measured (true) or given
  double assumed_sigma_px = 1.0;  // the refinement's whitening sigma
  double variance_factor = 1.0;   // s^2 (1 when given)
  int residuals = 0;
  int parameters = 0;             // free columns
  // The robot's pose error (robot_noise.h): per view, about the flange's
  // axes (rad) and along them (m). With robot noise in the model sigma_px
  // is the pixel component alone and the sigmas hold at both.
  bool robot_modelled = false;
  bool robot_estimated = false;  // from the data (else given, or not modelled)
  double robot_sigma_rotation_rad = 0.0;
  double robot_sigma_translation_m = 0.0;
  std::string robot_message;  // why not modelled or not estimated, when so
  // The residuals' own noise (the classic a-posteriori sigma, robot noise
  // included in it): what the per-image flags are judged against.
  double residual_sigma_px = 1.0;
};

struct ParameterSigma {
  std::string name;   // "focal_length", "fx", "principal_point.cx", "distortion.k1"
  std::string unit;   // "px", "m", ""
  double value = 0.0;
  double sigma = 0.0;  // 0 when held
  bool free = false;
  double resampled_sigma = std::numeric_limits<double>::quiet_NaN();  // jackknife; NaN: none
};

// A pose a_from_b with its sigmas.
struct PoseSigma {
  std::string name;  // "hand_from_camera", "stations[0]"
  Rigid3d pose;
  bool has_sigma = false;
  Eigen::Vector3d translation_sigma_m = Eigen::Vector3d::Zero();   // along the parent's axes
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Zero();    // about the parent's axes
  // Planar stations: x, y (m) and theta (rad) instead.
  bool planar = false;
  Eigen::Vector3d planar_sigma = Eigen::Vector3d::Zero();
  // The horizontal (x, y) position covariance in m^2 (the page's ellipses).
  Eigen::Matrix2d horizontal_covariance = Eigen::Matrix2d::Zero();
  // The leave-one-view-out jackknife's sigmas, the same axes (robot_noise.h).
  bool has_resampled = false;
  Eigen::Vector3d resampled_translation_sigma_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d resampled_rotation_sigma_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d resampled_planar_sigma = Eigen::Vector3d::Zero();
};

struct ImageResidual {
  int observation = 0;
  std::string image;  // empty for a feature dataset
  int station = 0;
  int features = 0;
  double rms_px = 0.0;
  double worst_px = 0.0;
  std::string worst_feature;  // "point 12"
  int outliers = 0;
  bool flagged = false;
  std::string why;  // when flagged
};

struct Correlation {
  std::string a, b;  // column names, or derived quantities
  double rho = 0.0;
  std::string meaning;  // why it matters, in words
};

struct UncertaintySummary {
  NoiseEstimate noise;
  bool has_covariance = false;
  std::string covariance_message;  // why not, when not
  std::vector<ParameterSigma> intrinsics;
  PoseSigma hand_eye;
  std::vector<PoseSigma> stations;
  std::vector<ImageResidual> images;
  // The hand-eye translation along the optical axis against f first (the
  // depth / focal length trade-off of a target seen face on), then the
  // strongest other pairs among the global parameters.
  std::vector<Correlation> correlations;
  // Every free column's sigma (BundleProblem::columns() names) at the
  // noise above, in physical units: m, px, rad of rotation angle (twice the
  // quaternion tangent) or unitless. The report's table of every sigma.
  std::vector<std::pair<std::string, double>> column_sigmas;
  // The jackknife beside the model: how many views were left out one at a
  // time, or why none.
  bool has_resampled = false;
  int resampled_views = 0;
  std::string resampling_message;
  // The jackknife's disagreements with the model, one line each (also
  // among `warnings`): the report's verdict is "Check" while any is there.
  std::vector<std::string> resampling_warnings;
  // How well the motion determines the hand-eye translation (computed when
  // it is free), and the warning when it does not (also among `warnings`;
  // the verdict is "Check" while it is there).
  MotionStrength motion;
  std::vector<std::string> motion_warnings;
  // UncertaintyOptions::model_alternative taken into the sigmas: the
  // hand-eye's shift (along and about the parent's axes) and one line.
  bool model_shift_included = false;
  std::string model_alternative_name;
  Eigen::Vector3d hand_eye_shift_translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_eye_shift_rotation_rad = Eigen::Vector3d::Zero();
  std::string model_shift_message;
  // UncertaintyOptions::ambiguous_alternatives the sigmas took in, one
  // line each (also among `warnings`: the report's verdict is "Check").
  int ambiguities_included = 0;
  std::vector<std::string> ambiguity_warnings;
  std::vector<std::string> warnings;
  // With the robot noise in the weights (RobotNoiseOptions::reweight and a
  // robot noise above 0): the weighted answer, which the sigmas above are
  // of and which replaces the refinement's.
  std::optional<CalibrationEstimate> reweighted_estimate;
};

// At the refined estimate of `result` over `dataset` (as calibrated), with
// the refinement's options and the parameters the observability check held.
StatusOr<UncertaintySummary> AnalyzeUncertainty(const Dataset& dataset, const RefineResult& result,
                                                const RefineOptions& options,
                                                const UncertaintyOptions& uncertainty = {});

// The same for people: Markdown tables with units (report.md).
std::string UncertaintyMarkdown(const UncertaintySummary& summary, const Dataset& dataset);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_UNCERTAINTY_H_

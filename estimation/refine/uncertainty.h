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

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "estimation/refine/options.h"
#include "estimation/refine/refine.h"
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

  Status Validate() const;
};

struct NoiseEstimate {
  double sigma_px = 1.0;          // the noise the sigmas hold at
  bool a_posteriori = true;       // measured (true) or given
  double assumed_sigma_px = 1.0;  // the refinement's whitening sigma
  double variance_factor = 1.0;   // s^2 (1 when given)
  int residuals = 0;
  int parameters = 0;             // free columns
};

struct ParameterSigma {
  std::string name;   // "focal_length", "fx", "principal_point.cx", "distortion.k1"
  std::string unit;   // "px", "m", ""
  double value = 0.0;
  double sigma = 0.0;  // 0 when held
  bool free = false;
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
  std::vector<std::string> warnings;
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

// The robot's pose error in the uncertainty model, and the sigmas checked
// by resampling the views.
//
// Why. A pixel-only model says that every feature of a view is wrong on its
// own. On real robots the reported flange pose (base_from_hand) is wrong by
// millimetres and tenths of a degree, one error shared by every feature of
// the view; the a-posteriori variance factor scales the pixel noise and
// cannot represent it, so the sigmas of the hand-eye and of the stations come
// out several times too small (measured on four real robots' sets).
//
// Model. Each view v has a small unknown correction delta_v = (omega, tau) of
// its flange pose, in the flange frame:
//   base_from_hand_true = base_from_hand_reported * Exp(delta_v),
//   omega ~ N(0, sigma_rot^2 I3) rad,  tau ~ N(0, sigma_trans^2 I3) m,
// independent of the pixel noise N(0, s0 sigma_px^2) of every image
// coordinate. Marginalising delta_v (its Schur complement: the corrections
// never share a view) leaves the view's residuals correlated:
//   Cov(r_v) = s0 I + sigma_rot^2 G_v,rot G_v,rot^T + sigma_trans^2 G_v,t G_v,t^T,
// G_v the whitened residuals' derivative with respect to delta_v. For
// eye-in-hand the correction is a left perturbation of hand_from_camera
// (base_from_hand Exp(delta) hand_from_camera); for eye-to-hand, whose views
// give hand_from_base, it is Exp(-delta) on the right of the station
// (landmark_from_hand): hand_from_base_true = Exp(-delta) hand_from_base.
//
// Variance components (Foerstner; Koch, "Parameter estimation and hypothesis
// testing in linear models", ch. 3.6): with the least-squares residuals
// e = (I - H) r, H = J N^+ J^T, the quadratic forms q_k = e^T V_k e
// (V_0 = I on the feature rows, V_rot = blockdiag G_v,rot G_v,rot^T, V_t
// likewise) have expectations
//   E[q_k] = sum_j s_j tr(V_k (I - H) V_j (I - H)) + tr(V_k H V_p H),
// V_p the priors' rows (known unit variance). The three equations are solved
// for s = (s0, sigma_rot^2, sigma_trans^2) >= 0 (a component the data leave
// negative is set to 0 and the others solved again); a component the user
// gives is held. This is MINQUE with unit prior weights: unbiased for the
// unweighted estimate the refinement computes, but widely spread where the
// robot noise is large beside the pixel noise; it starts the REML iteration
// (`reml`, estimation/refine/uncertainty.cc), whose update this analysis
// also computes at the weighted solution (`updated_components`).
//
// Covariance. The estimate stays the refinement's (pixel-weighted) unless
// `reweight` is asked for, so its covariance is the sandwich
//   Cov = N^+ (s0 K_0 + sigma_rot^2 K_rot + sigma_trans^2 K_t + K_p) N^+,
// K_k = J^T V_k J: with no robot noise it is s0 N^+, the classic one.
//
// Resampling. The leave-one-view-out jackknife, each refit one Gauss-Newton
// step from the solution (the refit's first iteration; the solution's
// gradient is zero, so leaving view v out moves it by
// (N - N_v)^-1 J_v^T e_v):
//   Cov_jack = (n - 1) / n sum_v (d_v - mean d)(d_v - mean d)^T.
// It needs no noise model at all, so it checks the model's sigmas: a ratio
// outside [0.5, 2] is named.
//
// Weighted (`reweight`). With the components s, each view's residuals get
// the weight W_v = Cov(r_v)^-1, by Woodbury without an m x m matrix:
//   J_v^T W_v J_v = (J_v^T J_v - A_v M_v^-1 A_v^T) / s0,
//   A_v = J_v^T G~_v, M_v = s0 I6 + G~_v^T G~_v, G~_v = G_v diag(sigma_rot I3, sigma_trans I3):
// exactly the flange corrections delta_v as parameters with their priors,
// Schur-eliminated (they never share a view). The step from the pixel-
// weighted solution is -N_W^-1 g_W, the covariance N_W^-1, and the
// jackknife's per-view scores are J_v^T W_v (e_v + J_v step). The cost is one dense p x p factorisation per
// view (p free columns).
#ifndef ACTIVECAL_ESTIMATION_REFINE_ROBOT_NOISE_H_
#define ACTIVECAL_ESTIMATION_REFINE_ROBOT_NOISE_H_

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "estimation/refine/problem.h"
#include "geometry/status.h"

namespace activecal {

struct RobotNoiseOptions {
  // Model the robot's pose error (false: the pixel-only model).
  bool model = true;
  // Given sigmas (e.g. a datasheet's repeatability, --robot_sigma_deg /
  // --robot_sigma_mm); absent: estimated from the data.
  std::optional<double> given_sigma_rotation_rad;
  std::optional<double> given_sigma_translation_m;
  // The pixel variance factor s0 when the user gives the pixel noise
  // (given sigma_px / assumed sigma_px)^2; absent: estimated.
  std::optional<double> given_pixel_variance_factor;
  // The dense analysis holds N (p x p) and one factorisation per view:
  // beyond this many free columns neither the model nor the jackknife is
  // computed (said in the message).
  int max_columns = 400;
  // The estimated components need views to tell a shared error from the
  // pixel noise; below this many views the robot noise is not estimated.
  int min_views = 4;
  // The robot noise in the weights (off by default): the answer becomes
  // the weighted (generalised least-squares) one, a view's features
  // correlated through its flange correction, one Gauss-Newton step of the
  // weighted problem from the refinement's solution, with covariance
  // N_W^-1 and the jackknife of the weighted answer (off: the
  // pixel-weighted answer and the sandwich covariance). Measured in
  // docs/uncertainty.md, "The robot noise in the weights": it brings the
  // ViSP sets' answers within 1-3 mm and 0.3-0.5 deg of the published ones
  // (pixel weighting: up to 23 mm, 3.6 deg), but with the components
  // estimated from 6-16 views its sigmas are too small (simulated 3-sigma
  // coverage 95.6 %, the jackknife up to 6.6x the model on 8 real views),
  // so it is not the default.
  bool reweight = false;
  // The components by REML (Foerstner's iteration of the weighted
  // problem from the MINQUE start; uncertainty.cc) rather than MINQUE
  // alone: MINQUE with unit prior weights is unbiased but, where the robot
  // noise is large beside the pixel noise and its rotation and translation
  // nearly confounded (a board seen face on), so spread that it puts the
  // robot's share into the pixel noise in one draw out of six (simulated
  // fixed arm, 2 mm / 0.2 deg).
  bool reml = true;
  // Leave-one-view-out jackknife (linearised) beside the model.
  bool jackknife = true;
  int min_jackknife_views = 6;
  // The jackknife is skipped (said in its message) beyond this much work:
  // views x p^3 / 3 floating-point operations, about a second here.
  double max_jackknife_flops = 2e9;

  Status Validate() const;
};

struct RobotNoiseAnalysis {
  bool modelled = false;     // the components were estimated or given
  std::string message;       // why not, when not
  bool estimated = true;     // robot sigmas from the data (else given)
  double pixel_variance_factor = 1.0;  // s0, at the refinement's assumed sigma_px
  double sigma_rotation_rad = 0.0;
  double sigma_translation_m = 0.0;
  int views = 0;
  // Every free column (BundleProblem::columns() order, tangent space) at
  // the components above.
  Eigen::MatrixXd covariance;
  // The robot noise in the weights (RobotNoiseOptions::reweight): the
  // step from the problem's values to the weighted answer, every free
  // column in tangent space.
  bool reweighted = false;
  Eigen::VectorXd reweight_step;
  // The components (s0, sigma_rot^2, sigma_trans^2) one Foerstner
  // iteration finds at the weighted solution (REML at its fixed point;
  // every component, given ones too: the caller keeps what the user gave);
  // empty unless reweighted.
  std::optional<Eigen::Vector3d> updated_components;
  // How much of the features' variance each component makes at unit value:
  // the feature rows, sum_v tr(G_v,rot G_v,rot^T), sum_v tr(G_v,t G_v,t^T)
  // (s_k times it is component k's share of the residuals' expected sum of
  // squares). Zero when the robot noise is not modelled.
  Eigen::Vector3d variance_traces = Eigen::Vector3d::Zero();
  // The leave-one-view-out jackknife, the same columns; a column the
  // resampling cannot move (e.g. a station of one view) has NaN.
  bool has_jackknife = false;
  std::string jackknife_message;
  int jackknife_views = 0;
  Eigen::MatrixXd jackknife_covariance;
};

// The pose block the flange correction moves, by delta = (omega, tau) at
// delta = 0: 7 ambient numbers (qw, qx, qy, qz, tx, ty, tz) by 6.
// eye_in_hand: hand_from_camera' = Exp(delta) hand_from_camera;
// eye_to_hand: station' = station Exp(delta)^-1 (see the header comment).
Eigen::Matrix<double, 7, 6> FlangeCorrectionJacobian(HandEyeSetup setup, const double* pose_block);

// At the problem's current values (the refined estimate). `excluded` are
// features left out (robust loss outliers: (observation, label)).
StatusOr<RobotNoiseAnalysis> AnalyzeRobotNoise(BundleProblem* problem, const Dataset& dataset,
                                               const RobotNoiseOptions& options,
                                               const std::set<std::pair<int, std::string>>& excluded = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_ROBOT_NOISE_H_

#include "estimation/refine/robot_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_set>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <ceres/problem.h>

#include "estimation/refine/chain.h"
#include "estimation/refine/information.h"

namespace activecal {
namespace {

using Matrix76 = Eigen::Matrix<double, 7, 6>;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Quaternion product a * b, (w, x, y, z).
Eigen::Vector4d QuaternionProduct(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return Eigen::Vector4d(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                         a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                         a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                         a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

// d p' / d delta at delta = 0 (7 ambient numbers of the pose block by
// (omega, tau)) for p' = Exp(delta) p: q' = q(omega) q with q(omega) ~
// (1, omega / 2), t' = R(omega) t + tau ~ t - [t]x omega + tau.
Matrix76 LeftPerturbation(const double* p) {
  Matrix76 m = Matrix76::Zero();
  const Eigen::Vector4d q(p[0], p[1], p[2], p[3]);
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e[1 + i] = 0.5;
    m.block<4, 1>(0, i) = QuaternionProduct(e, q);
  }
  m.block<3, 3>(4, 0) = -Skew(Eigen::Vector3d(p[4], p[5], p[6]));
  m.block<3, 3>(4, 3) = Eigen::Matrix3d::Identity();
  return m;
}

// The same for p' = p Exp(delta)^-1: q' = q q(-omega), t' = t - R tau.
Matrix76 RightInversePerturbation(const double* p) {
  Matrix76 m = Matrix76::Zero();
  const Eigen::Vector4d q(p[0], p[1], p[2], p[3]);
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e[1 + i] = -0.5;
    m.block<4, 1>(0, i) = QuaternionProduct(q, e);
  }
  const Rigid3d pose = PoseBlockToRigid(p);
  m.block<3, 3>(4, 3) = -pose.RotationMatrix();
  return m;
}

// The pseudo-inverse of a symmetric PSD matrix, column-scaled to unit
// diagonal first (so the tolerance is unit-free); the rank it kept.
Eigen::MatrixXd ScaledPseudoInverse(const Eigen::MatrixXd& n, int* rank) {
  const int p = static_cast<int>(n.rows());
  Eigen::VectorXd d(p);
  for (int i = 0; i < p; ++i) d[i] = n(i, i) > 0.0 ? 1.0 / std::sqrt(n(i, i)) : 0.0;
  const Eigen::MatrixXd scaled = d.asDiagonal() * n * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const Eigen::VectorXd& l = eig.eigenvalues();
  const double top = l.size() > 0 ? l.maxCoeff() : 0.0;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(p);
  *rank = 0;
  for (int i = 0; i < p; ++i) {
    if (l[i] > 1e-14 * top) {
      inv[i] = 1.0 / l[i];
      ++*rank;
    }
  }
  return d.asDiagonal() * (eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose()) *
         d.asDiagonal();
}

// One view's share of the analysis.
struct ViewPart {
  std::vector<int> columns;  // the free columns its rows touch
  Eigen::MatrixXd information;  // J_v^T J_v on those columns
  Eigen::VectorXd score;        // J_v^T e_v on those columns
  int station = -1;
  // Kept for the reweighting (robot noise in the weights): the view's
  // whitened Jacobian on its columns, its residuals and G_v.
  RowMatrix jacobian;
  Eigen::VectorXd residuals;
  RowMatrix flange;  // m x 6, empty when the robot noise is not modelled
};

// s >= 0 solving the moment equations t s = b in least squares, the
// components in `held` kept at their values in `s`: every subset of the
// free components is tried, the feasible one with the smallest residual
// kept. False when no subset with s0 > 0 is feasible.
bool SolveComponents(const Eigen::Matrix3d& t, const Eigen::Vector3d& b, const std::array<bool, 3>& held,
                     Eigen::Vector3d* s) {
  // Rows scaled to unit norm: the three equations are in different units.
  Eigen::Matrix3d ts = t;
  Eigen::Vector3d bs = b;
  for (int k = 0; k < 3; ++k) {
    const double norm = t.row(k).norm();
    if (norm > 0.0) {
      ts.row(k) /= norm;
      bs[k] /= norm;
    }
  }
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_s = *s;
  bool found = false;
  for (int mask = 0; mask < 8; ++mask) {
    // mask bit k: component k free (estimated) in this subset.
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      if (held[k] && (mask >> k & 1)) ok = false;
    }
    if (!held[0] && !(mask & 1)) ok = false;  // the pixel noise is always estimated unless given
    if (!ok) continue;
    std::vector<int> free;
    for (int k = 0; k < 3; ++k)
      if (mask >> k & 1) free.push_back(k);
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      if (held[k]) x[k] = (*s)[k];
    Eigen::Vector3d rhs = bs - ts * x;
    if (!free.empty()) {
      Eigen::MatrixXd a(3, free.size());
      for (size_t c = 0; c < free.size(); ++c) a.col(c) = ts.col(free[c]);
      const Eigen::VectorXd y = a.colPivHouseholderQr().solve(rhs);
      if (!y.allFinite()) continue;
      for (size_t c = 0; c < free.size(); ++c) x[free[c]] = y[c];
    }
    bool feasible = x[0] > 0.0;
    for (int k = 1; k < 3; ++k) feasible = feasible && x[k] >= 0.0;
    if (!feasible) continue;
    const double r = (ts * x - bs).squaredNorm();
    // A larger subset wins at an equal fit (it explains the data as well).
    if (r < best * (1.0 - 1e-12)) {
      best = r;
      best_s = x;
      found = true;
    }
  }
  if (found) *s = best_s;
  return found;
}

}  // namespace

Eigen::Matrix<double, 7, 6> FlangeCorrectionJacobian(HandEyeSetup setup, const double* pose_block) {
  return setup == HandEyeSetup::kEyeToHand ? RightInversePerturbation(pose_block) : LeftPerturbation(pose_block);
}

Status RobotNoiseOptions::Validate() const {
  const auto bad = [](const std::optional<double>& v) { return v && !(std::isfinite(*v) && *v >= 0.0); };
  if (bad(given_sigma_rotation_rad)) return Status::Error("the robot's rotation sigma must be finite and >= 0");
  if (bad(given_sigma_translation_m)) return Status::Error("the robot's translation sigma must be finite and >= 0");
  if (given_pixel_variance_factor && !(*given_pixel_variance_factor > 0.0))
    return Status::Error("the pixel variance factor must be positive");
  if (max_columns < 1 || min_views < 1 || min_jackknife_views < 2)
    return Status::Error("robot noise: max_columns, min_views and min_jackknife_views must be positive");
  return Status::Ok();
}

StatusOr<RobotNoiseAnalysis> AnalyzeRobotNoise(BundleProblem* bp, const Dataset& dataset,
                                               const RobotNoiseOptions& options,
                                               const std::set<std::pair<int, std::string>>& excluded) {
  if (Status s = options.Validate(); !s.ok()) return s;
  RobotNoiseAnalysis out;
  const int p = static_cast<int>(bp->columns().size());
  if (p == 0) {
    out.message = "no free parameters";
    return out;
  }
  if (p > options.max_columns) {
    out.message = std::to_string(p) + " free parameters, more than the dense analysis' " +
                  std::to_string(options.max_columns) + ": robot noise and jackknife not computed";
    return out;
  }
  const bool eye_to_hand = dataset.robot.setup == HandEyeSetup::kEyeToHand;
  const bool planar = dataset.robot.model.base == BaseType::kPlanar;
  const int perturbed = eye_to_hand ? kStationBlock : kHandFromCameraBlock;
  const bool can_model = options.model && !(eye_to_hand && planar);

  // The feature blocks view by view, then every other block (priors).
  ceres::Problem& problem = bp->problem();
  std::map<int, std::vector<ceres::ResidualBlockId>> view_blocks;
  std::unordered_set<ceres::ResidualBlockId> feature_blocks, seen;
  {
    std::map<ceres::ResidualBlockId, bool> block_excluded;
    for (const FeatureBlock& f : bp->features()) {
      feature_blocks.insert(f.residual_block);
      const bool ex = excluded.count({f.observation, f.label()}) > 0;
      auto it = block_excluded.find(f.residual_block);
      // A block shared by several features (no robust loss) is never excluded.
      if (it == block_excluded.end()) {
        block_excluded[f.residual_block] = ex;
      } else {
        it->second = it->second && ex;
      }
    }
    for (const FeatureBlock& f : bp->features()) {
      if (block_excluded[f.residual_block] || !seen.insert(f.residual_block).second) continue;
      view_blocks[f.observation].push_back(f.residual_block);
    }
  }
  std::vector<ceres::ResidualBlockId> all, ordered, priors;
  problem.GetResidualBlocks(&all);
  std::vector<std::pair<int, int>> view_rows;  // per view: [begin, end) rows
  std::vector<int> view_observation;
  int rows = 0;
  for (const auto& [obs, blocks] : view_blocks) {
    const int begin = rows;
    for (ceres::ResidualBlockId id : blocks) {
      ordered.push_back(id);
      rows += problem.GetCostFunctionForResidualBlock(id)->num_residuals();
    }
    view_rows.emplace_back(begin, rows);
    view_observation.push_back(obs);
  }
  const int feature_rows = rows;
  for (ceres::ResidualBlockId id : all) {
    if (feature_blocks.count(id)) continue;
    ordered.push_back(id);
    priors.push_back(id);
  }
  out.views = static_cast<int>(view_rows.size());
  auto jacobian = WhitenedJacobian(bp, ordered);
  if (!jacobian.ok()) return jacobian.status();
  const ceres::CRSMatrix& j = *jacobian;
  std::vector<double> e;
  {
    ceres::Problem::EvaluateOptions eo;
    eo.residual_blocks = ordered;
    eo.apply_loss_function = false;
    eo.num_threads = 1;
    if (!problem.Evaluate(eo, nullptr, &e, nullptr, nullptr)) return Status::Error("the residuals do not evaluate");
  }
  if (static_cast<int>(e.size()) != j.num_rows || j.num_cols != p) {
    return Status::Error("robot noise: the Jacobian and the residuals disagree in size");
  }

  // Which station each free column belongs to.
  std::vector<int> column_station(p, -1);
  for (int c = 0; c < p; ++c) column_station[c] = bp->columns()[c].station;

  Eigen::MatrixXd n = Eigen::MatrixXd::Zero(p, p), kp = n, k1 = n, k2 = n, l11 = n, l12 = n, l22 = n;
  Eigen::Matrix3d tvv = Eigen::Matrix3d::Zero();  // tr(V_k V_j)
  Eigen::Vector3d q = Eigen::Vector3d::Zero();    // e^T V_k e
  std::vector<ViewPart> parts;
  parts.reserve(view_rows.size());
  for (size_t v = 0; v < view_rows.size(); ++v) {
    const auto [begin, end] = view_rows[v];
    const int m = end - begin;
    ViewPart part;
    part.station = dataset.observations[view_observation[v]].station;
    std::vector<int> local(p, -1);
    for (int r = begin; r < end; ++r) {
      for (int x = j.rows[r]; x < j.rows[r + 1]; ++x) {
        const int c = j.cols[x];
        if (local[c] < 0) {
          local[c] = static_cast<int>(part.columns.size());
          part.columns.push_back(c);
        }
      }
    }
    const int kc = static_cast<int>(part.columns.size());
    RowMatrix jv = RowMatrix::Zero(m, kc);
    for (int r = begin; r < end; ++r)
      for (int x = j.rows[r]; x < j.rows[r + 1]; ++x) jv(r - begin, local[j.cols[x]]) = j.values[x];
    const Eigen::Map<const Eigen::VectorXd> ev(e.data() + begin, m);
    part.information = jv.transpose() * jv;
    part.score = jv.transpose() * ev;
    for (int a = 0; a < kc; ++a)
      for (int b = 0; b < kc; ++b) n(part.columns[a], part.columns[b]) += part.information(a, b);
    q[0] += ev.squaredNorm();
    tvv(0, 0) += m;
    if (can_model) {
      // G_v: the view's whitened residuals by the flange correction.
      RowMatrix g(m, 6);
      int row = 0;
      for (ceres::ResidualBlockId id : view_blocks[view_observation[v]]) {
        const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
        std::vector<double*> params;
        problem.GetParameterBlocksForResidualBlock(id, &params);
        const int nr = cost->num_residuals();
        const int size = cost->parameter_block_sizes()[perturbed];
        if (size != kPoseBlockSize) {
          return Status::Error("robot noise: the perturbed block is not a pose (programmer error)");
        }
        std::vector<double> res(nr);
        RowMatrix d(nr, size);
        std::vector<double*> jac(params.size(), nullptr);
        jac[perturbed] = d.data();
        if (!cost->Evaluate(params.data(), res.data(), jac.data())) {
          return Status::Error("robot noise: a view's residuals do not evaluate");
        }
        const Matrix76 pert = FlangeCorrectionJacobian(dataset.robot.setup, params[perturbed]);
        g.middleRows(row, nr) = d * pert;
        row += nr;
      }
      part.flange = g;
      const auto gr = g.leftCols<3>(), gt = g.rightCols<3>();
      const Eigen::Matrix<double, 6, 6> c = g.transpose() * g;
      const Eigen::Matrix<double, 6, 1> ge = g.transpose() * ev;
      q[1] += ge.head<3>().squaredNorm();
      q[2] += ge.tail<3>().squaredNorm();
      tvv(0, 1) += gr.squaredNorm();
      tvv(0, 2) += gt.squaredNorm();
      tvv(1, 1) += c.topLeftCorner<3, 3>().squaredNorm();
      tvv(1, 2) += c.topRightCorner<3, 3>().squaredNorm();
      tvv(2, 2) += c.bottomRightCorner<3, 3>().squaredNorm();
      // B_k = J_v^T G_v,k on the view's columns, scattered into p.
      const Eigen::MatrixXd b = jv.transpose() * g;  // kc x 6
      Eigen::MatrixXd bf = Eigen::MatrixXd::Zero(p, 6);
      for (int a = 0; a < kc; ++a) bf.row(part.columns[a]) = b.row(a);
      const auto b1 = bf.leftCols<3>(), b2 = bf.rightCols<3>();
      k1.noalias() += b1 * b1.transpose();
      k2.noalias() += b2 * b2.transpose();
      l11.noalias() += b1 * c.topLeftCorner<3, 3>() * b1.transpose();
      l12.noalias() += b1 * c.topRightCorner<3, 3>() * b2.transpose();
      l22.noalias() += b2 * c.bottomRightCorner<3, 3>() * b2.transpose();
    }
    part.jacobian = std::move(jv);
    part.residuals = ev;
    parts.push_back(std::move(part));
  }
  const Eigen::MatrixXd k0 = n;  // the features' information, before the priors
  // The priors' rows (unit variance, known).
  for (int r = feature_rows; r < j.num_rows; ++r) {
    for (int x = j.rows[r]; x < j.rows[r + 1]; ++x)
      for (int y = j.rows[r]; y < j.rows[r + 1]; ++y) kp(j.cols[x], j.cols[y]) += j.values[x] * j.values[y];
  }
  n += kp;
  int rank = 0;
  const Eigen::MatrixXd ninv = ScaledPseudoInverse(n, &rank);
  if (rank < p) {
    out.message = "the information matrix has rank " + std::to_string(rank) + " of " + std::to_string(p);
    return out;
  }

  // The components.
  Eigen::Vector3d s(options.given_pixel_variance_factor.value_or(1.0),
                    std::pow(options.given_sigma_rotation_rad.value_or(0.0), 2),
                    std::pow(options.given_sigma_translation_m.value_or(0.0), 2));
  const bool rotation_given = options.given_sigma_rotation_rad.has_value();
  const bool translation_given = options.given_sigma_translation_m.has_value();
  std::array<bool, 3> held = {options.given_pixel_variance_factor.has_value(), !can_model || rotation_given,
                              !can_model || translation_given};
  if (can_model && out.views < options.min_views) {
    held[1] = held[2] = true;  // too few views to separate: held at the given values (0 unless given)
  }
  // tr(A B) as the sum of A o B^T: p^2 work, not the product's p^3.
  const auto tr2 = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return a.cwiseProduct(b.transpose()).sum();
  };
  const auto tr = [&](const Eigen::MatrixXd& a) { return tr2(ninv, a); };
  const Eigen::MatrixXd nk0 = ninv * k0, nk1 = ninv * k1, nk2 = ninv * k2, nkp = ninv * kp;
  const std::array<const Eigen::MatrixXd*, 3> nk = {&nk0, &nk1, &nk2};
  Eigen::Matrix3d t = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = q;
  if (can_model) {
    const Eigen::Matrix3d ttr = Eigen::Matrix3d(tvv.selfadjointView<Eigen::Upper>());
    Eigen::Matrix3d hv;  // tr(V_k H V_j) = tr(N^+ L_kj)
    hv(0, 0) = tr(k0);
    hv(0, 1) = hv(1, 0) = tr(k1);
    hv(0, 2) = hv(2, 0) = tr(k2);
    hv(1, 1) = tr(l11);
    hv(1, 2) = hv(2, 1) = tr(l12);
    hv(2, 2) = tr(l22);
    for (int a = 0; a < 3; ++a) {
      for (int c = 0; c < 3; ++c) t(a, c) = ttr(a, c) - 2.0 * hv(a, c) + tr2(*nk[a], *nk[c]);
      b[a] -= tr2(*nk[a], nkp);
    }
  } else {
    t(0, 0) = tvv(0, 0) - 2.0 * tr(k0) + tr2(nk0, nk0);
    b[0] -= tr2(nk0, nkp);
    t(1, 1) = t(2, 2) = 1.0;  // unused rows: held at 0
    b[1] = b[2] = 0.0;
  }
  bool conservative = false;
  bool solved = SolveComponents(t, b, held, &s);
  if (!solved && held[1] && held[2] && !held[0] && (s[1] > 0.0 || s[2] > 0.0)) {
    // The given robot noise explains more than the residuals hold: the
    // pixel noise is then taken as the residuals' own (the pixel-only
    // variance factor), the given robot noise on top of it (conservative).
    Eigen::Vector3d classic(1.0, 0.0, 0.0);
    if (SolveComponents(t, b, {false, true, true}, &classic)) {
      s[0] = classic[0];
      conservative = solved = true;
    }
  }
  if (!solved || !(s[0] > 0.0) || !s.allFinite()) {
    out.message = "the variance components have no positive solution (fewer residuals than parameters?)";
    return out;
  }
  out.modelled = can_model;
  if (!can_model) {
    out.message = options.model ? "robot noise not modelled for an eye-to-hand dataset on a planar base"
                                : "robot noise not modelled (as asked)";
  } else if (out.views < options.min_views && !(rotation_given && translation_given)) {
    out.message = "only " + std::to_string(out.views) + " views: the robot noise is not estimated (give it)";
  }
  if (conservative) {
    out.message = "the given robot noise explains more than the residuals hold: the pixel noise is taken as the "
                  "residuals' own, the robot noise on top of it (conservative)";
  }
  out.estimated = can_model && !(rotation_given && translation_given) && out.views >= options.min_views;
  out.pixel_variance_factor = s[0];
  if (can_model) out.variance_traces = Eigen::Vector3d(tvv(0, 0), tvv(0, 1), tvv(0, 2));
  out.sigma_rotation_rad = std::sqrt(std::max(0.0, s[1]));
  out.sigma_translation_m = std::sqrt(std::max(0.0, s[2]));
  Eigen::MatrixXd middle = s[0] * k0 + kp;
  if (can_model) middle += s[1] * k1 + s[2] * k2;
  out.covariance = ninv * middle * ninv;
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose()).eval();

  // The robot noise in the weights (the corrections delta_v solved with
  // their priors, Schur-eliminated view by view; see the header): one
  // Gauss-Newton step of the weighted problem from the refinement's
  // solution, its covariance N_W^-1, and the jackknife of the weighted
  // estimate.
  if (can_model && options.reweight && (s[1] > 0.0 || s[2] > 0.0)) {
    const double sr = std::sqrt(std::max(0.0, s[1])), st = std::sqrt(std::max(0.0, s[2]));
    Eigen::MatrixXd nw = kp;
    Eigen::VectorXd gw = Eigen::VectorXd::Zero(p);
    for (int r = feature_rows; r < j.num_rows; ++r)
      for (int x = j.rows[r]; x < j.rows[r + 1]; ++x) gw[j.cols[x]] += j.values[x] * e[r];
    // Per view, kept for the components' update below: G~, A = J^T G~ and
    // the factorised M = s0 I6 + G~^T G~.
    struct Weighted {
      RowMatrix gs;
      Eigen::MatrixXd a;  // kc x 6
      Eigen::LDLT<Eigen::Matrix<double, 6, 6>> mf;
      Eigen::MatrixXd info;   // J^T W J
      Eigen::VectorXd score;  // J^T W e
    };
    std::vector<Weighted> weighted(parts.size());
    for (size_t v = 0; v < parts.size(); ++v) {
      const ViewPart& part = parts[v];
      Weighted& w = weighted[v];
      w.gs = part.flange;
      w.gs.leftCols<3>() *= sr;
      w.gs.rightCols<3>() *= st;
      w.a = part.jacobian.transpose() * w.gs;
      Eigen::Matrix<double, 6, 6> m6 = w.gs.transpose() * w.gs;
      m6.diagonal().array() += s[0];
      w.mf.compute(m6);
      const Eigen::Matrix<double, 6, 1> ge = w.gs.transpose() * part.residuals;
      w.info = (part.information - w.a * w.mf.solve(w.a.transpose())) / s[0];
      w.score = (part.score - w.a * w.mf.solve(ge)) / s[0];
      for (size_t x = 0; x < part.columns.size(); ++x) {
        gw[part.columns[x]] += w.score[x];
        for (size_t y = 0; y < part.columns.size(); ++y) nw(part.columns[x], part.columns[y]) += w.info(x, y);
      }
    }
    int wrank = 0;
    const Eigen::MatrixXd nwinv = ScaledPseudoInverse(nw, &wrank);
    if (wrank == p) {
      out.reweight_step = -nwinv * gw;
      out.reweighted = true;
      out.covariance = 0.5 * (nwinv + nwinv.transpose());
      // The variance components again at the weighted solution (Foerstner's
      // iteration; at its fixed point REML): sigma_k^2' = sigma_k^2 Omega_k / r_k,
      // Omega_k the group's weighted squared residuals (the corrections'
      // estimates delta~_v for the robot, the features' residuals after
      // them for the pixels), r_k its redundancy n_k - tr(N_full^-1 N_k).
      // In the corrections scaled to unit prior (delta~ = delta / sigma):
      //   delta~_v = -M^-1 G~^T e^_v,  e^_v = e_v + J_v step,  M = s0 I6 + G~^T G~,
      //   Cov(delta~_v) = s0 M^-1 + M^-1 A^T N_W^-1 A M^-1   (A = J_v^T G~ on its columns).
      std::vector<Eigen::VectorXd> steps(parts.size());  // the step on each view's columns
      {
        double omega_rot = 0.0, omega_t = 0.0, pixel_ss = 0.0, share_rot = 0.0, share_t = 0.0;
        for (size_t v = 0; v < parts.size(); ++v) {
          const ViewPart& part = parts[v];
          const Weighted& w = weighted[v];
          const int kc = static_cast<int>(part.columns.size());
          Eigen::VectorXd step(kc);
          Eigen::MatrixXd cov_cols(kc, kc);
          for (int x = 0; x < kc; ++x) {
            step[x] = out.reweight_step[part.columns[x]];
            for (int y = 0; y < kc; ++y) cov_cols(x, y) = nwinv(part.columns[x], part.columns[y]);
          }
          steps[v] = step;
          const Eigen::VectorXd ehat = part.residuals + part.jacobian * step;
          const Eigen::Matrix<double, 6, 1> delta = -w.mf.solve(w.gs.transpose() * ehat);
          pixel_ss += (ehat + w.gs * delta).squaredNorm();
          omega_rot += delta.head<3>().squaredNorm();
          omega_t += delta.tail<3>().squaredNorm();
          const Eigen::MatrixXd ma = w.mf.solve(w.a.transpose());  // 6 x kc
          Eigen::Matrix<double, 6, 6> cov = s[0] * w.mf.solve(Eigen::Matrix<double, 6, 6>::Identity());
          cov += ma * cov_cols * ma.transpose();
          share_rot += cov.topLeftCorner<3, 3>().trace();
          share_t += cov.bottomRightCorner<3, 3>().trace();
        }
        const double dims = p + 6.0 * parts.size();
        const double share_p = tr2(nwinv, kp);
        const double share_0 = dims - share_rot - share_t - share_p;
        const double r0 = feature_rows - share_0, rrot = 3.0 * parts.size() - share_rot,
                     rt = 3.0 * parts.size() - share_t;
        Eigen::Vector3d next = s;
        // Every component (the caller keeps those the user gave).
        if (r0 > 0.0) next[0] = pixel_ss / r0;
        if (rrot > 0.0 && s[1] > 0.0) next[1] = s[1] * omega_rot / rrot;
        if (rt > 0.0 && s[2] > 0.0) next[2] = s[2] * omega_t / rt;
        if (next.allFinite() && next[0] > 0.0) out.updated_components = next;
      }
      // At the weighted estimate each view's score is its share of the
      // zero gradient there: J_v^T W_v (e_v + J_v step).
      n = nw;
      for (size_t v = 0; v < parts.size(); ++v) {
        parts[v].information = weighted[v].info;
        parts[v].score = weighted[v].score + weighted[v].info * steps[v];
      }
    }
  }

  // The jackknife.
  if (!options.jackknife) {
    out.jackknife_message = "not asked for";
    return out;
  }
  if (out.views < options.min_jackknife_views) {
    out.jackknife_message = "only " + std::to_string(out.views) + " views (the jackknife needs " +
                            std::to_string(options.min_jackknife_views) + ")";
    return out;
  }
  // One p x p factorisation per view: kept to about a second of work.
  const double flops = static_cast<double>(parts.size()) * p * p * p / 3.0;
  if (flops > options.max_jackknife_flops) {
    out.jackknife_message = "skipped: " + std::to_string(parts.size()) + " views of " + std::to_string(p) +
                            " free parameters each (" + std::to_string(static_cast<long long>(flops / 1e9)) +
                            " Gflop, more than the limit)";
    return out;
  }
  std::map<int, int> views_per_station;
  for (const ViewPart& part : parts) ++views_per_station[part.station];
  std::vector<Eigen::VectorXd> moves;
  std::vector<std::vector<bool>> defined;
  Eigen::VectorXd d(p);
  for (int c = 0; c < p; ++c) d[c] = n(c, c) > 0.0 ? 1.0 / std::sqrt(n(c, c)) : 0.0;
  for (const ViewPart& part : parts) {
    // Columns that only this view determines (a station seen once) are
    // left out of its refit; they have no jackknife.
    std::vector<bool> keep(p, true);
    if (views_per_station[part.station] <= 1) {
      for (int c = 0; c < p; ++c) keep[c] = column_station[c] != part.station;
    }
    Eigen::MatrixXd reduced = n;
    Eigen::VectorXd score = Eigen::VectorXd::Zero(p);
    for (size_t a = 0; a < part.columns.size(); ++a) {
      score[part.columns[a]] = part.score[a];
      for (size_t c = 0; c < part.columns.size(); ++c)
        reduced(part.columns[a], part.columns[c]) -= part.information(a, c);
    }
    std::vector<int> idx;
    for (int c = 0; c < p; ++c)
      if (keep[c]) idx.push_back(c);
    const int r = static_cast<int>(idx.size());
    if (r == 0) continue;  // nothing left to refit
    Eigen::MatrixXd a(r, r);
    Eigen::VectorXd g(r);
    for (int x = 0; x < r; ++x) {
      g[x] = d[idx[x]] * score[idx[x]];
      for (int y = 0; y < r; ++y) a(x, y) = d[idx[x]] * reduced(idx[x], idx[y]) * d[idx[y]];
    }
    Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
    const Eigen::VectorXd diag = ldlt.vectorD();
    if (ldlt.info() != Eigen::Success || !(diag.minCoeff() > 1e-12 * std::max(1.0, diag.maxCoeff()))) {
      continue;  // leaving this view out leaves something undetermined
    }
    const Eigen::VectorXd y = ldlt.solve(g);
    Eigen::VectorXd move = Eigen::VectorXd::Zero(p);
    std::vector<bool> def(p, false);
    for (int x = 0; x < r; ++x) {
      move[idx[x]] = d[idx[x]] * y[x];
      def[idx[x]] = true;
    }
    moves.push_back(move);
    defined.push_back(def);
  }
  out.jackknife_views = static_cast<int>(moves.size());
  if (out.jackknife_views < options.min_jackknife_views) {
    out.jackknife_message = "only " + std::to_string(out.jackknife_views) + " views can be left out one at a time";
    return out;
  }
  // Per pair of columns, over the refits that define both.
  Eigen::MatrixXd sum2 = Eigen::MatrixXd::Zero(p, p), count = sum2;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(p), mean_count = Eigen::VectorXd::Zero(p);
  for (size_t v = 0; v < moves.size(); ++v)
    for (int c = 0; c < p; ++c)
      if (defined[v][c]) {
        mean[c] += moves[v][c];
        mean_count[c] += 1.0;
      }
  for (int c = 0; c < p; ++c) mean[c] = mean_count[c] > 0 ? mean[c] / mean_count[c] : 0.0;
  for (size_t v = 0; v < moves.size(); ++v) {
    const Eigen::VectorXd dv = moves[v] - mean;
    for (int a = 0; a < p; ++a) {
      if (!defined[v][a]) continue;
      for (int c = 0; c < p; ++c) {
        if (!defined[v][c]) continue;
        sum2(a, c) += dv[a] * dv[c];
        count(a, c) += 1.0;
      }
    }
  }
  out.jackknife_covariance = Eigen::MatrixXd::Constant(p, p, std::numeric_limits<double>::quiet_NaN());
  for (int a = 0; a < p; ++a)
    for (int c = 0; c < p; ++c)
      if (count(a, c) >= options.min_jackknife_views) {
        const double m = count(a, c);
        out.jackknife_covariance(a, c) = (m - 1.0) / m * sum2(a, c);
      }
  out.has_jackknife = true;
  return out;
}

}  // namespace activecal

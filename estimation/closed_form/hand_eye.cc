#include "estimation/closed_form/hand_eye.h"

#include <cmath>
#include <algorithm>
#include <map>
#include <sstream>
#include <vector>

#include <Eigen/SVD>

namespace activecal {

Status HandEyeOptions::Validate() const {
  if (!(min_pair_rotation_rad >= 0.0 && min_pair_rotation_rad < M_PI)) {
    return Status::Error("min_pair_rotation_rad must be in [0, pi)");
  }
  if (!(min_axis_spread >= 0.0 && min_axis_spread < 1.0)) return Status::Error("min_axis_spread must be in [0, 1)");
  return Status::Ok();
}

namespace {

// The rotation closest to `nominal` among those taking unit `from` to unit
// `to`: nominal corrected by the smallest rotation aligning nominal * from
// with to (the rotation about `to` stays the nominal one).
Eigen::Matrix3d AlignKeepingNominal(const Eigen::Matrix3d& nominal, const Eigen::Vector3d& from,
                                    const Eigen::Vector3d& to) {
  const Eigen::Vector3d mapped = nominal * from;
  const Eigen::Quaterniond fix = Eigen::Quaterniond::FromTwoVectors(mapped, to);
  return fix.toRotationMatrix() * nominal;
}

}  // namespace

StatusOr<HandEyeSolution> SolveHandEye(const std::vector<MotionPair>& pairs, const Rigid3d& nominal,
                                       const HandEyeOptions& options) {
  if (const Status s = options.Validate(); !s.ok()) return s;
  if (pairs.empty()) return Status::Error("hand-eye: no pair of views at one station (AX = XB needs two)");
  HandEyeSolution out;

  // Rotation: orthogonal Procrustes on the rotation vectors, alpha = R beta.
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  // of the hand axes, weighted by angle^2
  for (const MotionPair& p : pairs) {
    const Eigen::Vector3d alpha = p.hand_motion.AngleAxis();
    const Eigen::Vector3d beta = p.camera_motion.AngleAxis();
    if (!alpha.allFinite() || !beta.allFinite() || alpha.norm() < options.min_pair_rotation_rad) continue;
    m += alpha * beta.transpose();
    scatter += alpha * alpha.transpose();
    ++out.pairs_used;
  }
  const Eigen::Matrix3d r_nominal = nominal.RotationMatrix();
  Eigen::Matrix3d r = r_nominal;
  std::ostringstream why;
  if (out.pairs_used == 0) {
    why << "the arm's relative rotations at every station are below " << options.min_pair_rotation_rad
        << " rad: the hand-eye rotation cannot be determined, nominal kept";
  } else {
    const Eigen::JacobiSVD<Eigen::Matrix3d> axes(scatter, Eigen::ComputeFullU);
    const Eigen::Vector3d s = axes.singularValues();
    if (s[1] > options.min_axis_spread * options.min_axis_spread * s[0]) {
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
      d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
      r = svd.matrixU() * d * svd.matrixV().transpose();
      out.rotation_determined = true;
    } else {
      // One common axis: R is fixed up to a rotation about it. Align the
      // camera's mean axis with the hand's and keep nominal about the axis.
      const Eigen::Vector3d hand_axis = axes.matrixU().col(0);
      Eigen::Vector3d camera_axis = (m.transpose() * hand_axis).normalized();
      r = AlignKeepingNominal(r_nominal, camera_axis, hand_axis);
      const Eigen::Vector3d axis_hand = hand_axis;
      why << "the arm's relative rotations at every station share one axis (hand frame "
          << axis_hand.transpose().format(Eigen::IOFormat(3, 0, " ", " ", "", "", "(", ")"))
          << "): the hand-eye rotation about it and the translation along it cannot be determined, nominal kept";
    }
  }

  // Translation: (R_A - I) t = R t_B - t_A, least squares; directions the
  // pairs leave undetermined keep the nominal translation (minimum-norm
  // correction of it).
  Eigen::MatrixXd a(3 * pairs.size(), 3);
  Eigen::VectorXd b(3 * pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Matrix3d ra = pairs[i].hand_motion.RotationMatrix();
    a.block<3, 3>(3 * i, 0) = ra - Eigen::Matrix3d::Identity();
    b.segment<3>(3 * i) = r * pairs[i].camera_motion.translation - pairs[i].hand_motion.translation;
  }
  const Eigen::VectorXd rhs = b - a * nominal.translation;
  Eigen::JacobiSVD<Eigen::MatrixXd> tsvd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector3d sv = tsvd.singularValues();
  // (R_A - I) has singular values 2 sin(angle / 2): the same threshold as
  // the rotation's.
  const double threshold = 2.0 * std::sin(0.5 * std::max(options.min_pair_rotation_rad, 1e-9)) * options.min_axis_spread;
  tsvd.setThreshold(sv[0] > 0.0 ? threshold / sv[0] : 1.0);
  const Eigen::Vector3d delta = sv[0] > 0.0 ? Eigen::Vector3d(tsvd.solve(rhs)) : Eigen::Vector3d::Zero();
  out.translation_determined = tsvd.rank() == 3;
  if (!out.translation_determined && out.rotation_determined && why.str().empty()) {
    why << "the arm's relative rotations leave the hand-eye translation along " << (3 - tsvd.rank())
        << " direction(s) undetermined, nominal kept there";
  }
  out.hand_from_camera = Rigid3d(r, nominal.translation + delta);
  out.degenerate = why.str();

  double rot2 = 0.0, tr2 = 0.0;
  for (const MotionPair& p : pairs) {
    const Rigid3d ax = p.hand_motion * out.hand_from_camera;
    const Rigid3d xb = out.hand_from_camera * p.camera_motion;
    rot2 += std::pow(RotationAngleBetween(ax.rotation, xb.rotation), 2);
    tr2 += (ax.translation - xb.translation).squaredNorm();
  }
  out.rotation_rms_rad = std::sqrt(rot2 / pairs.size());
  out.translation_rms_m = std::sqrt(tr2 / pairs.size());
  return out;
}

Status LocatedHandEyeOptions::Validate() const {
  if (!(depth_weight >= 0.0 && depth_weight <= 1.0)) return Status::Error("depth_weight must be in [0, 1]");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return Status::Error("rank_tolerance must be in (0, 1)");
  return Status::Ok();
}

namespace {

// One located point: its weight W (the camera-frame weights turned into the
// base frame), its view's arm pose and its group (a station's point).
struct LocatedTerm {
  Eigen::Matrix3d w;
  Eigen::Matrix3d r_bh;                    // base_from_hand's rotation
  const Eigen::Vector3d* p = nullptr;      // the point in its camera frame
  const Eigen::Vector3d* t_bh = nullptr;   // base_from_hand's translation
  int group = 0;
};

// The normal equations of sum_i (b - G_i x - g_i)^T W_i (b - G_i x - g_i)
// with each group's b (a station's point in the base frame) eliminated,
// solved for x (N unknowns, fixed size); false when rank-deficient. A group
// of one point carries no constraint and is left out.
// `linearize(term, &G, &g)` gives a term's G (3 x N) and g.
template <int N, typename Linearize>
bool SolveEliminated(const std::vector<LocatedTerm>& terms, int num_groups, double rank_tolerance,
                     const Linearize& linearize, Eigen::Matrix<double, N, 1>* x) {
  using Gmat = Eigen::Matrix<double, 3, N>;
  struct Group {
    Eigen::Matrix3d sum_w = Eigen::Matrix3d::Zero();
    Gmat sum_wg = Gmat::Zero();
    Eigen::Vector3d sum_wgg = Eigen::Vector3d::Zero();
    Eigen::Matrix<double, N, N> sum_gwg = Eigen::Matrix<double, N, N>::Zero();
    Eigen::Matrix<double, N, 1> sum_gwg0 = Eigen::Matrix<double, N, 1>::Zero();
    int count = 0;
  };
  std::vector<Group> groups(static_cast<size_t>(num_groups));
  for (const LocatedTerm& term : terms) {
    Gmat g;
    Eigen::Vector3d g0;
    linearize(term, &g, &g0);
    Group& grp = groups[static_cast<size_t>(term.group)];
    const Gmat wg = term.w * g;
    grp.sum_w += term.w;
    grp.sum_wg += wg;
    grp.sum_wgg += term.w * g0;
    grp.sum_gwg += g.transpose() * wg;
    grp.sum_gwg0 += wg.transpose() * g0;
    ++grp.count;
  }
  Eigen::Matrix<double, N, N> h = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> b = Eigen::Matrix<double, N, 1>::Zero();
  for (const Group& grp : groups) {
    if (grp.count < 2) continue;
    const Eigen::Matrix3d inv = grp.sum_w.inverse();
    h += grp.sum_gwg - grp.sum_wg.transpose() * inv * grp.sum_wg;
    b += grp.sum_gwg0 - grp.sum_wg.transpose() * inv * grp.sum_wgg;
  }
  // Minimise x^T H x + 2 b^T x: H x = -b, with H scaled to a unit diagonal.
  Eigen::Matrix<double, N, 1> d = h.diagonal().cwiseAbs().cwiseSqrt();
  for (int i = 0; i < N; ++i) d[i] = d[i] > 0.0 ? 1.0 / d[i] : 1.0;
  const Eigen::Matrix<double, N, N> hs = d.asDiagonal() * h * d.asDiagonal();
  Eigen::JacobiSVD<Eigen::Matrix<double, N, N>> svd(hs, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  if (!(sv[N - 1] > rank_tolerance * sv[0])) return false;
  *x = d.asDiagonal() * svd.solve(-(d.asDiagonal() * b));
  return x->allFinite();
}

}  // namespace

StatusOr<HandEyeSolution> SolveHandEyeFromLocatedPoints(const std::vector<LocatedPointView>& views,
                                                        const Rigid3d& nominal,
                                                        const LocatedHandEyeOptions& options) {
  if (const Status s = options.Validate(); !s.ok()) return s;
  const Eigen::Matrix3d r_nominal = nominal.RotationMatrix();
  // Each point's weight in the camera frame: across the ray 1, along it
  // depth_weight^2; in the base frame through the nominal rotation.
  std::vector<LocatedTerm> terms;
  std::map<std::pair<int, int>, int> group_of;  // (station, point id) -> group
  for (const LocatedPointView& v : views) {
    const Eigen::Matrix3d r_bh = v.base_from_hand.RotationMatrix();
    const Eigen::Matrix3d r = r_bh * r_nominal;  // base_from_camera, nominal
    for (size_t k = 0; k < v.point_ids.size() && k < v.camera_points.size(); ++k) {
      const Eigen::Vector3d& p_c = v.camera_points[k];
      const Eigen::Vector3d ray = p_c.normalized();
      const Eigen::Matrix3d w_c =
          Eigen::Matrix3d::Identity() - (1.0 - options.depth_weight * options.depth_weight) * ray * ray.transpose();
      LocatedTerm term;
      term.w = r * w_c * r.transpose() / std::max(p_c.squaredNorm(), 1e-12);
      term.r_bh = r_bh;
      term.p = &p_c;
      term.t_bh = &v.base_from_hand.translation;
      term.group = group_of.emplace(std::make_pair(v.station, v.point_ids[k]), static_cast<int>(group_of.size()))
                       .first->second;
      terms.push_back(term);
    }
  }
  const int num_groups = static_cast<int>(group_of.size());
  HandEyeSolution out;
  for (const LocatedPointView& v : views) out.pairs_used += static_cast<int>(v.point_ids.size());
  // Unknown x = (vec R_X column-major (9), t_X (3)); per view and point
  // G x = R_bh (R_X p + t_X), g = t_bh.
  Eigen::Matrix<double, 12, 1> x;
  const bool rotation_ok = SolveEliminated<12>(
      terms, num_groups, options.rank_tolerance,
      [](const LocatedTerm& term, Eigen::Matrix<double, 3, 12>* g, Eigen::Vector3d* g0) {
        // R_X p = (p^T kron I) vec(R_X).
        for (int c = 0; c < 3; ++c) g->block<3, 3>(0, 3 * c) = term.r_bh * (*term.p)[c];
        g->block<3, 3>(0, 9) = term.r_bh;
        *g0 = *term.t_bh;
      },
      &x);
  Eigen::Matrix3d r = r_nominal;
  std::ostringstream why;
  if (rotation_ok) {
    Eigen::Matrix3d m;
    for (int c = 0; c < 3; ++c) m.col(c) = x.segment<3>(3 * c);
    if (m.determinant() > 0.0) {
      r = ProjectToRotation(m);
      out.rotation_determined = true;
    } else {
      why << "the located points give no proper rotation; ";
    }
  } else {
    why << "the arm's motions and the located points do not determine the hand-eye rotation; ";
  }
  // t_X with R_X fixed: G x = R_bh t_X, g = R_bh R_X p + t_bh.
  Eigen::Matrix<double, 3, 1> xt;
  const bool translation_ok = SolveEliminated<3>(
      terms, num_groups, options.rank_tolerance,
      [&r](const LocatedTerm& term, Eigen::Matrix<double, 3, 3>* g, Eigen::Vector3d* g0) {
        *g = term.r_bh;
        *g0 = term.r_bh * (r * *term.p) + *term.t_bh;
      },
      &xt);
  Eigen::Vector3d t = nominal.translation;
  if (translation_ok) {
    t = xt;
    out.translation_determined = true;
  } else {
    why << "the arm's motions do not determine the hand-eye translation";
  }
  if (!out.rotation_determined && !out.translation_determined) {
    return Status::Error("hand-eye from located points: " + why.str());
  }
  out.hand_from_camera = Rigid3d(r, t);
  std::string w = why.str();
  if (!w.empty()) out.degenerate = w + " (nominal kept)";
  return out;
}

}  // namespace activecal

#include "estimation/closed_form/line_solver.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "geometry/lines.h"

namespace activecal {
namespace {

// Finite and of a magnitude that cannot overflow the products below: the
// non-finite and absurd inputs are rejected up front (pixels or metres of
// 1e12 are not data).
template <typename V>
bool Plausible(const V& v) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() < 1e12;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// A line in the solver's working image coordinates: unit normal n of the
// image line, unit 3-D direction d, a 3-D point p, and its direction group.
struct WorkLine {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d d = Eigen::Vector3d::UnitX();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  int group = 0;
};

// Rotation candidate in working coordinates (f_w, S_w relative to them).
struct Candidate {
  Eigen::Matrix3d rotation;
  double focal_w = 1.0;
  double scale_w = 1.0;
};

LineSolverSummary Fail(LineSolverSummary summary, LineSolverStatus status,
                       const std::string& message) {
  summary.status = status;
  summary.message = message;
  summary.solutions.clear();
  return summary;
}

// Metric image coordinates relative to the image centre (eqs. 1-5).
Eigen::Vector2d Metric(const Camera& camera, const Eigen::Vector2d& uv) {
  return Eigen::Vector2d((uv.x() - camera.cx) * camera.pixel_pitch_x,
                         (uv.y() - camera.cy) * camera.pixel_pitch_y);
}

// Distinct directions (sign ignored) and the group of every line.
struct DirectionAnalysis {
  std::vector<Eigen::Vector3d> distinct;
  LandmarkShape shape = LandmarkShape::kUnknown;
  Eigen::Matrix3d plane_frame = Eigen::Matrix3d::Identity();  // columns e1, e2, normal
};

// Cells of a uniform grid over vectors (directions, points, pixels): every
// vector within `radius` of v lies in a cell that v's box of +-radius meets,
// so a neighbour query looks at those few cells instead of at every vector.
class VectorGrid {
 public:
  // Cells 16 radii wide: the box of +-radius around a vector then meets
  // one cell per axis most of the time, two at most.
  explicit VectorGrid(double radius) : radius_(std::max(radius, 1e-15)), cell_(16.0 * radius_) {}

  // Calls visit(index) for every vector stored in a cell that the box of
  // +-radius around v meets (a superset of those within radius of v).
  template <typename Visit>
  void ForNeighbours(const Eigen::Vector3d& v, Visit visit) const {
    const Key lo = KeyOf(v - Eigen::Vector3d::Constant(radius_)), hi = KeyOf(v + Eigen::Vector3d::Constant(radius_));
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z) {
          const auto it = cells_.find(Key{x, y, z});
          if (it == cells_.end()) continue;
          for (int index : it->second) visit(index);
        }
  }
  void Insert(const Eigen::Vector3d& v, int index) { cells_[KeyOf(v)].push_back(index); }

 private:
  using Key = std::array<int64_t, 3>;
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = 1469598103934665603ull;
      for (int64_t x : k) h = (h ^ static_cast<uint64_t>(x)) * 1099511628211ull;
      return static_cast<size_t>(h);
    }
  };
  Key KeyOf(const Eigen::Vector3d& v) const {
    Key k;
    // Callers pass finite vectors of magnitude <= 1e12 (Plausible); the
    // clamp only keeps absurd cells representable.
    for (int i = 0; i < 3; ++i) k[i] = static_cast<int64_t>(std::floor(std::clamp(v(i) / cell_, -4e18, 4e18)));
    return k;
  }
  double radius_, cell_;
  std::unordered_map<Key, std::vector<int>, KeyHash> cells_;
};

// Groups the lines by direction, sign ignored: a line joins the first group
// (in order of creation) whose direction is within the tolerance, else
// founds one. Groups are looked up in a grid (linear in the lines, where a
// scan of all groups per line is quadratic on a large target).
DirectionAnalysis AnalyzeDirections(std::vector<WorkLine>* lines, const LineSolverOptions& options) {
  DirectionAnalysis a;
  const double cos_tol = std::cos(options.parallel_tolerance_rad);
  // |cos(angle)| >= cos_tol puts two unit vectors (one of them negated)
  // within the chord 2 sin(tol / 2) of each other.
  VectorGrid grid(2.0 * std::sin(0.5 * options.parallel_tolerance_rad) * (1.0 + 1e-9));
  for (WorkLine& line : *lines) {
    int group = -1;
    auto consider = [&](int g) {
      if ((group < 0 || g < group) && std::abs(a.distinct[g].dot(line.d)) >= cos_tol) group = g;
    };
    grid.ForNeighbours(line.d, consider);
    grid.ForNeighbours(-line.d, consider);
    if (group < 0) {
      group = static_cast<int>(a.distinct.size());
      a.distinct.push_back(line.d);
      grid.Insert(line.d, group);
    }
    line.group = group;
  }
  if (a.distinct.size() < 2) return a;
  Eigen::MatrixXd dirs(a.distinct.size(), 3);
  for (size_t g = 0; g < a.distinct.size(); ++g) dirs.row(g) = a.distinct[g].transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(dirs, Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues().size() == 3
                                 ? Eigen::Vector3d(svd.singularValues())
                                 : Eigen::Vector3d(svd.singularValues()(0), svd.singularValues()(1), 0.0);
  const bool planar = sv(2) <= options.planar_tolerance * sv(0);
  a.shape = planar ? LandmarkShape::kPlanar : LandmarkShape::kGeneral;
  Eigen::Matrix3d v = svd.matrixV();
  if (v.determinant() < 0) v.col(2) = -v.col(2);
  a.plane_frame = v;
  return a;
}

// Largest / smallest of the first `used` singular values; inf when the
// smallest is below the rank tolerance.
struct RankCheck {
  bool rank_ok = false;
  double condition = kInf;
};
RankCheck CheckRank(const Eigen::VectorXd& sv, int used, double rank_tolerance) {
  RankCheck c;
  if (sv.size() < used || used <= 0 || !(sv(0) > 0)) return c;
  const double smallest = sv(used - 1);
  c.rank_ok = smallest > rank_tolerance * sv(0);
  c.condition = c.rank_ok ? sv(0) / smallest : kInf;
  return c;
}

// The R factor of a tall N x C matrix, padded to C x C: same singular
// values and right singular vectors, so the SVD runs on a small fixed-size
// matrix (cost O(N C^2) for the QR instead of a Jacobi sweep over N rows).
template <int C>
Eigen::Matrix<double, C, C> SquareFactor(const Eigen::Matrix<double, Eigen::Dynamic, C>& a) {
  Eigen::Matrix<double, C, C> r = Eigen::Matrix<double, C, C>::Zero();
  if (a.rows() <= C) {
    r.topRows(a.rows()) = a;
    return r;
  }
  Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, C>> qr(a);
  r = qr.matrixQR().template topRows<C>().template triangularView<Eigen::Upper>();
  return r;
}

// General landmark: vec(M), M = diag(S, 1, 1/f) R, from kron(d, n)^T vec(M) = 0 (eq. 20).
LineSolverStatus SolveGeneral(const std::vector<WorkLine>& lines, const LineSolverOptions& options,
                              bool estimate_intrinsics, std::vector<Candidate>* out,
                              double* condition, std::string* message) {
  const int n = static_cast<int>(lines.size());
  if (n < 8) {
    *message = "general landmark needs >= 8 lines, got " + std::to_string(n);
    return LineSolverStatus::kTooFewCorrespondences;
  }
  Eigen::Matrix<double, Eigen::Dynamic, 9> a(n, 9);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) a.block<1, 3>(i, 3 * j) = lines[i].d(j) * lines[i].n.transpose();
  }
  Eigen::Matrix<double, 9, 1> h;
  if (!options.use_paper_r5_form) {
    Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(SquareFactor<9>(a), Eigen::ComputeFullV);
    const RankCheck rc = CheckRank(svd.singularValues(), 8, options.rank_tolerance);
    *condition = rc.condition;
    if (!rc.rank_ok) {
      *message = "the N x 9 line system has rank < 8 (need >= 4 non-coplanar directions, lines not through one point)";
      return LineSolverStatus::kRankDeficient;
    }
    if (rc.condition > options.max_condition_number) {
      *message = "the N x 9 line system is ill conditioned (condition " + std::to_string(rc.condition) + ")";
      return LineSolverStatus::kIllConditioned;
    }
    h = svd.matrixV().col(8);
  } else {
    // Eqs. (20)-(22): divide by r5 (index 4 of vec(M)), solve N x 8 by SVD.
    Eigen::Matrix<double, Eigen::Dynamic, 8> a8(n, 8);
    a8.leftCols<4>() = a.leftCols<4>();
    a8.rightCols<4>() = a.rightCols<4>();
    const Eigen::VectorXd b = -a.col(4);
    Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 8>> svd(a8, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const RankCheck rc = CheckRank(svd.singularValues(), 8, options.rank_tolerance);
    *condition = rc.condition;
    if (!rc.rank_ok) {
      *message = "the N x 8 system of eq. (21) has rank < 8";
      return LineSolverStatus::kRankDeficient;
    }
    if (rc.condition > options.max_condition_number) {
      *message = "the N x 8 system of eq. (21) is ill conditioned (condition " +
                 std::to_string(rc.condition) + "; r5 near zero?)";
      return LineSolverStatus::kIllConditioned;
    }
    const Eigen::Matrix<double, 8, 1> x = svd.solve(b);
    h << x.head<4>(), 1.0, x.tail<4>();
  }
  const Eigen::Matrix3d m = Eigen::Map<const Eigen::Matrix3d>(h.data());  // column-major
  const Eigen::Vector3d rho = m.rowwise().norm();
  if (!(rho.minCoeff() > options.rank_tolerance * rho.maxCoeff()) || !m.allFinite()) {
    *message = "a row of M = diag(S, 1, 1/f) R vanished: f or S undetermined";
    return LineSolverStatus::kIntrinsicsUndetermined;
  }
  Candidate c;
  Eigen::Matrix3d r;
  if (estimate_intrinsics) {
    // |lambda| = |second row|; S and f from the first and third rows.
    c.scale_w = rho(0) / rho(1);
    c.focal_w = rho(1) / rho(2);
    r = rho.cwiseInverse().asDiagonal() * m;
  } else {
    r = m / rho.mean();
  }
  if (r.determinant() < 0) r = -r;  // det R = +1 fixes the sign of the null vector
  c.rotation = ProjectToRotation(r);
  out->push_back(c);
  return LineSolverStatus::kOk;
}

// Planar landmark, in the plane's own frame (d = (d1, d2, 0)): the first two
// columns of M from kron(d2, n)^T vec(M2) = 0, then 1/S^2 and f^2 from the
// orthonormality of those columns of R.
LineSolverStatus SolvePlanar(const std::vector<WorkLine>& lines, const DirectionAnalysis& dirs,
                             const LineSolverOptions& options, bool estimate_intrinsics,
                             std::vector<Candidate>* out, double* condition, std::string* message) {
  const int n = static_cast<int>(lines.size());
  if (dirs.distinct.size() < 3) {
    *message = "planar landmark with only " + std::to_string(dirs.distinct.size()) +
               " distinct line directions (e.g. one square's edges): f and S are undetermined; need >= 3";
    return estimate_intrinsics ? LineSolverStatus::kIntrinsicsUndetermined
                               : LineSolverStatus::kTooFewCorrespondences;
  }
  if (n < 5) {
    *message = "planar landmark needs >= 5 lines, got " + std::to_string(n);
    return LineSolverStatus::kTooFewCorrespondences;
  }
  const Eigen::Matrix3d& p = dirs.plane_frame;
  Eigen::Matrix<double, Eigen::Dynamic, 6> a(n, 6);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d dp = p.transpose() * lines[i].d;
    a.block<1, 3>(i, 0) = dp(0) * lines[i].n.transpose();
    a.block<1, 3>(i, 3) = dp(1) * lines[i].n.transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(SquareFactor<6>(a), Eigen::ComputeFullV);
  const RankCheck rc = CheckRank(svd.singularValues(), 5, options.rank_tolerance);
  *condition = rc.condition;
  if (!rc.rank_ok) {
    *message = "the N x 6 planar line system has rank < 5 (lines through one point?)";
    return LineSolverStatus::kRankDeficient;
  }
  if (rc.condition > options.max_condition_number) {
    *message = "the N x 6 planar line system is ill conditioned (condition " + std::to_string(rc.condition) + ")";
    return LineSolverStatus::kIllConditioned;
  }
  const Eigen::Matrix<double, 6, 1> h = svd.matrixV().col(5);
  const Eigen::Vector3d ca = h.head<3>(), cb = h.tail<3>();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  // diag(1/S, 1, f) in working units
  Candidate c;
  if (estimate_intrinsics) {
    // u = 1/S^2, w = f^2: c1 . c2 = 0 and |c1|^2 = |c2|^2 (the paper's first two rows).
    Eigen::Matrix2d m;
    m << ca(0) * cb(0), ca(2) * cb(2), ca(0) * ca(0) - cb(0) * cb(0), ca(2) * ca(2) - cb(2) * cb(2);
    const Eigen::Vector2d rhs(-ca(1) * cb(1), -(ca(1) * ca(1) - cb(1) * cb(1)));
    if (!m.allFinite() || !rhs.allFinite()) {  // found by the solvers fuzzer: SVD of NaN crashes
      *message = "planar landmark: the intrinsics system overflowed";
      return LineSolverStatus::kRankDeficient;
    }
    Eigen::JacobiSVD<Eigen::Matrix2d> s2(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double cond2 = s2.singularValues()(1) > 0 ? s2.singularValues()(0) / s2.singularValues()(1) : kInf;
    if (!(cond2 < options.max_condition_number)) {
      *message = "planar landmark: 1/S^2 and f^2 undetermined (landmark nearly fronto-parallel or its "
                 "vanishing line parallel to an image axis)";
      return LineSolverStatus::kIntrinsicsUndetermined;
    }
    const Eigen::Vector2d uw = s2.solve(rhs);
    if (!(uw(0) > 0) || !(uw(1) > 0)) {
      *message = "planar landmark: no positive 1/S^2 and f^2 fit the lines";
      return LineSolverStatus::kIntrinsicsUndetermined;
    }
    scale = Eigen::Vector3d(std::sqrt(uw(0)), 1.0, std::sqrt(uw(1)));
    c.scale_w = 1.0 / scale(0);
    c.focal_w = scale(2);
  }
  Eigen::Matrix<double, 3, 2> c12;
  c12.col(0) = scale.asDiagonal() * ca;
  c12.col(1) = scale.asDiagonal() * cb;
  // Nearest pair of orthonormal columns (polar factor).
  Eigen::JacobiSVD<Eigen::MatrixXd> sp(Eigen::MatrixXd(c12), Eigen::ComputeThinU | Eigen::ComputeThinV);
  c12 = sp.matrixU() * sp.matrixV().transpose();
  Eigen::Matrix3d rp;
  rp.col(0) = c12.col(0);
  rp.col(1) = c12.col(1);
  rp.col(2) = c12.col(0).cross(c12.col(1));
  // Both signs of the null vector give det +1; the points in front decide.
  c.rotation = ProjectToRotation(rp) * p.transpose();
  out->push_back(c);
  const Eigen::Matrix3d flip = Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  c.rotation = ProjectToRotation(rp * flip) * p.transpose();
  out->push_back(c);
  return LineSolverStatus::kOk;
}

// Known intrinsics, too few directions for the linear forms: the vanishing
// point v1 of a direction with >= 2 lines fixes R d1 = +-v1; one line of a
// second direction d2 puts R d2 on its projecting plane at angle acos(d1.d2)
// from R d1: up to 4 rotations.
LineSolverStatus SolveVanishingPoint(const std::vector<WorkLine>& lines, const DirectionAnalysis& dirs,
                                     const LineSolverOptions& options, std::vector<Candidate>* out,
                                     std::string* message) {
  const int groups = static_cast<int>(dirs.distinct.size());
  int best_group = -1;
  Eigen::Vector3d v1 = Eigen::Vector3d::Zero();
  double best_quality = 0.0;
  for (int g = 0; g < groups; ++g) {
    std::vector<Eigen::Vector3d> normals;
    for (const WorkLine& l : lines)
      if (l.group == g) normals.push_back(l.n);
    if (normals.size() < 2) continue;
    Eigen::MatrixXd nm(normals.size(), 3);
    for (size_t i = 0; i < normals.size(); ++i) nm.row(i) = normals[i].transpose();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(nm, Eigen::ComputeFullV);
    const double quality = svd.singularValues()(1) / svd.singularValues()(0);
    if (quality > best_quality) {
      best_quality = quality;
      best_group = g;
      v1 = svd.matrixV().col(2);
    }
  }
  if (best_group < 0 || !(best_quality > options.rank_tolerance)) {
    *message = "known intrinsics need >= 2 distinct lines of one direction and 1 of another";
    return LineSolverStatus::kTooFewCorrespondences;
  }
  const Eigen::Vector3d d1 = dirs.distinct[best_group];
  // The other line most nearly perpendicular to d1 is the most informative.
  int other = -1;
  double best_sin = 0.0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].group == best_group) continue;
    const double s = lines[i].d.cross(d1).norm();
    if (s > best_sin) {
      best_sin = s;
      other = static_cast<int>(i);
    }
  }
  if (other < 0) {
    *message = "known intrinsics need lines in >= 2 directions";
    return LineSolverStatus::kAllDirectionsParallel;
  }
  const Eigen::Vector3d d2 = lines[other].d;
  const Eigen::Vector3d n2 = lines[other].n.normalized();
  const double c12 = d1.dot(d2);
  // Orthonormal basis of the projecting plane of the other line.
  Eigen::Vector3d e1 = n2.unitOrthogonal();
  Eigen::Vector3d e2 = n2.cross(e1);
  auto triad = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Eigen::Matrix3d t;
    t.col(0) = a.normalized();
    t.col(1) = (b - t.col(0).dot(b) * t.col(0)).normalized();
    t.col(2) = t.col(0).cross(t.col(1));
    return t;
  };
  const Eigen::Matrix3d from = triad(d1, d2);
  for (double sign : {1.0, -1.0}) {
    const Eigen::Vector3d b1 = sign * v1;
    const double p = b1.dot(e1), q = b1.dot(e2);
    const double rho = std::hypot(p, q);
    if (!(rho > 1e-12)) continue;
    const double phi0 = std::atan2(q, p);
    const double delta = std::acos(std::clamp(c12 / rho, -1.0, 1.0));
    for (double phi : {phi0 + delta, phi0 - delta}) {
      const Eigen::Vector3d w = std::cos(phi) * e1 + std::sin(phi) * e2;
      Candidate c;
      c.rotation = triad(b1, w) * from.transpose();
      out->push_back(c);
    }
  }
  if (out->empty()) {
    *message = "vanishing point lies on the other line's projecting plane normal";
    return LineSolverStatus::kRankDeficient;
  }
  return LineSolverStatus::kOk;
}

// Gauss-Newton on sum (n^T R d)^2 over the rotation (known intrinsics).
Eigen::Matrix3d RefineRotation(const std::vector<WorkLine>& lines, Eigen::Matrix3d r, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const WorkLine& l : lines) {
      const Eigen::Vector3d rd = r * l.d;
      const double res = l.n.dot(rd);
      const Eigen::Vector3d j = rd.cross(l.n);  // d res / d delta, R <- exp(delta) R
      h += j * j.transpose();
      g += j * res;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(h);
    if (!(es.eigenvalues()(0) > 1e-12 * es.eigenvalues()(2))) break;
    const Eigen::Vector3d delta = -es.eigenvectors() *
                                  (es.eigenvalues().cwiseInverse().asDiagonal() *
                                   (es.eigenvectors().transpose() * g));
    if (!delta.allFinite()) break;
    r = Eigen::AngleAxisd(delta.norm(), delta.norm() > 0 ? Eigen::Vector3d(delta.normalized())
                                                         : Eigen::Vector3d::UnitX())
            .toRotationMatrix() *
        r;
    if (delta.norm() < 1e-15) break;
  }
  return ProjectToRotation(r);
}

bool InFront(const Rigid3d& pose, const std::vector<LineCorrespondence>& lines,
             const std::vector<PointCorrespondence>& points, double min_depth) {
  for (const auto& l : lines)
    if (!((pose * l.point).z() > min_depth)) return false;
  for (const auto& p : points)
    if (!((pose * p.point).z() > min_depth)) return false;
  return true;
}

}  // namespace

const char* ToString(LineSolverStatus status) {
  switch (status) {
    case LineSolverStatus::kOk: return "ok";
    case LineSolverStatus::kInvalidOptions: return "invalid options";
    case LineSolverStatus::kInvalidInput: return "invalid input";
    case LineSolverStatus::kDuplicatedPoints: return "duplicated points";
    case LineSolverStatus::kTooFewCorrespondences: return "too few correspondences";
    case LineSolverStatus::kAllDirectionsParallel: return "all line directions parallel";
    case LineSolverStatus::kRankDeficient: return "rank deficient";
    case LineSolverStatus::kIllConditioned: return "ill conditioned";
    case LineSolverStatus::kIntrinsicsUndetermined: return "f and S undetermined";
    case LineSolverStatus::kBehindCamera: return "points behind the camera";
  }
  return "unknown";
}

Status LineSolverOptions::Validate() const {
  auto fail = [](const char* m) { return Status::Error(m); };
  if (!(parallel_tolerance_rad >= 0 && parallel_tolerance_rad < 0.5)) return fail("parallel_tolerance_rad must be in [0, 0.5)");
  if (!(planar_tolerance >= 0 && planar_tolerance < 1)) return fail("planar_tolerance must be in [0, 1)");
  if (!(rank_tolerance > 0 && rank_tolerance < 1)) return fail("rank_tolerance must be in (0, 1)");
  if (!(max_condition_number > 1)) return fail("max_condition_number must be > 1");
  if (!(min_depth >= 0) || !std::isfinite(min_depth)) return fail("min_depth must be finite and >= 0");
  if (refine_iterations < 0) return fail("refine_iterations must be >= 0");
  return Status::Ok();
}

std::vector<LineCorrespondence> LinesFromPoints(const std::vector<PointCorrespondence>& points) {
  std::vector<LineCorrespondence> lines;
  auto add = [&](size_t i, size_t j) {
    const Eigen::Vector3d d = points[j].point - points[i].point;
    if (!(d.norm() > 1e-12) || !((points[j].uv - points[i].uv).norm() > 1e-9)) return;
    LineCorrespondence l;
    l.uv1 = points[i].uv;
    l.uv2 = points[j].uv;
    l.point = points[i].point;
    l.direction = d.normalized();
    lines.push_back(l);
  };
  const size_t n = points.size();
  if (n <= 2 * kLineAnchors + 1) {
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j) add(i, j);
    return lines;
  }
  // Anchors by farthest-point sampling on the 3-D points: the first the
  // point farthest from the centroid, each next the point farthest from the
  // anchors so far.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p.point;
  centroid /= static_cast<double>(n);
  std::vector<double> distance(n);
  for (size_t i = 0; i < n; ++i) distance[i] = (points[i].point - centroid).squaredNorm();
  std::vector<size_t> anchors;
  std::vector<bool> is_anchor(n, false);
  for (int a = 0; a < kLineAnchors; ++a) {
    const size_t next = static_cast<size_t>(std::max_element(distance.begin(), distance.end()) - distance.begin());
    if (is_anchor[next]) break;  // every point coincides with an anchor
    anchors.push_back(next);
    is_anchor[next] = true;
    for (size_t i = 0; i < n; ++i) {
      const double d = (points[i].point - points[next].point).squaredNorm();
      distance[i] = a == 0 ? d : std::min(distance[i], d);
    }
    distance[next] = -1.0;
  }
  lines.reserve(anchors.size() * n);
  for (size_t k = 0; k < anchors.size(); ++k) {
    const size_t a = anchors[k];
    for (size_t i = 0; i < n; ++i) {
      // A pair of anchors once, from the earlier anchor.
      if (i == a || (is_anchor[i] && std::find(anchors.begin(), anchors.begin() + k, i) != anchors.begin() + k)) {
        continue;
      }
      add(std::min(a, i), std::max(a, i));
    }
  }
  return lines;
}

double LineResidualPx(const Camera& camera, const Rigid3d& camera_from_landmark,
                      const LineCorrespondence& line) {
  Line3d l3;
  l3.point = line.point;
  l3.direction = line.direction.normalized();
  const auto image = ProjectLine(camera, camera_from_landmark, l3);
  if (!image || !((camera_from_landmark * line.point).z() > 0)) return kInf;
  return std::max(std::abs(image->SignedDistance(line.uv1)), std::abs(image->SignedDistance(line.uv2)));
}

double PointResidualPx(const Camera& camera, const Rigid3d& camera_from_landmark,
                       const PointCorrespondence& point) {
  Eigen::Vector2d uv;
  if (!camera.Project(camera_from_landmark * point.point, &uv)) return kInf;
  return (uv - point.uv).norm();
}

double ReprojectionRmsPx(const Camera& camera, const Rigid3d& camera_from_landmark,
                         const std::vector<LineCorrespondence>& lines,
                         const std::vector<PointCorrespondence>& points) {
  double sum = 0.0;
  int count = 0;
  // Image line l ~ K^-T N, N the projecting plane's normal (eq. 12).
  const Eigen::Matrix3d k_inv_t = CalibrationMatrix(camera).inverse().transpose();
  const Eigen::Matrix3d r = camera_from_landmark.RotationMatrix();
  const Eigen::Vector3d& t = camera_from_landmark.translation;
  for (const auto& line : lines) {
    const Eigen::Vector3d n = (r * line.point + t).cross(r * line.direction);
    const Eigen::Vector3d l = k_inv_t * n;
    const double ln = l.head<2>().norm();
    if (!(ln > 0)) return kInf;
    const double d1 = (l.x() * line.uv1.x() + l.y() * line.uv1.y() + l.z()) / ln;
    const double d2 = (l.x() * line.uv2.x() + l.y() * line.uv2.y() + l.z()) / ln;
    sum += d1 * d1 + d2 * d2;
    count += 2;
  }
  for (const auto& p : points) {
    Eigen::Vector2d uv;
    if (!camera.Project(r * p.point + t, &uv)) return kInf;
    sum += (uv - p.uv).squaredNorm();
    count += 2;
  }
  return count > 0 ? std::sqrt(sum / count) : 0.0;
}

TranslationResult SolveTranslation(const Eigen::Matrix3d& r, const Camera& camera,
                                   const std::vector<LineCorrespondence>& lines,
                                   const std::vector<PointCorrespondence>& points,
                                   double rank_tolerance) {
  TranslationResult result;
  const int rows = static_cast<int>(2 * points.size() + lines.size());
  if (rows < 3) {
    result.status = LineSolverStatus::kTooFewCorrespondences;
    return result;
  }
  // Centre the 3-D points: solve t' = R c + t, then t = t' - R c.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p.point;
  for (const auto& l : lines) centroid += l.point;
  centroid /= static_cast<double>(points.size() + lines.size());
  const double sfx = camera.scale_x * camera.focal_length, fy = camera.focal_length;
  auto normalized = [&](const Eigen::Vector2d& uv) {
    const Eigen::Vector2d m = Metric(camera, uv);
    return Eigen::Vector3d(m.x() / sfx, m.y() / fy, 1.0);
  };
  Eigen::MatrixXd a(rows, 3);
  Eigen::VectorXd b(rows);
  int row = 0;
  for (const auto& p : points) {
    // Eqs. (23)-(26): x (r3.p + tz) = r1.p + tx, y (r3.p + tz) = r2.p + ty.
    const Eigen::Vector3d x = normalized(p.uv);
    const Eigen::Vector3d rp = r * (p.point - centroid);
    a.row(row) << 1.0, 0.0, -x.x();
    b(row++) = x.x() * rp.z() - rp.x();
    a.row(row) << 0.0, 1.0, -x.y();
    b(row++) = x.y() * rp.z() - rp.y();
  }
  for (const auto& l : lines) {
    // n^T (R p0 + t) = 0, n the line's normal in normalised coordinates.
    Eigen::Vector3d n = normalized(l.uv1).cross(normalized(l.uv2));
    const double nn = n.head<2>().norm();
    if (!(nn > 0)) {
      a.row(row).setZero();
      b(row++) = 0.0;
      continue;
    }
    n /= nn;
    a.row(row) = n.transpose();
    b(row++) = -n.dot(r * (l.point - centroid));
  }
  // 3 unknowns: the normal equations suffice (their singular values are the
  // squares of A's, so the rank test uses sqrt of the eigenvalue ratio with
  // a tolerance no finer than 1e-6).
  const Eigen::Matrix3d h = a.transpose() * a;
  const Eigen::Vector3d g = a.transpose() * b;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(h);
  const Eigen::Vector3d ev = es.eigenvalues();
  const double tol = std::max(rank_tolerance, 1e-6);
  if (!(ev(2) > 0) || !(std::sqrt(std::max(ev(0), 0.0) / ev(2)) > tol)) {
    result.status = LineSolverStatus::kRankDeficient;
    return result;
  }
  result.translation = es.eigenvectors() * (ev.cwiseInverse().asDiagonal() * (es.eigenvectors().transpose() * g)) -
                       r * centroid;
  if (!result.translation.allFinite()) result.status = LineSolverStatus::kRankDeficient;
  return result;
}

LineSolverSummary SolveLandmarkPose(const std::vector<LineCorrespondence>& lines,
                                    const std::vector<PointCorrespondence>& points,
                                    const Camera& camera, const LineSolverOptions& options) {
  LineSolverSummary summary;
  std::string why;
  if (const Status valid = options.Validate(); !valid.ok()) {
    return Fail(summary, LineSolverStatus::kInvalidOptions, valid.message());
  }
  if (!(camera.pixel_pitch_x > 0) || !(camera.pixel_pitch_y > 0) || !std::isfinite(camera.cx) ||
      !std::isfinite(camera.cy))
    return Fail(summary, LineSolverStatus::kInvalidInput, "camera centre or pixel pitch invalid");
  const bool estimate = options.estimate_intrinsics;
  if (!estimate && (!(camera.focal_length > 0) || !(camera.scale_x > 0)))
    return Fail(summary, LineSolverStatus::kInvalidInput, "known intrinsics: f and S must be > 0");
  for (size_t i = 0; i < lines.size(); ++i) {
    const auto& l = lines[i];
    if (!Plausible(l.uv1) || !Plausible(l.uv2) || !Plausible(l.point) || !Plausible(l.direction) ||
        !(l.direction.norm() > 0))
      return Fail(summary, LineSolverStatus::kInvalidInput,
                  "line " + std::to_string(i) + ": non-finite value or zero direction");
    if (!((l.uv1 - l.uv2).norm() > 1e-9))
      return Fail(summary, LineSolverStatus::kDuplicatedPoints,
                  "line " + std::to_string(i) + ": its two image points coincide");
  }
  for (size_t i = 0; i < points.size(); ++i)
    if (!Plausible(points[i].uv) || !Plausible(points[i].point))
      return Fail(summary, LineSolverStatus::kInvalidInput, "point " + std::to_string(i) + ": non-finite value");
  if (lines.size() < 3)
    return Fail(summary, LineSolverStatus::kTooFewCorrespondences,
                "need >= 3 lines, got " + std::to_string(lines.size()));

  // Working coordinates: metric image coordinates scaled to unit RMS
  // (unknown f, S: then f_w = f / scale), or normalised coordinates (known).
  double scale = 1.0;
  if (estimate && options.normalize) {
    double sum = 0.0;
    for (const auto& l : lines) sum += Metric(camera, l.uv1).squaredNorm() + Metric(camera, l.uv2).squaredNorm();
    const double rms = std::sqrt(sum / (2.0 * lines.size()));
    if (rms > 0 && std::isfinite(rms)) scale = rms;
  }
  const double sx = estimate ? scale : camera.scale_x * camera.focal_length;
  const double sy = estimate ? scale : camera.focal_length;
  std::vector<WorkLine> work(lines.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    const Eigen::Vector2d m1 = Metric(camera, lines[i].uv1), m2 = Metric(camera, lines[i].uv2);
    const Eigen::Vector3d q1(m1.x() / sx, m1.y() / sy, 1.0), q2(m2.x() / sx, m2.y() / sy, 1.0);
    // Weight by segment length: the normal's error, hence the algebraic
    // residual of eq. (20), shrinks as 1 / length.
    work[i].n = q1.cross(q2).normalized() * (options.weight_by_length ? (q1 - q2).norm() : 1.0);
    work[i].d = lines[i].direction.normalized();
    work[i].p = lines[i].point;
  }
  const DirectionAnalysis dirs = AnalyzeDirections(&work, options);
  summary.num_distinct_directions = static_cast<int>(dirs.distinct.size());
  summary.shape = dirs.shape;
  if (dirs.distinct.size() < 2)
    return Fail(summary, LineSolverStatus::kAllDirectionsParallel, "all 3-D lines share one direction");

  std::vector<Candidate> candidates;
  LineSolverStatus status;
  std::string message;
  double condition = 0.0;
  if (dirs.shape == LandmarkShape::kGeneral)
    status = SolveGeneral(work, options, estimate, &candidates, &condition, &message);
  else
    status = SolvePlanar(work, dirs, options, estimate, &candidates, &condition, &message);
  if (status != LineSolverStatus::kOk && !estimate) {
    // Known intrinsics: fall back to the minimal vanishing-point form.
    candidates.clear();
    std::string vp_message;
    const LineSolverStatus vp = SolveVanishingPoint(work, dirs, options, &candidates, &vp_message);
    if (vp == LineSolverStatus::kOk) {
      status = vp;
    } else if (status == LineSolverStatus::kTooFewCorrespondences) {
      status = vp;
      message = vp_message;
    }
  }
  summary.condition_number = condition;
  if (status != LineSolverStatus::kOk) return Fail(summary, status, message);

  Camera out_camera = camera;
  out_camera.distortion.fill(0.0);
  bool any_translation = false;
  for (Candidate& c : candidates) {
    if (!estimate) c.rotation = RefineRotation(work, c.rotation, options.refine_iterations);
    LineSolution s;
    s.focal_length = estimate ? c.focal_w * scale : camera.focal_length;
    s.scale_x = estimate ? c.scale_w : camera.scale_x;
    if (!(s.focal_length > 0) || !(s.scale_x > 0) || !std::isfinite(s.focal_length) || !std::isfinite(s.scale_x))
      continue;
    s.camera = out_camera;
    s.camera.focal_length = s.focal_length;
    s.camera.scale_x = s.scale_x;
    const TranslationResult t = SolveTranslation(c.rotation, s.camera, lines, points, options.rank_tolerance);
    if (t.status != LineSolverStatus::kOk) continue;
    any_translation = true;
    s.camera_from_landmark = Rigid3d(c.rotation, t.translation);
    if (!InFront(s.camera_from_landmark, lines, points, options.min_depth)) continue;
    s.reprojection_rms_px = ReprojectionRmsPx(s.camera, s.camera_from_landmark, lines, points);
    if (!std::isfinite(s.reprojection_rms_px)) continue;
    // Drop duplicates of a solution already kept.
    bool duplicate = false;
    for (const auto& kept : summary.solutions) {
      if (RotationAngleBetween(kept.camera_from_landmark.rotation, s.camera_from_landmark.rotation) < 1e-9)
        duplicate = true;
    }
    if (!duplicate) summary.solutions.push_back(s);
  }
  if (!any_translation)
    return Fail(summary, LineSolverStatus::kRankDeficient,
                "translation undetermined (need >= 2 points or >= 3 lines not through one point)");
  if (summary.solutions.empty())
    return Fail(summary, LineSolverStatus::kBehindCamera, "every candidate puts landmark points behind the camera");
  std::sort(summary.solutions.begin(), summary.solutions.end(),
            [](const LineSolution& a, const LineSolution& b) { return a.reprojection_rms_px < b.reprojection_rms_px; });
  summary.status = LineSolverStatus::kOk;
  return summary;
}

LineSolverSummary SolveLandmarkPoseFromPoints(const std::vector<PointCorrespondence>& points,
                                              const Camera& camera, const LineSolverOptions& options) {
  LineSolverSummary summary;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!Plausible(points[i].uv) || !Plausible(points[i].point))
      return Fail(summary, LineSolverStatus::kInvalidInput, "point " + std::to_string(i) + ": non-finite value");
  }
  // Two points coincide when their 3-D points are within 1e-12 max(1, |p_i|)
  // or their pixels within 1e-9 px; the first such pair (by i, then j < i) is
  // reported. Grids (cells no smaller than the tolerances) keep it linear.
  double largest = 1.0;
  for (const auto& p : points) largest = std::max(largest, p.point.norm());
  VectorGrid grid_3d(1e-12 * largest), grid_uv(1e-9);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d uv(points[i].uv.x(), points[i].uv.y(), 0.0);
    int first = -1;
    auto check = [&](int j) {
      const bool same = (points[i].point - points[j].point).norm() <= 1e-12 * std::max(1.0, points[i].point.norm()) ||
                        (points[i].uv - points[j].uv).norm() <= 1e-9;
      if (same && (first < 0 || j < first)) first = j;
    };
    grid_3d.ForNeighbours(points[i].point, check);
    grid_uv.ForNeighbours(uv, check);
    if (first >= 0) {
      return Fail(summary, LineSolverStatus::kDuplicatedPoints,
                  "points " + std::to_string(first) + " and " + std::to_string(i) + " coincide");
    }
    grid_3d.Insert(points[i].point, static_cast<int>(i));
    grid_uv.Insert(uv, static_cast<int>(i));
  }
  return SolveLandmarkPose(LinesFromPoints(points), points, camera, options);
}

LandmarkShape DetectLandmarkShape(const std::vector<LineCorrespondence>& lines,
                                  const std::vector<PointCorrespondence>& points,
                                  const LineSolverOptions& options) {
  std::vector<WorkLine> work;
  auto add = [&](const LineCorrespondence& l) {
    if (!(l.direction.norm() > 0) || !l.direction.allFinite()) return;
    WorkLine w;
    w.d = l.direction.normalized();
    work.push_back(w);
  };
  for (const auto& l : lines) add(l);
  for (const auto& l : LinesFromPoints(points)) add(l);
  return AnalyzeDirections(&work, options).shape;
}

RobustLineSolverSummary SolveLandmarkPoseRansac(const std::vector<LineCorrespondence>& lines,
                                                const std::vector<PointCorrespondence>& points,
                                                const Camera& camera, const LineSolverOptions& options,
                                                const RansacOptions& ransac_options, int sample_size) {
  RobustLineSolverSummary out;
  const int num_lines = static_cast<int>(lines.size());
  const int num_data = num_lines + static_cast<int>(points.size());
  if (sample_size <= 0) {
    const bool planar = DetectLandmarkShape(lines, points, options) == LandmarkShape::kPlanar;
    sample_size = planar ? (lines.empty() ? 4 : 6) : (lines.empty() ? 6 : 9);
  }
  auto split = [&](const std::vector<int>& sample, std::vector<LineCorrespondence>* ls,
                   std::vector<PointCorrespondence>* ps) {
    for (int i : sample) {
      if (i < num_lines)
        ls->push_back(lines[i]);
      else
        ps->push_back(points[i - num_lines]);
    }
    const std::vector<LineCorrespondence> from_points = LinesFromPoints(*ps);
    ls->insert(ls->end(), from_points.begin(), from_points.end());
  };
  const std::function<std::vector<LineSolution>(const std::vector<int>&)> solver =
      [&](const std::vector<int>& sample) {
        std::vector<LineCorrespondence> ls;
        std::vector<PointCorrespondence> ps;
        split(sample, &ls, &ps);
        return SolveLandmarkPose(ls, ps, camera, options).solutions;
      };
  const std::function<double(const LineSolution&, int)> residual = [&](const LineSolution& s, int i) {
    return i < num_lines ? LineResidualPx(s.camera, s.camera_from_landmark, lines[i])
                         : PointResidualPx(s.camera, s.camera_from_landmark, points[i - num_lines]);
  };
  const RansacSummary<LineSolution> r = Ransac<LineSolution>(num_data, sample_size, solver, residual, ransac_options);
  out.iterations = r.iterations;
  if (!r.found) {
    out.solve.status = num_data < sample_size ? LineSolverStatus::kTooFewCorrespondences
                                              : LineSolverStatus::kRankDeficient;
    out.solve.message = r.message;
    return out;
  }
  std::vector<LineCorrespondence> ls;
  std::vector<PointCorrespondence> ps;
  for (int i : r.inliers) {
    if (i < num_lines) {
      out.line_inliers.push_back(i);
      ls.push_back(lines[i]);
    } else {
      out.point_inliers.push_back(i - num_lines);
      ps.push_back(points[i - num_lines]);
    }
  }
  // The final solve on the inliers (lines from inlier point pairs only when
  // the inlier lines alone do not suffice, as in the samples).
  out.solve = SolveLandmarkPose(ls, ps, camera, options);
  if (!out.solve.ok()) {
    const std::vector<LineCorrespondence> from_points = LinesFromPoints(ps);
    ls.insert(ls.end(), from_points.begin(), from_points.end());
    out.solve = SolveLandmarkPose(ls, ps, camera, options);
  }
  if (!out.solve.ok()) {
    // Keep RANSAC's own refit model rather than nothing.
    out.solve.status = LineSolverStatus::kOk;
    out.solve.message.clear();
    out.solve.solutions = {r.model};
  }
  return out;
}

}  // namespace activecal

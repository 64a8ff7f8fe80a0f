#include "estimation/planning/posture_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include <Eigen/Dense>
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include "estimation/refine/information.h"
#include "estimation/refine/refine.h"
#include "estimation/simulation/posture_sampling.h"
#include "geometry/conic.h"
#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

// Eigenvalues of the column-scaled information below this fraction (squared)
// of the largest make it singular, as ComputeInformation's rank_tolerance.
double RankTolerance2(const RefineOptions& o) { return o.observability.rank_tolerance * o.observability.rank_tolerance; }

// Inverse of a symmetric PSD matrix after scaling it to unit diagonal;
// false when it is singular to the tolerance.
bool InvertScaled(const Eigen::MatrixXd& a, double tol2, Eigen::MatrixXd* inverse) {
  const int n = static_cast<int>(a.rows());
  if (n == 0) {
    *inverse = Eigen::MatrixXd(0, 0);
    return true;
  }
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) {
    if (!(a(i, i) > 0.0)) return false;
    d[i] = 1.0 / std::sqrt(a(i, i));
  }
  const Eigen::MatrixXd s = d.asDiagonal() * a * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s);
  const Eigen::VectorXd& w = eig.eigenvalues();
  if (!(w(0) > tol2 * w(n - 1))) return false;
  const Eigen::MatrixXd& v = eig.eigenvectors();
  *inverse = d.asDiagonal() * (v * w.cwiseInverse().asDiagonal() * v.transpose()) * d.asDiagonal();
  return true;
}

// Positions of (x, y, theta) within a station's tangent block.
std::array<int, 3> XyThetaIndices(BaseType base) {
  // Planar: (x, y, theta). Spatial: (rotation[0..2], translation x, y, z).
  return base == BaseType::kPlanar ? std::array<int, 3>{0, 1, 2} : std::array<int, 3>{3, 4, 2};
}

Eigen::Matrix3d XyThetaBlock(const Eigen::MatrixXd& station_cov, BaseType base) {
  const auto idx = XyThetaIndices(base);
  Eigen::Matrix3d c;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c(r, k) = station_cov(idx[r], idx[k]);
  }
  return c;
}

// The dataset's landmark placed where the estimate puts it.
LandmarkSection EstimatedLandmark(const Dataset& dataset, const CalibrationEstimate& estimate) {
  LandmarkSection l = dataset.landmark;
  l.world_from_landmark = estimate.world_from_landmark;
  return l;
}

// The robot as the estimate knows it (hand-eye).
RobotModel EstimatedRobot(const Dataset& dataset, const CalibrationEstimate& estimate) {
  RobotModel r = dataset.robot.model;
  r.hand_from_camera = estimate.hand_from_camera;
  return r;
}

Camera EstimatedCamera(const Dataset& dataset, const CalibrationEstimate& estimate) {
  Camera c = estimate.camera;
  c.width = dataset.camera.width;
  c.height = dataset.camera.height;
  return c;
}

}  // namespace

const char* PostureCriterionName(PostureCriterion c) {
  switch (c) {
    case PostureCriterion::kTraceXy: return "trace_xy";
    case PostureCriterion::kDet: return "det";
    case PostureCriterion::kHeading: return "heading";
  }
  return "?";
}

StatusOr<PostureCriterion> ParsePostureCriterion(const std::string& name) {
  for (PostureCriterion c :
       {PostureCriterion::kTraceXy, PostureCriterion::kDet, PostureCriterion::kHeading}) {
    if (name == PostureCriterionName(c)) return c;
  }
  return Status::Error("unknown criterion '" + name + "' (expected trace_xy, det or heading)");
}

double CriterionValue(PostureCriterion c, const Eigen::Matrix3d& cov) {
  switch (c) {
    case PostureCriterion::kTraceXy: return cov(0, 0) + cov(1, 1);
    case PostureCriterion::kDet: return cov.determinant();
    case PostureCriterion::kHeading: return std::sqrt(std::max(0.0, cov(2, 2)));
  }
  return std::numeric_limits<double>::infinity();
}

Status PosturePlannerOptions::Validate() const {
  if (num_candidates < 1) return Status::Error("num_candidates must be at least 1");
  if (num_candidates > kMaxPlannerCandidates) {
    return Status::Error("num_candidates must be at most " + std::to_string(kMaxPlannerCandidates) +
                         " (datasets/FORMAT.md, Limits), got " + std::to_string(num_candidates));
  }
  if (search_rounds > kMaxPlannerSearchRounds) {
    return Status::Error("search_rounds must be at most " + std::to_string(kMaxPlannerSearchRounds) +
                         " (datasets/FORMAT.md, Limits), got " + std::to_string(search_rounds));
  }
  if (search_rounds >= 0 && static_cast<int64_t>(num_candidates) * (1 + search_rounds) > kMaxPlannerCandidatesTotal) {
    return Status::Error("num_candidates x (1 + search_rounds) must be at most " +
                         std::to_string(kMaxPlannerCandidatesTotal) + " (datasets/FORMAT.md, Limits), got " +
                         std::to_string(static_cast<int64_t>(num_candidates) * (1 + search_rounds)));
  }
  if (max_attempts_per_candidate < 1) {
    return Status::Error("max_attempts_per_candidate must be at least 1");
  }
  if (!(aim_jitter_rad >= 0.0 && aim_jitter_rad < M_PI / 2)) {
    return Status::Error("aim_jitter_rad must be in [0, pi/2)");
  }
  if (!(border_px >= 0.0)) return Status::Error("border_px must not be negative");
  if (!(min_extent_px >= 0.0)) return Status::Error("min_extent_px must not be negative");
  if (search_rounds < 0) return Status::Error("search_rounds must not be negative");
  if (search_keep < 1) return Status::Error("search_keep must be at least 1");
  if (!(search_step_rad > 0.0)) return Status::Error("search_step_rad must be positive");
  if (conic_edge_points != 0 && conic_edge_points < 5) {
    return Status::Error("conic_edge_points must be 0 (as observed) or at least 5");
  }
  return refine.Validate();
}

StationSigmas StationSigmas::FromCovariance(const Eigen::Matrix3d& c) {
  StationSigmas s;
  s.covariance = c;
  s.sigma_x = std::sqrt(std::max(0.0, c(0, 0)));
  s.sigma_y = std::sqrt(std::max(0.0, c(1, 1)));
  s.sigma_theta = std::sqrt(std::max(0.0, c(2, 2)));
  s.sigma_position = std::sqrt(std::max(0.0, c(0, 0) + c(1, 1)));
  return s;
}

StationSigmas StationSigmas::Unobservable() {
  const double inf = std::numeric_limits<double>::infinity();
  StationSigmas s;
  s.covariance = Eigen::Matrix3d::Constant(inf);
  s.sigma_x = s.sigma_y = s.sigma_theta = s.sigma_position = inf;
  s.observable = false;
  return s;
}

Observation PredictObservation(const Dataset& dataset, const CalibrationEstimate& estimate,
                               int station, const Eigen::VectorXd& joints,
                               int conic_edge_points) {
  // The feature kinds this robot's detector reports at this station.
  bool points = false, segments = false;
  std::set<int> circles, spheres;
  long edge_sum = 0, edge_count = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (const Observation& o : dataset.observations) {
      if (pass == 0 && o.station != station) continue;
      points = points || !o.points.empty();
      segments = segments || !o.segments.empty();
      for (const ConicObservation& c : o.conics) {
        (c.kind == ConicObservation::Kind::kCircle ? circles : spheres).insert(c.id);
        edge_sum += static_cast<long>(c.edge.size());
        ++edge_count;
      }
    }
    if (points || segments || !circles.empty() || !spheres.empty()) break;
  }
  const int edges = conic_edge_points > 0 ? conic_edge_points
                    : edge_count > 0     ? static_cast<int>(std::lround(
                                               static_cast<double>(edge_sum) / edge_count))
                                         : 40;

  Observation obs;
  obs.station = station;
  obs.joints = joints;
  const Camera cam = EstimatedCamera(dataset, estimate);
  const Eigen::VectorXd* offsets =
      estimate.joint_offsets.size() == joints.size() ? &estimate.joint_offsets : nullptr;
  const Rigid3d base_from_hand = ObservationBaseFromHand(dataset.robot.model, obs, offsets);
  const Rigid3d world_from_camera = WorldFromCamera(estimate.world_from_base[station],
                                                    base_from_hand, estimate.hand_from_camera);
  const Rigid3d camera_from_landmark = world_from_camera.Inverse() * estimate.world_from_landmark;
  const LandmarkSection& l = dataset.landmark;
  auto project = [&](const Eigen::Vector3d& p_landmark) {
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    cam.Project(camera_from_landmark * p_landmark, &uv);
    return uv;
  };
  if (points) {
    for (size_t i = 0; i < l.points.size(); ++i) {
      obs.points.push_back(PointObservation{static_cast<int>(i), project(l.points[i])});
    }
  }
  if (segments) {
    for (size_t i = 0; i < l.segments.size(); ++i) {
      const Eigen::Vector3d a = l.points[l.segments[i].first], b = l.points[l.segments[i].second];
      // The mean of the simulator's 10-40 % and 60-90 % draws.
      obs.segments.push_back(SegmentObservation{static_cast<int>(i), project(a + 0.25 * (b - a)),
                                                project(a + 0.75 * (b - a))});
    }
  }
  for (int id : circles) {
    if (id < 0 || id >= static_cast<int>(l.circles.size())) continue;
    const Circle3d& c = l.circles[id];
    ConicObservation co;
    co.kind = ConicObservation::Kind::kCircle;
    co.id = id;
    for (int e = 0; e < edges; ++e) {
      co.edge.push_back(project(PointOnCircle3d(c.center, c.normal, c.radius, 2.0 * M_PI * (e + 0.5) / edges)));
    }
    obs.conics.push_back(co);
  }
  for (int id : spheres) {
    if (id < 0 || id >= static_cast<int>(l.spheres.size())) continue;
    const Sphere3d& sp = l.spheres[id];
    const auto contour = SphereOccludingContour(camera_from_landmark * sp.center, sp.radius);
    if (!contour) continue;
    const Rigid3d landmark_from_camera = camera_from_landmark.Inverse();
    ConicObservation co;
    co.kind = ConicObservation::Kind::kSphere;
    co.id = id;
    for (int e = 0; e < edges; ++e) {
      co.edge.push_back(project(landmark_from_camera * PointOnCircle3d(contour->center, contour->axis,
                                                                       contour->radius, 2.0 * M_PI * (e + 0.5) / edges)));
    }
    obs.conics.push_back(co);
  }
  return obs;
}

StatusOr<PredictedCovariances> PredictStationCovariances(
    const Dataset& dataset, const CalibrationEstimate& estimate, int station,
    const std::vector<Observation>& candidates, const RefineOptions& options) {
  const int num_stations = static_cast<int>(dataset.stations.size());
  if (station < 0 || station >= num_stations) {
    return Status::Error("station " + std::to_string(station) + " out of range (the dataset has " +
                         std::to_string(num_stations) + ")");
  }
  // One problem over the dataset and every candidate; the Gaussian model.
  Dataset augmented = dataset;
  for (const Observation& c : candidates) {
    augmented.observations.push_back(c);
    augmented.observations.back().station = station;
  }
  RefineOptions o = options;
  o.measurement.SetAllLosses(LossType::kNone, 1.0);
  auto built = BuildProblem(augmented, estimate, o);
  if (!built.ok()) return Status::Error("the information cannot be built: " + built.message());
  BundleProblem& bp = **built;

  // Residual blocks: the dataset's (every block that is not a candidate's
  // feature, priors included) first, then each candidate's features.
  const int first_candidate = static_cast<int>(dataset.observations.size());
  const int num_candidates = static_cast<int>(candidates.size());
  std::set<ceres::ResidualBlockId> candidate_blocks;
  std::vector<std::vector<ceres::ResidualBlockId>> per_candidate(num_candidates);
  std::vector<int> candidate_rows(num_candidates, 0);
  for (const FeatureBlock& f : bp.features()) {
    if (f.observation < first_candidate) continue;
    // A view's features of one kind share a residual block: list it once.
    std::vector<ceres::ResidualBlockId>& blocks = per_candidate[f.observation - first_candidate];
    if (blocks.empty() || blocks.back() != f.residual_block) blocks.push_back(f.residual_block);
    candidate_rows[f.observation - first_candidate] += f.num_residuals;
    candidate_blocks.insert(f.residual_block);
  }
  std::vector<ceres::ResidualBlockId> all, order;
  bp.problem().GetResidualBlocks(&all);
  for (ceres::ResidualBlockId id : all) {
    if (candidate_blocks.count(id) == 0) order.push_back(id);
  }
  for (const auto& blocks : per_candidate) order.insert(order.end(), blocks.begin(), blocks.end());

  auto jacobian = WhitenedJacobian(&bp, order);
  if (!jacobian.ok()) return Status::Error("the Jacobian cannot be evaluated at the estimate");
  const ceres::CRSMatrix& j = *jacobian;
  const std::vector<ParameterColumn>& columns = bp.columns();
  const int n = static_cast<int>(columns.size());

  // The other stations are eliminated (Schur complement); this station and
  // the global parameters are kept.
  std::vector<int> group(n);
  for (int c = 0; c < n; ++c) group[c] = columns[c].station == station ? -1 : columns[c].station;
  BlockInformation h0(group, num_stations);
  std::vector<int> station_local;  // kept-block indices of the station's columns, in order
  for (size_t k = 0; k < h0.kept_columns().size(); ++k) {
    if (columns[h0.kept_columns()[k]].station == station) station_local.push_back(static_cast<int>(k));
  }
  const int station_size = static_cast<int>(station_local.size());
  if (station_size != (dataset.robot.model.base == BaseType::kPlanar ? 3 : 6)) {
    return Status::Error("station " + std::to_string(station) + " is not free in the refinement");
  }
  int total_candidate_rows = 0;
  for (int rows : candidate_rows) total_candidate_rows += rows;
  const int base_rows = j.num_rows - total_candidate_rows;
  h0.AddRows(j, 0, base_rows);
  const Eigen::VectorXd d = h0.UnitDiagonalScale();
  h0.Scale(d);
  const double tol2 = RankTolerance2(o);
  const SchurElimination elimination = EliminateGroups(h0, tol2, h0.LargestBlockEigenvalue());
  for (int s = 0; s < num_stations; ++s) {
    if (!elimination.group_inverse[s].null_vectors.empty()) {
      return Status::Error("station " + std::to_string(s) +
                           " is not determined by its observations (singular information)");
    }
  }
  // M0, the information on the kept columns (column-scaled).
  const Eigen::MatrixXd& m0 = elimination.reduced;
  Eigen::VectorXd dk(h0.kept_columns().size());
  for (size_t k = 0; k < h0.kept_columns().size(); ++k) dk[static_cast<Eigen::Index>(k)] = d[h0.kept_columns()[k]];

  const BaseType base = dataset.robot.model.base;
  auto station_sigmas = [&](const Eigen::MatrixXd& m) {
    Eigen::MatrixXd inv;
    if (!InvertScaled(m, tol2, &inv)) return StationSigmas::Unobservable();
    inv = dk.asDiagonal() * inv * dk.asDiagonal();
    Eigen::MatrixXd block(station_size, station_size);
    for (int a = 0; a < station_size; ++a) {
      for (int b = 0; b < station_size; ++b) block(a, b) = inv(station_local[a], station_local[b]);
    }
    return StationSigmas::FromCovariance(XyThetaBlock(block, base));
  };

  PredictedCovariances out;
  out.current = station_sigmas(m0);
  int row = base_rows;
  for (int c = 0; c < num_candidates; ++c) {
    // A candidate's rows touch only this station and the global columns.
    BlockInformation hc(group, num_stations);
    hc.AddRows(j, row, row + candidate_rows[c]);
    hc.Scale(d);
    row += candidate_rows[c];
    out.with_candidate.push_back(station_sigmas(m0 + hc.kept()));
  }
  return out;
}

StatusOr<StationSigmas> StationSigmasFromInformation(const Dataset& dataset,
                                                     const CalibrationEstimate& estimate,
                                                     int station, const RefineOptions& options) {
  if (station < 0 || station >= static_cast<int>(dataset.stations.size())) {
    return Status::Error("station " + std::to_string(station) + " out of range");
  }
  RefineOptions o = options;
  o.measurement.SetAllLosses(LossType::kNone, 1.0);
  auto bp = BuildProblem(dataset, estimate, o);
  if (!bp.ok()) return bp.status();
  auto info = ComputeInformation(bp->get());
  if (!info.ok()) return info.status();
  const Eigen::MatrixXd& c = info->station_covariance[station];
  if (c.rows() == 0) return Status::Error("station " + std::to_string(station) + " is not free");
  if (info->rank < info->num_columns) return StationSigmas::Unobservable();
  return StationSigmas::FromCovariance(XyThetaBlock(c, dataset.robot.model.base));
}

StatusOr<PosturePlanSummary> PlanNextPosture(const Dataset& dataset,
                                             const CalibrationEstimate& estimate, int station,
                                             const PosturePlannerOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  const int num_stations = static_cast<int>(dataset.stations.size());
  if (station < 0 || station >= num_stations) {
    return Status::Error("station " + std::to_string(station) + " out of range (the dataset has " +
                         std::to_string(num_stations) + " station" +
                         (num_stations == 1 ? "" : "s") + ", 0 to " +
                         std::to_string(num_stations - 1) + ")");
  }
  if (dataset.robot.model.arm.num_joints() == 0) {
    return Status::Error("the robot has no arm_dh joints: there are no postures to plan");
  }
  if (Status s = CheckEstimate(dataset, estimate); !s.ok()) return s;

  const RobotModel robot = EstimatedRobot(dataset, estimate);
  const Camera camera = EstimatedCamera(dataset, estimate);
  const LandmarkSection landmark = EstimatedLandmark(dataset, estimate);
  const Eigen::Vector3d target = LandmarkCentreWorld(landmark);
  const Rigid3d& world_from_base = estimate.world_from_base[station];

  PosturePlanSummary summary;
  summary.station = station;
  summary.criterion = options.criterion;
  PortableRng rng(options.seed);
  std::vector<PostureCandidate> candidates;
  const std::function<bool()>& should_stop = options.refine.driver.should_stop;
  const auto stopped = [&]() { return should_stop && should_stop(); };
  // Draws until `wanted` more postures are accepted (or the attempts run
  // out, or a stop is asked for); `propose` gives the joints of one draw.
  // Returns the new ones.
  auto draw_candidates = [&](int wanted, const std::function<Eigen::VectorXd()>& propose) {
    std::vector<PostureCandidate> fresh;
    const long max_draws = static_cast<long>(wanted) * options.max_attempts_per_candidate;
    for (long k = 0; k < max_draws && static_cast<int>(fresh.size()) < wanted; ++k) {
      if (k % 64 == 0 && stopped()) break;
      const Eigen::VectorXd q = propose();
      const int draw = summary.draws++;
      const PostureView view = CheckPosture(robot, world_from_base, camera, landmark,
                                            options.border_px, options.min_extent_px, q);
      if (view.check == PostureCheck::kOutsideLimits) {
        ++summary.rejected_limits;
        continue;
      }
      if (view.check == PostureCheck::kNotInView) {
        ++summary.rejected_not_in_view;
        continue;
      }
      PostureCandidate c;
      c.draw = draw;
      c.joints = q;
      c.world_from_camera = view.world_from_camera;
      fresh.push_back(c);
    }
    return fresh;
  };
  // Predicts and scores `fresh`, appends them to the candidates, re-ranks.
  // In batches: each candidate's prediction depends only on the dataset and
  // itself (I_0 + J_c^T J_c), so batches give the same numbers as one
  // problem over all, with bounded memory and a stop check between them.
  constexpr size_t kBatch = 256;
  auto rank = [&](std::vector<PostureCandidate> fresh) -> Status {
    for (size_t begin = 0; begin < fresh.size(); begin += kBatch) {
      if (stopped()) return Status::Error("interrupted");
      const size_t end = std::min(fresh.size(), begin + kBatch);
      std::vector<Observation> predicted;
      for (size_t i = begin; i < end; ++i) {
        predicted.push_back(
            PredictObservation(dataset, estimate, station, fresh[i].joints, options.conic_edge_points));
      }
      auto covariances = PredictStationCovariances(dataset, estimate, station, predicted, options.refine);
      if (!covariances.ok()) return covariances.status();
      summary.current = covariances->current;
      summary.current_criterion = summary.current.observable
                                      ? CriterionValue(options.criterion, summary.current.covariance)
                                      : std::numeric_limits<double>::infinity();
      for (size_t i = begin; i < end; ++i) {
        fresh[i].predicted = covariances->with_candidate[i - begin];
        fresh[i].criterion_value =
            fresh[i].predicted.observable
                ? CriterionValue(options.criterion, fresh[i].predicted.covariance)
                : std::numeric_limits<double>::infinity();
        candidates.push_back(fresh[i]);
      }
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const PostureCandidate& a, const PostureCandidate& b) {
                       return a.criterion_value < b.criterion_value ||
                              (a.criterion_value == b.criterion_value && a.draw < b.draw);
                     });
    return Status::Ok();
  };

  std::vector<PostureCandidate> first = draw_candidates(options.num_candidates, [&]() {
    return DrawSteeredPosture(rng, robot, world_from_base, target, options.aim_jitter_rad);
  });
  if (stopped()) return Status::Error("interrupted");
  if (first.empty()) {
    return Status::Error("no posture keeps the whole landmark in view from station " +
                         std::to_string(station) + " (" + std::to_string(summary.draws) +
                         " drawn: " + std::to_string(summary.rejected_limits) +
                         " outside the joint limits, " +
                         std::to_string(summary.rejected_not_in_view) + " not in view)");
  }
  if (Status s = rank(std::move(first)); !s.ok()) return s;

  const std::vector<DhJoint>& joints = robot.arm.joints();
  for (int round = 0; round < options.search_rounds; ++round) {
    const int keep = std::min<int>(options.search_keep, static_cast<int>(candidates.size()));
    std::vector<Eigen::VectorXd> parents;
    for (int i = 0; i < keep; ++i) parents.push_back(candidates[i].joints);
    int next_parent = 0;
    std::vector<PostureCandidate> fresh = draw_candidates(options.num_candidates, [&]() {
      Eigen::VectorXd q = parents[next_parent++ % keep];
      for (int j = 0; j < q.size(); ++j) {
        q[j] += options.search_step_rad * rng.Normal();
        if (joints[j].HasLimits()) q[j] = std::clamp(q[j], joints[j].min_angle, joints[j].max_angle);
      }
      const double jitter = options.aim_jitter_rad;
      const double ax = std::tan(jitter * rng.Uniform(-1.0, 1.0));
      const double ay = std::tan(jitter * rng.Uniform(-1.0, 1.0));
      return SteerToward(robot, world_from_base, target, Eigen::Vector3d(ax, ay, 1.0).normalized(), q);
    });
    if (stopped()) return Status::Error("interrupted");
    if (fresh.empty()) break;
    if (Status s = rank(std::move(fresh)); !s.ok()) return s;
  }
  summary.ranked = std::move(candidates);
  return summary;
}

std::vector<double> SeparationOf(const Dataset& dataset, const CalibrationEstimate& answer,
                                 const CalibrationEstimate& alternative, int station,
                                 const std::vector<Eigen::VectorXd>& joints, double sigma_px) {
  std::vector<double> out;
  out.reserve(joints.size());
  const double w = 1.0 / (sigma_px * sigma_px);
  for (const Eigen::VectorXd& q : joints) {
    const Observation a = PredictObservation(dataset, answer, station, q);
    const Observation b = PredictObservation(dataset, alternative, station, q);
    double sum = 0.0;
    bool lost = a.points.size() != b.points.size() || a.segments.size() != b.segments.size() ||
                a.conics.size() != b.conics.size();
    for (size_t i = 0; !lost && i < a.points.size(); ++i) sum += (a.points[i].uv - b.points[i].uv).squaredNorm();
    for (size_t i = 0; !lost && i < a.segments.size(); ++i) {
      const Eigen::Vector2d d = a.segments[i].uv2 - a.segments[i].uv1;
      if (!(d.norm() > 0.0)) continue;
      const Eigen::Vector2d n(-d.y() / d.norm(), d.x() / d.norm());
      for (const Eigen::Vector2d& p : {b.segments[i].uv1, b.segments[i].uv2}) {
        const double e = n.dot(p - a.segments[i].uv1);
        sum += e * e;
      }
    }
    for (size_t i = 0; !lost && i < a.conics.size(); ++i) {
      if (a.conics[i].edge.size() != b.conics[i].edge.size()) {
        lost = true;
        break;
      }
      for (size_t j = 0; j < a.conics[i].edge.size(); ++j)
        sum += (a.conics[i].edge[j] - b.conics[i].edge[j]).squaredNorm();
    }
    out.push_back(lost || !std::isfinite(sum) ? std::numeric_limits<double>::infinity() : w * sum);
  }
  return out;
}

}  // namespace activecal

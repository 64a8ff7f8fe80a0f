#include "estimation/refine/problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include "estimation/refine/costs/conic_sampson_cost.h"
#include "estimation/refine/costs/line_reprojection_cost.h"
#include "estimation/refine/costs/floor_prior_cost.h"
#include "estimation/refine/costs/odometry_prior_cost.h"
#include "estimation/refine/costs/point_reprojection_cost.h"
#include "estimation/refine/costs/vector_prior_cost.h"
#include "estimation/refine/costs/view_cost.h"
#include "estimation/refine/covariance.h"

namespace activecal {
namespace {

// Columns of the reduced (Schur) system up to which DENSE_SCHUR is used.
constexpr int kDenseSchurMaxSize = 200;

using PoseManifold = ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>>;

ceres::LossFunction* MakeLoss(const LossSpec& spec, double sigma_px) {
  const double a = spec.scale_px / sigma_px;  // residuals are in sigmas
  switch (spec.type) {
    case LossType::kNone:
      return nullptr;
    case LossType::kHuber:
      return new ceres::HuberLoss(a);
    case LossType::kCauchy:
      return new ceres::CauchyLoss(a);
    case LossType::kTukey:
      return new ceres::TukeyLoss(a);
  }
  return nullptr;
}

const char* kXyz[3] = {"x", "y", "z"};

}  // namespace

std::string FeatureBlock::label() const { return kind + " " + std::to_string(index); }

StatusOr<std::unique_ptr<BundleProblem>> BuildProblem(const Dataset& dataset,
                                                      const CalibrationEstimate& seed,
                                                      const RefineOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (Status s = CheckEstimate(dataset, seed); !s.ok()) return s;
  if (dataset.stations.empty()) return Status::Error("the dataset has no stations");

  std::unique_ptr<BundleProblem> bp(new BundleProblem());
  bp->dataset_ = &dataset;
  bp->options_ = options;
  bp->base_ = dataset.robot.model.base;
  bp->num_distortion_ = seed.num_distortion;
  bp->camera_template_ = seed.camera;
  bp->problem_ = std::make_unique<ceres::Problem>();
  if (Status s = bp->AddParameterBlocks(seed); !s.ok()) return s;
  const int num_joints = dataset.robot.model.arm.num_joints();
  Eigen::VectorXd offsets = Eigen::VectorXd::Zero(num_joints);
  if (seed.joint_offsets.size() == num_joints) offsets = seed.joint_offsets;
  for (size_t i = 0; i < dataset.observations.size(); ++i) {
    if (Status s = bp->AddObservation(static_cast<int>(i), offsets); !s.ok()) return s;
  }
  if (bp->features_.empty()) return Status::Error("the dataset has no usable features");
  bp->AddPriors();
  // Never hand a bad seed to the solver silently.
  if (Status s = bp->CheckSeedEvaluates(); !s.ok()) return s;
  bp->CollectFreeBlocks();
  return bp;
}

// Parameter blocks, manifolds and constancy; whether the arm (joint offsets,
// joint angles) is part of the problem.
Status BundleProblem::AddParameterBlocks(const CalibrationEstimate& seed) {
  const Dataset& dataset = *dataset_;
  const RobotModel& robot = dataset.robot.model;
  const int num_stations = static_cast<int>(dataset.stations.size());
  ceres::Problem& problem = *problem_;
  const ParameterSelection& sel = options_.parameters;
  const int num_joints = robot.arm.num_joints();
  bool any_joints = false;
  for (const Observation& o : dataset.observations) any_joints = any_joints || o.joints.has_value();
  arm_in_problem_ = num_joints > 0 && any_joints &&
                    (sel.IsFree(RefineParameter::kJointOffsets) || options_.priors.joint_sigma_rad > 0.0);

  stations_.resize(num_stations);
  joints_.resize(dataset.observations.size());
  joint_offsets_.assign(num_joints, 0.0);
  if (seed.joint_offsets.size() == num_joints) {
    for (int j = 0; j < num_joints; ++j) joint_offsets_[j] = seed.joint_offsets[j];
  }
  SetEstimate(seed);

  const int station_size = robot.base == BaseType::kPlanar ? kPlanarStationSize : kPoseBlockSize;
  std::vector<int> station_uses(num_stations, 0);
  for (const Observation& o : dataset.observations) {
    if (o.station < 0 || o.station >= num_stations) {
      return Status::Error("observation station index " + std::to_string(o.station) + " out of range");
    }
    ++station_uses[o.station];
  }
  for (int k = 0; k < num_stations; ++k) {
    if (station_uses[k] == 0) {
      return Status::Error("station " + std::to_string(k) + " has no observations: its pose cannot be estimated");
    }
    problem.AddParameterBlock(stations_[k].data(), station_size);
    if (station_size == kPoseBlockSize) problem.SetManifold(stations_[k].data(), new PoseManifold());
    if (!sel.IsFree(RefineParameter::kStations)) problem.SetParameterBlockConstant(stations_[k].data());
  }
  problem.AddParameterBlock(hand_from_camera_.data(), kPoseBlockSize, new PoseManifold());
  if (!sel.IsFree(RefineParameter::kHandFromCamera)) problem.SetParameterBlockConstant(hand_from_camera_.data());
  problem.AddParameterBlock(landmark_.data(), kPoseBlockSize, new PoseManifold());
  if (!sel.IsFree(RefineParameter::kLandmark)) problem.SetParameterBlockConstant(landmark_.data());
  problem.AddParameterBlock(intrinsics_.data(), kIntrinsicsSize);
  RefreshIntrinsics();
  if (arm_in_problem_) {
    problem.AddParameterBlock(joint_offsets_.data(), num_joints);
    if (!sel.IsFree(RefineParameter::kJointOffsets)) {
      problem.SetParameterBlockConstant(joint_offsets_.data());
    } else if (options_.priors.joint_offset_sigma_rad > 0.0) {
      problem.AddResidualBlock(
          VectorPriorCost::Create(Eigen::VectorXd::Zero(num_joints), options_.priors.joint_offset_sigma_rad),
          nullptr, joint_offsets_.data());
    }
  }
  return Status::Ok();
}

// One observation's feature residuals (points, segments, conics; eqs. 1-5,
// 9-10, 27-29 along the chain of eqs. 6-8), each whitened by its sigma.
Status BundleProblem::AddObservation(int i, const Eigen::VectorXd& offsets) {
  const Dataset& dataset = *dataset_;
  const LandmarkSection& landmark = dataset.landmark;
  const RobotModel& robot = dataset.robot.model;
  const int num_joints = robot.arm.num_joints();
  ceres::Problem& problem = *problem_;
  const MeasurementModel& measurement = options_.measurement;
  const double sigma = measurement.sigma_px;
  const double conic_sigma = measurement.conic_sigma_px > 0.0 ? measurement.conic_sigma_px : sigma;
  const Observation& o = dataset.observations[i];
  const std::string where = "observations[" + std::to_string(i) + "]";
  if (!o.joints && !o.base_from_hand) return Status::Error(where + ": no joints or base_from_hand");
  if (o.joints && o.joints->size() != num_joints) {
    return Status::Error(where + ".joints: " + std::to_string(o.joints->size()) + " angles for a " +
                         std::to_string(num_joints) + "-joint arm");
  }
  ViewGeometry view;
  view.base = robot.base;
  view.pixel_pitch_x = camera_template_.pixel_pitch_x;
  view.pixel_pitch_y = camera_template_.pixel_pitch_y;
  std::vector<double*> blocks = {stations_[o.station].data(), hand_from_camera_.data(), intrinsics_.data(),
                                 landmark_.data()};
  if (arm_in_problem_ && o.joints) {
    if (!arm_) arm_ = std::make_shared<const DhArm>(robot.arm);
    view.arm = arm_;
    view.base_from_arm = robot.base_from_arm.Matrix();
    joints_[i].assign(o.joints->data(), o.joints->data() + num_joints);
    problem.AddParameterBlock(joints_[i].data(), num_joints);
    if (options_.priors.joint_sigma_rad > 0.0) {
      problem.AddResidualBlock(VectorPriorCost::Create(*o.joints, options_.priors.joint_sigma_rad), nullptr,
                               joints_[i].data());
    } else {
      problem.SetParameterBlockConstant(joints_[i].data());
    }
    blocks.push_back(joint_offsets_.data());
    blocks.push_back(joints_[i].data());
  } else {
    view.base_from_hand = ObservationBaseFromHand(robot, o, o.joints ? &offsets : nullptr).Matrix();
  }
  // Features of one kind: one residual block for the whole view when the
  // kind has no robust loss (the chain is then evaluated once for all of
  // them), else one block per feature, since Ceres applies a loss to a whole
  // block and each feature must be down-weighted alone.
  auto add_kind = [&](const auto& features, const std::vector<FeatureBlock>& labels, const LossSpec& loss,
                      double s) {
    using Feature = typename std::decay_t<decltype(features)>::value_type;
    if (features.empty()) return;
    auto add_block = [&](std::vector<Feature> group, size_t first) {
      const size_t count = group.size();
      auto* cost = new ViewCost<Feature>(view, std::move(group));
      const ceres::ResidualBlockId id = problem.AddResidualBlock(cost, MakeLoss(loss, s), blocks);
      for (size_t k = 0; k < count; ++k) {
        FeatureBlock f = labels[first + k];
        f.observation = i;
        f.sigma_px = s;
        f.num_residuals = cost->features()[k].num_residuals();
        f.first_residual = cost->first_residual(static_cast<int>(k));
        f.residual_block = id;
        features_.push_back(f);
      }
    };
    if (loss.type == LossType::kNone) {
      add_block(features, 0);
    } else {
      for (size_t k = 0; k < features.size(); ++k) add_block({features[k]}, k);
    }
  };
  if (measurement.use_points) {
    std::vector<PointReprojectionCost> points;
    std::vector<FeatureBlock> labels;
    for (size_t j = 0; j < o.points.size(); ++j) {
      const PointObservation& p = o.points[j];
      if (p.id < 0 || p.id >= static_cast<int>(landmark.points.size())) {
        return Status::Error(where + ".points[" + std::to_string(j) + "].id: unknown point id " +
                             std::to_string(p.id));
      }
      points.emplace_back(landmark.points[p.id], p.uv, sigma);
      labels.push_back(FeatureBlock{0, "point", static_cast<int>(j), p.id});
    }
    add_kind(points, labels, measurement.point_loss, sigma);
  }
  if (measurement.use_segments) {
    std::vector<LineReprojectionCost> segments;
    std::vector<FeatureBlock> labels;
    for (size_t j = 0; j < o.segments.size(); ++j) {
      const SegmentObservation& s = o.segments[j];
      if (s.id < 0 || s.id >= static_cast<int>(landmark.segments.size())) {
        return Status::Error(where + ".segments[" + std::to_string(j) + "].id: unknown segment id " +
                             std::to_string(s.id));
      }
      const auto [a, b] = landmark.segments[s.id];
      const int np = static_cast<int>(landmark.points.size());
      if (a < 0 || a >= np || b < 0 || b >= np || (landmark.points[a] - landmark.points[b]).norm() == 0.0) {
        return Status::Error("landmark.segments[" + std::to_string(s.id) + "]: not two distinct known points");
      }
      segments.emplace_back(landmark.points[a], landmark.points[b], s.uv1, s.uv2, sigma);
      labels.push_back(FeatureBlock{0, "segment", static_cast<int>(j), s.id});
    }
    add_kind(segments, labels, measurement.segment_loss, sigma);
  }
  if (measurement.use_conics) {
    std::vector<ConicSampsonCost> conics;
    std::vector<FeatureBlock> labels;
    for (size_t j = 0; j < o.conics.size(); ++j) {
      const ConicObservation& c = o.conics[j];
      if (c.edge.empty()) continue;
      const bool circle = c.kind == ConicObservation::Kind::kCircle;
      const int n = static_cast<int>(circle ? landmark.circles.size() : landmark.spheres.size());
      if (c.id < 0 || c.id >= n) {
        return Status::Error(where + ".conics[" + std::to_string(j) + "]: unknown " +
                             (circle ? "circle" : "sphere") + " id " + std::to_string(c.id));
      }
      conics.push_back(circle ? ConicSampsonCost::Circle(landmark.circles[c.id].center, landmark.circles[c.id].normal,
                                                         landmark.circles[c.id].radius, c.edge, conic_sigma)
                              : ConicSampsonCost::Sphere(landmark.spheres[c.id].center, landmark.spheres[c.id].radius,
                                                         c.edge, conic_sigma));
      labels.push_back(FeatureBlock{0, "conic", static_cast<int>(j), c.id});
    }
    add_kind(conics, labels, measurement.conic_loss, conic_sigma);
  }
  return Status::Ok();
}

// Odometry priors on planar stations, floor priors on spatial ones.
void BundleProblem::AddPriors() {
  const Dataset& dataset = *dataset_;
  const PriorOptions& priors = options_.priors;
  const int num_stations = static_cast<int>(dataset.stations.size());
  if (priors.odometry_sigma_xy_m > 0.0 && base_ == BaseType::kPlanar) {
    for (int k = 0; k < num_stations; ++k) {
      if (!dataset.stations[k].odometry) continue;
      problem_->AddResidualBlock(OdometryPriorCost::Create(*dataset.stations[k].odometry, priors.odometry_sigma_xy_m,
                                                           priors.odometry_sigma_theta_rad),
                                 nullptr, stations_[k].data());
    }
  }
  // A spatial base stays near the floor, level.
  if (priors.floor_sigma_m > 0.0 && base_ == BaseType::kSpatial) {
    for (int k = 0; k < num_stations; ++k) {
      problem_->AddResidualBlock(
          FloorPriorCost::Create(priors.floor_height_m, priors.floor_sigma_m, priors.floor_sigma_rad), nullptr,
          stations_[k].data());
    }
  }
}

Status BundleProblem::CheckSeedEvaluates() {
  const std::vector<double> rms = FeatureRmsPx();
  for (size_t k = 0; k < features_.size(); ++k) {
    if (!std::isfinite(rms[k])) {
      const FeatureBlock& f = features_[k];
      return Status::Error("the seed does not evaluate at observations[" + std::to_string(f.observation) + "] " +
                           f.label() + " (landmark behind the camera or not finite)");
    }
  }
  return Status::Ok();
}

void BundleProblem::SetEstimate(const CalibrationEstimate& e) {
  for (size_t k = 0; k < stations_.size() && k < e.world_from_base.size(); ++k) {
    if (base_ == BaseType::kPlanar) {
      const Pose2d p = Rigid3ToPlanar(e.world_from_base[k]);
      stations_[k] = {p.x, p.y, p.theta, 0, 0, 0, 0};
    } else {
      RigidToPoseBlock(e.world_from_base[k], stations_[k].data());
    }
  }
  RigidToPoseBlock(e.hand_from_camera, hand_from_camera_.data());
  RigidToPoseBlock(e.world_from_landmark, landmark_.data());
  Camera c = e.camera;
  if (num_distortion_ == 2) c.distortion[2] = c.distortion[3] = c.distortion[4] = 0.0;
  c.ToParameters(intrinsics_.data());
  if (e.joint_offsets.size() == static_cast<int>(joint_offsets_.size())) {
    for (size_t j = 0; j < joint_offsets_.size(); ++j) joint_offsets_[j] = e.joint_offsets[j];
  }
}

CalibrationEstimate BundleProblem::Estimate() const {
  CalibrationEstimate e;
  e.num_distortion = num_distortion_;
  e.camera = Camera::FromParameters(intrinsics_.data(), camera_template_.pixel_pitch_x,
                                    camera_template_.pixel_pitch_y);
  e.camera.width = camera_template_.width;
  e.camera.height = camera_template_.height;
  e.hand_from_camera = PoseBlockToRigid(hand_from_camera_.data());
  e.world_from_landmark = PoseBlockToRigid(landmark_.data());
  for (const auto& s : stations_) {
    e.world_from_base.push_back(base_ == BaseType::kPlanar
                                    ? PlanarToRigid3(Pose2d{s[0], s[1], WrapAngle(s[2])})
                                    : PoseBlockToRigid(s.data()));
  }
  e.joint_offsets = Eigen::Map<const Eigen::VectorXd>(joint_offsets_.data(),
                                                      static_cast<int>(joint_offsets_.size()));
  return e;
}

void BundleProblem::Fix(RefineParameter p) {
  ceres::Problem& problem = *problem_;
  const int pi = static_cast<int>(p);
  if (pi >= 0 && pi < kNumRefineParameters) options_.parameters.Set(p, false);
  auto set_constant = [&](double* block) {
    if (problem.HasParameterBlock(block)) problem.SetParameterBlockConstant(block);
  };
  switch (p) {
    case RefineParameter::kHandFromCamera:
      set_constant(hand_from_camera_.data());
      break;
    case RefineParameter::kLandmark:
      set_constant(landmark_.data());
      break;
    case RefineParameter::kJointOffsets:
      if (!joint_offsets_.empty()) set_constant(joint_offsets_.data());
      break;
    case RefineParameter::kStations:
      for (auto& s : stations_) set_constant(s.data());
      break;
    default:
      RefreshIntrinsics();
  }
  if (!features_.empty()) CollectFreeBlocks();
}

void BundleProblem::FixDistortionCoefficient(int k) {
  if (k < 0 || k >= kNumDistortionCoefficients) return;
  options_.parameters.distortion_held[k] = true;
  RefreshIntrinsics();
  if (!features_.empty()) CollectFreeBlocks();
}

void BundleProblem::RefreshIntrinsics() {
  ceres::Problem& problem = *problem_;
  {
    {
      // Intrinsics: a subset manifold over the entries still free.
      const ParameterSelection& sel = options_.parameters;
      std::vector<int> fixed;
      if (!sel.IsFree(RefineParameter::kFocalLength)) fixed.push_back(kFocalLength);
      if (!sel.IsFree(RefineParameter::kScaleX)) fixed.push_back(kScaleX);
      if (!sel.IsFree(RefineParameter::kPrincipalPoint)) {
        fixed.push_back(kCx);
        fixed.push_back(kCy);
      }
      for (int k = kK1; k < kIntrinsicsSize; ++k) {
        const bool in_model = k <= kK2 || num_distortion_ == 5;
        if (!sel.IsDistortionCoefficientFree(k - kK1) || !in_model) fixed.push_back(k);
      }
      double* block = intrinsics_.data();
      if (static_cast<int>(fixed.size()) == kIntrinsicsSize) {
        problem.SetManifold(block, nullptr);
        problem.SetParameterBlockConstant(block);
      } else {
        problem.SetParameterBlockVariable(block);
        problem.SetManifold(block, fixed.empty()
                                       ? nullptr
                                       : new ceres::SubsetManifold(kIntrinsicsSize, fixed));
      }
    }
  }
}

void BundleProblem::CollectFreeBlocks() {
  free_blocks_.clear();
  free_block_station_.clear();
  columns_.clear();
  const ceres::Problem& problem = *problem_;
  auto add_block = [&](double* block, int station, RefineParameter group,
                       const std::vector<std::string>& names) {
    if (!problem.HasParameterBlock(block) || problem.IsParameterBlockConstant(block)) return;
    const int index = static_cast<int>(free_blocks_.size());
    free_blocks_.push_back(block);
    free_block_station_.push_back(station);
    for (const std::string& n : names) columns_.push_back(ParameterColumn{n, group, station, index});
  };
  auto pose_names = [](const std::string& prefix) {
    std::vector<std::string> n;
    for (int i = 0; i < 3; ++i) n.push_back(prefix + ".rotation[" + std::to_string(i) + "]");
    for (int i = 0; i < 3; ++i) n.push_back(prefix + ".translation." + kXyz[i]);
    return n;
  };
  for (size_t k = 0; k < stations_.size(); ++k) {
    const std::string prefix = "stations[" + std::to_string(k) + "]";
    add_block(stations_[k].data(), static_cast<int>(k), RefineParameter::kStations,
              base_ == BaseType::kPlanar
                  ? std::vector<std::string>{prefix + ".x", prefix + ".y", prefix + ".theta"}
                  : pose_names(prefix));
  }
  add_block(hand_from_camera_.data(), -1, RefineParameter::kHandFromCamera,
            pose_names("hand_from_camera"));
  {
    // Intrinsics: only the free entries are columns (the subset manifold's tangent).
    std::vector<std::string> names;
    const ParameterSelection& sel = options_.parameters;
    if (sel.IsFree(RefineParameter::kFocalLength)) names.push_back("focal_length");
    if (sel.IsFree(RefineParameter::kScaleX)) names.push_back("scale_x");
    if (sel.IsFree(RefineParameter::kPrincipalPoint)) {
      names.push_back("principal_point.cx");
      names.push_back("principal_point.cy");
    }
    const char* dn[5] = {"k1", "k2", "p1", "p2", "k3"};
    for (int k = 0; k < (num_distortion_ == 5 ? 5 : 2); ++k) {
      if (sel.IsDistortionCoefficientFree(k)) names.push_back(std::string("distortion.") + dn[k]);
    }
    if (!problem.IsParameterBlockConstant(intrinsics_.data())) {
      const int index = static_cast<int>(free_blocks_.size());
      free_blocks_.push_back(intrinsics_.data());
      free_block_station_.push_back(-1);
      for (const std::string& n : names) {
        RefineParameter g = RefineParameter::kDistortion;
        if (n == "focal_length") g = RefineParameter::kFocalLength;
        if (n == "scale_x") g = RefineParameter::kScaleX;
        if (n.rfind("principal_point", 0) == 0) g = RefineParameter::kPrincipalPoint;
        columns_.push_back(ParameterColumn{n, g, -1, index});
      }
    }
  }
  add_block(landmark_.data(), -1, RefineParameter::kLandmark, pose_names("landmark"));
  if (!joint_offsets_.empty()) {
    std::vector<std::string> names;
    for (size_t j = 0; j < joint_offsets_.size(); ++j) {
      names.push_back("joint_offsets[" + std::to_string(j) + "]");
    }
    add_block(joint_offsets_.data(), -1, RefineParameter::kJointOffsets, names);
  }
  for (size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].empty()) continue;
    std::vector<std::string> names;
    for (size_t j = 0; j < joints_[i].size(); ++j) {
      names.push_back("observations[" + std::to_string(i) + "].joints[" + std::to_string(j) + "]");
    }
    // Per-observation joint angles are not fixed by name; they are grouped
    // with the joint offsets for reporting.
    add_block(joints_[i].data(), -1, RefineParameter::kJointOffsets, names);
  }
}

int BundleProblem::reduced_size() const {
  int n = 0;
  for (const ParameterColumn& c : columns_) n += c.station < 0 ? 1 : 0;
  return n;
}

double BundleProblem::Cost() {
  double cost = 0.0;
  problem_->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  return cost;
}

bool BundleProblem::FeatureResiduals(std::vector<std::vector<double>>* residuals) {
  residuals->assign(features_.size(), {});
  bool all = true;
  std::vector<double> r;
  // Features of one residual block are consecutive: each block is evaluated
  // once, its slices handed out.
  for (size_t k = 0; k < features_.size();) {
    const ceres::ResidualBlockId id = features_[k].residual_block;
    size_t end = k;
    int rows = 0;
    while (end < features_.size() && features_[end].residual_block == id) {
      rows = std::max(rows, features_[end].first_residual + features_[end].num_residuals);
      ++end;
    }
    r.assign(rows, 0.0);
    double cost = 0.0;
    const bool ok = problem_->EvaluateResidualBlock(id, false, &cost, r.data(), nullptr) && std::isfinite(cost);
    for (; k < end; ++k) {
      const FeatureBlock& f = features_[k];
      if (!ok) {
        all = false;
        continue;
      }
      (*residuals)[k].resize(f.num_residuals);
      for (int i = 0; i < f.num_residuals; ++i) (*residuals)[k][i] = r[f.first_residual + i] * f.sigma_px;
    }
  }
  return all;
}

std::vector<double> BundleProblem::FeatureRmsPx() {
  std::vector<std::vector<double>> r;
  FeatureResiduals(&r);
  std::vector<double> rms(features_.size(), std::numeric_limits<double>::infinity());
  for (size_t k = 0; k < features_.size(); ++k) {
    if (r[k].empty() && features_[k].num_residuals > 0) continue;
    double sum = 0.0;
    for (double v : r[k]) sum += v * v;
    rms[k] = std::sqrt(sum / std::max<size_t>(1, r[k].size()));
  }
  return rms;
}

double BundleProblem::ReprojectionRmsPx() {
  const std::vector<double> rms = FeatureRmsPx();
  double sum = 0.0;
  int n = 0;
  for (size_t k = 0; k < features_.size(); ++k) {
    sum += rms[k] * rms[k] * features_[k].num_residuals;
    n += features_[k].num_residuals;
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

bool BundleProblem::AllFeaturesEvaluate() {
  for (double rms : FeatureRmsPx()) {
    if (!std::isfinite(rms)) return false;
  }
  return true;
}

RefineSummary Solve(BundleProblem* bp) {
  SolveControl control;
  control.compute_covariance = bp->options().driver.compute_covariance;
  return Solve(bp, control);
}

RefineSummary Solve(BundleProblem* bp, const SolveControl& control) {
  const RefineOptions& options = bp->options();
  ceres::Problem& problem = bp->problem();
  RefineSummary out;

  ceres::Solver::Options solver;
  solver.max_num_iterations = options.solver.max_iterations;
  solver.function_tolerance = options.solver.function_tolerance;
  solver.gradient_tolerance = options.solver.gradient_tolerance;
  solver.parameter_tolerance = options.solver.parameter_tolerance;
  // One thread unless told otherwise: Ceres' per-thread sums would make the
  // result depend on the thread count (SolverOptions::deterministic).
  solver.num_threads = options.solver.deterministic ? 1 : options.solver.threads;
  solver.minimizer_progress_to_stdout = options.solver.verbose;
  solver.logging_type = options.solver.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  const bool stations_free = bp->IsFree(RefineParameter::kStations);
  solver.linear_solver_type =
      bp->reduced_size() <= kDenseSchurMaxSize ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  if (stations_free) {
    // Stations first: eliminated by the Schur complement.
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    std::vector<double*> all;
    problem.GetParameterBlocks(&all);
    std::vector<bool> is_station(all.size(), false);
    for (size_t b = 0; b < bp->free_blocks().size(); ++b) {
      if (bp->free_block_station()[b] < 0) continue;
      for (size_t a = 0; a < all.size(); ++a) {
        if (all[a] == bp->free_blocks()[b]) is_station[a] = true;
      }
    }
    for (size_t a = 0; a < all.size(); ++a) ordering->AddElementToGroup(all[a], is_station[a] ? 0 : 1);
    solver.linear_solver_ordering = ordering;
  }
  if (bp->free_blocks().empty()) {
    out.estimate = bp->Estimate();
    out.initial_cost = out.final_cost = bp->Cost();
    out.reprojection_rms_px = bp->ReprojectionRmsPx();
    out.termination = "NO_FREE_PARAMETERS";
    out.converged = true;
    return out;
  }
  // Cooperative interruption and early abandonment: Ceres calls this after
  // every iteration.
  class StopCallback : public ceres::IterationCallback {
   public:
    StopCallback(const std::function<bool()>& stop, const std::function<bool(int, double)>& abandon)
        : stop_(stop), abandon_(abandon) {}
    ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
      if (stop_ && stop_()) return ceres::SOLVER_ABORT;
      if (abandon_ && it.iteration > 0 && it.step_is_successful && abandon_(it.iteration, it.cost)) {
        abandoned = true;
        return ceres::SOLVER_ABORT;
      }
      return ceres::SOLVER_CONTINUE;
    }
    bool abandoned = false;

   private:
    const std::function<bool()>& stop_;
    const std::function<bool(int, double)>& abandon_;
  };
  StopCallback stop_callback(options.driver.should_stop, control.abandon);
  if (options.driver.should_stop || control.abandon) solver.callbacks.push_back(&stop_callback);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  out.estimate = bp->Estimate();
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.solve_seconds = summary.total_time_in_seconds;
  out.termination =
      std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " + summary.message;
  out.converged = summary.termination_type == ceres::CONVERGENCE ||
                  summary.termination_type == ceres::USER_SUCCESS;
  if (summary.termination_type == ceres::NO_CONVERGENCE) {
    out.converged = false;  // iteration limit: reported, the estimate is still the best found
  }
  if (options.driver.should_stop && options.driver.should_stop()) {
    out.interrupted = true;
    out.converged = false;
    return out;  // no outlier list or covariance for an abandoned solve
  }
  if (stop_callback.abandoned) {
    out.abandoned = true;
    out.converged = false;
    return out;
  }
  out.reprojection_rms_px = bp->ReprojectionRmsPx();
  const std::vector<double> rms = bp->FeatureRmsPx();
  for (size_t k = 0; k < bp->features().size(); ++k) {
    const FeatureBlock& f = bp->features()[k];
    if (rms[k] > options.measurement.outlier_threshold_sigmas * f.sigma_px) {
      out.outliers.push_back(OutlierReport{f.observation, f.label(), rms[k]});
    }
  }
  if (control.compute_covariance) ComputeCovariance(bp, &out);
  return out;
}

}  // namespace activecal

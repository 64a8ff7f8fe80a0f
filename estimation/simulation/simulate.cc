#include "estimation/simulation/simulate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Dense>

#include "estimation/dataset/section_readers.h"
#include "estimation/io/yaml_reader.h"
#include "estimation/simulation/posture_sampling.h"
#include "estimation/simulation/render.h"
#include "geometry/conic.h"
#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

using Rng = PortableRng;

using yaml::Fail;
using yaml::Join;
using yaml::Node;
using yaml::Printable;
using yaml::ShortNumber;

constexpr const char* kScenarioFormat = "activecal-scenario/1";

// The IRL-2001 landmark of the paper (estimation/dataset/target_layout.h, Irl2001Landmark),
// appended after any features already there.
void AddIrl2001(LandmarkSection* landmark) {
  const int base = static_cast<int>(landmark->points.size());
  const LandmarkSection irl = Irl2001Landmark();
  for (const auto& p : irl.points) landmark->points.push_back(p);
  for (const auto& [a, b] : irl.segments) landmark->segments.emplace_back(base + a, base + b);
}

// Reading a scenario (datasets/FORMAT.md, "Scenario files"). Its sections
// have a dataset's keys, but describe the truth, and keys a dataset requires
// may be left out for their defaults; a null value is the default too.

// The dataset the simulation writes must be one the reader accepts.
Status CheckObservationCount(size_t stations, int postures) {
  if (postures < 0 || static_cast<double>(stations) * postures > static_cast<double>(limits::kMaxObservations)) {
    return Status::Error(std::to_string(stations) + " stations x " + std::to_string(postures) +
                         " postures is more than the limit of " + std::to_string(limits::kMaxObservations) +
                         " observations (datasets/FORMAT.md, Limits)");
  }
  return Status::Ok();
}

// A true pose: read as a dataset's, then projected onto SO(3), so that the
// truth the simulation is built on is a rotation to the last bit (a file's
// rotations are orthonormal only to 1e-6).
Rigid3d TruePose(const Node& node) {
  node.RequireMap();
  const Eigen::Matrix3d r = node.Required("rotation").Rotation();
  return Rigid3d(ProjectToRotation(r), node.Required("translation").Vector3());
}

// key: a non-negative number, when given.
void ReadNonNegative(const Node& node, const char* key, double* value) {
  if (node.Has(key)) *value = node.Required(key).NonNegativeNumber();
}

// The true camera; scale_x (1) and distortion (none) may be left out.
CameraSection ReadCamera(const Node& n) {
  CameraSection section;
  Camera& c = section.camera;
  ParseImageSize(n.Required("image_size"), &section.width, &section.height);
  c.width = section.width;
  c.height = section.height;
  if (n.Has("pixel_pitch")) {
    ParsePixelPitch(n.Required("pixel_pitch"), &c);
    section.has_pixel_pitch = true;
  }
  c.focal_length = n.Required("focal_length").PositiveNumber();
  c.scale_x = n.Has("scale_x") ? n.Required("scale_x").PositiveNumber() : 1.0;
  const Eigen::Vector2d pp = n.Required("principal_point").Numbers(2, "cx, cy");
  c.cx = pp.x();
  c.cy = pp.y();
  section.num_distortion = n.Has("distortion") ? n.Required("distortion").Distortion(&c.distortion) : 2;
  return section;
}

// The landmark: the preset's features first, then those listed.
LandmarkSection ReadLandmark(const Node& n) {
  LandmarkSection l;
  l.world_from_landmark = TruePose(n.Required("world_from_landmark"));
  if (n.Has("preset")) {
    const Node preset = n.Required("preset");
    const std::string name = preset.String();
    if (name != "irl2001") Fail(preset.path(), "unknown preset '" + Printable(name) + "' (known: irl2001)");
    AddIrl2001(&l);
  }
  ParseLandmarkFeatures(n, &l);
  // The simulator draws edge points around unit normals.
  for (Circle3d& circle : l.circles) circle.normal.normalize();
  if (l.points.empty() && l.circles.empty() && l.spheres.empty()) {
    Fail(n.path(), "no points, circles or spheres (give a preset or list features)");
  }
  // The preset alone is the irl2001 target: the dataset then says so, which
  // lets a detector run on its rendered images.
  if (n.Has("preset") && !n.Has("points") && !n.Has("segments") && !n.Has("circles") && !n.Has("spheres")) {
    l.target = TargetDescription{};
    l.target->type = TargetType::kIrl2001;
  }
  return l;
}

// One row of robot.arm_dh, theta_offset optional (0). The sampler draws
// within the limits, so they must span an interval.
DhJoint ReadDhJoint(const Node& j) {
  const DhJoint joint = ParseDhJoint(j, /*theta_offset_optional=*/true);
  if (joint.HasLimits() && !(joint.min_angle < joint.max_angle)) {
    Fail(Join(j.path(), "limits"), "min " + ShortNumber(joint.min_angle) + " must be below max " +
                                       ShortNumber(joint.max_angle));
  }
  return joint;
}

// The true robot; base may be left out (planar).
RobotModel ReadRobot(const Node& n) {
  RobotModel r;
  const std::string base = n.Has("base") ? n.Required("base").String() : "planar";
  if (base == "planar") {
    r.base = BaseType::kPlanar;
  } else if (base == "spatial") {
    r.base = BaseType::kSpatial;
  } else {
    Fail(Join(n.path(), "base"), "expected 'planar' or 'spatial', got '" + Printable(base) + "'");
  }
  r.base_from_arm = TruePose(n.Required("base_from_arm"));
  const Node dh = n.Required("arm_dh");
  std::vector<DhJoint> joints;
  for (size_t i = 0; i < dh.Size(); ++i) joints.push_back(ReadDhJoint(dh[i]));
  if (joints.empty()) Fail(dh.path(), "the simulator needs at least one joint");
  r.arm = DhArm(joints);
  r.hand_from_camera = TruePose(n.Required("hand_from_camera"));
  return r;
}

// The `simulation` section: noise, outliers, features, posture sampling.
void ReadSimulation(const Node& m, Scenario* s) {
  m.RequireMap();
  ReadNonNegative(m, "noise_px", &s->noise_px);
  ReadNonNegative(m, "outlier_rate", &s->outlier_rate);
  if (s->outlier_rate > 1.0) {
    Fail(Join(m.path(), "outlier_rate"), "must be at most 1 (a fraction), got " + ShortNumber(s->outlier_rate));
  }
  ReadNonNegative(m, "outlier_px", &s->outlier_px);
  if (m.Has("features")) {
    s->points = s->segments = s->conics = false;
    const Node f = m.Required("features");
    for (size_t i = 0; i < f.Size(); ++i) {
      const std::string kind = f[i].String();
      if (kind == "points") {
        s->points = true;
      } else if (kind == "segments") {
        s->segments = true;
      } else if (kind == "conics") {
        s->conics = true;
      } else {
        Fail(f[i].path(), "expected points, segments or conics, got '" + Printable(kind) + "'");
      }
    }
  }
  if (m.Has("conic_edge_points")) {
    const Node n = m.Required("conic_edge_points");
    s->conic_edge_points = n.Integer();
    if (s->conic_edge_points < 5) {
      Fail(n.path(), "must be at least 5 (a conic has 5 degrees of freedom), got " +
                         std::to_string(s->conic_edge_points));
    }
    if (s->conic_edge_points > limits::kMaxConicEdgePoints) {
      Fail(n.path(), "must be at most " + std::to_string(limits::kMaxConicEdgePoints) +
                         " (datasets/FORMAT.md, Limits), got " + std::to_string(s->conic_edge_points));
    }
  }
  ReadNonNegative(m, "joint_noise_rad", &s->joint_noise_rad);
  ReadNonNegative(m, "robot_pose_sigma_m", &s->robot_pose_sigma_m);
  ReadNonNegative(m, "robot_pose_sigma_rad", &s->robot_pose_sigma_rad);
  if (m.Has("give_base_from_hand")) s->give_base_from_hand = m.Required("give_base_from_hand").Bool();
  ReadNonNegative(m, "aim_jitter_rad", &s->aim_jitter_rad);
  ReadNonNegative(m, "border_px", &s->border_px);
  ReadNonNegative(m, "min_extent_px", &s->min_extent_px);
}

// The `nominal` section: how far the dataset's starting guesses are from the truth.
void ReadNominal(const Node& m, Scenario* s) {
  m.RequireMap();
  ReadNonNegative(m, "focal_error", &s->nominal_focal_error);
  ReadNonNegative(m, "center_error_px", &s->nominal_center_error_px);
  ReadNonNegative(m, "hand_eye_rotation_rad", &s->nominal_hand_eye_rot_rad);
  ReadNonNegative(m, "hand_eye_translation_m", &s->nominal_hand_eye_trans_m);
  ReadNonNegative(m, "odometry_sigma_xy_m", &s->odometry_sigma_xy_m);
  ReadNonNegative(m, "odometry_sigma_theta_rad", &s->odometry_sigma_theta_rad);
}

Scenario ParseScenario(const Node& root) {
  root.RequireMap();
  yaml::CheckFormat(root, kScenarioFormat);
  // Every top-level key is read: a misspelt one (noise under `simulaton:`)
  // is refused, never silently left at its default.
  root.RefuseUnknownKeys({"format", "name", "camera", "landmark", "robot", "stations", "postures_per_station",
                          "simulation", "nominal"});
  Scenario s;
  if (root.Has("name")) s.name = root.Required("name").String();
  s.camera = ReadCamera(root.Required("camera"));
  s.landmark = ReadLandmark(root.Required("landmark"));
  s.robot = ReadRobot(root.Required("robot"));
  // True world_from_base: [x, y, theta] for a planar base, a pose for a spatial one.
  const Node stations = root.Required("stations");
  if (stations.Size() > limits::kMaxStations) {
    Fail(stations.path(), std::to_string(stations.Size()) + " stations, more than the limit of " +
                              std::to_string(limits::kMaxStations) + " (datasets/FORMAT.md, Limits)");
  }
  for (size_t i = 0; i < stations.Size(); ++i) {
    if (s.robot.base == BaseType::kPlanar) {
      s.stations.push_back(stations[i].PlanarPose());
    } else {
      s.spatial_stations.push_back(TruePose(stations[i]));
    }
  }
  if (stations.Size() == 0) Fail(stations.path(), "expected at least one station, got an empty list");
  if (root.Has("postures_per_station")) {
    const Node n = root.Required("postures_per_station");
    s.postures_per_station = n.Integer();
    if (s.postures_per_station < 1) {
      Fail(n.path(), "must be at least 1, got " + std::to_string(s.postures_per_station));
    }
    if (Status ok = CheckObservationCount(stations.Size(), s.postures_per_station); !ok.ok()) {
      Fail(n.path(), ok.message());
    }
  }
  if (root.Has("simulation")) ReadSimulation(root.Required("simulation"), &s);
  if (root.Has("nominal")) ReadNominal(root.Required("nominal"), &s);
  return s;
}

Eigen::Vector2d Displacement(Rng& rng, double magnitude) {
  const double a = rng.Uniform(0.0, 2.0 * M_PI);
  const double m = rng.Uniform(0.5, 1.0) * magnitude;
  return Eigen::Vector2d(m * std::cos(a), m * std::sin(a));
}

// The features of one observation from the posture `view` (truth), with the
// scenario's noise and outliers, drawing from `rng` in a fixed order: joint
// noise, points, segments, conics. The robot's pose error is drawn from
// `robot_rng` (`rng` when null) only when it is on, so that a scenario
// without it draws as before and one with it samples the same postures.
// `actual` receives the camera's true world pose (the error included).
Observation MakeObservation(const Scenario& s, int station, const Eigen::VectorXd& q,
                            const PostureView& nominal, Rng& rng, int obs_index,
                            std::vector<Simulation::Outlier>* outliers, Rigid3d* actual = nullptr,
                            Rng* robot_rng = nullptr) {
  const Camera& cam = s.camera.camera;
  const int n = s.robot.arm.num_joints();
  Observation obs;
  obs.station = station;
  if (s.give_base_from_hand) {
    obs.base_from_hand = nominal.base_from_hand;
  } else {
    Eigen::VectorXd reported = q;
    for (int j = 0; j < n; ++j) reported[j] += s.joint_noise_rad * rng.Normal();
    obs.joints = reported;
  }
  PostureView view = nominal;
  if (s.robot_pose_sigma_m > 0.0 || s.robot_pose_sigma_rad > 0.0) {
    Rng& r_rng = robot_rng != nullptr ? *robot_rng : rng;
    Eigen::Vector3d omega, tau;
    for (int i = 0; i < 3; ++i) omega[i] = s.robot_pose_sigma_rad * r_rng.Normal();
    for (int i = 0; i < 3; ++i) tau[i] = s.robot_pose_sigma_m * r_rng.Normal();
    const double angle = omega.norm();
    const Eigen::Quaterniond r = angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle))
                                             : Eigen::Quaterniond::Identity();
    const Rigid3d flange_error(r, tau);  // hand_reported_from_hand_true
    // world_from_camera = world_from_base base_from_hand Exp(delta) hand_from_camera.
    const Rigid3d& hc = s.robot.hand_from_camera;
    view.world_from_camera = nominal.world_from_camera * hc.Inverse() * flange_error * hc;
    view.camera_from_landmark = view.world_from_camera.Inverse() * s.landmark.world_from_landmark;
  }
  if (actual != nullptr) *actual = view.world_from_camera;
  auto project = [&](const Eigen::Vector3d& p_landmark) {
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    cam.Project(view.camera_from_landmark * p_landmark, &uv);
    return Eigen::Vector2d(uv + s.noise_px * Eigen::Vector2d(rng.Normal(), rng.Normal()));
  };
  auto is_outlier = [&](const char* kind, int index) {
    const bool outlier = s.outlier_rate > 0.0 && rng.Uniform() < s.outlier_rate;
    if (outlier && outliers != nullptr) outliers->push_back({obs_index, kind, index});
    return outlier;
  };
  if (s.points) {
    for (size_t i = 0; i < s.landmark.points.size(); ++i) {
      PointObservation po;
      po.id = static_cast<int>(i);
      po.uv = project(s.landmark.points[i]);
      if (is_outlier("point", po.id)) po.uv += Displacement(rng, s.outlier_px);
      obs.points.push_back(po);
    }
  }
  if (s.segments) {
    for (size_t i = 0; i < s.landmark.segments.size(); ++i) {
      const Eigen::Vector3d a = s.landmark.points[s.landmark.segments[i].first];
      const Eigen::Vector3d b = s.landmark.points[s.landmark.segments[i].second];
      // Two points anywhere on the imaged line, as a line detector reports.
      const double t1 = rng.Uniform(0.1, 0.4), t2 = rng.Uniform(0.6, 0.9);
      SegmentObservation so;
      so.id = static_cast<int>(i);
      so.uv1 = project(a + t1 * (b - a));
      so.uv2 = project(a + t2 * (b - a));
      if (is_outlier("segment", so.id)) {
        so.uv1 += Displacement(rng, s.outlier_px);
        so.uv2 += Displacement(rng, s.outlier_px);
      }
      obs.segments.push_back(so);
    }
  }
  if (s.conics) {
    for (size_t i = 0; i < s.landmark.circles.size(); ++i) {
      const Circle3d& c = s.landmark.circles[i];
      ConicObservation co;
      co.kind = ConicObservation::Kind::kCircle;
      co.id = static_cast<int>(i);
      for (int e = 0; e < s.conic_edge_points; ++e) {
        const double a = 2.0 * M_PI * (e + rng.Uniform()) / s.conic_edge_points;
        co.edge.push_back(project(PointOnCircle3d(c.center, c.normal, c.radius, a)));
      }
      if (is_outlier("conic", static_cast<int>(obs.conics.size()))) {
        const Eigen::Vector2d shift = Displacement(rng, s.outlier_px);
        for (auto& uv : co.edge) uv += shift;
      }
      obs.conics.push_back(co);
    }
    for (size_t i = 0; i < s.landmark.spheres.size(); ++i) {
      const Sphere3d& sp = s.landmark.spheres[i];
      // Sampled views keep the camera outside every sphere (LandmarkInView).
      const auto contour = SphereOccludingContour(view.camera_from_landmark * sp.center, sp.radius);
      const Rigid3d landmark_from_camera = view.camera_from_landmark.Inverse();
      ConicObservation co;
      co.kind = ConicObservation::Kind::kSphere;
      co.id = static_cast<int>(i);
      for (int e = 0; e < s.conic_edge_points && contour; ++e) {
        const double a = 2.0 * M_PI * (e + rng.Uniform()) / s.conic_edge_points;
        co.edge.push_back(project(landmark_from_camera *
                                  PointOnCircle3d(contour->center, contour->axis, contour->radius, a)));
      }
      if (is_outlier("conic", static_cast<int>(obs.conics.size()))) {
        const Eigen::Vector2d shift = Displacement(rng, s.outlier_px);
        for (auto& uv : co.edge) uv += shift;
      }
      obs.conics.push_back(co);
    }
  }
  return obs;
}

}  // namespace

StatusOr<Scenario> ReadScenario(const std::string& path) {
  return yaml::Guarded<Scenario>(
      path, [&]() { return ParseScenario(yaml::LoadFile(path, yaml::NonFinite::kMustBeFinite, InputKind::kScenario)); });
}

StatusOr<Simulation> Simulate(const Scenario& s, uint64_t seed) {
  Rng rng(seed);
  Rng robot_rng(seed * 0x9E3779B97F4A7C15ull + 0x5851F42D4C957F2Dull);  // the robot's pose error alone
  const Camera& cam = s.camera.camera;
  const bool planar = s.robot.base == BaseType::kPlanar;
  const size_t num_stations = planar ? s.stations.size() : s.spatial_stations.size();
  if (num_stations == 0) return Status::Error("scenario '" + s.name + "' has no stations");
  if (Status ok = CheckObservationCount(num_stations, s.postures_per_station); !ok.ok()) {
    return Status::Error("postures_per_station: " + ok.message());
  }
  const Eigen::Vector3d target = LandmarkCentreWorld(s.landmark);

  Simulation sim;
  Dataset& d = sim.dataset;
  d.name = s.name;
  d.landmark = s.landmark;
  d.robot.model = s.robot;

  // Nominal values: the truth perturbed, drawn first so that they do not
  // depend on how many posture attempts were needed.
  d.camera = s.camera;
  d.camera.camera.focal_length = cam.focal_length * (1.0 + s.nominal_focal_error * rng.Normal());
  d.camera.camera.cx = cam.cx + s.nominal_center_error_px * rng.Normal();
  d.camera.camera.cy = cam.cy + s.nominal_center_error_px * rng.Normal();
  {
    const Eigen::Vector3d axis = rng.UnitVector();
    const double angle = s.nominal_hand_eye_rot_rad * rng.Normal();
    const Eigen::Vector3d dt(rng.Normal(), rng.Normal(), rng.Normal());
    d.robot.model.hand_from_camera =
        s.robot.hand_from_camera *
        Rigid3d::FromAngleAxis(angle * axis, s.nominal_hand_eye_trans_m * dt);
  }

  sim.truth.camera = cam;
  sim.truth.num_distortion = s.camera.num_distortion;
  sim.truth.hand_from_camera = s.robot.hand_from_camera;
  sim.truth.base = s.robot.base;
  sim.truth.planar_stations = planar ? s.stations : std::vector<Pose2d>{};
  sim.truth.spatial_stations = planar ? std::vector<Rigid3d>{} : s.spatial_stations;

  for (size_t k = 0; k < num_stations; ++k) {
    Station station;
    if (planar) {
      const Pose2d& p = s.stations[k];
      station.odometry = Pose2d{p.x + s.odometry_sigma_xy_m * rng.Normal(),
                                p.y + s.odometry_sigma_xy_m * rng.Normal(),
                                WrapAngle(p.theta + s.odometry_sigma_theta_rad * rng.Normal())};
    }
    d.stations.push_back(station);
    const Rigid3d world_from_base = sim.truth.WorldFromBase(k);

    int found = 0;
    for (int attempt = 0; attempt < 400 && found < s.postures_per_station; ++attempt) {
      const Eigen::VectorXd q =
          DrawSteeredPosture(rng, s.robot, world_from_base, target, s.aim_jitter_rad);
      const PostureView view = CheckPosture(s.robot, world_from_base, cam, s.landmark,
                                            s.border_px, s.min_extent_px, q);
      if (view.check != PostureCheck::kAccepted) continue;
      ++found;
      const int obs_index = static_cast<int>(d.observations.size());
      Rigid3d actual;
      d.observations.push_back(
          MakeObservation(s, static_cast<int>(k), q, view, rng, obs_index, &sim.outliers, &actual, &robot_rng));
      sim.world_from_camera.push_back(actual);
    }
    if (found < s.postures_per_station) {
      return Status::Error("scenario '" + s.name + "': station " + std::to_string(k) + " found only " +
                           std::to_string(found) + " of " + std::to_string(s.postures_per_station) +
                           " postures with the whole landmark in view (is it within reach and "
                           "field of view?)");
    }
  }
  return sim;
}

Observation SimulateObservation(const Scenario& s, int station, const Eigen::VectorXd& q,
                                PortableRng& rng) {
  const bool planar = s.robot.base == BaseType::kPlanar;
  const Rigid3d world_from_base =
      planar ? PlanarToRigid3(s.stations.at(station)) : s.spatial_stations.at(station);
  PostureView view;
  view.base_from_hand = BaseFromHand(s.robot, q);
  view.world_from_camera =
      WorldFromCamera(world_from_base, view.base_from_hand, s.robot.hand_from_camera);
  view.camera_from_landmark = view.world_from_camera.Inverse() * s.landmark.world_from_landmark;
  return MakeObservation(s, station, q, view, rng, 0, nullptr);
}

}  // namespace activecal

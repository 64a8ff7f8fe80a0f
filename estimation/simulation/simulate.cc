#include "estimation/simulation/simulate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Dense>

#include "estimation/simulation/posture_sampling.h"
#include "estimation/simulation/render.h"
#include "estimation/dataset/yaml_util.h"
#include "geometry/conic.h"
#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

using Rng = PortableRng;

// The IRL-2001 landmark of the paper (estimation/dataset/target_layout.h, Irl2001Landmark),
// appended after any features already there.
void AddIrl2001(LandmarkSection* landmark) {
  const int base = static_cast<int>(landmark->points.size());
  const LandmarkSection irl = Irl2001Landmark();
  for (const auto& p : irl.points) landmark->points.push_back(p);
  for (const auto& [a, b] : irl.segments) landmark->segments.emplace_back(base + a, base + b);
}

Camera ReadCamera(const yaml::Node& n, CameraSection* section) {
  Camera c;
  const auto size = n.Child("image_size").Doubles(2);
  section->width = static_cast<int>(size[0]);
  section->height = static_cast<int>(size[1]);
  if (section->width <= 0 || section->height <= 0 || size[0] != section->width ||
      size[1] != section->height) {
    throw yaml::YamlError(n.path + ".image_size", "expected two positive integers");
  }
  c.width = section->width;
  c.height = section->height;
  if (n.Has("pixel_pitch")) {
    const yaml::Node p = n.Child("pixel_pitch");
    if (p.Size() != 2) throw yaml::YamlError(p.path, "expected 2 numbers");
    c.pixel_pitch_x = p.At(0).PositiveDouble();
    c.pixel_pitch_y = p.At(1).PositiveDouble();
    section->has_pixel_pitch = true;
  }
  c.focal_length = n.Child("focal_length").PositiveDouble();
  c.scale_x = n.Has("scale_x") ? n.Child("scale_x").PositiveDouble() : 1.0;
  const Eigen::Vector2d pp = n.Child("principal_point").Vector2();
  c.cx = pp.x();
  c.cy = pp.y();
  section->num_distortion = 2;
  if (n.Has("distortion")) {
    const auto d = n.Child("distortion").Doubles();
    if (d.size() != 2 && d.size() != 5) {
      throw yaml::YamlError(n.path + ".distortion",
                            "expected 2 (k1, k2) or 5 (k1, k2, p1, p2, k3) numbers, got " +
                                std::to_string(d.size()));
    }
    section->num_distortion = static_cast<int>(d.size());
    if (d.size() == 2) {
      c.distortion = {d[0], d[1], 0.0, 0.0, 0.0};
    } else {
      c.distortion = {d[0], d[1], d[2], d[3], d[4]};
    }
  }
  section->camera = c;
  return c;
}

LandmarkSection ReadLandmark(const yaml::Node& n) {
  LandmarkSection l;
  l.world_from_landmark = n.Child("world_from_landmark").Pose();
  if (n.Has("preset")) {
    const std::string preset = n.Child("preset").String();
    if (preset == "irl2001") {
      AddIrl2001(&l);
    } else {
      throw yaml::YamlError(n.path + ".preset", "unknown preset '" + preset + "' (known: irl2001)");
    }
  }
  if (n.Has("points")) {
    const yaml::Node p = n.Child("points");
    for (size_t i = 0; i < p.Size(); ++i) l.points.push_back(p.At(i).Vector3());
  }
  if (n.Has("segments")) {
    const yaml::Node s = n.Child("segments");
    for (size_t i = 0; i < s.Size(); ++i) {
      const yaml::Node e = s.At(i);
      if (e.Size() != 2) throw yaml::YamlError(e.path, "expected 2 point ids");
      const int a = e.At(0).Int(), b = e.At(1).Int();
      for (int id : {a, b}) {
        if (id < 0 || id >= static_cast<int>(l.points.size())) {
          throw yaml::YamlError(e.path, "unknown point id " + std::to_string(id));
        }
      }
      l.segments.emplace_back(a, b);
    }
  }
  if (n.Has("circles")) {
    const yaml::Node c = n.Child("circles");
    for (size_t i = 0; i < c.Size(); ++i) {
      Circle3d circle;
      circle.center = c.At(i).Child("center").Vector3();
      circle.normal = c.At(i).Child("normal").Vector3();
      if (!(circle.normal.norm() > 1e-9)) throw yaml::YamlError(c.At(i).path + ".normal", "zero");
      circle.normal.normalize();
      circle.radius = c.At(i).Child("radius").PositiveDouble();
      l.circles.push_back(circle);
    }
  }
  if (n.Has("spheres")) {
    const yaml::Node s = n.Child("spheres");
    for (size_t i = 0; i < s.Size(); ++i) {
      Sphere3d sphere;
      sphere.center = s.At(i).Child("center").Vector3();
      sphere.radius = s.At(i).Child("radius").PositiveDouble();
      l.spheres.push_back(sphere);
    }
  }
  if (l.points.empty() && l.circles.empty() && l.spheres.empty()) {
    throw yaml::YamlError(n.path, "no points, circles or spheres");
  }
  // The preset alone is the irl2001 target: the dataset then says so, which
  // lets a detector run on its rendered images.
  if (n.Has("preset") && !n.Has("points") && !n.Has("segments") && !n.Has("circles") && !n.Has("spheres")) {
    l.target = TargetDescription{};
    l.target->type = TargetType::kIrl2001;
  }
  return l;
}

RobotModel ReadRobot(const yaml::Node& n) {
  RobotModel r;
  const std::string base = n.Has("base") ? n.Child("base").String() : "planar";
  if (base == "planar") {
    r.base = BaseType::kPlanar;
  } else if (base == "spatial") {
    r.base = BaseType::kSpatial;
  } else {
    throw yaml::YamlError(n.path + ".base", "expected planar or spatial, got '" + base + "'");
  }
  r.base_from_arm = n.Child("base_from_arm").Pose();
  std::vector<DhJoint> joints;
  const yaml::Node dh = n.Child("arm_dh");
  for (size_t i = 0; i < dh.Size(); ++i) {
    const yaml::Node j = dh.At(i);
    DhJoint joint;
    joint.a = j.Child("a").Double();
    joint.alpha = j.Child("alpha").Double();
    joint.d = j.Child("d").Double();
    joint.theta_offset = j.Has("theta_offset") ? j.Child("theta_offset").Double() : 0.0;
    if (j.Has("limits")) {
      const Eigen::Vector2d lim = j.Child("limits").Vector2();
      if (!(lim.x() < lim.y())) throw yaml::YamlError(j.path + ".limits", "min must be below max");
      joint.min_angle = lim.x();
      joint.max_angle = lim.y();
    }
    joints.push_back(joint);
  }
  if (joints.empty()) throw yaml::YamlError(dh.path, "the simulator needs at least one joint");
  r.arm = DhArm(joints);
  r.hand_from_camera = n.Child("hand_from_camera").Pose();
  return r;
}

Scenario ParseScenario(const yaml::Node& root) {
  Scenario s;
  const std::string format = root.Child("format").String();
  if (format != "activecal-scenario/1") {
    throw yaml::YamlError("format", "expected activecal-scenario/1, got '" + format + "'");
  }
  s.name = root.Has("name") ? root.Child("name").String() : "scenario";
  ReadCamera(root.Child("camera"), &s.camera);
  s.landmark = ReadLandmark(root.Child("landmark"));
  s.robot = ReadRobot(root.Child("robot"));
  const yaml::Node stations = root.Child("stations");
  for (size_t i = 0; i < stations.Size(); ++i) {
    if (s.robot.base == BaseType::kPlanar) {
      const auto v = stations.At(i).Doubles(3);
      s.stations.push_back(Pose2d{v[0], v[1], v[2]});
    } else {
      s.spatial_stations.push_back(stations.At(i).Pose());
    }
  }
  if (stations.Size() == 0) throw yaml::YamlError(stations.path, "no stations");
  if (root.Has("postures_per_station")) {
    s.postures_per_station = root.Child("postures_per_station").Int();
    if (s.postures_per_station < 1) {
      throw yaml::YamlError("postures_per_station", "must be at least 1");
    }
  }
  if (root.Has("simulation")) {
    const yaml::Node m = root.Child("simulation");
    if (m.Has("noise_px")) s.noise_px = m.Child("noise_px").NonNegativeDouble();
    if (m.Has("outlier_rate")) {
      s.outlier_rate = m.Child("outlier_rate").NonNegativeDouble();
      if (s.outlier_rate > 1.0) throw yaml::YamlError(m.path + ".outlier_rate", "must be <= 1");
    }
    if (m.Has("outlier_px")) s.outlier_px = m.Child("outlier_px").NonNegativeDouble();
    if (m.Has("features")) {
      s.points = s.segments = s.conics = false;
      const yaml::Node f = m.Child("features");
      for (size_t i = 0; i < f.Size(); ++i) {
        const std::string kind = f.At(i).String();
        if (kind == "points") s.points = true;
        else if (kind == "segments") s.segments = true;
        else if (kind == "conics") s.conics = true;
        else throw yaml::YamlError(f.At(i).path, "expected points, segments or conics");
      }
    }
    if (m.Has("conic_edge_points")) {
      s.conic_edge_points = m.Child("conic_edge_points").Int();
      if (s.conic_edge_points < 5) throw yaml::YamlError(m.path + ".conic_edge_points", "need >= 5");
    }
    if (m.Has("joint_noise_rad")) s.joint_noise_rad = m.Child("joint_noise_rad").NonNegativeDouble();
    if (m.Has("give_base_from_hand")) s.give_base_from_hand = m.Child("give_base_from_hand").Bool();
    if (m.Has("aim_jitter_rad")) s.aim_jitter_rad = m.Child("aim_jitter_rad").NonNegativeDouble();
    if (m.Has("border_px")) s.border_px = m.Child("border_px").NonNegativeDouble();
    if (m.Has("min_extent_px")) s.min_extent_px = m.Child("min_extent_px").NonNegativeDouble();
  }
  if (root.Has("nominal")) {
    const yaml::Node m = root.Child("nominal");
    if (m.Has("focal_error")) s.nominal_focal_error = m.Child("focal_error").NonNegativeDouble();
    if (m.Has("center_error_px")) s.nominal_center_error_px = m.Child("center_error_px").NonNegativeDouble();
    if (m.Has("hand_eye_rotation_rad")) s.nominal_hand_eye_rot_rad = m.Child("hand_eye_rotation_rad").NonNegativeDouble();
    if (m.Has("hand_eye_translation_m")) s.nominal_hand_eye_trans_m = m.Child("hand_eye_translation_m").NonNegativeDouble();
    if (m.Has("odometry_sigma_xy_m")) s.odometry_sigma_xy_m = m.Child("odometry_sigma_xy_m").NonNegativeDouble();
    if (m.Has("odometry_sigma_theta_rad")) s.odometry_sigma_theta_rad = m.Child("odometry_sigma_theta_rad").NonNegativeDouble();
  }
  return s;
}

Eigen::Vector2d Displacement(Rng& rng, double magnitude) {
  const double a = rng.Uniform(0.0, 2.0 * M_PI);
  const double m = rng.Uniform(0.5, 1.0) * magnitude;
  return Eigen::Vector2d(m * std::cos(a), m * std::sin(a));
}

// The features of one observation from the posture `view` (truth), with the
// scenario's noise and outliers, drawing from `rng` in a fixed order: joint
// noise, points, segments, conics.
Observation MakeObservation(const Scenario& s, int station, const Eigen::VectorXd& q,
                            const PostureView& view, Rng& rng, int obs_index,
                            std::vector<Simulation::Outlier>* outliers) {
  const Camera& cam = s.camera.camera;
  const int n = s.robot.arm.num_joints();
  Observation obs;
  obs.station = station;
  if (s.give_base_from_hand) {
    obs.base_from_hand = view.base_from_hand;
  } else {
    Eigen::VectorXd reported = q;
    for (int j = 0; j < n; ++j) reported[j] += s.joint_noise_rad * rng.Normal();
    obs.joints = reported;
  }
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
  try {
    return ParseScenario(yaml::LoadFile(path));
  } catch (const yaml::YamlError& e) {
    return Status::Error(path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    return Status::Error(path + ": " + e.what());
  }
}

StatusOr<Simulation> Simulate(const Scenario& s, uint64_t seed) {
  Rng rng(seed);
  const Camera& cam = s.camera.camera;
  const bool planar = s.robot.base == BaseType::kPlanar;
  const size_t num_stations = planar ? s.stations.size() : s.spatial_stations.size();
  if (num_stations == 0) return Status::Error("scenario '" + s.name + "' has no stations");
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
      d.observations.push_back(
          MakeObservation(s, static_cast<int>(k), q, view, rng, obs_index, &sim.outliers));
      sim.world_from_camera.push_back(view.world_from_camera);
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

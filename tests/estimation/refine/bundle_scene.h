// A small synthetic-scene builder for the refinement tests: a 5-joint arm on
// a planar base, a landmark on a wall (planar: two squares; non-planar: a
// box), stations facing it at a chosen distance, postures jittered around a
// home posture that looks at the landmark. Exact ground truth; noise and
// outliers on demand; fixed seeds.
#ifndef ACTIVECAL_TESTS_ESTIMATION_REFINE_BUNDLE_SCENE_H_
#define ACTIVECAL_TESTS_ESTIMATION_REFINE_BUNDLE_SCENE_H_

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "estimation/dataset/dataset.h"
#include "geometry/camera.h"
#include "geometry/lines.h"
#include "kinematics/frame_chain.h"

namespace activecal::testing {

struct SceneSpec {
  bool planar_landmark = true;
  double landmark_size = 0.4;  // side of the big square / box, m
  bool points = true;
  bool segments = false;
  bool circles = false;
  int num_stations = 3;
  int postures = 6;
  double distance_min = 1.5, distance_max = 2.5;  // camera to landmark, m
  double noise_px = 0.0;
  double outlier_rate = 0.0;  // fraction of points displaced grossly
  double outlier_px = 40.0;
  double joint_jitter_rad = 0.12;
  double max_bearing_rad = 0.4;    // stations within this angle of the wall normal
  bool only_first_joint = false;   // every posture differs in q1 only
  bool give_base_from_hand = false;
  double k1 = 0.0;                 // true radial distortion
  int num_distortion = 2;
  uint32_t seed = 1;
};

struct Scene {
  Dataset dataset;
  GroundTruth truth;
  std::vector<Rigid3d> world_from_camera;
  std::vector<std::pair<int, int>> outliers;  // (observation, point index)
};

inline DhArm TestArm() {
  std::vector<DhJoint> j(5);
  j[0] = {0.0, M_PI / 2, 0.35, 0.0};
  j[1] = {0.25, 0.0, 0.0, 0.0};
  j[2] = {0.20, 0.0, 0.0, 0.0};
  j[3] = {0.0, M_PI / 2, 0.0, M_PI / 2};
  j[4] = {0.0, 0.0, 0.10, 0.0};
  return DhArm(j);
}

inline Eigen::VectorXd HomeJoints() {
  Eigen::VectorXd q(5);
  q << 0.0, 0.3, -0.5, 0.2, 0.0;
  return q;
}

// True camera: 640x480, 9.9 um pitch, f = 8 mm.
inline Camera TestCamera(double k1 = 0.0) {
  Camera c;
  c.focal_length = 0.008;
  c.scale_x = 1.02;
  c.cx = 322.0;
  c.cy = 238.0;
  c.pixel_pitch_x = c.pixel_pitch_y = 9.9e-6;
  c.width = 640;
  c.height = 480;
  c.distortion[0] = k1;
  return c;
}

inline Scene MakeScene(const SceneSpec& spec) {
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Scene scene;
  Dataset& d = scene.dataset;
  d.name = "test_scene";
  const Camera camera = TestCamera(spec.k1);
  d.camera.width = camera.width;
  d.camera.height = camera.height;
  d.camera.has_pixel_pitch = true;
  d.camera.num_distortion = spec.num_distortion;
  // Nominal camera: 2% off in f, 3 px off in the centre.
  d.camera.camera = camera;
  d.camera.camera.focal_length *= 1.02;
  d.camera.camera.scale_x = 1.0;
  d.camera.camera.cx = 320.0;
  d.camera.camera.cy = 240.0;
  d.camera.camera.distortion = camera.distortion;

  // Robot: camera looks along the base x axis at the home posture.
  RobotModel robot;
  robot.base = BaseType::kPlanar;
  robot.base_from_arm = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0.0, 0.4));
  robot.arm = TestArm();
  const Rigid3d base_from_hand_home = BaseFromHand(robot, HomeJoints());
  Eigen::Matrix3d base_r_camera;
  base_r_camera.col(2) = Eigen::Vector3d::UnitX();   // camera z: forward
  base_r_camera.col(0) = -Eigen::Vector3d::UnitY();  // camera x: right
  base_r_camera.col(1) = -Eigen::Vector3d::UnitZ();  // camera y: down
  const Rigid3d base_from_camera_home(base_r_camera, base_from_hand_home.translation);
  const Rigid3d hand_from_camera_true =
      base_from_hand_home.Inverse() * base_from_camera_home *
      Rigid3d::FromAngleAxis(Eigen::Vector3d(0.01, -0.02, 0.015), Eigen::Vector3d(0.03, -0.02, 0.05));
  robot.hand_from_camera = hand_from_camera_true *
                           Rigid3d::FromAngleAxis(Eigen::Vector3d(0.01, 0.01, -0.01),
                                                  Eigen::Vector3d(0.005, 0.0, -0.005));
  d.robot.model = robot;
  const double camera_height = (base_from_hand_home * hand_from_camera_true).translation.z();

  // Landmark on the wall y = 0, its frame: x = world x, y = world -z (down),
  // z = world +y (into the wall).
  Eigen::Matrix3d w_r_l;
  w_r_l.col(0) = Eigen::Vector3d::UnitX();
  w_r_l.col(1) = -Eigen::Vector3d::UnitZ();
  w_r_l.col(2) = Eigen::Vector3d::UnitY();
  d.landmark.world_from_landmark = Rigid3d(w_r_l, Eigen::Vector3d(0.0, 0.0, camera_height));
  const double s = spec.landmark_size / 2;
  auto& pts = d.landmark.points;
  if (spec.planar_landmark) {
    for (double f : {1.0, 0.5}) {
      const double o = f == 1.0 ? 0.0 : 0.1 * spec.landmark_size;
      pts.push_back({-s * f + o, -s * f, 0});
      pts.push_back({s * f + o, -s * f, 0});
      pts.push_back({s * f + o, s * f, 0});
      pts.push_back({-s * f + o, s * f, 0});
    }
    for (int q = 0; q < 2; ++q)
      for (int e = 0; e < 4; ++e) d.landmark.segments.push_back({4 * q + e, 4 * q + (e + 1) % 4});
  } else {
    for (double z : {0.0, -s}) {  // the box stands out of the wall
      pts.push_back({-s, -s, z});
      pts.push_back({s, -s, z});
      pts.push_back({s, s, z});
      pts.push_back({-s, s, z});
    }
    for (int q = 0; q < 2; ++q)
      for (int e = 0; e < 4; ++e) d.landmark.segments.push_back({4 * q + e, 4 * q + (e + 1) % 4});
    for (int e = 0; e < 4; ++e) d.landmark.segments.push_back({e, e + 4});
  }
  if (spec.circles) {
    d.landmark.circles.push_back(Circle3d{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d::UnitZ(), 0.3 * s});
  }

  GroundTruth& t = scene.truth;
  t.camera = camera;
  t.num_distortion = spec.num_distortion;
  t.hand_from_camera = hand_from_camera_true;
  t.base = BaseType::kPlanar;
  std::uniform_int_distribution<int> pick(0, 1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int k = 0; k < spec.num_stations; ++k) {
    const double dist = spec.distance_min + (spec.distance_max - spec.distance_min) * u01(rng);
    const double bearing = spec.max_bearing_rad * unit(rng);  // around the wall normal
    // Camera home position, then the base behind it.
    const Eigen::Vector2d cam(dist * std::sin(bearing), -dist * std::cos(bearing));
    const double theta = M_PI / 2 + bearing + 0.02 * unit(rng);
    const Eigen::Vector2d forward(std::cos(theta), std::sin(theta));
    const Eigen::Vector2d left(-std::sin(theta), std::cos(theta));
    const Eigen::Vector3d c_in_base = (base_from_hand_home * hand_from_camera_true).translation;
    const Eigen::Vector2d base_xy = cam - forward * c_in_base.x() - left * c_in_base.y();
    t.planar_stations.push_back(Pose2d{base_xy.x(), base_xy.y(), theta});
    Station st;
    st.odometry = Pose2d{base_xy.x() + 0.05 * gauss(rng), base_xy.y() + 0.05 * gauss(rng),
                         theta + 0.02 * gauss(rng)};
    d.stations.push_back(st);
  }
  std::uniform_real_distribution<double> outlier_pick(0.0, 1.0);
  for (int k = 0; k < spec.num_stations; ++k) {
    const Rigid3d world_from_base = PlanarToRigid3(t.planar_stations[k]);
    int made = 0;
    for (int attempt = 0; attempt < 1000 && made < spec.postures; ++attempt) {
      Eigen::VectorXd q = HomeJoints();
      if (spec.only_first_joint) {
        q[0] += spec.joint_jitter_rad * unit(rng);
      } else {
        for (int j = 0; j < q.size(); ++j) q[j] += spec.joint_jitter_rad * unit(rng);
      }
      const Rigid3d base_from_hand = BaseFromHand(robot, q);
      const Rigid3d wc = WorldFromCamera(world_from_base, base_from_hand, hand_from_camera_true);
      const Rigid3d camera_from_landmark = wc.Inverse() * d.landmark.world_from_landmark;
      Observation o;
      o.station = k;
      if (spec.give_base_from_hand) {
        o.base_from_hand = base_from_hand;
      } else {
        o.joints = q;
      }
      bool ok = true;
      std::vector<Eigen::Vector2d> uv(pts.size());
      for (size_t i = 0; i < pts.size() && ok; ++i) {
        Eigen::Vector2d p = Eigen::Vector2d::Zero();
        ok = camera.Project(camera_from_landmark * pts[i], &p) && camera.InImage(p, 20.0);
        uv[i] = p;
      }
      if (!ok) continue;
      if (spec.points) {
        for (size_t i = 0; i < pts.size(); ++i) {
          Eigen::Vector2d p = uv[i] + spec.noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
          if (spec.outlier_rate > 0.0 && outlier_pick(rng) < spec.outlier_rate) {
            p += spec.outlier_px * Eigen::Vector2d(unit(rng), unit(rng)).normalized();
            scene.outliers.push_back({static_cast<int>(scene.world_from_camera.size()),
                                      static_cast<int>(o.points.size())});
          }
          o.points.push_back(PointObservation{static_cast<int>(i), p});
        }
      }
      if (spec.segments) {
        for (size_t sg = 0; sg < d.landmark.segments.size(); ++sg) {
          const auto [a, b] = d.landmark.segments[sg];
          // Two points inside the segment (at 1/4 and 2/3), imaged, plus
          // noise along the image normal.
          const Eigen::Vector3d pa = pts[a] + 0.25 * (pts[b] - pts[a]);
          const Eigen::Vector3d pb = pts[a] + 0.66 * (pts[b] - pts[a]);
          Eigen::Vector2d ua = Eigen::Vector2d::Zero(), ub = Eigen::Vector2d::Zero();
          camera.Project(camera_from_landmark * pa, &ua);
          camera.Project(camera_from_landmark * pb, &ub);
          ua += spec.noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
          ub += spec.noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
          o.segments.push_back(SegmentObservation{static_cast<int>(sg), ua, ub});
        }
      }
      if (spec.circles) {
        const Circle3d& c = d.landmark.circles[0];
        ConicObservation co;
        co.kind = ConicObservation::Kind::kCircle;
        co.id = 0;
        const Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();
        for (int e = 0; e < 24; ++e) {
          const double a = 2 * M_PI * e / 24;
          const Eigen::Vector3d p = c.center + c.radius * (std::cos(a) * e1 + std::sin(a) * e2);
          Eigen::Vector2d u = Eigen::Vector2d::Zero();
          camera.Project(camera_from_landmark * p, &u);
          co.edge.push_back(u + spec.noise_px * Eigen::Vector2d(gauss(rng), gauss(rng)));
        }
        o.conics.push_back(co);
      }
      d.observations.push_back(o);
      scene.world_from_camera.push_back(wc);
      ++made;
    }
  }
  return scene;
}

}  // namespace activecal::testing

#endif  // ACTIVECAL_TESTS_ESTIMATION_REFINE_BUNDLE_SCENE_H_

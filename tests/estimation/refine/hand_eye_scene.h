// A fixed arm's hand-eye scene with exact ground truth: a chessboard, a
// camera on the hand looking at it from a spherical cap of postures
// (eye-in-hand), or a fixed camera looking at the board carried by the hand
// (eye-to-hand), as the folder importer builds such datasets
// (estimation/detection/folder_import.h: the world is the board's frame, one
// spatial station, observations give base_from_hand, eye-to-hand read
// backwards). Noise and lens distortion on demand; fixed seeds.
#ifndef ACTIVECAL_TESTS_ESTIMATION_REFINE_HAND_EYE_SCENE_H_
#define ACTIVECAL_TESTS_ESTIMATION_REFINE_HAND_EYE_SCENE_H_

#include <cmath>
#include <random>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/target_layout.h"
#include "geometry/camera.h"

namespace activecal::testing {

struct HandEyeSpec {
  bool eye_to_hand = false;
  int views = 15;
  double noise_px = 0.3;
  double k1 = 0.0;          // the true lens's radial distortion
  double p1 = 0.0, p2 = 0.0;  // and its tangential terms
  int num_distortion = 2;
  int rows = 6, cols = 9;   // chessboard inner corners
  double square = 0.03;
  double distance = 0.55;   // camera to board centre, m
  double tilt_rad = 0.5;    // how far off face-on the views go
  double roll_rad = 0.5;    // eye-in-hand: the camera's roll about its axis, up to +-this
  double azimuth_span_rad = 2 * M_PI;  // eye-in-hand: the views' spread around the board
  // Eye-in-hand: the camera's x axis kept across the base's y (else across
  // the vertical: a camera circling the board turns with its azimuth, and
  // one looking straight down has no stable x).
  bool x_across_base_y = false;
  uint32_t seed = 1;
  // The robot's pose error: the images are made from the flange at
  // base_from_hand * Exp(omega, tau) (flange frame, each axis N(0, sigma^2),
  // drawn from a generator of their own), the dataset reports base_from_hand.
  double robot_sigma_m = 0.0;
  double robot_sigma_rad = 0.0;
};

struct HandEyeScene {
  Dataset dataset;
  GroundTruth truth;
  std::vector<Rigid3d> base_from_hand;  // the robot's flange poses (the controller's)
  Rigid3d base_from_board;              // where the board is
};

inline Camera HandEyeCamera(double k1) {
  Camera c;
  c.focal_length = 600.0;  // px (no pixel pitch)
  c.scale_x = 1.003;
  c.cx = 322.5;
  c.cy = 237.0;
  c.width = 640;
  c.height = 480;
  c.distortion[0] = k1;
  return c;
}

// The camera at `eye` looking at `target` with a roll about its axis, its
// x axis across `up`.
inline Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double roll,
                      const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Rigid3d(Eigen::Matrix3d(r * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix()), eye);
}

inline HandEyeScene MakeHandEyeScene(const HandEyeSpec& spec) {
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  HandEyeScene scene;
  Dataset& d = scene.dataset;
  d.name = spec.eye_to_hand ? "eye_to_hand_scene" : "eye_in_hand_scene";
  Camera camera = HandEyeCamera(spec.k1);
  camera.distortion[2] = spec.p1;
  camera.distortion[3] = spec.p2;
  d.camera.width = camera.width;
  d.camera.height = camera.height;
  d.camera.has_pixel_pitch = false;
  d.camera.num_distortion = spec.num_distortion;
  d.camera.camera = camera;  // nominal: 3% off in f, centred, no distortion
  d.camera.camera.focal_length *= 1.03;
  d.camera.camera.scale_x = 1.0;
  d.camera.camera.cx = 319.5;
  d.camera.camera.cy = 239.5;
  d.camera.camera.distortion = {0, 0, 0, 0, 0};
  TargetDescription target;
  target.type = TargetType::kChessboard;
  target.rows = spec.rows;
  target.cols = spec.cols;
  target.square = spec.square;
  d.landmark = TargetLandmark(target);
  d.landmark.target = target;
  d.robot.model.base = BaseType::kSpatial;
  d.robot.setup = spec.eye_to_hand ? HandEyeSetup::kEyeToHand : HandEyeSetup::kEyeInHand;
  d.stations.resize(1);
  const Eigen::Vector3d board_centre((spec.cols - 1) * spec.square / 2, (spec.rows - 1) * spec.square / 2, 0.0);

  GroundTruth& t = scene.truth;
  t.camera = camera;
  t.num_distortion = spec.num_distortion;
  t.base = BaseType::kSpatial;
  // The camera on the flange (eye-in-hand) or the board on it (eye-to-hand).
  const Rigid3d mount = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.05, -0.03, 1.5), Eigen::Vector3d(0.06, -0.03, 0.05));
  std::vector<Rigid3d> camera_from_board;
  std::mt19937 robot_rng(spec.seed + 7919);
  const auto flange_error = [&]() {
    if (!(spec.robot_sigma_m > 0.0 || spec.robot_sigma_rad > 0.0)) return Rigid3d();
    Eigen::Vector3d w, t;
    for (int i = 0; i < 3; ++i) w[i] = spec.robot_sigma_rad * g(robot_rng);
    for (int i = 0; i < 3; ++i) t[i] = spec.robot_sigma_m * g(robot_rng);
    return Rigid3d::FromAngleAxis(w, t);
  };
  if (!spec.eye_to_hand) {
    // The board flat on a table 0.6 m in front of the base.
    scene.base_from_board = Rigid3d(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                                    Eigen::Vector3d(0.6, -0.1, 0.02));
    const Eigen::Vector3d centre = scene.base_from_board * board_centre;
    for (int i = 0; i < spec.views; ++i) {
      const double az = spec.azimuth_span_rad * i / spec.views + 0.2 * (spec.azimuth_span_rad / (2 * M_PI)) * u(rng);
      const double el = spec.tilt_rad * (0.3 + 0.7 * std::abs(u(rng)));
      const Eigen::Vector3d eye = centre + spec.distance * Eigen::Vector3d(std::sin(el) * std::cos(az),
                                                                           std::sin(el) * std::sin(az), std::cos(el));
      const Rigid3d base_from_camera = LookAt(eye, centre + 0.03 * Eigen::Vector3d(u(rng), u(rng), 0), spec.roll_rad * u(rng),
                 spec.x_across_base_y ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ());
      scene.base_from_hand.push_back(base_from_camera * mount.Inverse());
      const Rigid3d actual = scene.base_from_hand.back() * flange_error() * mount;
      camera_from_board.push_back(actual.Inverse() * scene.base_from_board);
    }
    t.hand_from_camera = mount;
    t.spatial_stations = {scene.base_from_board.Inverse()};  // world = board
  } else {
    // The camera fixed 1 m from the base, the board on the hand in front of it.
    const Rigid3d base_from_camera =
        LookAt(Eigen::Vector3d(1.1, 0.3, 0.7), Eigen::Vector3d(0.5, 0.0, 0.3), 0.1);
    const Eigen::Vector3d axis = base_from_camera.RotationMatrix().col(2);
    for (int i = 0; i < spec.views; ++i) {
      const Eigen::Vector3d where = base_from_camera.translation + spec.distance * axis +
                                    0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      // The board faces the camera, tilted by up to tilt_rad.
      const Rigid3d facing = LookAt(where, base_from_camera.translation, u(rng));
      const Rigid3d base_from_board =
          Rigid3d(Eigen::Matrix3d(facing.RotationMatrix() *
                                  Eigen::AngleAxisd(spec.tilt_rad * u(rng), Eigen::Vector3d::UnitX()).toRotationMatrix() *
                                  Eigen::AngleAxisd(spec.tilt_rad * u(rng), Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                  Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix()),
                  where) *
          Rigid3d(Eigen::Matrix3d::Identity(), -board_centre);
      const Rigid3d base_from_hand = base_from_board * mount.Inverse();
      scene.base_from_hand.push_back(base_from_hand);
      camera_from_board.push_back(base_from_camera.Inverse() * base_from_hand * flange_error() * mount);
    }
    t.hand_from_camera = base_from_camera;             // ours: base_from_camera
    t.spatial_stations = {mount.Inverse()};            // ours: board_from_hand
    scene.base_from_board = Rigid3d();
  }
  for (int i = 0; i < spec.views; ++i) {
    Observation o;
    o.station = 0;
    o.base_from_hand = spec.eye_to_hand ? scene.base_from_hand[i].Inverse() : scene.base_from_hand[i];
    for (size_t p = 0; p < d.landmark.points.size(); ++p) {
      Eigen::Vector2d uv;
      if (!camera.Project(camera_from_board[i] * d.landmark.points[p], &uv) || !camera.InImage(uv, 5.0)) continue;
      o.points.push_back(PointObservation{static_cast<int>(p), uv + spec.noise_px * Eigen::Vector2d(g(rng), g(rng))});
    }
    d.observations.push_back(o);
  }
  return scene;
}

}  // namespace activecal::testing

#endif  // ACTIVECAL_TESTS_ESTIMATION_REFINE_HAND_EYE_SCENE_H_

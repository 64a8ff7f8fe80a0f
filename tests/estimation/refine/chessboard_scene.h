// A hand-eye chessboard scene as a user's real set looks (the speed and
// accuracy comparisons with OpenCV's pipeline): one fixed arm (base:
// spatial, one station) carries the camera; the world frame is the board's
// (world_from_landmark identity); every observation gives the controller's
// base_from_hand and the board's inner corners as points (no segments), in
// OpenCV's corner order. Defaults: 28 views of a 24 x 17-corner board of 30 mm
// squares, a 1920 x 1200 camera (f = 1650 px, OpenCV's 5 distortion
// coefficients, pixel units: no pixel pitch) 0.75-1.3 m from the board,
// tilted up to 35 degrees, 0.2 px corner noise. Nominal values as a user has
// them: f from the lens data (3 % off), the principal point at the image
// centre, no distortion, the hand-eye from the drawing (2 degrees, 1 cm off),
// no guess of where the base stands. Exact ground truth, fixed seed.
#ifndef ACTIVECAL_TESTS_ESTIMATION_REFINE_CHESSBOARD_SCENE_H_
#define ACTIVECAL_TESTS_ESTIMATION_REFINE_CHESSBOARD_SCENE_H_

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/target_layout.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"

namespace activecal::testing {

struct ChessboardSceneSpec {
  int views = 28;
  int rows = 17, cols = 24;  // inner corners
  double square_m = 0.03;
  int width = 1920, height = 1200;
  double focal_px = 1650.0;
  std::array<double, 5> distortion = {-0.11, 0.085, 0.0004, -0.0003, -0.02};  // k1, k2, p1, p2, k3
  double distance_min_m = 0.75, distance_max_m = 1.3;
  double max_tilt_rad = 0.6;  // view direction from the board normal
  double noise_px = 0.2;
  double border_px = 15.0;  // every corner this far inside the image
  uint32_t seed = 7;
};

struct ChessboardScene {
  Dataset dataset;
  GroundTruth truth;
  std::vector<Rigid3d> world_from_camera;  // true, per observation
};

inline ChessboardScene MakeChessboardScene(const ChessboardSceneSpec& spec) {
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), u01(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  ChessboardScene scene;
  Dataset& d = scene.dataset;
  d.name = "chessboard_hand_eye";

  Camera camera;  // the truth
  camera.focal_length = spec.focal_px;
  camera.scale_x = 1.0008;
  camera.cx = 0.5 * (spec.width - 1) + 7.3;
  camera.cy = 0.5 * (spec.height - 1) - 4.1;
  camera.distortion = spec.distortion;
  camera.width = spec.width;
  camera.height = spec.height;

  TargetDescription target;
  target.type = TargetType::kChessboard;
  target.rows = spec.rows;
  target.cols = spec.cols;
  target.square = spec.square_m;
  d.landmark = TargetLandmark(target);
  d.landmark.target = target;
  d.landmark.world_from_landmark = Rigid3d::Identity();

  d.camera.width = spec.width;
  d.camera.height = spec.height;
  d.camera.has_pixel_pitch = false;
  d.camera.num_distortion = 5;
  d.camera.camera = camera;
  d.camera.camera.focal_length = spec.focal_px * 1.03;
  d.camera.camera.scale_x = 1.0;
  d.camera.camera.cx = 0.5 * (spec.width - 1);
  d.camera.camera.cy = 0.5 * (spec.height - 1);
  d.camera.camera.distortion.fill(0.0);

  // The arm's base 1.1 m behind the board's plane, turned; the camera on the
  // flange, turned 90 degrees about the flange's z axis and offset.
  const Rigid3d world_from_base =
      Rigid3d::FromAngleAxis(Eigen::Vector3d(0.2, -0.1, 0.9), Eigen::Vector3d(0.45, 0.9, -1.1));
  const Rigid3d hand_from_camera_true = Rigid3d(
      Eigen::Matrix3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(0.03, Eigen::Vector3d(1.0, -0.5, 0.2).normalized())),
      Eigen::Vector3d(0.052, -0.031, 0.094));
  RobotModel robot;
  robot.base = BaseType::kSpatial;
  robot.hand_from_camera =
      hand_from_camera_true * Rigid3d::FromAngleAxis(Eigen::Vector3d(0.02, -0.015, 0.02) * 0.7,
                                                     Eigen::Vector3d(0.006, -0.005, 0.006));
  d.robot.model = robot;
  d.stations.resize(1);

  GroundTruth& t = scene.truth;
  t.camera = camera;
  t.num_distortion = 5;
  t.hand_from_camera = hand_from_camera_true;
  t.base = BaseType::kSpatial;
  t.spatial_stations = {world_from_base};

  const Eigen::Vector3d centre(0.5 * (spec.cols - 1) * spec.square_m, 0.5 * (spec.rows - 1) * spec.square_m, 0.0);
  for (int attempt = 0; attempt < 100000 && static_cast<int>(d.observations.size()) < spec.views; ++attempt) {
    // The camera on the z < 0 side (datasets/FORMAT.md: the board is seen
    // from its front), aimed near the board's centre, rolled at random.
    const double tilt = spec.max_tilt_rad * std::sqrt(u01(rng));
    const double azimuth = 2.0 * M_PI * u01(rng);
    const Eigen::Vector3d from_board(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                                     -std::cos(tilt));
    const double distance = spec.distance_min_m + (spec.distance_max_m - spec.distance_min_m) * u01(rng);
    const Eigen::Vector3d aim = centre + Eigen::Vector3d(0.08 * unit(rng), 0.06 * unit(rng), 0.0);
    const Eigen::Vector3d position = aim + distance * from_board;
    const Eigen::Vector3d z = (aim - position).normalized();
    Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z.x() * z;
    x.normalize();
    const Eigen::Matrix3d rz(Eigen::AngleAxisd(0.35 * unit(rng), z));
    x = rz * x;
    Eigen::Matrix3d r;
    r.col(0) = x;
    r.col(1) = z.cross(x);
    r.col(2) = z;
    const Rigid3d world_from_camera(r, position);
    const Rigid3d camera_from_landmark = world_from_camera.Inverse() * d.landmark.world_from_landmark;
    Observation o;
    o.station = 0;
    o.base_from_hand = world_from_base.Inverse() * world_from_camera * hand_from_camera_true.Inverse();
    bool inside = true;
    for (size_t i = 0; i < d.landmark.points.size() && inside; ++i) {
      Eigen::Vector2d uv;
      inside = camera.Project(camera_from_landmark * d.landmark.points[i], &uv) && camera.InImage(uv, spec.border_px);
      o.points.push_back({static_cast<int>(i), uv});
    }
    if (!inside) continue;
    for (PointObservation& p : o.points) p.uv += spec.noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
    d.observations.push_back(std::move(o));
    scene.world_from_camera.push_back(world_from_camera);
  }
  return scene;
}

}  // namespace activecal::testing

#endif  // ACTIVECAL_TESTS_ESTIMATION_REFINE_CHESSBOARD_SCENE_H_

#include "estimation/experiments/random_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "estimation/dataset/target_layout.h"
#include "estimation/simulation/posture_sampling.h"

namespace activecal {

Status RandomSceneOptions::Validate() const {
  if (!(min_range_m > 0.0) || !(max_range_m >= min_range_m) || !std::isfinite(max_range_m))
    return Status::Error("random scenes: need 0 < min_range_m <= max_range_m");
  if (min_stations < 1 || max_stations < min_stations || max_stations > 64)
    return Status::Error("random scenes: need 1 <= min_stations <= max_stations <= 64");
  if (min_postures < 1 || max_postures < min_postures || max_postures > 200)
    return Status::Error("random scenes: need 1 <= min_postures <= max_postures <= 200");
  for (double f : {fixed_arm_fraction, distortion_fraction, outlier_rate})
    if (!(f >= 0.0 && f <= 1.0)) return Status::Error("random scenes: fractions must be in [0, 1]");
  if (!(noise_px >= 0.0) || !std::isfinite(noise_px)) return Status::Error("random scenes: noise_px must be >= 0");
  return Status::Ok();
}

namespace {

int UniformInt(PortableRng& rng, int lo, int hi) {
  return std::min(hi, lo + static_cast<int>(rng.Uniform() * (hi - lo + 1)));
}

// The corridor scenario's arm (datasets/scenarios/corridor.yaml), its
// lengths scaled.
DhArm DrawArm(PortableRng& rng) {
  const double h = M_PI / 2;
  std::vector<DhJoint> j(5);
  j[0] = {0.0, h, 0.35 * rng.Uniform(0.7, 1.3), 0.0, -3.14, 3.14};
  j[1] = {0.30 * rng.Uniform(0.7, 1.3), 0.0, 0.0, 0.0, -0.3, 2.2};
  j[2] = {0.25 * rng.Uniform(0.7, 1.3), 0.0, 0.0, 0.0, -2.4, 2.4};
  j[3] = {0.0, h, 0.0, h, -2.0, 2.0};
  j[4] = {0.0, 0.0, 0.12 * rng.Uniform(0.7, 1.3), 0.0, -3.14, 3.14};
  return DhArm(j);
}

}  // namespace

StatusOr<Scenario> DrawRandomScene(const RandomSceneOptions& options, uint64_t seed) {
  if (Status s = options.Validate(); !s.ok()) return s;
  PortableRng rng(seed ^ 0x5eed5ce4e5ULL);
  Scenario s;

  // Camera.
  static const int kSizes[3][2] = {{640, 480}, {1024, 768}, {1280, 960}};
  const int size = UniformInt(rng, 0, 2);
  CameraSection& cam = s.camera;
  cam.width = kSizes[size][0];
  cam.height = kSizes[size][1];
  cam.has_pixel_pitch = true;
  cam.num_distortion = 2;
  Camera& c = cam.camera;
  c.width = cam.width;
  c.height = cam.height;
  const double pitch = rng.Uniform(4e-6, 10e-6);
  c.pixel_pitch_x = c.pixel_pitch_y = pitch;
  const double fov = rng.Uniform(35.0, 75.0) * M_PI / 180.0;
  c.focal_length = 0.5 * cam.width / std::tan(0.5 * fov) * pitch;
  c.scale_x = rng.Uniform(0.99, 1.02);
  c.cx = 0.5 * cam.width * (1.0 + rng.Uniform(-0.03, 0.03));
  c.cy = 0.5 * cam.height * (1.0 + rng.Uniform(-0.03, 0.03));
  c.distortion.fill(0.0);
  const bool distorted = rng.Uniform() < options.distortion_fraction;
  if (distorted) {
    c.distortion[0] = rng.Uniform(-0.25, 0.12);
    c.distortion[1] = rng.Uniform(-0.05, 0.05);
  }

  // Range, robot, stations.
  const double range = options.min_range_m * std::pow(options.max_range_m / options.min_range_m, rng.Uniform());
  const bool fixed_arm = rng.Uniform() < options.fixed_arm_fraction;
  s.robot.base = fixed_arm ? BaseType::kSpatial : BaseType::kPlanar;
  s.robot.base_from_arm = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1, 0.0, fixed_arm ? 0.1 : 0.4));
  s.robot.arm = DrawArm(rng);
  // The hand-eye: the corridor's (camera x along hand y) turned by up to
  // 0.3 rad about a random axis, 2-8 cm off the flange.
  const Eigen::Matrix3d nominal_rotation = (Eigen::Matrix3d() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished();
  const Eigen::Vector3d tilt = rng.UnitVector() * rng.Uniform(0.0, 0.3);
  s.robot.hand_from_camera = Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(tilt.norm(), tilt.normalized()).toRotationMatrix() * nominal_rotation),
      Eigen::Vector3d(rng.Uniform(-0.03, 0.03), rng.Uniform(-0.03, 0.06), rng.Uniform(0.02, 0.08)));

  // Landmark on the wall y = 0 (the corridor's frame: landmark x = -world
  // x, y down, z into the wall), its size in proportion to the range.
  const double height = rng.Uniform(0.8, 1.3);
  s.landmark.world_from_landmark = Rigid3d(
      Eigen::Quaterniond((Eigen::Matrix3d() << -1, 0, 0, 0, 0, -1, 0, -1, 0).finished()),
      Eigen::Vector3d(0.0, 0.0, height));
  const double extent = std::clamp(range * rng.Uniform(0.04, 0.15), 0.1, 1.5);
  const int kind = UniformInt(rng, 0, 3);
  std::string what;
  char buf[256];
  LandmarkSection& l = s.landmark;
  if (kind == 0) {
    const int cols = UniformInt(rng, 4, 9), rows = UniformInt(rng, 3, 7);
    const double step = extent / (cols - 1);
    for (int r = 0; r < rows; ++r)
      for (int q = 0; q < cols; ++q)
        l.points.emplace_back((q - 0.5 * (cols - 1)) * step, (r - 0.5 * (rows - 1)) * step, 0.0);
    s.segments = false;
    std::snprintf(buf, sizeof(buf), "planar grid %d x %d %.3g m", cols, rows, extent);
  } else if (kind == 1) {
    const LandmarkSection irl = Irl2001Landmark();
    const double scale = extent / 0.2;
    for (const Eigen::Vector3d& p : irl.points) l.points.push_back(scale * p);
    l.segments = irl.segments;
    std::snprintf(buf, sizeof(buf), "irl2001 x %.3g", scale);
  } else if (kind == 2) {
    const double a = 0.5 * extent;
    l.points = {{-a, -a, 0}, {a, -a, 0}, {a, a, 0}, {-a, a, 0}, {-a, -a, -2 * a}, {a, -a, -2 * a}, {-a, a, -2 * a},
                {0, 0, -2 * a}};
    l.segments = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 4}, {1, 5}, {3, 6}, {4, 5}, {4, 6}, {5, 7}, {6, 7}};
    std::snprintf(buf, sizeof(buf), "box corner %.3g m", extent);
  } else {
    const double a = 0.5 * extent;
    l.circles.push_back(Circle3d{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -1), 0.3 * a});
    l.points = {{-a, -0.6 * a, 0}, {a, -0.6 * a, 0}, {a, 0.6 * a, 0}, {-a, 0.6 * a, 0}};
    s.segments = false;
    s.conics = true;
    std::snprintf(buf, sizeof(buf), "disc and 4 points %.3g m", extent);
  }
  what = buf;

  const int stations = fixed_arm ? 1 : UniformInt(rng, options.min_stations, options.max_stations);
  s.postures_per_station = UniformInt(rng, options.min_postures, options.max_postures);
  for (int k = 0; k < stations; ++k) {
    // Across the wall's normal (+y), up to 50 deg either side, facing the
    // landmark to 0.3 rad (the arm aims the camera).
    const double bearing = rng.Uniform(-50.0, 50.0) * M_PI / 180.0;
    const double r = range * rng.Uniform(0.85, 1.15);
    const double x = r * std::sin(bearing), y = r * std::cos(bearing);
    const double heading = std::atan2(-y, -x) + rng.Uniform(-0.3, 0.3);
    if (fixed_arm) {
      s.spatial_stations.push_back(PlanarToRigid3(Pose2d{x, y, heading}));
    } else {
      s.stations.push_back(Pose2d{x, y, heading});
    }
  }
  s.aim_jitter_rad = 0.05;
  s.border_px = 10.0;
  s.min_extent_px = 8.0;
  s.noise_px = options.noise_px;
  s.outlier_rate = options.outlier_rate;
  s.odometry_sigma_xy_m = 0.05 + 0.02 * range;
  s.odometry_sigma_theta_rad = 0.03;
  std::snprintf(buf, sizeof(buf), "random %llu: %s, %s %d station%s x %d, range %.3g m, %d x %d, fov %.0f deg%s",
                static_cast<unsigned long long>(seed), what.c_str(), fixed_arm ? "fixed arm" : "mobile", stations,
                stations == 1 ? "" : "s", s.postures_per_station, range, cam.width, cam.height, fov * 180.0 / M_PI,
                distorted ? ", distorted" : "");
  s.name = buf;
  return s;
}

}  // namespace activecal

#include "estimation/closed_form/closed_form_seed.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

constexpr double kExactPositionTolM = 1e-6;
constexpr double kExactAngleTolRad = 1e-6;
constexpr double kExactRelativeTol = 1e-6;

struct HandScene {
  Dataset dataset;
  std::vector<Pose2d> true_stations;
  Camera true_camera;
};

// A planar base with a 5-joint DH arm looking at a landmark ~2.5 m away;
// exact projections. The landmark is IRL-2001-like (two squares on a wall,
// planar) or a box (non-planar). The nominal hand_from_camera equals the
// truth, the nominal f is 3% off (the seed estimates it).
HandScene MakeHandScene(bool planar_landmark, uint64_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  HandScene h;
  Dataset& d = h.dataset;
  d.name = "hand-made";
  Camera cam;
  cam.focal_length = 0.008;
  cam.scale_x = 1.02;
  cam.cx = 320;
  cam.cy = 240;
  cam.pixel_pitch_x = cam.pixel_pitch_y = 9.9e-6;
  cam.width = 640;
  cam.height = 480;
  h.true_camera = cam;
  d.camera.width = 640;
  d.camera.height = 480;
  d.camera.has_pixel_pitch = true;
  d.camera.camera = cam;
  d.camera.camera.focal_length = 0.008 * 1.03;
  d.camera.camera.scale_x = 1.0;

  RobotModel& robot = d.robot.model;
  robot.base = BaseType::kPlanar;
  robot.base_from_arm = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.2, 0.0, 0.5));
  std::vector<DhJoint> joints(5);
  joints[0].d = 0.3;
  joints[0].alpha = M_PI / 2;
  joints[1].a = 0.3;
  joints[2].a = 0.25;
  joints[3].alpha = M_PI / 2;
  joints[4].d = 0.1;
  robot.arm = DhArm(joints);
  robot.hand_from_camera = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.1, -0.2, 0.05), Eigen::Vector3d(0.05, 0.0, 0.08));

  const Eigen::VectorXd q0 = (Eigen::VectorXd(5) << 0.1, 0.4, -0.6, 0.3, 0.2).finished();
  // Landmark: 2.5 m along the camera's axis at station 0 / posture q0,
  // turned so that its plane is seen obliquely (f observable).
  const Rigid3d world_from_camera0 =
      WorldFromCamera(Rigid3d::Identity(), BaseFromHand(robot, q0), robot.hand_from_camera);
  const Rigid3d camera0_from_landmark =
      Rigid3d::FromAngleAxis(Eigen::Vector3d(0.5, 0.4, 0.3), Eigen::Vector3d(0.0, 0.0, 2.5));
  d.landmark.world_from_landmark = world_from_camera0 * camera0_from_landmark;
  auto& pts = d.landmark.points;
  if (planar_landmark) {
    // 0.10 m square and a 0.05 m square beside it.
    pts = {{0, 0, 0}, {0.1, 0, 0}, {0.1, 0.1, 0}, {0, 0.1, 0},
           {0.15, 0.025, 0}, {0.2, 0.025, 0}, {0.2, 0.075, 0}, {0.15, 0.075, 0}};
    for (int s = 0; s < 2; ++s)
      for (int i = 0; i < 4; ++i) d.landmark.segments.push_back({4 * s + i, 4 * s + (i + 1) % 4});
  } else {
    for (int i = 0; i < 8; ++i) pts.push_back(Eigen::Vector3d(0.3 * (i & 1), 0.25 * ((i >> 1) & 1), 0.2 * ((i >> 2) & 1)));
    const int edges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    for (const auto& e : edges) d.landmark.segments.push_back({e[0], e[1]});
  }

  const int num_stations = 3, postures = 4;
  for (int s = 0; s < num_stations; ++s) {
    Pose2d st{0.15 * u(rng), 0.15 * u(rng), 0.05 * u(rng)};
    if (s == 0) st = Pose2d{0, 0, 0};
    h.true_stations.push_back(st);
    Station station;
    station.odometry = Pose2d{st.x + 0.05, st.y - 0.03, st.theta + 0.01};
    d.stations.push_back(station);
    for (int k = 0; k < postures; ++k) {
      for (int attempt = 0;; ++attempt) {
        CHECK_LT(attempt, 1000) << "scene generator: landmark never in view";
        Eigen::VectorXd q = q0;
        for (int j = 0; j < 5; ++j) q(j) += 0.08 * u(rng);
        Observation obs;
        obs.station = s;
        obs.joints = q;
        const Rigid3d world_from_camera =
            WorldFromCamera(PlanarToRigid3(st), BaseFromHand(robot, q), robot.hand_from_camera);
        const Rigid3d camera_from_landmark = world_from_camera.Inverse() * d.landmark.world_from_landmark;
        bool inside = true;
        std::vector<Eigen::Vector2d> uv(pts.size());
        for (size_t i = 0; i < pts.size(); ++i)
          inside = inside && cam.Project(camera_from_landmark * pts[i], &uv[i]) && cam.InImage(uv[i], 5.0);
        if (!inside) continue;
        for (size_t i = 0; i < pts.size(); ++i) obs.points.push_back({static_cast<int>(i), uv[i]});
        for (size_t sg = 0; sg < d.landmark.segments.size(); ++sg) {
          const auto [a, b] = d.landmark.segments[sg];
          SegmentObservation so;
          so.id = static_cast<int>(sg);
          so.uv1 = 0.8 * uv[a] + 0.2 * uv[b];  // any two points on the imaged line
          so.uv2 = 0.3 * uv[a] + 0.7 * uv[b];
          obs.segments.push_back(so);
        }
        d.observations.push_back(obs);
        break;
      }
    }
  }
  return h;
}

void ExpectStationsExact(const HandScene& h, const ClosedFormSeed& seed) {
  ASSERT_EQ(seed.planar_stations.size(), h.true_stations.size());
  for (size_t s = 0; s < h.true_stations.size(); ++s) {
    EXPECT_NEAR(seed.planar_stations[s].x, h.true_stations[s].x, kExactPositionTolM) << "station " << s;
    EXPECT_NEAR(seed.planar_stations[s].y, h.true_stations[s].y, kExactPositionTolM) << "station " << s;
    EXPECT_NEAR(WrapAngle(seed.planar_stations[s].theta - h.true_stations[s].theta), 0.0, kExactAngleTolRad)
        << "station " << s;
    EXPECT_FALSE(seed.stations[s].from_odometry);
  }
  EXPECT_NEAR(seed.camera.focal_length / h.true_camera.focal_length, 1.0, kExactRelativeTol);
  EXPECT_NEAR(seed.camera.scale_x / h.true_camera.scale_x, 1.0, kExactRelativeTol);
  EXPECT_TRUE(seed.intrinsics_estimated);
  EXPECT_TRUE(seed.failed_views.empty());
  EXPECT_LT(seed.reprojection_rms_px, 1e-6);
}

TEST(ClosedFormSeed, ExactStationsPlanarLandmark) {
  const HandScene h = MakeHandScene(true, 1);
  for (bool ransac : {true, false}) {
    ClosedFormOptions o;
    o.use_ransac = ransac;
    const auto seed = SeedFromClosedForm(h.dataset, o);
    ASSERT_TRUE(seed.ok()) << seed.message();
    ExpectStationsExact(h, *seed);
  }
}

TEST(ClosedFormSeed, ExactStationsNonPlanarLandmark) {
  const HandScene h = MakeHandScene(false, 2);
  for (bool ransac : {true, false}) {
    ClosedFormOptions o;
    o.use_ransac = ransac;
    const auto seed = SeedFromClosedForm(h.dataset, o);
    ASSERT_TRUE(seed.ok()) << seed.message();
    ExpectStationsExact(h, *seed);
    // Per-observation camera poses equal the chain's.
    for (size_t k = 0; k < h.dataset.observations.size(); ++k) {
      const auto& obs = h.dataset.observations[k];
      const Rigid3d truth = WorldFromCamera(PlanarToRigid3(h.true_stations[obs.station]),
                                            ObservationBaseFromHand(h.dataset.robot.model, obs),
                                            h.dataset.robot.model.hand_from_camera);
      EXPECT_LT(RotationAngleBetween(truth.rotation, seed->world_from_camera[k].rotation), kExactAngleTolRad);
      EXPECT_LT((truth.translation - seed->world_from_camera[k].translation).norm(), kExactPositionTolM);
    }
  }
}

TEST(ClosedFormSeed, FailedViewIsReportedAndStationFallsBack) {
  HandScene h = MakeHandScene(false, 3);
  // Observation 0 keeps two points only; every view of station 2 is emptied.
  h.dataset.observations[0].points.resize(2);
  h.dataset.observations[0].segments.clear();
  for (auto& obs : h.dataset.observations) {
    if (obs.station == 2) {
      obs.points.clear();
      obs.segments.clear();
    }
  }
  const auto seed = SeedFromClosedForm(h.dataset);
  ASSERT_TRUE(seed.ok()) << seed.message();
  ASSERT_FALSE(seed->failed_views.empty());
  EXPECT_EQ(seed->failed_views.front(), 0);
  EXPECT_FALSE(seed->views[0].ok());
  EXPECT_FALSE(seed->views[0].message.empty());
  EXPECT_TRUE(seed->stations[2].from_odometry);
  EXPECT_NEAR(seed->planar_stations[0].x, h.true_stations[0].x, kExactPositionTolM);
  // Without odometry to fall back on, the seed fails with a message.
  for (auto& st : h.dataset.stations) st.odometry.reset();
  const auto failed = SeedFromClosedForm(h.dataset);
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.message().find("station 2"), std::string::npos) << failed.message();
}

// One view of station 0 whose every feature is shifted by (60, 40) px: its
// closed form is a consistent but wrong pose. The paper's plain mean over
// the station's views (the seed's stations) is dragged off by it; the
// robust pick (the mean of the views that reproject the station best),
// offered as a second seed, keeps the three exact views and is exact.
TEST(ClosedFormSeed, RobustStationChoiceIgnoresAWrongView) {
  HandScene h = MakeHandScene(false, 5);
  int shifted = -1;
  for (size_t k = 0; k < h.dataset.observations.size(); ++k) {
    if (h.dataset.observations[k].station != 0) continue;
    shifted = static_cast<int>(k);  // the station's last view
  }
  ASSERT_GE(shifted, 0);
  Observation& bad = h.dataset.observations[shifted];
  const Eigen::Vector2d shift(60.0, 40.0);
  for (auto& p : bad.points) p.uv += shift;
  for (auto& sg : bad.segments) {
    sg.uv1 += shift;
    sg.uv2 += shift;
  }
  for (bool ransac : {true, false}) {
    ClosedFormOptions o;
    o.use_ransac = ransac;
    const auto seed = SeedFromClosedForm(h.dataset, o);
    ASSERT_TRUE(seed.ok()) << seed.message();
    ASSERT_TRUE(seed->views[shifted].ok());
    const double mean_error = std::hypot(seed->planar_stations[0].x - h.true_stations[0].x,
                                         seed->planar_stations[0].y - h.true_stations[0].y);
    EXPECT_GT(mean_error, 0.01) << "the shifted view should drag the plain mean";
    ASSERT_TRUE(seed->robust_differs);
    ASSERT_EQ(seed->robust_world_from_base.size(), h.true_stations.size());
    const Pose2d robust = Rigid3ToPlanar(seed->robust_world_from_base[0]);
    EXPECT_NEAR(robust.x, h.true_stations[0].x, kExactPositionTolM);
    EXPECT_NEAR(robust.y, h.true_stations[0].y, kExactPositionTolM);
    EXPECT_NEAR(WrapAngle(robust.theta - h.true_stations[0].theta), 0.0, kExactAngleTolRad);
    // The other stations' views are all exact: their pick is their mean.
    EXPECT_FALSE(seed->stations[1].robust_differs);
    EXPECT_FALSE(seed->stations[2].robust_differs);
    o.robust_station_choice = false;
    const auto plain = SeedFromClosedForm(h.dataset, o);
    ASSERT_TRUE(plain.ok()) << plain.message();
    EXPECT_FALSE(plain->robust_differs);
    EXPECT_EQ(plain->planar_stations[0].x, seed->planar_stations[0].x);
  }
}

TEST(ClosedFormSeed, InvalidOptions) {
  const HandScene h = MakeHandScene(true, 4);
  ClosedFormOptions o;
  o.ransac.inlier_threshold_px = -1;
  EXPECT_FALSE(SeedFromClosedForm(h.dataset, o).ok());
}

}  // namespace
}  // namespace activecal

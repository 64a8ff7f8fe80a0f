#include "estimation/simulation/simulate.h"

#include <iterator>

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "estimation/dataset/dataset_io.h"
#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

constexpr double kExactPx = 1e-9;  // zero-noise reprojection of the ground truth

std::string ScenarioPath(const std::string& name) {
  return std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/" + name + ".yaml";
}

Scenario LoadOrDie(const std::string& name) {
  auto s = ReadScenario(ScenarioPath(name));
  EXPECT_TRUE(s.ok()) << s.message();
  return s.ok() ? s.value() : Scenario();
}

// Re-projects the ground truth through the full chain, independently of the
// simulator's bookkeeping, and compares with every observed feature.
double MaxReprojectionOfTruth(const Simulation& sim) {
  const Dataset& d = sim.dataset;
  RobotModel truth_robot = d.robot.model;
  truth_robot.hand_from_camera = sim.truth.hand_from_camera;
  double worst = 0.0;
  for (const Observation& obs : d.observations) {
    const Rigid3d world_from_camera =
        WorldFromCamera(sim.truth.WorldFromBase(obs.station),
                        ObservationBaseFromHand(truth_robot, obs), sim.truth.hand_from_camera);
    const Rigid3d camera_from_landmark = world_from_camera.Inverse() * d.landmark.world_from_landmark;
    for (const PointObservation& p : obs.points) {
      Eigen::Vector2d uv = Eigen::Vector2d::Zero();
      EXPECT_TRUE(sim.truth.camera.Project(camera_from_landmark * d.landmark.points[p.id], &uv));
      worst = std::max(worst, (uv - p.uv).norm());
    }
    for (const SegmentObservation& s : obs.segments) {
      // Both image points must lie on the image of the 3-D line (pinhole).
      Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
      sim.truth.camera.Project(camera_from_landmark * d.landmark.points[d.landmark.segments[s.id].first], &a);
      sim.truth.camera.Project(camera_from_landmark * d.landmark.points[d.landmark.segments[s.id].second], &b);
      const Eigen::Vector2d dir = (b - a).normalized();
      for (const Eigen::Vector2d& uv : {s.uv1, s.uv2}) {
        const Eigen::Vector2d r = uv - a;
        worst = std::max(worst, std::abs(r.x() * dir.y() - r.y() * dir.x()));
      }
    }
  }
  return worst;
}

TEST(Simulate, EveryShippedScenarioReadsAndSimulates) {
  for (const std::string name : {"corridor", "near", "box", "round"}) {
    Scenario s = LoadOrDie(name);
    auto sim = Simulate(s, 1);
    ASSERT_TRUE(sim.ok()) << name << ": " << sim.message();
    EXPECT_EQ(sim->dataset.observations.size(),
              static_cast<size_t>(s.postures_per_station) * sim->truth.num_stations());
    EXPECT_EQ(sim->world_from_camera.size(), sim->dataset.observations.size());
  }
}

TEST(Simulate, ZeroNoiseObservationsAreTheProjectionsOfTheTruth) {
  for (const std::string name : {"corridor", "box"}) {
    Scenario s = LoadOrDie(name);
    s.noise_px = 0.0;
    auto sim = Simulate(s, 7);
    ASSERT_TRUE(sim.ok()) << sim.message();
    EXPECT_LT(MaxReprojectionOfTruth(*sim), kExactPx) << name;
  }
}

TEST(Simulate, CorridorStationsAreFiveToEightMetresFromTheLandmark) {
  Scenario s = LoadOrDie("corridor");
  auto sim = Simulate(s, 3);
  ASSERT_TRUE(sim.ok()) << sim.message();
  EXPECT_EQ(sim->truth.num_stations(), 6u);
  for (size_t i = 0; i < sim->world_from_camera.size(); ++i) {
    const Eigen::Vector3d landmark = sim->dataset.landmark.world_from_landmark.translation;
    const double distance = (sim->world_from_camera[i].translation - landmark).norm();
    EXPECT_GT(distance, 5.0);
    EXPECT_LT(distance, 8.0);
  }
  // Every IRL-2001 corner is observed in every view.
  for (const auto& obs : sim->dataset.observations) {
    EXPECT_EQ(obs.points.size(), 8u);
    EXPECT_EQ(obs.segments.size(), 8u);
    ASSERT_TRUE(obs.joints.has_value());
    EXPECT_EQ(obs.joints->size(), 5);
  }
}

TEST(Simulate, SameSeedSameDataDifferentSeedDifferentData) {
  Scenario s = LoadOrDie("corridor");
  auto a = Simulate(s, 42), b = Simulate(s, 42), c = Simulate(s, 43);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a->dataset.observations.size(), b->dataset.observations.size());
  for (size_t i = 0; i < a->dataset.observations.size(); ++i) {
    EXPECT_EQ(*a->dataset.observations[i].joints, *b->dataset.observations[i].joints);
    for (size_t j = 0; j < a->dataset.observations[i].points.size(); ++j) {
      EXPECT_EQ(a->dataset.observations[i].points[j].uv, b->dataset.observations[i].points[j].uv);
    }
  }
  EXPECT_NE(a->dataset.observations[0].points[0].uv, c->dataset.observations[0].points[0].uv);
}

TEST(Simulate, OutliersAreRecordedAndDisplaced) {
  Scenario s = LoadOrDie("corridor");
  s.noise_px = 0.0;
  s.outlier_rate = 0.2;
  auto sim = Simulate(s, 5);
  ASSERT_TRUE(sim.ok()) << sim.message();
  const size_t features = sim->dataset.observations.size() * 16;
  EXPECT_GT(sim->outliers.size(), features / 10);
  EXPECT_LT(sim->outliers.size(), features * 3 / 10);
  EXPECT_GT(MaxReprojectionOfTruth(*sim), s.outlier_px / 2 - 1e-9);
}

TEST(Simulate, BaseFromHandObservationsReproduceTheTruth) {
  Scenario s = LoadOrDie("corridor");
  s.noise_px = 0.0;
  s.give_base_from_hand = true;
  auto sim = Simulate(s, 9);
  ASSERT_TRUE(sim.ok()) << sim.message();
  for (const auto& obs : sim->dataset.observations) {
    EXPECT_FALSE(obs.joints.has_value());
    EXPECT_TRUE(obs.base_from_hand.has_value());
  }
  EXPECT_LT(MaxReprojectionOfTruth(*sim), kExactPx);
}

TEST(Simulate, ConicsScenarioHasEdgePointsOnTheTrueConics) {
  Scenario s = LoadOrDie("round");
  auto sim = Simulate(s, 2);
  ASSERT_TRUE(sim.ok()) << sim.message();
  for (const auto& obs : sim->dataset.observations) {
    EXPECT_EQ(obs.conics.size(), 3u);
    for (const auto& c : obs.conics) EXPECT_EQ(c.edge.size(), static_cast<size_t>(s.conic_edge_points));
  }
}

TEST(Simulate, UnreachableLandmarkIsAClearError) {
  Scenario s = LoadOrDie("corridor");
  s.stations[0] = Pose2d{0.0, 400.0, -1.5};  // the landmark is a speck from 400 m
  auto sim = Simulate(s, 1);
  ASSERT_FALSE(sim.ok());
  EXPECT_NE(sim.message().find("station 0"), std::string::npos) << sim.message();
}

TEST(ReadScenario, BadFilesNameFileKeyAndReason) {
  const std::string dir = ::testing::TempDir();
  struct Case {
    const char* text;
    const char* expected;
  } cases[] = {
      {"", "is empty"},
      {"format: [unclosed", "malformed"},
      {"format: activecal-scenario/2\n", "format"},
      {"format: activecal-scenario/1\n", "camera: missing"},
      {"format: activecal-scenario/1\ncamera: {image_size: [640], focal_length: 1, principal_point: [0, 0]}\n",
       "camera.image_size: expected 2 integers"},
      {"format: activecal-scenario/1\ncamera: {image_size: [640, 480], focal_length: -1, principal_point: [0, 0]}\n",
       "camera.focal_length: must be positive"},
      {"format: activecal-scenario/1\ncamera: {image_size: [640, 480], focal_length: .nan, principal_point: [0, 0]}\n",
       "camera.focal_length: must be finite"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = dir + "/bad_scenario_" + std::to_string(i++) + ".yaml";
    std::ofstream(path) << c.text;
    auto s = ReadScenario(path);
    ASSERT_FALSE(s.ok()) << c.text;
    EXPECT_NE(s.message().find(path), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(c.expected), std::string::npos) << s.message();
  }
  auto missing = ReadScenario(dir + "/no_such_file.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("cannot be read"), std::string::npos);
}

}  // namespace
}  // namespace activecal

namespace activecal {
namespace {

constexpr double kRoundTripPose = 1e-15;  // rotations pass through a quaternion on reading

TEST(SimulateRoundTrip, WrittenAndReadBackEqualsTheScene) {
  Scenario s = LoadOrDie("corridor");
  s.noise_px = 0.0;
  auto sim = Simulate(s, 21);
  ASSERT_TRUE(sim.ok()) << sim.message();
  const std::string dir = ::testing::TempDir() + "/simulate_round_trip";
  ASSERT_TRUE(WriteGroundTruth(sim->truth, dir).ok());
  ASSERT_TRUE(WriteDataset(sim->dataset, dir).ok());
  auto read = ReadDataset(dir);
  ASSERT_TRUE(read.ok()) << read.message();
  auto truth = ReadGroundTruth(dir, *read);
  ASSERT_TRUE(truth.ok()) << truth.message();

  const Dataset& a = sim->dataset;
  const Dataset& b = *read;
  ASSERT_EQ(a.observations.size(), b.observations.size());
  ASSERT_EQ(a.stations.size(), b.stations.size());
  EXPECT_EQ(a.camera.camera.focal_length, b.camera.camera.focal_length);
  EXPECT_EQ(a.camera.camera.cx, b.camera.camera.cx);
  EXPECT_EQ(a.landmark.points, b.landmark.points);
  EXPECT_EQ(a.landmark.segments, b.landmark.segments);
  EXPECT_LT((a.robot.model.hand_from_camera.Matrix() - b.robot.model.hand_from_camera.Matrix())
                .cwiseAbs().maxCoeff(), kRoundTripPose);
  for (size_t i = 0; i < a.observations.size(); ++i) {
    const Observation& x = a.observations[i];
    const Observation& y = b.observations[i];
    EXPECT_EQ(x.station, y.station);
    ASSERT_TRUE(y.joints.has_value());
    EXPECT_EQ(*x.joints, *y.joints);
    ASSERT_EQ(x.points.size(), y.points.size());
    for (size_t j = 0; j < x.points.size(); ++j) {
      EXPECT_EQ(x.points[j].id, y.points[j].id);
      EXPECT_EQ(x.points[j].uv, y.points[j].uv);
    }
    ASSERT_EQ(x.segments.size(), y.segments.size());
    for (size_t j = 0; j < x.segments.size(); ++j) {
      EXPECT_EQ(x.segments[j].uv1, y.segments[j].uv1);
      EXPECT_EQ(x.segments[j].uv2, y.segments[j].uv2);
    }
  }
  for (size_t k = 0; k < a.stations.size(); ++k) {
    ASSERT_TRUE(b.stations[k].odometry.has_value());
    EXPECT_EQ(a.stations[k].odometry->x, b.stations[k].odometry->x);
    EXPECT_EQ(a.stations[k].odometry->theta, b.stations[k].odometry->theta);
    EXPECT_EQ(sim->truth.planar_stations[k].x, truth->planar_stations[k].x);
    EXPECT_EQ(sim->truth.planar_stations[k].theta, truth->planar_stations[k].theta);
  }

  // The truth as read back still reproduces the zero-noise observations.
  Simulation reread = *sim;
  reread.dataset = b;
  reread.truth = *truth;
  EXPECT_LT(MaxReprojectionOfTruth(reread), kExactPx);
}

TEST(SimulateRoundTrip, SameSeedSameBytes) {
  Scenario s = LoadOrDie("corridor");
  auto a = Simulate(s, 5), b = Simulate(s, 5);
  ASSERT_TRUE(a.ok() && b.ok());
  const std::string da = ::testing::TempDir() + "/same_bytes_a", db = ::testing::TempDir() + "/same_bytes_b";
  ASSERT_TRUE(WriteDataset(a->dataset, da).ok());
  ASSERT_TRUE(WriteDataset(b->dataset, db).ok());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string text = slurp(da + "/dataset.yaml");
  EXPECT_FALSE(text.empty());
  EXPECT_EQ(text, slurp(db + "/dataset.yaml"));
}

}  // namespace
}  // namespace activecal

namespace activecal {
namespace {

// The robot's pose error (Scenario::robot_pose_sigma_m, _rad): the reported
// joints stay those of the error-free run, the features move, and the
// recorded true camera poses are the moved ones (they reproject exactly).
TEST(Simulate, RobotPoseErrorMovesTheFeaturesNotTheReportedJoints) {
  Scenario s = LoadOrDie("near");
  s.noise_px = 0.0;
  auto clean = Simulate(s, 3);
  ASSERT_TRUE(clean.ok()) << clean.message();
  s.robot_pose_sigma_m = 2e-3;
  s.robot_pose_sigma_rad = 0.002;
  auto moved = Simulate(s, 3);
  ASSERT_TRUE(moved.ok()) << moved.message();
  ASSERT_EQ(clean->dataset.observations.size(), moved->dataset.observations.size());
  double shift = 0.0;
  for (size_t i = 0; i < clean->dataset.observations.size(); ++i) {
    const Observation &a = clean->dataset.observations[i], &b = moved->dataset.observations[i];
    ASSERT_TRUE(a.joints && b.joints);
    EXPECT_EQ(*a.joints, *b.joints);
    for (size_t p = 0; p < a.points.size(); ++p) shift = std::max(shift, (a.points[p].uv - b.points[p].uv).norm());
    EXPECT_GT((clean->world_from_camera[i].translation - moved->world_from_camera[i].translation).norm(), 0.0);
    // The features are the projections of the recorded (moved) camera pose.
    const Rigid3d camera_from_landmark = moved->world_from_camera[i].Inverse() * s.landmark.world_from_landmark;
    for (const PointObservation& po : b.points) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(s.camera.camera.Project(camera_from_landmark * s.landmark.points[po.id], &uv));
      EXPECT_LT((uv - po.uv).norm(), kExactPx);
    }
  }
  EXPECT_GT(shift, 0.1);  // px: millimetres at 1-2.5 m move the image
}

}  // namespace
}  // namespace activecal

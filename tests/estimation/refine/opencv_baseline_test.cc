#include "estimation/refine/opencv_baseline.h"

#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "estimation/simulation/simulate.h"

namespace activecal {
namespace {

// OpenCV converts the points to float inside calibrateCamera, so "exact"
// means float precision (1e-7 relative on pixel coordinates) here.
constexpr double kExactRelativeFocal = 1e-4;
constexpr double kExactPositionM = 1e-3;
constexpr double kExactHeadingRad = 1e-5;
constexpr double kFitRmsOverNoise = 2.0;  // calibrateCamera RMS / pixel noise sigma

Scenario Corridor() {
  auto s = ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/corridor.yaml");
  EXPECT_TRUE(s.ok()) << s.message();
  return s.value();
}

TEST(OpenCvBaseline, ExactDataGivesTheTruth) {
  Scenario s = Corridor();
  s.noise_px = 0.0;
  auto sim = Simulate(s, 11);
  ASSERT_TRUE(sim.ok()) << sim.message();
  auto result = RunOpenCvBaseline(sim->dataset);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_NEAR(result->camera.focal_length, sim->truth.camera.focal_length,
              kExactRelativeFocal * sim->truth.camera.focal_length);
  for (size_t k = 0; k < sim->truth.num_stations(); ++k) {
    ASSERT_TRUE(result->station_ok[k]);
    const Pose2d& t = sim->truth.planar_stations[k];
    const Pose2d& e = result->stations[k];
    EXPECT_LT(std::hypot(e.x - t.x, e.y - t.y), kExactPositionM) << "station " << k;
    EXPECT_LT(std::abs(WrapAngle(e.theta - t.theta)), kExactHeadingRad) << "station " << k;
  }
}

// At 5-8 m a 0.2 m planar landmark carries little perspective, so
// calibrateCamera fits the images well (RMS near the noise) with f off by
// tens of percent, and the linear robot-world hand-eye step is
// ill-conditioned when a station's postures all look at one distant landmark
// (relative rotations nearly about the optical axis): OpenCV's base poses can
// be metres off. The test pins what is reliable (a good fit, finite output)
// and prints the rest; the experiment tables report it beside ours.
TEST(OpenCvBaseline, NoisyDataFitsTheImages) {
  Scenario s = Corridor();
  s.postures_per_station = 3;
  auto sim = Simulate(s, 12);
  ASSERT_TRUE(sim.ok()) << sim.message();
  auto result = RunOpenCvBaseline(sim->dataset);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_GT(result->camera.focal_length, 0.0);
  EXPECT_LT(result->reprojection_rms_px, kFitRmsOverNoise * s.noise_px);
  for (size_t k = 0; k < sim->truth.num_stations(); ++k) {
    const Pose2d& t = sim->truth.planar_stations[k];
    const Pose2d& e = result->stations[k];
    EXPECT_TRUE(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.theta));
    std::cout << "OpenCV baseline station " << k << ": position error "
              << std::hypot(e.x - t.x, e.y - t.y) << " m\n";
  }
}

TEST(OpenCvBaseline, TooFewViewsIsAClearError) {
  auto sim = Simulate(Corridor(), 13);
  ASSERT_TRUE(sim.ok());
  Dataset d = sim->dataset;
  d.observations.resize(2);
  auto result = RunOpenCvBaseline(d);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.message().find("at least 3 views"), std::string::npos) << result.message();
}

}  // namespace
}  // namespace activecal

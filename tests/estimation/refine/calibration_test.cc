// The seed policy of the main job (estimation/refine/calibration.h): one
// solve from the closed form where its result is credible, every seed where
// the stations are so uncertain that the cost may have several minima.
#include "estimation/refine/calibration.h"

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "estimation/simulation/simulate.h"
#include "tests/estimation/refine/corridor_scene.h"

namespace activecal {
namespace {

CalibrationRun CalibrateCorridor(double noise_px, uint64_t seed) {
  auto sim = Simulate(CorridorScenario(noise_px), seed);
  EXPECT_TRUE(sim.ok()) << sim.message();
  CalibrationOptions options;
  options.refine.measurement.sigma_px = noise_px;
  auto run = CalibrateDataset(sim->dataset, options);
  EXPECT_TRUE(run.ok()) << run.message();
  return run.ok() ? *run : CalibrationRun();
}

// At 0.1 px the corridor's stations are known to under 1 % of their 5-8 m
// (sqrt(CRLB) 0.032 m): one solve.
TEST(SeedPolicy, OneSolveWhereTheStationsAreWellDetermined) {
  const CalibrationRun run = CalibrateCorridor(0.1, 3);
  EXPECT_EQ(run.solves, 1) << run.seed_policy;
  EXPECT_NE(run.seed_policy.find("credible"), std::string::npos) << run.seed_policy;
  const double spread = StationSpread(run.refine.summary, 0.1);
  EXPECT_GT(spread, 0.0);
  EXPECT_LT(spread, kFlatStationFraction);
}

// At 1 px they are uncertain to 5-11 %: the threshold effect, where one
// solve from the closed form ended above the lowest minimum in 16-18 of 200
// trials. Every seed is refined, and the one kept is the lowest.
TEST(SeedPolicy, EverySeedWhereTheCostMayHaveSeveralMinima) {
  const CalibrationRun run = CalibrateCorridor(1.0, 3);
  EXPECT_GT(run.solves, 1) << run.seed_policy;
  EXPECT_NE(run.seed_policy.find("of its distance to the landmark"), std::string::npos) << run.seed_policy;
  ASSERT_FALSE(run.refine.seed_costs.empty());
  for (const auto& [name, cost] : run.refine.seed_costs) {
    EXPECT_LE(run.refine.summary.final_cost, cost * (1.0 + 1e-9)) << name;
  }
}

}  // namespace
}  // namespace activecal

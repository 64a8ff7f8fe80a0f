// ExperimentOptions::check_coverage on the near scene with the robot's pose
// error simulated: every refined trial records its axes, the coverage and
// the estimated robot noise reach the summary and the CSVs. The coverage
// figures themselves are Monte Carlo runs of activecal_experiment (docs/results.md).
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "estimation/experiments/experiment.h"
#include "estimation/simulation/simulate.h"

namespace activecal {
namespace {

TEST(Coverage, RefinedTrialsRecordTheirAxesAndTheRobotNoise) {
  auto scenario = ReadScenario(ACTIVECAL_SOURCE_DIR "/datasets/scenarios/near.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.message();
  scenario->robot_pose_sigma_m = 2e-3;
  scenario->robot_pose_sigma_rad = 0.2 * M_PI / 180;
  ExperimentOptions o;
  o.trials = 2;
  o.methods = {"refined"};
  o.compute_crlb = false;
  o.check_coverage = true;
  auto result = RunExperiment(*scenario, o);
  ASSERT_TRUE(result.ok()) << result.message();
  for (const TrialRecord& t : result->trials) {
    ASSERT_TRUE(t.ok) << t.message;
    EXPECT_EQ(t.hand_eye_axes, 6);
    EXPECT_EQ(t.station_axes, 3 * static_cast<int>(scenario->stations.size()));
    EXPECT_GE(t.hand_eye_within, 0);
    EXPECT_LE(t.hand_eye_within, t.hand_eye_axes);
    EXPECT_GT(t.robot_sigma_m, 0.0);
  }
  ASSERT_EQ(result->summary.size(), 1u);
  EXPECT_GE(result->summary[0].hand_eye_coverage, 0.0);
  EXPECT_LE(result->summary[0].hand_eye_coverage, 1.0);
  EXPECT_GT(result->summary[0].robot_sigma_median_m, 0.0);
  EXPECT_NE(SummaryCsv(*result).find("hand_eye_coverage"), std::string::npos);
  EXPECT_NE(SummaryTable(*result).find("coverage at noise"), std::string::npos);
}

TEST(Coverage, OffByDefaultAndUnchecked) {
  auto scenario = ReadScenario(ACTIVECAL_SOURCE_DIR "/datasets/scenarios/near.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.message();
  ExperimentOptions o;
  o.trials = 1;
  o.methods = {"refined"};
  o.compute_crlb = false;
  auto result = RunExperiment(*scenario, o);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_EQ(result->trials[0].hand_eye_axes, -1);
  EXPECT_TRUE(std::isnan(result->summary[0].hand_eye_coverage));
}

}  // namespace
}  // namespace activecal

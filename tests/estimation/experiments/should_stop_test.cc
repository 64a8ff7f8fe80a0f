// The stop predicates of RefineOptions, RansacOptions and ExperimentOptions
// (SIGINT/SIGTERM in the programs): a predicate that fires ends
// the work with the error "interrupted", never with a partial result, and
// one that never fires changes nothing.
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/refine/refine.h"
#include "estimation/refine/seeds.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/experiments/experiment.h"
#include "estimation/closed_form/ransac.h"
#include "estimation/simulation/simulate.h"

namespace activecal {
namespace {

const std::string kCorridor = ACTIVECAL_SOURCE_DIR "/datasets/scenarios/corridor.yaml";

Dataset SmallCorridor() {
  auto scenario = ReadScenario(kCorridor);
  EXPECT_TRUE(scenario.ok()) << scenario.message();
  scenario->postures_per_station = 2;
  auto sim = Simulate(*scenario, 4);
  EXPECT_TRUE(sim.ok()) << sim.message();
  return sim->dataset;
}

TEST(ShouldStop, RefineStopsWithInterrupted) {
  const Dataset d = SmallCorridor();
  const std::vector<NamedSeed> seeds = DatasetSeeds(d, nullptr);
  ASSERT_FALSE(seeds.empty());
  RefineOptions options;
  int polls = 0;
  options.driver.should_stop = [&polls]() { return ++polls > 2; };  // fires during the first solve
  auto stopped = Refine(d, seeds, options);
  ASSERT_FALSE(stopped.ok());
  EXPECT_EQ(stopped.message(), "interrupted");
  EXPECT_GT(polls, 2);
}

TEST(ShouldStop, NeverFiringChangesNothing) {
  const Dataset d = SmallCorridor();
  const std::vector<NamedSeed> seeds = DatasetSeeds(d, nullptr);
  RefineOptions plain, polled;
  int polls = 0;
  polled.driver.should_stop = [&polls]() {
    ++polls;
    return false;
  };
  auto a = Refine(d, seeds, plain);
  auto b = Refine(d, seeds, polled);
  ASSERT_TRUE(a.ok()) << a.message();
  ASSERT_TRUE(b.ok()) << b.message();
  EXPECT_GT(polls, 0);
  EXPECT_EQ(a->summary.final_cost, b->summary.final_cost);
  EXPECT_EQ(a->summary.iterations, b->summary.iterations);
  EXPECT_FALSE(b->summary.interrupted);
}

TEST(ShouldStop, RansacStopsAfterThePollThatFires) {
  // A hopeless search (no model ever fits) would draw max_iterations samples.
  RansacOptions options;
  options.min_iterations = 0;
  int polls = 0;
  options.should_stop = [&polls]() { return ++polls > 5; };
  const auto summary = Ransac<double>(
      20, 2, [](const std::vector<int>&) { return std::vector<double>{0.0}; },
      [](const double&, int) { return 1e9; }, options);
  EXPECT_FALSE(summary.found);
  EXPECT_EQ(summary.message, "interrupted");
  EXPECT_EQ(summary.iterations, 5);
}

TEST(ShouldStop, ExperimentStopsWithInterrupted) {
  auto scenario = ReadScenario(kCorridor);
  ASSERT_TRUE(scenario.ok());
  ExperimentOptions options;
  options.trials = 3;
  options.methods = {"closed_form"};
  options.compute_crlb = false;
  options.should_stop = []() { return true; };
  auto result = RunExperiment(*scenario, options, nullptr);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.message(), "interrupted");
}

}  // namespace
}  // namespace activecal

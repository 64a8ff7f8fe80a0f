// The search for other minima (estimation/refine/global_search.h): nothing
// found where the data leave no doubt; on the corridor at 1 px, where the
// landmark spans 20-70 px, the mirrored stations it finds are true minima
// within the likelihood-ratio threshold, reported and taken into the
// sigmas; from the higher of two minima it reaches the lower.
#include "estimation/refine/global_search.h"

#include <cmath>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "estimation/refine/calibration.h"
#include "estimation/refine/uncertainty.h"
#include "estimation/simulation/simulate.h"
#include "tests/estimation/refine/corridor_scene.h"

namespace activecal {
namespace {

struct Calibrated {
  Simulation sim;
  CalibrationOptions options;
  CalibrationRun run;
};

Calibrated CalibrateCorridor(double noise_px, uint64_t seed) {
  Calibrated c;
  auto sim = Simulate(CorridorScenario(noise_px), seed);
  EXPECT_TRUE(sim.ok()) << sim.message();
  c.sim = *sim;
  c.options.refine.measurement.sigma_px = noise_px;
  auto run = CalibrateDataset(c.sim.dataset, c.options);
  EXPECT_TRUE(run.ok()) << run.message();
  if (run.ok()) c.run = *run;
  return c;
}

// At 0.1 px the mirrored stations cost hundreds of times the threshold: the
// search runs, finds nothing, and leaves the answer as it was.
TEST(GlobalSearch, FindsNothingWhereTheDataLeaveNoDoubt) {
  const Calibrated c = CalibrateCorridor(0.1, 3);
  const GlobalSearchSummary& s = c.run.search;
  EXPECT_TRUE(s.ran) << s.skipped;
  EXPECT_GT(s.starts, 0);
  EXPECT_FALSE(s.improved) << s.improvement;
  EXPECT_TRUE(s.ambiguities.empty()) << s.ambiguities.front().message;
  EXPECT_EQ(c.run.solves, 1) << c.run.seed_policy;
}

// At 1 px (seed 5: two stations mirrored about the landmark's normal plane,
// 2 m from the answer) each alternative is a minimum of its own: refined
// from it, the cost stays where the search says, within the chi-square
// threshold of the answer's, and many sigmas away.
TEST(GlobalSearch, ReportsMirroredStationsTheDataCannotTellApart) {
  const Calibrated c = CalibrateCorridor(1.0, 5);
  const GlobalSearchSummary& s = c.run.search;
  ASSERT_TRUE(s.ran) << s.skipped;
  ASSERT_FALSE(s.ambiguities.empty()) << s.Describe();
  const double best = c.run.refine.summary.final_cost;
  for (const AlternativeMinimum& a : s.ambiguities) {
    SCOPED_TRACE(a.message);
    EXPECT_GE(a.cost_difference, 0.0);
    EXPECT_LE(a.likelihood_ratio, a.threshold);
    EXPECT_GT(a.distance_sigmas, GlobalSearchOptions().distinct_sigmas);
    EXPECT_NE(a.message.find("ambiguous"), std::string::npos);
    RefineOptions options = c.options.refine;
    options.driver.compute_covariance = false;
    auto again = Refine(c.sim.dataset, {NamedSeed{"alternative", a.estimate}}, options);
    ASSERT_TRUE(again.ok()) << again.message();
    EXPECT_NEAR(again->summary.final_cost, best + a.cost_difference, 1e-6 * best);
    const Rigid3d& station = again->summary.estimate.world_from_base[a.station];
    EXPECT_LT((station.translation - a.estimate.world_from_base[a.station].translation).norm(), 1e-4);
  }
  // The sigmas take the difference in: the station's x sigma covers the
  // other minimum.
  UncertaintyOptions u;
  u.robot.model = false;
  for (const AlternativeMinimum& a : s.ambiguities) u.ambiguous_alternatives.push_back({a.estimate, a.message});
  auto with = AnalyzeUncertainty(c.sim.dataset, c.run.refine, c.options.refine, u);
  ASSERT_TRUE(with.ok()) << with.message();
  EXPECT_EQ(with->ambiguities_included, static_cast<int>(s.ambiguities.size()));
  for (const AlternativeMinimum& a : s.ambiguities) {
    const PoseSigma& p = with->stations[a.station];
    ASSERT_TRUE(p.has_sigma);
    const double shift = std::abs(Rigid3ToPlanar(a.estimate.world_from_base[a.station]).x -
                                  Rigid3ToPlanar(c.run.refine.summary.estimate.world_from_base[a.station]).x);
    EXPECT_GE(p.planar_sigma[0], shift * (1.0 - 1e-9));
  }
}

// Started at the higher of two minima, the search reaches the lower one and
// reports the one it left as the ambiguity.
TEST(GlobalSearch, ReachesTheLowerOfTwoMinima) {
  const Calibrated c = CalibrateCorridor(1.0, 5);
  ASSERT_FALSE(c.run.search.ambiguities.empty());
  const AlternativeMinimum& higher = c.run.search.ambiguities.front();
  ASSERT_GT(higher.cost_difference, 0.0);
  RefineOptions options = c.options.refine;
  for (RefineParameter p : c.run.refine.fixed_by_observability) options.parameters.Set(p, false);
  options.observability.check = false;
  auto start = Refine(c.sim.dataset, {NamedSeed{"higher", higher.estimate}}, options);
  ASSERT_TRUE(start.ok()) << start.message();
  RefineResult result = *start;
  ASSERT_GT(result.summary.final_cost, c.run.refine.summary.final_cost);
  auto s = SearchOtherMinima(c.sim.dataset, options, GlobalSearchOptions(), &result);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(s->improved) << s->Describe();
  EXPECT_NEAR(result.summary.final_cost, c.run.refine.summary.final_cost, 1e-6 * c.run.refine.summary.final_cost);
  EXPECT_TRUE(result.summary.has_covariance);
  bool left_reported = false;
  for (const AlternativeMinimum& a : s->ambiguities) left_reported |= a.station == higher.station;
  EXPECT_TRUE(left_reported) << s->Describe();
}

TEST(GlobalSearch, DisabledOrInvalid) {
  GlobalSearchOptions o;
  o.steps_sigma = {0.0};
  EXPECT_FALSE(o.Validate().ok());
  o = GlobalSearchOptions();
  o.ambiguity_confidence = 1.0;
  EXPECT_FALSE(o.Validate().ok());
  o = GlobalSearchOptions();
  o.enabled = false;
  RefineResult r;
  auto s = SearchOtherMinima(Simulate(CorridorScenario(0.1), 1)->dataset, RefineOptions(), o, &r);
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->ran);
  EXPECT_NE(s->Describe().find("not run"), std::string::npos);
}

}  // namespace
}  // namespace activecal

// One circle per view (the paper's eqs. 27-30): a disc on the wall, its normal along the
// floor, seen by 4 stations x 6 postures, no points. A view alone cannot
// pose the camera (the rotation about the normal is free) and locates the
// circle twice over; the closed form chooses with the arm's known motion
// (eq. 30, ResolveRoundAmbiguity) and solves every station from the chosen
// centres and normals. One ambiguity stays, the landmark's own symmetry: a
// station half-turned about the vertical through the circle's centre sees
// the same circle. The closed form takes the side the landmark's normal
// points to (FORMAT.md), the search for other minima states the other.
#include <cmath>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "estimation/closed_form/chain_closed_form.h"
#include "estimation/refine/calibration.h"
#include "estimation/simulation/simulate.h"

namespace activecal {
namespace {

// Exact to rounding: the conic fit and the cone's decomposition of 40 exact
// edge points.
constexpr double kExactM = 1e-6, kExactRad = 1e-6;

Scenario OneCircleScenario(double noise_px) {
  auto s = ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/round.yaml");
  EXPECT_TRUE(s.ok()) << s.message();
  Scenario out = s.ok() ? *s : Scenario();
  // The disc on the wall alone (round.yaml's circle 0, normal towards the corridor).
  out.landmark.circles.resize(1);
  out.landmark.spheres.clear();
  out.landmark.points.clear();
  out.landmark.segments.clear();
  out.points = false;
  out.segments = false;
  out.conics = true;
  out.noise_px = noise_px;
  // The intrinsics and the hand-eye known (held below).
  out.nominal_focal_error = 0.0;
  out.nominal_center_error_px = 0.0;
  out.nominal_hand_eye_rot_rad = 0.0;
  out.nominal_hand_eye_trans_m = 0.0;
  return out;
}

Simulation Simulated(double noise_px, uint64_t seed) {
  auto sim = Simulate(OneCircleScenario(noise_px), seed);
  EXPECT_TRUE(sim.ok()) << sim.message();
  return sim.ok() ? *sim : Simulation();
}

void ExpectStations(const std::vector<Rigid3d>& stations, const GroundTruth& truth, double tol_m, double tol_rad,
                    const std::string& what) {
  ASSERT_EQ(stations.size(), truth.planar_stations.size()) << what;
  for (size_t k = 0; k < stations.size(); ++k) {
    const Pose2d p = Rigid3ToPlanar(stations[k]), t = truth.planar_stations[k];
    EXPECT_LT(std::hypot(p.x - t.x, p.y - t.y), tol_m) << what << " station " << k;
    EXPECT_LT(std::abs(std::remainder(p.theta - t.theta, 2 * M_PI)), tol_rad) << what << " station " << k;
  }
}

TEST(OneCirclePerView, ClosedFormExact) {
  const Simulation sim = Simulated(0.0, 1);
  ASSERT_EQ(sim.dataset.observations.size(), 24u);
  for (const Observation& o : sim.dataset.observations) {
    ASSERT_TRUE(o.points.empty());
    ASSERT_EQ(o.conics.size(), 1u);
  }
  auto cf = SolveChainClosedForm(sim.dataset);
  ASSERT_TRUE(cf.ok()) << cf.message();
  ExpectStations(cf->estimate.world_from_base, sim.truth, kExactM, kExactRad, "closed form");
}

// Default options, then the intrinsics and hand-eye held (as
// a user who knows them would): no failure, the refined stations exact, and every
// station's half-turned twin stated as ambiguous (the verdict "Check").
TEST(OneCirclePerView, RefinedExactAndTheSymmetryStated) {
  const Simulation sim = Simulated(0.0, 1);
  for (const bool held : {false, true}) {
    SCOPED_TRACE(held ? "intrinsics and hand-eye held" : "defaults");
    CalibrationOptions options;
    if (held) {
      for (RefineParameter p : {RefineParameter::kFocalLength, RefineParameter::kScaleX,
                                RefineParameter::kPrincipalPoint, RefineParameter::kHandFromCamera}) {
        options.refine.parameters.Set(p, false);
      }
    }
    auto run = CalibrateDataset(sim.dataset, options);
    ASSERT_TRUE(run.ok()) << run.message();
    ASSERT_TRUE(run->closed_form_ok) << run->closed_form_message;
    ExpectStations(run->closed_form_estimate.world_from_base, sim.truth, kExactM, kExactRad, "closed form");
    ExpectStations(run->refine.summary.estimate.world_from_base, sim.truth, kExactM, kExactRad, "refined");
    ASSERT_TRUE(run->search.ran) << run->search.skipped;
    EXPECT_GT(run->search.half_turns, 0);
    std::vector<bool> stated(sim.truth.planar_stations.size(), false);
    for (const AlternativeMinimum& a : run->search.ambiguities) {
      SCOPED_TRACE(a.message);
      ASSERT_GE(a.station, 0);
      ASSERT_LT(a.station, static_cast<int>(stated.size()));
      // The twin: the truth half-turned about the vertical through the circle's centre.
      const Eigen::Vector3d c = sim.dataset.landmark.world_from_landmark * sim.dataset.landmark.circles[0].center;
      const Pose2d t = sim.truth.planar_stations[a.station];
      const Pose2d p = Rigid3ToPlanar(a.estimate.world_from_base[a.station]);
      EXPECT_LT(std::hypot(p.x - (2 * c.x() - t.x), p.y - (2 * c.y() - t.y)), 1e-4);
      EXPECT_LT(std::abs(std::remainder(p.theta - t.theta - M_PI, 2 * M_PI)), 1e-4);
      stated[a.station] = true;
    }
    for (size_t k = 0; k < stated.size(); ++k) EXPECT_TRUE(stated[k]) << "station " << k;
  }
}

// At 0.3 px the same choice holds: the closed form's stations within a few
// centimetres (4 m from a 0.2 m disc), the refinement no further.
TEST(OneCirclePerView, NoisyClosedFormOnTheRightSide) {
  constexpr double kNoisyM = 0.25, kNoisyRad = 0.08;
  for (uint64_t seed : {1u, 2u, 3u}) {
    const Simulation sim = Simulated(0.3, seed);
    auto cf = SolveChainClosedForm(sim.dataset);
    ASSERT_TRUE(cf.ok()) << cf.message();
    ExpectStations(cf->estimate.world_from_base, sim.truth, kNoisyM, kNoisyRad, "closed form seed " + std::to_string(seed));
  }
}

// A horizontal ring instead (round.yaml's circle 1, its normal vertical):
// each station's heading turns the ring into itself, so neither the closed
// form nor the refinement may answer. The calibration is refused, naming
// the stations' free direction; nothing is made up.
TEST(OneCirclePerView, HorizontalRingLeavesTheHeadingFreeAndIsRefused) {
  auto s = ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/round.yaml");
  ASSERT_TRUE(s.ok()) << s.message();
  Scenario scenario = OneCircleScenario(0.0);
  scenario.landmark.circles = {s->landmark.circles[1]};
  auto sim = Simulate(scenario, 1);
  ASSERT_TRUE(sim.ok()) << sim.message();
  EXPECT_FALSE(SolveChainClosedForm(sim->dataset).ok());
  auto run = CalibrateDataset(sim->dataset, CalibrationOptions());
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.message().find("cannot determine stations"), std::string::npos) << run.message();
}

}  // namespace
}  // namespace activecal

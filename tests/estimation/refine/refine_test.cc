// The refinement beyond exact data: observability failures (one test each),
// efficiency against the Cramer-Rao bound, outliers with a robust loss,
// convergence from seeds, covariance against Monte Carlo, seed checks.
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "estimation/refine/cramer_rao.h"
#include "estimation/refine/information.h"
#include "estimation/refine/observability.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/problem.h"
#include "estimation/refine/seeds.h"
#include "estimation/simulation/simulate.h"
#include "tests/estimation/refine/bundle_scene.h"

namespace activecal {
namespace {

using testing::MakeScene;
using testing::Scene;
using testing::SceneSpec;

// Loose efficiency bound asserted in tests (docs/results.md's efficiency figures are measured by
// the larger Monte Carlo: ACTIVECAL_MC_TRIALS=200).
constexpr double kEfficiencyBound = 1.35;
// With 10% gross outliers and a robust loss (docs/results.md's 20%, with room for
// 8 trials' spread: 1.02 here; 200 trials of activecal_experiment
// --outlier_rate=0.1 --loss=cauchy measure 1.08-1.09 on the near scene).
constexpr double kOutlierEfficiencyBound = 1.25;
// "Same minimum" from two seeds.
constexpr double kSameMinimumTolM = 1e-6;

int McTrials(int default_count) {
  const char* env = std::getenv("ACTIVECAL_MC_TRIALS");
  return env ? std::max(1, std::atoi(env)) : default_count;
}

bool MessageNames(const std::string& message, const std::string& name) {
  return message.find(name) != std::string::npos;
}

CalibrationEstimate Truth(const Scene& s) { return EstimateFromTruth(s.dataset, s.truth); }

// --- Observability: one test per named failure ------------------------------

// Every posture differs only in q1, whose axis is the base's vertical: the
// hand-eye rotation about that axis trades off against every station's
// heading (W R_z(q1) C X = W R_z(phi) R_z(q1) R_z(-phi) C X), so it must be
// named and the solve refused.
TEST(BundleObservability, HandEyeRotationSharedAxisIsNamedAndRefused) {
  SceneSpec spec;
  spec.only_first_joint = true;
  const Scene scene = MakeScene(spec);
  RefineOptions options;
  auto result = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(MessageNames(result.message(), "hand_from_camera")) << result.message();
  EXPECT_TRUE(MessageNames(result.message(), "theta")) << result.message();
  std::printf("%s\n", result.message().c_str());
}

TEST(BundleObservability, HandEyeRotationSharedAxisFixedWhenAllowed) {
  SceneSpec spec;
  spec.only_first_joint = true;
  const Scene scene = MakeScene(spec);
  RefineOptions options;
  options.observability.fix_unobservable = true;
  auto result = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_TRUE(result.ok()) << result.message();
  ASSERT_EQ(result->fixed_by_observability.size(), 1u);
  EXPECT_EQ(result->fixed_by_observability[0], RefineParameter::kHandFromCamera);
}

// Every view fronto-parallel to the planar landmark, the camera moved by
// pure translations (no rotation between views, which would fix f through
// the known arm rotations). With depth_jitter 0 all views share one depth and
// (f, depth) -> (s f, s depth) leaves every image unchanged.
Scene FrontoParallelScene(double camera_distance = 1.7, double depth_jitter = 0.0) {
  SceneSpec spec;
  spec.give_base_from_hand = true;
  spec.num_stations = 1;
  Scene scene = MakeScene(spec);
  // Replace the postures by pure lateral moves of a camera looking straight
  // at the wall, and put the station square to the wall.
  Dataset& d = scene.dataset;
  GroundTruth& t = scene.truth;
  t.planar_stations[0] = Pose2d{0.0, -camera_distance - 0.3, M_PI / 2};
  Eigen::Matrix3d base_r_camera;
  base_r_camera.col(2) = Eigen::Vector3d::UnitX();
  base_r_camera.col(0) = -Eigen::Vector3d::UnitY();
  base_r_camera.col(1) = -Eigen::Vector3d::UnitZ();
  const Rigid3d base_from_camera_home(base_r_camera, Eigen::Vector3d(0.3, 0.0, 0.9));
  // Landmark height = camera height.
  d.landmark.world_from_landmark.translation.z() = 0.9;
  const Camera camera = t.camera;
  d.observations.clear();
  scene.world_from_camera.clear();
  const double lateral[][3] = {{0, 0, 0},      {0.2, 0.05, 1},  {-0.15, 0.1, -1},
                                {0.1, -0.12, 0.5}, {-0.2, -0.05, -0.5}};
  for (const auto& l : lateral) {
    const Rigid3d base_from_camera(
        base_r_camera,
        base_from_camera_home.translation + Eigen::Vector3d(depth_jitter * l[2], l[0], l[1]));
    Observation o;
    o.station = 0;
    o.base_from_hand = base_from_camera * t.hand_from_camera.Inverse();
    const Rigid3d wc = PlanarToRigid3(t.planar_stations[0]) * base_from_camera;
    const Rigid3d cl = wc.Inverse() * d.landmark.world_from_landmark;
    for (size_t i = 0; i < d.landmark.points.size(); ++i) {
      Eigen::Vector2d uv;
      EXPECT_TRUE(camera.Project(cl * d.landmark.points[i], &uv));
      o.points.push_back(PointObservation{static_cast<int>(i), uv});
    }
    d.observations.push_back(o);
    scene.world_from_camera.push_back(wc);
  }
  d.stations[0].odometry = t.planar_stations[0];
  return scene;
}

TEST(BundleObservability, FocalLengthFrontoParallelIsNamedAndRefused) {
  const Scene scene = FrontoParallelScene();
  RefineOptions options;
  // The hand-eye is known here (a pure translation family also leaves it
  // open); the question is f.
  options.parameters.Set(RefineParameter::kHandFromCamera, false);
  auto result = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(MessageNames(result.message(), "focal_length")) << result.message();
  std::printf("%s\n", result.message().c_str());
}

TEST(BundleObservability, FocalLengthFrontoParallelFixedWhenAllowed) {
  const Scene scene = FrontoParallelScene();
  RefineOptions options;
  options.parameters.Set(RefineParameter::kHandFromCamera, false);
  options.observability.fix_unobservable = true;
  auto result = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_TRUE(result.ok()) << result.message();
  ASSERT_FALSE(result->fixed_by_observability.empty());
  EXPECT_EQ(result->fixed_by_observability[0], RefineParameter::kFocalLength);
}

// Far (12 m) and fronto-parallel, the camera translated by up to +-10 cm in
// depth between views: not exactly degenerate, but f is determined only to
// tens of percent at 1 px, so the sigma bound names it.
TEST(BundleObservability, FocalLengthFarViewsNamedBySigmaBound) {
  const Scene scene = FrontoParallelScene(12.0, 0.1);
  RefineOptions options;
  options.parameters.Set(RefineParameter::kHandFromCamera, false);
  auto bp = BuildProblem(scene.dataset, Truth(scene), options);
  ASSERT_TRUE(bp.ok()) << bp.message();
  auto info = ComputeInformation(bp->get());
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->rank, info->num_columns);  // full rank: only the sigma bound can tell
  auto result = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(MessageNames(result.message(), "focal_length")) << result.message();
  EXPECT_TRUE(MessageNames(result.message(), "predicted sigma")) << result.message();
  std::printf("%s\n", result.message().c_str());
}

// Freeing the landmark opens the gauge (the whole scene can move in the
// floor plane): named.
TEST(BundleObservability, FreeLandmarkGaugeIsNamed) {
  const Scene scene = MakeScene(SceneSpec{});
  RefineOptions options;
  options.parameters.Set(RefineParameter::kLandmark, true);
  auto result = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(MessageNames(result.message(), "landmark")) << result.message();
}

// A well-posed scene passes with full rank.
TEST(BundleObservability, WellPosedSceneHasFullRank) {
  const Scene scene = MakeScene(SceneSpec{});
  auto bp = BuildProblem(scene.dataset, Truth(scene), RefineOptions{});
  ASSERT_TRUE(bp.ok());
  auto report = AnalyzeObservability(bp->get());
  ASSERT_TRUE(report.ok());
  EXPECT_TRUE(report->ok()) << report->message;
  EXPECT_EQ(report->information.rank, report->information.num_columns);
  EXPECT_GT(report->information.condition, 1.0);
  std::printf("well-posed: %d columns, condition %.3g\n", report->information.num_columns,
              report->information.condition);
}

// --- Seeds ---------------------------------------------------------------

TEST(BundleSeeds, BadSeedIsRejectedWithAReason) {
  const Scene scene = MakeScene(SceneSpec{});
  CalibrationEstimate behind = Truth(scene);
  for (Rigid3d& w : behind.world_from_base) {
    Pose2d p = Rigid3ToPlanar(w);
    p.theta += M_PI;  // looking away from the landmark
    w = PlanarToRigid3(p);
  }
  CalibrationEstimate nan = Truth(scene);
  nan.camera.focal_length = std::numeric_limits<double>::quiet_NaN();
  auto only_bad = Refine(scene.dataset, {NamedSeed{"behind", behind}, NamedSeed{"nan", nan}},
                         RefineOptions{});
  ASSERT_FALSE(only_bad.ok());
  EXPECT_TRUE(MessageNames(only_bad.message(), "behind: the seed does not evaluate"))
      << only_bad.message();
  EXPECT_TRUE(MessageNames(only_bad.message(), "nan: seed camera is not finite"))
      << only_bad.message();
  // With a good candidate too, the good one is used and the bad ones listed.
  auto mixed = Refine(scene.dataset, {NamedSeed{"behind", behind}, NamedSeed{"truth", Truth(scene)}},
                      RefineOptions{});
  ASSERT_TRUE(mixed.ok()) << mixed.message();
  EXPECT_EQ(mixed->seed, "truth");
  EXPECT_EQ(mixed->rejected_seeds.size(), 1u);
}

TEST(BundleSeeds, LowestCostSeedIsChosen) {
  SceneSpec spec;
  spec.noise_px = 0.5;
  const Scene scene = MakeScene(spec);
  std::vector<std::string> unavailable;
  std::vector<NamedSeed> seeds = DatasetSeeds(scene.dataset, &unavailable);
  ASSERT_EQ(seeds.size(), 2u);
  auto result = Refine(scene.dataset, seeds, RefineOptions{});
  ASSERT_TRUE(result.ok()) << result.message();
  double best = 1e300;
  for (const auto& [name, cost] : result->seed_costs) best = std::min(best, cost);
  for (const auto& [name, cost] : result->seed_costs) {
    if (name == result->seed) {
      EXPECT_EQ(cost, best);
    }
  }
}

TEST(BundleOptions, ValidateAndParse) {
  RefineOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.measurement.sigma_px = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o = RefineOptions{};
  o.priors.odometry_sigma_xy_m = 0.1;  // theta sigma missing
  EXPECT_FALSE(o.Validate().ok());
  ParameterSelection sel;
  EXPECT_TRUE(sel.Apply("distortion, joint_offsets", true).ok());
  EXPECT_TRUE(sel.IsFree(RefineParameter::kDistortion));
  const Status bad = sel.Apply("focal_lenght", false);
  EXPECT_FALSE(bad.ok());
  EXPECT_TRUE(MessageNames(bad.message(), "focal_lenght"));
  EXPECT_FALSE(ParseLossType("l2").ok());
  EXPECT_EQ(*ParseLossType("tukey"), LossType::kTukey);
}

// --- Statistics -------------------------------------------------------------

struct McResult {
  double refined_rmse_m = 0, crlb_m = 0, seed_rmse_m = 0, heading_rmse = 0, crlb_heading = 0;
  int trials = 0;
};

// Monte Carlo over the simulator's scenario at a noise level.
McResult RunMonteCarlo(const std::string& scenario_name, double noise_px, int trials,
                       double outlier_rate, LossType loss, std::vector<OutlierReport>* outliers,
                       int* outliers_flagged_correctly = nullptr, int* outliers_total = nullptr) {
  auto scenario = ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/" +
                               scenario_name + ".yaml");
  EXPECT_TRUE(scenario.ok()) << scenario.message();
  McResult r;
  if (!scenario.ok()) return r;
  scenario->noise_px = noise_px;
  scenario->outlier_rate = outlier_rate;
  double se = 0, crlb = 0, seed_se = 0, he = 0, crlb_h = 0;
  int n = 0;
  for (int t = 0; t < trials; ++t) {
    auto sim = Simulate(*scenario, 1000 + t);
    EXPECT_TRUE(sim.ok()) << sim.message();
    if (!sim.ok()) continue;
    RefineOptions options;
    options.measurement.sigma_px = noise_px;
    options.driver.compute_covariance = false;
    if (loss != LossType::kNone) options.measurement.SetAllLosses(loss, 3.0 * noise_px);
    auto bound = ComputeCramerRaoBound(sim->dataset, sim->truth, options);
    EXPECT_TRUE(bound.ok()) << bound.message();
    std::vector<std::string> unavailable;
    auto result = Refine(sim->dataset, DatasetSeeds(sim->dataset, &unavailable), options);
    EXPECT_TRUE(result.ok()) << result.message();
    if (!bound.ok() || !result.ok()) continue;
    std::vector<std::string> u2;
    const auto seeds = DatasetSeeds(sim->dataset, &u2);
    const CalibrationEstimate* seed = nullptr;
    for (const auto& s : seeds) if (s.name == result->seed) seed = &s.estimate;
    for (size_t k = 0; k < sim->truth.planar_stations.size(); ++k) {
      const Pose2d p = Rigid3ToPlanar(result->summary.estimate.world_from_base[k]);
      const Pose2d& g = sim->truth.planar_stations[k];
      se += std::pow(p.x - g.x, 2) + std::pow(p.y - g.y, 2);
      he += std::pow(WrapAngle(p.theta - g.theta), 2);
      crlb += std::pow(bound->station_position_sigma_m[k], 2);
      crlb_h += std::pow(bound->station_heading_sigma_rad[k], 2);
      if (seed) {
        const Pose2d q = Rigid3ToPlanar(seed->world_from_base[k]);
        seed_se += std::pow(q.x - g.x, 2) + std::pow(q.y - g.y, 2);
      }
      ++n;
    }
    if (outliers) {
      for (const OutlierReport& o : result->summary.outliers) outliers->push_back(o);
    }
    if (outliers_total) {
      for (const auto& o : sim->outliers) {
        ++*outliers_total;
        const std::string label = o.kind + " " + std::to_string(o.index);
        for (const OutlierReport& f : result->summary.outliers) {
          if (f.observation == o.observation && f.feature == label) {
            ++*outliers_flagged_correctly;
            break;
          }
        }
      }
    }
    ++r.trials;
  }
  if (n == 0) return r;
  r.refined_rmse_m = std::sqrt(se / n);
  r.crlb_m = std::sqrt(crlb / n);
  r.seed_rmse_m = std::sqrt(seed_se / n);
  r.heading_rmse = std::sqrt(he / n);
  r.crlb_heading = std::sqrt(crlb_h / n);
  return r;
}

void PrintMc(const char* name, double noise, const McResult& r) {
  std::printf("MC %-8s %.2f px, %3d trials: refined RMSE %.4g m, sqrt(CRLB) %.4g m, "
              "efficiency %.3f; heading %.3g rad vs %.3g; seed RMSE %.4g m\n",
              name, noise, r.trials, r.refined_rmse_m, r.crlb_m, r.refined_rmse_m / r.crlb_m,
              r.heading_rmse, r.crlb_heading, r.seed_rmse_m);
}

TEST(BundleEfficiency, NearScenarioWithinLooseBoundOfCrlb) {
  for (double noise : {0.1, 1.0}) {
    const McResult r = RunMonteCarlo("near", noise, McTrials(10), 0.0, LossType::kNone, nullptr);
    PrintMc("near", noise, r);
    ASSERT_GT(r.trials, 0);
    EXPECT_LT(r.refined_rmse_m / r.crlb_m, kEfficiencyBound);
    EXPECT_LT(r.refined_rmse_m, r.seed_rmse_m);
  }
}

TEST(BundleEfficiency, CorridorScenarioWithinLooseBoundOfCrlb) {
  for (double noise : {0.1, 1.0}) {
    const McResult r = RunMonteCarlo("corridor", noise, McTrials(6), 0.0, LossType::kNone, nullptr);
    PrintMc("corridor", noise, r);
    ASSERT_GT(r.trials, 0);
    // At 1 px the corridor is not asserted: the landmark spans 20-70 px and
    // the cost has several minima; the refinement reaches the lowest one
    // (activecal_experiment --convergence: 200 of 200 at or below the
    // truth-seeded minimum), but that maximum-likelihood answer has heavy
    // tails (RMSE 1.41 x sqrt(CRLB) over 200 trials, median below it).
    if (noise < 0.5) {
      EXPECT_LT(r.refined_rmse_m / r.crlb_m, kEfficiencyBound);
    }
  }
}

TEST(BundleOutliers, TenPercentGrossOutliersWithRobustLoss) {
  std::vector<OutlierReport> outliers;
  int flagged = 0, total = 0;
  const McResult r = RunMonteCarlo("near", 0.5, McTrials(8), 0.10, LossType::kCauchy, &outliers,
                                   &flagged, &total);
  PrintMc("near+10%", 0.5, r);
  std::printf("outliers: %d of %d injected flagged; %zu listed\n", flagged, total, outliers.size());
  ASSERT_GT(r.trials, 0);
  EXPECT_LT(r.refined_rmse_m / r.crlb_m, kOutlierEfficiencyBound);
  ASSERT_GT(total, 0);
  EXPECT_GT(flagged, 0.8 * total);
}

// From perturbed seeds (up to 0.3 m, 0.1 rad, 9% in f) the solve reaches
// the minimum found from the truth: every station within kNoiseFloorSigmas of
// its standard deviation (the solver stops at the noise floor,
// SolverOptions::function_tolerance) or kSameMinimumTolM, whichever is larger.
constexpr double kNoiseFloorSigmas = 1e-3;
TEST(BundleConvergence, FromPerturbedSeedsReachesTheMinimumFromTruth) {
  SceneSpec spec;
  spec.noise_px = 0.5;
  spec.segments = true;
  const Scene scene = MakeScene(spec);
  RefineOptions options;
  options.measurement.sigma_px = 0.5;
  auto from_truth = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_TRUE(from_truth.ok()) << from_truth.message();
  ASSERT_TRUE(from_truth->summary.has_covariance) << from_truth->summary.covariance_message;
  std::vector<double> tolerance_m;
  for (const Eigen::MatrixXd& c : from_truth->summary.station_covariance) {
    // Planar: (x, y, theta); spatial: (rotation, translation).
    const double variance = c.rows() == 3 ? c.topLeftCorner<2, 2>().trace() : c.bottomRightCorner<3, 3>().trace();
    tolerance_m.push_back(std::max(kSameMinimumTolM, kNoiseFloorSigmas * std::sqrt(variance)));
  }
  options.driver.compute_covariance = false;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int trials = McTrials(30);
  int reached = 0;
  for (int t = 0; t < trials; ++t) {
    CalibrationEstimate e = Truth(scene);
    e.camera.focal_length *= 1.0 + 0.09 * u(rng);
    e.camera.cx += 10 * u(rng);
    e.hand_from_camera = e.hand_from_camera *
                         Rigid3d::FromAngleAxis(0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                                                0.03 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    for (Rigid3d& w : e.world_from_base) {
      Pose2d p = Rigid3ToPlanar(w);
      p.x += 0.3 * u(rng);
      p.y += 0.3 * u(rng);
      p.theta += 0.1 * u(rng);
      w = PlanarToRigid3(p);
    }
    auto r = Refine(scene.dataset, {NamedSeed{"perturbed", e}}, options);
    if (!r.ok()) continue;
    bool same = true;
    for (size_t k = 0; k < e.world_from_base.size(); ++k) {
      same = same && (r->summary.estimate.world_from_base[k].translation -
                      from_truth->summary.estimate.world_from_base[k].translation)
                             .norm() < tolerance_m[k];
    }
    reached += same;
  }
  std::printf("convergence: %d of %d perturbed seeds reached the minimum from the truth\n", reached,
              trials);
  EXPECT_EQ(reached, trials);
}

constexpr double kCovarianceRoundingRel = 1e-10;
// The driver: several seeds, one of them far off (every station 2 m and
// 0.6 rad away), solved on 1 and on 3 threads give bit-identical results,
// the same winner and the same abandoned seeds; the covariance is the
// winner's, equal to rounding.
TEST(BundleDriver, SeedsGiveTheSameResultOnAnyThreadCount) {
  SceneSpec spec;
  spec.noise_px = 0.5;
  spec.segments = true;
  const Scene scene = MakeScene(spec);
  std::vector<NamedSeed> seeds;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 4; ++k) {
    CalibrationEstimate e = Truth(scene);
    const double scale = k == 3 ? 1.0 : 0.1 * k;
    e.camera.focal_length *= 1.0 + 0.05 * scale * u(rng);
    for (Rigid3d& w : e.world_from_base) {
      Pose2d p = Rigid3ToPlanar(w);
      p.x += 2.0 * scale * u(rng);
      p.y += 2.0 * scale * u(rng);
      p.theta += 0.6 * scale * u(rng);
      w = PlanarToRigid3(p);
    }
    seeds.push_back(NamedSeed{"seed" + std::to_string(k), e});
  }
  RefineOptions options;
  options.measurement.sigma_px = 0.5;
  options.solver.threads = 1;
  auto one = Refine(scene.dataset, seeds, options);
  options.solver.threads = 3;
  auto three = Refine(scene.dataset, seeds, options);
  ASSERT_TRUE(one.ok()) << one.message();
  ASSERT_TRUE(three.ok()) << three.message();
  EXPECT_EQ(one->seed, three->seed);
  EXPECT_EQ(one->abandoned_seeds, three->abandoned_seeds);
  EXPECT_EQ(one->summary.final_cost, three->summary.final_cost);
  EXPECT_EQ(one->summary.iterations, three->summary.iterations);
  for (size_t k = 0; k < one->summary.estimate.world_from_base.size(); ++k) {
    EXPECT_EQ(one->summary.estimate.world_from_base[k].translation,
              three->summary.estimate.world_from_base[k].translation);
  }
  ASSERT_TRUE(one->summary.has_covariance);
  ASSERT_TRUE(three->summary.has_covariance);
  // The covariance's sparse QR runs through the BLAS, whose own blocking
  // may reorder sums from one call to the next: equal to rounding.
  ASSERT_EQ(one->summary.column_sigmas.size(), three->summary.column_sigmas.size());
  for (Eigen::Index k = 0; k < one->summary.column_sigmas.size(); ++k) {
    EXPECT_NEAR(one->summary.column_sigmas[k], three->summary.column_sigmas[k],
                kCovarianceRoundingRel * one->summary.column_sigmas[k]);
  }
  for (const std::string& a : one->abandoned_seeds) std::printf("abandoned: %s\n", a.c_str());
  EXPECT_FALSE(one->summary.abandoned);
}

// The covariance of the stations (ceres::Covariance) agrees with the
// Cramer-Rao bound at the solution's neighbourhood, and both are in m / rad.
TEST(BundleCovariance, StationCovarianceMatchesInformation) {
  SceneSpec spec;
  spec.noise_px = 0.5;
  const Scene scene = MakeScene(spec);
  RefineOptions options;
  options.measurement.sigma_px = 0.5;
  auto r = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_TRUE(r->summary.has_covariance) << r->summary.covariance_message;
  auto bound = ComputeCramerRaoBound(scene.dataset, scene.truth, options);
  ASSERT_TRUE(bound.ok());
  for (size_t k = 0; k < scene.dataset.stations.size(); ++k) {
    const Eigen::MatrixXd& c = r->summary.station_covariance[k];
    ASSERT_EQ(c.rows(), 3);
    const Eigen::MatrixXd& b = bound->information.station_covariance[k];
    // Evaluated at the estimate vs at the truth: equal to a few percent.
    EXPECT_NEAR(std::sqrt(c(0, 0)), std::sqrt(b(0, 0)), 0.05 * std::sqrt(b(0, 0)));
    EXPECT_NEAR(std::sqrt(c(2, 2)), std::sqrt(b(2, 2)), 0.05 * std::sqrt(b(2, 2)));
  }
}

// The scene with its bases made spatial (full SE(3) each), on the floor.
Scene SpatialScene(const SceneSpec& spec) {
  Scene scene = MakeScene(spec);
  scene.dataset.robot.model.base = BaseType::kSpatial;
  scene.truth.base = BaseType::kSpatial;
  scene.truth.spatial_stations.clear();
  for (size_t k = 0; k < scene.dataset.stations.size(); ++k) {
    const Rigid3d pose = PlanarToRigid3(scene.truth.planar_stations[k]);
    scene.truth.spatial_stations.push_back(pose);
    scene.dataset.stations[k].odometry.reset();
    scene.dataset.stations[k].world_from_base = pose;
  }
  return scene;
}

// Floor prior on spatial bases: exact data on a level floor still give the
// truth; with noise the prior holds each base's height and tilt within its
// sigmas, where without it they are only as good as the images make them.
TEST(BundlePriors, FloorPriorHoldsSpatialBasesNearTheFloor) {
  constexpr double kFloorSigmaM = 0.005, kFloorSigmaRad = 0.002;
  SceneSpec spec;
  const Scene exact = SpatialScene(spec);
  RefineOptions options;
  options.priors.floor_sigma_m = kFloorSigmaM;
  options.priors.floor_sigma_rad = kFloorSigmaRad;
  auto r = Refine(exact.dataset, {NamedSeed{"truth", Truth(exact)}}, options);
  ASSERT_TRUE(r.ok()) << r.message();
  for (size_t k = 0; k < exact.dataset.stations.size(); ++k)
    EXPECT_LT((r->summary.estimate.world_from_base[k].translation - exact.truth.spatial_stations[k].translation).norm(),
              1e-8);

  spec.noise_px = 1.0;
  const Scene noisy = SpatialScene(spec);
  options.measurement.sigma_px = 1.0;
  auto with = Refine(noisy.dataset, {NamedSeed{"truth", Truth(noisy)}}, options);
  RefineOptions free = options;
  free.priors.floor_sigma_m = free.priors.floor_sigma_rad = 0.0;
  auto without = Refine(noisy.dataset, {NamedSeed{"truth", Truth(noisy)}}, free);
  ASSERT_TRUE(with.ok()) << with.message();
  ASSERT_TRUE(without.ok()) << without.message();
  ASSERT_TRUE(with->summary.has_covariance && without->summary.has_covariance);
  for (size_t k = 0; k < noisy.dataset.stations.size(); ++k) {
    // Tangent covariance order: rotation (3), translation (3).
    const Eigen::MatrixXd& a = with->summary.station_covariance[k];
    const Eigen::MatrixXd& b = without->summary.station_covariance[k];
    ASSERT_EQ(a.rows(), 6);
    EXPECT_LT(std::sqrt(a(5, 5)), kFloorSigmaM);
    EXPECT_LT(std::sqrt(a(5, 5)), std::sqrt(b(5, 5)));
    EXPECT_LT(std::sqrt(a(0, 0)), std::sqrt(b(0, 0)));
    EXPECT_LT(std::abs(with->summary.estimate.world_from_base[k].translation.z()), 4.0 * kFloorSigmaM);
  }
  RefineOptions bad;
  bad.priors.floor_sigma_m = 0.01;  // the tilt sigma missing
  EXPECT_FALSE(bad.Validate().ok());
}

// Odometry prior and joint offsets: the problem accepts them and exact data
// still give the truth.
TEST(BundlePriors, OdometryPriorAndJointOffsetsOnExactData) {
  SceneSpec spec;
  const Scene scene = MakeScene(spec);
  RefineOptions options;
  options.priors.odometry_sigma_xy_m = 10.0;  // weak: exact data dominate
  options.priors.odometry_sigma_theta_rad = 10.0;
  options.parameters.Set(RefineParameter::kJointOffsets, true);
  options.priors.joint_offset_sigma_rad = 1e6;
  options.priors.joint_sigma_rad = 1e-9;  // joints as (tightly held) blocks
  options.observability.fix_unobservable = true;
  options.driver.compute_covariance = false;
  auto r = Refine(scene.dataset, {NamedSeed{"truth", Truth(scene)}}, options);
  ASSERT_TRUE(r.ok()) << r.message();
  for (size_t k = 0; k < scene.dataset.stations.size(); ++k) {
    const Pose2d p = Rigid3ToPlanar(r->summary.estimate.world_from_base[k]);
    // The odometry prior pulls by (odometry error / 10 m)^2: micrometres.
    EXPECT_NEAR(p.x, scene.truth.planar_stations[k].x, 1e-3);
    EXPECT_NEAR(p.y, scene.truth.planar_stations[k].y, 1e-3);
  }
}

}  // namespace
}  // namespace activecal

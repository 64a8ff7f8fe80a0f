// The posture planner (estimation/planning/posture_planner.h) and the closed loop
// (estimation/planning/posture_loop.h) on the corridor scenario.
#include "estimation/planning/posture_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/refine/information.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/seeds.h"
#include "estimation/planning/posture_loop.h"
#include "estimation/simulation/posture_sampling.h"
#include "estimation/simulation/simulate.h"

namespace activecal {
namespace {

// The planner's accuracy bound: predicted sigma within 10 % of the
// refinement's (median over trials).
constexpr double kPredictionTolerance = 0.10;
// The same information built two ways (dense Schur here, the refinement's
// block elimination in ComputeInformation): equal to rounding.
constexpr double kSameInformationRelative = 1e-6;
// Few trials in ctest; DISABLED_PlannedVsRandomCorridor runs the 100 of docs/results.md.
constexpr int kPredictionTrials = 5;
constexpr int kLoopTrials = 2;

Scenario Corridor() {
  auto s = ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/corridor.yaml");
  EXPECT_TRUE(s.ok()) << s.message();
  return s.ok() ? s.value() : Scenario();
}

// The corridor with fewer postures per station: quick to refine.
Simulation SimulateCorridor(uint64_t seed, int postures) {
  Scenario s = Corridor();
  s.postures_per_station = postures;
  auto sim = Simulate(s, seed);
  EXPECT_TRUE(sim.ok()) << sim.message();
  return sim.ok() ? std::move(sim).value() : Simulation();
}

PosturePlannerOptions SmallPlan(int candidates, uint64_t seed) {
  PosturePlannerOptions o;
  o.num_candidates = candidates;
  o.seed = seed;
  o.refine.measurement.sigma_px = 0.3;  // the corridor's noise
  return o;
}

double RelativeDifference(double a, double b) { return std::abs(a - b) / std::abs(b); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? std::nan("") : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

TEST(PosturePlanner, RankingIsDeterministicForASeed) {
  const Simulation sim = SimulateCorridor(3, 3);
  const CalibrationEstimate truth = EstimateFromTruth(sim.dataset, sim.truth);
  auto a = PlanNextPosture(sim.dataset, truth, 1, SmallPlan(12, 5));
  auto b = PlanNextPosture(sim.dataset, truth, 1, SmallPlan(12, 5));
  auto c = PlanNextPosture(sim.dataset, truth, 1, SmallPlan(12, 6));
  ASSERT_TRUE(a.ok()) << a.message();
  ASSERT_TRUE(b.ok() && c.ok());
  ASSERT_EQ(a->ranked.size(), 12u);
  ASSERT_EQ(b->ranked.size(), a->ranked.size());
  for (size_t i = 0; i < a->ranked.size(); ++i) {
    EXPECT_EQ(a->ranked[i].draw, b->ranked[i].draw);
    EXPECT_EQ(a->ranked[i].joints, b->ranked[i].joints);
    EXPECT_EQ(a->ranked[i].criterion_value, b->ranked[i].criterion_value);
    if (i > 0) {
      EXPECT_LE(a->ranked[i - 1].criterion_value, a->ranked[i].criterion_value);
    }
    // Adding an image never loses information.
    EXPECT_LE(a->ranked[i].criterion_value, a->current_criterion * (1.0 + 1e-9));
  }
  EXPECT_NE(a->ranked.front().joints, c->ranked.front().joints) << "another seed, other candidates";
}

TEST(PosturePlanner, CriteriaRankByTheirOwnValue) {
  const Simulation sim = SimulateCorridor(4, 3);
  const CalibrationEstimate truth = EstimateFromTruth(sim.dataset, sim.truth);
  for (PostureCriterion criterion :
       {PostureCriterion::kTraceXy, PostureCriterion::kDet, PostureCriterion::kHeading}) {
    PosturePlannerOptions o = SmallPlan(10, 2);
    o.criterion = criterion;
    auto plan = PlanNextPosture(sim.dataset, truth, 0, o);
    ASSERT_TRUE(plan.ok()) << plan.message();
    for (const PostureCandidate& c : plan->ranked) {
      EXPECT_DOUBLE_EQ(c.criterion_value, CriterionValue(criterion, c.predicted.covariance));
      EXPECT_LE(plan->ranked.front().criterion_value, c.criterion_value);
    }
  }
  const Eigen::Matrix3d diagonal = Eigen::Vector3d(1, 4, 9).asDiagonal();
  EXPECT_DOUBLE_EQ(CriterionValue(PostureCriterion::kHeading, diagonal), 3.0);
  EXPECT_DOUBLE_EQ(CriterionValue(PostureCriterion::kTraceXy, diagonal), 5.0);
  EXPECT_DOUBLE_EQ(CriterionValue(PostureCriterion::kDet, diagonal), 36.0);
  EXPECT_FALSE(ParsePostureCriterion("trace").ok());
  EXPECT_EQ(*ParsePostureCriterion("det"), PostureCriterion::kDet);
}

TEST(PosturePlanner, ProposesOnlyPosturesWithinLimitsAndInView) {
  Simulation sim = SimulateCorridor(5, 3);
  // Tight limits on the shoulder and elbow: many draws are steered onto them.
  std::vector<DhJoint> joints = sim.dataset.robot.model.arm.joints();
  joints[1].min_angle = 0.2;
  joints[1].max_angle = 0.9;
  joints[2].min_angle = -1.2;
  joints[2].max_angle = -0.3;
  sim.dataset.robot.model.arm = DhArm(joints);
  const CalibrationEstimate truth = EstimateFromTruth(sim.dataset, sim.truth);
  PosturePlannerOptions o = SmallPlan(20, 9);
  o.border_px = 40.0;  // a strict border: more draws fall out of view
  auto plan = PlanNextPosture(sim.dataset, truth, 2, o);
  ASSERT_TRUE(plan.ok()) << plan.message();
  EXPECT_GT(plan->rejected_not_in_view + plan->rejected_limits, 0) << "the test must reject some";
  EXPECT_EQ(plan->draws, static_cast<int>(plan->ranked.size()) + plan->rejected_not_in_view +
                             plan->rejected_limits);
  RobotModel robot = sim.dataset.robot.model;
  robot.hand_from_camera = truth.hand_from_camera;
  Camera camera = truth.camera;
  for (const PostureCandidate& c : plan->ranked) {
    EXPECT_TRUE(sim.dataset.robot.model.arm.WithinLimits(c.joints)) << c.joints.transpose();
    // Independently of the planner: every landmark point inside the border.
    const Rigid3d world_from_camera =
        WorldFromCamera(truth.world_from_base[2], BaseFromHand(robot, c.joints), robot.hand_from_camera);
    const Rigid3d camera_from_landmark =
        world_from_camera.Inverse() * sim.dataset.landmark.world_from_landmark;
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (const Eigen::Vector3d& p : sim.dataset.landmark.points) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(camera.Project(camera_from_landmark * p, &uv));
      EXPECT_TRUE(camera.InImage(uv, o.border_px)) << uv.transpose();
      lo = lo.cwiseMin(uv);
      hi = hi.cwiseMax(uv);
    }
    EXPECT_GE((hi - lo).maxCoeff(), o.min_extent_px);
  }
}

// Why planning gains less than 2x on the corridor (docs/results.md, active calibration): the
// corridor arm pitches every joint but the shoulder yaw in one vertical
// plane, so a camera steered at the landmark lies in the vertical plane
// through the shoulder and the landmark (within the hand-eye offset and the
// aim jitter) and cannot view it from beside. The wrist-yaw variant
// (datasets/scenarios/corridor_wrist_yaw.yaml) can, by +-0.5 m, and there
// the best candidate carries more information against the median one.
struct CandidateSpread {
  double max_abs_offset_m = 0.0;  // from the shoulder-landmark vertical plane
  double offset_range_m = 0.0;    // max - min of the signed offset
  double best_over_median_information = 0.0;
};

CandidateSpread SpreadOfCandidates(const std::string& scenario_file) {
  auto scenario = ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/" + scenario_file);
  EXPECT_TRUE(scenario.ok()) << scenario.message();
  if (!scenario.ok()) return {};
  Scenario sc = *scenario;
  sc.postures_per_station = 2;
  auto sim = Simulate(sc, 1);
  EXPECT_TRUE(sim.ok()) << sim.message();
  if (!sim.ok()) return {};
  const CalibrationEstimate truth = EstimateFromTruth(sim->dataset, sim->truth);
  auto plan = PlanNextPosture(sim->dataset, truth, 0, SmallPlan(200, 3));
  EXPECT_TRUE(plan.ok()) << plan.message();
  if (!plan.ok()) return {};
  const Rigid3d base_from_world = truth.world_from_base[0].Inverse();
  const Eigen::Vector3d shoulder = sim->dataset.robot.model.base_from_arm.translation;
  const Eigen::Vector3d to_landmark = base_from_world * truth.world_from_landmark.translation - shoulder;
  const Eigen::Vector3d normal = Eigen::Vector3d::UnitZ().cross(to_landmark).normalized();
  CandidateSpread spread;
  double lo = 1e9, hi = -1e9;
  std::vector<double> information;  // added by each candidate, 1 / sigma^2 units
  const double current = plan->current.sigma_position;
  for (const PostureCandidate& c : plan->ranked) {
    const double offset = normal.dot(base_from_world * c.world_from_camera.translation - shoulder);
    lo = std::min(lo, offset);
    hi = std::max(hi, offset);
    spread.max_abs_offset_m = std::max(spread.max_abs_offset_m, std::abs(offset));
    const double sigma = c.predicted.sigma_position;
    information.push_back(1.0 / (sigma * sigma) - 1.0 / (current * current));
  }
  spread.offset_range_m = hi - lo;
  spread.best_over_median_information =
      *std::max_element(information.begin(), information.end()) / Median(information);
  return spread;
}

TEST(PosturePlanner, CorridorArmCannotViewTheLandmarkFromBeside) {
  const CandidateSpread corridor = SpreadOfCandidates("corridor.yaml");
  const CandidateSpread wrist = SpreadOfCandidates("corridor_wrist_yaw.yaml");
  std::printf("camera offset from the shoulder-landmark plane over 200 candidates: corridor max %.3f m "
              "(range %.3f m), wrist yaw range %.3f m; best / median added information: %.2f, %.2f\n",
              corridor.max_abs_offset_m, corridor.offset_range_m, wrist.offset_range_m,
              corridor.best_over_median_information, wrist.best_over_median_information);
  EXPECT_LT(corridor.max_abs_offset_m, 0.15);
  EXPECT_GT(wrist.offset_range_m, 0.6);
  EXPECT_GT(wrist.best_over_median_information, corridor.best_over_median_information);
}

// The local search (search_rounds) starts from the plain ranking of the same
// seed, so its best is never worse; every posture it adds is within the
// limits and has the landmark in view (as the estimate predicts); the same
// seed gives the same ranking.
TEST(PosturePlanner, LocalSearchOnlyImprovesAndKeepsPosturesValid) {
  const Simulation sim = SimulateCorridor(6, 3);
  const CalibrationEstimate truth = EstimateFromTruth(sim.dataset, sim.truth);
  const PosturePlannerOptions plain_options = SmallPlan(10, 4);
  PosturePlannerOptions search_options = plain_options;
  search_options.search_rounds = 2;
  search_options.search_keep = 3;
  auto plain = PlanNextPosture(sim.dataset, truth, 0, plain_options);
  auto searched = PlanNextPosture(sim.dataset, truth, 0, search_options);
  auto again = PlanNextPosture(sim.dataset, truth, 0, search_options);
  ASSERT_TRUE(plain.ok()) << plain.message();
  ASSERT_TRUE(searched.ok()) << searched.message();
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(searched->ranked.size(), 30u);  // 10 drawn, 10 more per round
  EXPECT_LE(searched->ranked.front().criterion_value, plain->ranked.front().criterion_value);
  EXPECT_EQ(searched->draws, static_cast<int>(searched->ranked.size()) +
                                 searched->rejected_not_in_view + searched->rejected_limits);
  RobotModel robot = sim.dataset.robot.model;
  robot.hand_from_camera = truth.hand_from_camera;
  Camera camera = truth.camera;
  camera.width = sim.dataset.camera.width;
  camera.height = sim.dataset.camera.height;
  LandmarkSection landmark = sim.dataset.landmark;
  landmark.world_from_landmark = truth.world_from_landmark;
  ASSERT_EQ(again->ranked.size(), searched->ranked.size());
  for (size_t i = 0; i < searched->ranked.size(); ++i) {
    const PostureCandidate& c = searched->ranked[i];
    EXPECT_EQ(c.joints, again->ranked[i].joints) << "same seed, same ranking";
    EXPECT_TRUE(sim.dataset.robot.model.arm.WithinLimits(c.joints)) << c.joints.transpose();
    EXPECT_EQ(CheckPosture(robot, truth.world_from_base[0], camera, landmark, search_options.border_px,
                           search_options.min_extent_px, c.joints)
                  .check,
              PostureCheck::kAccepted);
    if (i > 0) {
      EXPECT_LE(searched->ranked[i - 1].criterion_value, c.criterion_value);
    }
  }
  PosturePlannerOptions bad = search_options;
  bad.search_step_rad = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(PosturePlanner, NoPostureInViewIsAClearError) {
  const Simulation sim = SimulateCorridor(6, 2);
  const CalibrationEstimate truth = EstimateFromTruth(sim.dataset, sim.truth);
  PosturePlannerOptions o = SmallPlan(3, 1);
  o.min_extent_px = 5000.0;  // larger than the image
  o.max_attempts_per_candidate = 5;
  auto plan = PlanNextPosture(sim.dataset, truth, 0, o);
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.message().find("no posture keeps the whole landmark in view"), std::string::npos)
      << plan.message();
  EXPECT_NE(plan.message().find("15 not in view"), std::string::npos) << plan.message();
  EXPECT_FALSE(PlanNextPosture(sim.dataset, truth, 6, SmallPlan(3, 1)).ok());
  EXPECT_FALSE(PlanNextPosture(sim.dataset, truth, -1, SmallPlan(3, 1)).ok());
  EXPECT_FALSE(SmallPlan(0, 1).Validate().ok());
}

// The planner's information equals the refinement's ComputeInformation on
// the dataset with the predicted observation appended, at the same estimate.
TEST(PosturePlanner, PredictionEqualsComputeInformationWithTheObservation) {
  const Simulation sim = SimulateCorridor(7, 3);
  const CalibrationEstimate truth = EstimateFromTruth(sim.dataset, sim.truth);
  const PosturePlannerOptions o = SmallPlan(4, 3);
  auto plan = PlanNextPosture(sim.dataset, truth, 4, o);
  ASSERT_TRUE(plan.ok()) << plan.message();
  auto now = StationSigmasFromInformation(sim.dataset, truth, 4, o.refine);
  ASSERT_TRUE(now.ok()) << now.message();
  EXPECT_LT(RelativeDifference(plan->current.sigma_position, now->sigma_position),
            kSameInformationRelative);
  EXPECT_LT(RelativeDifference(plan->current.sigma_theta, now->sigma_theta), kSameInformationRelative);
  for (const PostureCandidate& c : plan->ranked) {
    Dataset with = sim.dataset;
    with.observations.push_back(PredictObservation(sim.dataset, truth, 4, c.joints));
    auto after = StationSigmasFromInformation(with, truth, 4, o.refine);
    ASSERT_TRUE(after.ok()) << after.message();
    EXPECT_LT(RelativeDifference(c.predicted.sigma_x, after->sigma_x), kSameInformationRelative);
    EXPECT_LT(RelativeDifference(c.predicted.sigma_y, after->sigma_y), kSameInformationRelative);
    EXPECT_LT(RelativeDifference(c.predicted.sigma_theta, after->sigma_theta),
              kSameInformationRelative);
  }
}

// The active loop's check: refine, plan, take the best posture (simulated with
// noise at the truth), refine again; the sigma the planner predicted is the
// refinement's sigma with the new image to within 10 % (median).
TEST(PosturePlanner, PredictedSigmaMatchesTheRefinementWithTheNewImage) {
  const Scenario scenario = Corridor();
  std::vector<double> errors;
  for (int trial = 0; trial < kPredictionTrials; ++trial) {
    const Scenario& s = scenario;  // 6 postures per station
    auto sim = Simulate(s, 100 + trial);
    ASSERT_TRUE(sim.ok()) << sim.message();
    PosturePlannerOptions o = SmallPlan(10, 20 + trial);
    o.refine.driver.compute_covariance = false;
    std::vector<std::string> unavailable;
    auto refined = Refine(sim->dataset, DatasetSeeds(sim->dataset, &unavailable), o.refine);
    ASSERT_TRUE(refined.ok()) << refined.message();
    const int station = trial % 6;
    auto plan = PlanNextPosture(sim->dataset, refined->summary.estimate, station, o);
    ASSERT_TRUE(plan.ok()) << plan.message();
    PortableRng rng(500 + trial);
    Dataset with = sim->dataset;
    with.observations.push_back(SimulateObservation(s, station, plan->ranked[0].joints, rng));
    auto again = Refine(with, {NamedSeed{"before", refined->summary.estimate}}, o.refine);
    ASSERT_TRUE(again.ok()) << again.message();
    auto actual = StationSigmasFromInformation(with, again->summary.estimate, station, o.refine);
    ASSERT_TRUE(actual.ok()) << actual.message();
    // The same observation's information at the estimate before it: what
    // is left of the difference is the estimate's move (linearisation).
    auto at_old = StationSigmasFromInformation(with, refined->summary.estimate, station, o.refine);
    ASSERT_TRUE(at_old.ok()) << at_old.message();
    const double predicted = plan->ranked[0].predicted.sigma_position;
    errors.push_back(RelativeDifference(predicted, actual->sigma_position));
    std::cout << "trial " << trial << ": predicted " << predicted << " m, refinement "
              << actual->sigma_position << " m (before " << plan->current.sigma_position
              << " m; the noisy image at the old estimate " << at_old->sigma_position << " m)\n";
  }
  EXPECT_LT(Median(errors), kPredictionTolerance);
}

// Planned and random from the same start: the planned loop's station sigma
// at the budget is below the random one's (median over a few trials).
TEST(PostureLoop, PlannedPosturesReduceTheSigmaFasterThanRandomOnes) {
  const Scenario scenario = Corridor();
  std::vector<double> ratios;
  for (int trial = 0; trial < kLoopTrials; ++trial) {
    PostureLoopOptions o;
    o.station = 0;
    o.budget = 5;
    o.planner.num_candidates = 10;
    o.planner.refine.measurement.sigma_px = 0.3;
    Scenario s = scenario;
    s.postures_per_station = 3;
    o.policy = PosturePolicy::kPlanned;
    auto planned = RunPostureLoop(s, 40 + trial, o);
    o.policy = PosturePolicy::kRandom;
    auto random = RunPostureLoop(s, 40 + trial, o);
    ASSERT_TRUE(planned.ok()) << planned.message();
    ASSERT_TRUE(random.ok()) << random.message();
    ASSERT_EQ(planned->steps.size(), 4u);
    ASSERT_EQ(random->steps.size(), 4u);
    EXPECT_EQ(planned->steps[0].sigmas.sigma_position, random->steps[0].sigmas.sigma_position)
        << "same start";
    const double target = random->steps.back().sigmas.sigma_position;
    ratios.push_back(random->steps.back().images / ImagesToReach(*planned, target));
    std::cout << "trial " << trial << ": sigma after " << o.budget << " images planned "
              << planned->steps.back().sigmas.sigma_position << " m, random " << target
              << " m; images ratio " << ratios.back() << "\n";
  }
  EXPECT_GT(Median(ratios), 1.0);
}

// The random policy stays the sampler's first posture in view: the
// planner's search options do not change it.
TEST(PostureLoop, RandomPolicyIgnoresTheSearch) {
  Scenario s = Corridor();
  s.postures_per_station = 3;
  PostureLoopOptions o;
  o.policy = PosturePolicy::kRandom;
  o.budget = 3;
  o.planner.refine.measurement.sigma_px = 0.3;
  auto plain = RunPostureLoop(s, 21, o);
  o.planner.search_rounds = 3;
  auto searched = RunPostureLoop(s, 21, o);
  ASSERT_TRUE(plain.ok()) << plain.message();
  ASSERT_TRUE(searched.ok()) << searched.message();
  ASSERT_EQ(plain->steps.size(), searched->steps.size());
  for (size_t i = 0; i < plain->steps.size(); ++i) {
    EXPECT_EQ(plain->steps[i].joints, searched->steps[i].joints);
    EXPECT_EQ(plain->steps[i].sigmas.sigma_position, searched->steps[i].sigmas.sigma_position);
  }
}

TEST(PostureLoop, OptionsAreChecked) {
  PostureLoopOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.budget = 1;
  EXPECT_FALSE(o.Validate().ok());
  EXPECT_FALSE(ParsePosturePolicy("greedy").ok());
  EXPECT_EQ(*ParsePosturePolicy("random"), PosturePolicy::kRandom);
  PostureLoopResult r;
  for (int i = 0; i < 3; ++i) {
    PostureLoopStep step;
    step.images = 2 + i;
    step.sigmas.sigma_position = 0.4 / (1 << i);  // 0.4, 0.2, 0.1
    r.steps.push_back(step);
  }
  EXPECT_DOUBLE_EQ(ImagesToReach(r, 0.2), 3.0);
  EXPECT_NEAR(ImagesToReach(r, std::sqrt(0.02)), 3.5, 1e-12);  // halfway in log sigma
  EXPECT_TRUE(std::isinf(ImagesToReach(r, 0.05)));
  EXPECT_DOUBLE_EQ(ImagesToReach(r, 1.0), 2.0);
}

// The planning experiment: 100 trials of the corridor, station 0 starting
// with 2 postures, a budget of 12, planned against random; prints the median
// images ratio and writes the sigma-against-images curves as CSV to
// $ACTIVECAL_PLAN_CSV (default posture_loop.csv in the working folder).
// $ACTIVECAL_PLAN_TRIALS overrides the number of trials (from
// $ACTIVECAL_PLAN_FIRST_TRIAL, default 0: seeds 1000 + trial, so runs can be
// split), $ACTIVECAL_PLAN_BUDGET the budget, $ACTIVECAL_PLAN_CANDIDATES the
// candidates per step. Run with
//   ./build/tests/estimation_tests --gtest_also_run_disabled_tests
//       --gtest_filter='PostureLoop.DISABLED_PlannedVsRandomCorridor'
TEST(PostureLoop, DISABLED_PlannedVsRandomCorridor) {
  const char* trials_env = std::getenv("ACTIVECAL_PLAN_TRIALS");
  const int trials = trials_env != nullptr ? std::atoi(trials_env) : 100;
  const char* csv_env = std::getenv("ACTIVECAL_PLAN_CSV");
  const std::string csv_path = csv_env != nullptr ? csv_env : "posture_loop.csv";
  const char* budget_env = std::getenv("ACTIVECAL_PLAN_BUDGET");
  const int budget = budget_env != nullptr ? std::atoi(budget_env) : 12;
  const char* cand_env = std::getenv("ACTIVECAL_PLAN_CANDIDATES");
  const int candidates = cand_env != nullptr ? std::atoi(cand_env) : 30;
  const Scenario scenario = Corridor();
  std::ofstream csv(csv_path);
  csv << "policy,trial,images,sigma_position_m,sigma_theta_rad,predicted_sigma_position_m,"
         "position_error_m,heading_error_rad\n";
  csv.precision(8);
  std::vector<double> ratio_total, ratio_added, final_planned, final_random;
  std::vector<std::vector<double>> sigma[2];
  const char* first_env = std::getenv("ACTIVECAL_PLAN_FIRST_TRIAL");
  const int first_trial = first_env != nullptr ? std::atoi(first_env) : 0;
  for (int trial = first_trial; trial < first_trial + trials; ++trial) {
    PostureLoopOptions o;
    o.station = 0;
    o.budget = budget;
    o.planner.num_candidates = candidates;
    o.planner.refine.measurement.sigma_px = scenario.noise_px;
    PostureLoopResult results[2];
    for (int p = 0; p < 2; ++p) {
      o.policy = p == 0 ? PosturePolicy::kPlanned : PosturePolicy::kRandom;
      auto r = RunPostureLoop(scenario, 1000 + trial, o);
      ASSERT_TRUE(r.ok()) << r.message();
      results[p] = *r;
      for (const PostureLoopStep& step : r->steps) {
        csv << PosturePolicyName(o.policy) << "," << trial << "," << step.images << ","
            << step.sigmas.sigma_position << "," << step.sigmas.sigma_theta << ","
            << step.predicted_sigma_position << "," << step.position_error_m << ","
            << step.heading_error_rad << "\n";
        const size_t i = static_cast<size_t>(step.images - o.start_postures);
        if (sigma[p].size() <= i) sigma[p].resize(i + 1);
        sigma[p][i].push_back(step.sigmas.sigma_position);
      }
    }
    const double target = results[1].steps.back().sigmas.sigma_position;
    const double n_planned = ImagesToReach(results[0], target);
    ratio_total.push_back(budget / n_planned);
    ratio_added.push_back((budget - o.start_postures) / (n_planned - o.start_postures));
    final_planned.push_back(results[0].steps.back().sigmas.sigma_position);
    final_random.push_back(target);
    csv.flush();  // a long run can be read while it goes
    std::cout << "trial " << trial << ": random " << target << " m at " << budget
              << " images, planned reaches it at " << n_planned << " images" << std::endl;
  }
  std::cout << "trials " << trials << ", budget " << budget << " images, " << candidates
            << " candidates per step\n";
  for (size_t i = 0; i < sigma[0].size(); ++i) {
    std::cout << "images " << i + 2 << ": median sigma_position planned " << Median(sigma[0][i])
              << " m, random " << Median(sigma[1][i]) << " m\n";
  }
  std::cout << "median images ratio (random images at budget / planned images to the same "
               "sigma): total "
            << Median(ratio_total) << ", added images only " << Median(ratio_added) << "\n";
  std::cout << "wrote " << csv_path << "\n";
}

}  // namespace
}  // namespace activecal

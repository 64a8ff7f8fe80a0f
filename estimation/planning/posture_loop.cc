#include "estimation/planning/posture_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "estimation/refine/refine.h"
#include "estimation/refine/seeds.h"
#include "estimation/simulation/posture_sampling.h"

namespace activecal {
namespace {

// Seeds of the loop's generators, derived from the trial seed so that the
// noise of the added images and the candidates of each step differ from the
// simulation's draws and from each other.
constexpr uint64_t kImageNoiseSalt = 0x9e3779b97f4a7c15ULL;
constexpr uint64_t kPlannerSalt = 0xbf58476d1ce4e5b9ULL;
// Plans (each with fresh candidates) tried per step before giving up on
// finding a posture that is in view both as predicted and in truth.
constexpr int kMaxRetriesPerStep = 10;

struct Estimated {
  CalibrationEstimate estimate;
  StationSigmas sigmas;
};

StatusOr<Estimated> EstimateStation(const Dataset& dataset, const std::vector<NamedSeed>& seeds,
                                    int station, const RefineOptions& options) {
  auto refined = Refine(dataset, seeds, options);
  if (!refined.ok()) return refined.status();
  Estimated e;
  e.estimate = refined->summary.estimate;
  auto sigmas = StationSigmasFromInformation(dataset, e.estimate, station, options);
  if (!sigmas.ok()) return sigmas.status();
  e.sigmas = *sigmas;
  return e;
}

}  // namespace

const char* PosturePolicyName(PosturePolicy p) {
  return p == PosturePolicy::kPlanned ? "planned" : "random";
}

StatusOr<PosturePolicy> ParsePosturePolicy(const std::string& name) {
  if (name == "planned") return PosturePolicy::kPlanned;
  if (name == "random") return PosturePolicy::kRandom;
  return Status::Error("unknown postures policy '" + name + "' (expected planned or random)");
}

Status PostureLoopOptions::Validate() const {
  if (station < 0) return Status::Error("station must not be negative");
  if (start_postures < 1) return Status::Error("start_postures must be at least 1");
  if (budget < start_postures) return Status::Error("budget must be at least start_postures");
  if (budget > kMaxPostureBudget) {
    return Status::Error("budget must be at most " + std::to_string(kMaxPostureBudget) +
                         " images (datasets/FORMAT.md, Limits), got " + std::to_string(budget));
  }
  return planner.Validate();
}

StatusOr<PostureLoopResult> RunPostureLoop(const Scenario& scenario, uint64_t seed,
                                           const PostureLoopOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  const bool planar = scenario.robot.base == BaseType::kPlanar;
  const int num_stations =
      static_cast<int>(planar ? scenario.stations.size() : scenario.spatial_stations.size());
  if (options.station >= num_stations) {
    return Status::Error("station " + std::to_string(options.station) + " out of range (the scenario has " +
                         std::to_string(num_stations) + ")");
  }
  Scenario s = scenario;
  s.postures_per_station = std::max(s.postures_per_station, options.start_postures);
  auto sim = Simulate(s, seed);
  if (!sim.ok()) return sim.status();

  // The station keeps only its first start_postures images.
  Dataset dataset = sim->dataset;
  {
    std::vector<Observation> kept;
    int at_station = 0;
    for (const Observation& o : dataset.observations) {
      if (o.station == options.station && at_station++ >= options.start_postures) continue;
      kept.push_back(o);
    }
    dataset.observations = std::move(kept);
  }
  const GroundTruth& truth = sim->truth;
  const Rigid3d true_world_from_base = truth.WorldFromBase(options.station);

  RefineOptions refine = options.planner.refine;
  refine.driver.compute_covariance = false;
  refine.observability.check = false;

  PostureLoopResult result;
  result.policy = options.policy;
  result.station = options.station;
  auto record = [&](const Estimated& e, int images, const Eigen::VectorXd& joints,
                    double predicted) {
    PostureLoopStep step;
    step.images = images;
    step.joints = joints;
    step.sigmas = e.sigmas;
    step.predicted_sigma_position = predicted;
    const Rigid3d& w = e.estimate.world_from_base[options.station];
    step.position_error_m = (w.translation - true_world_from_base.translation).head<2>().norm();
    if (planar) {
      step.heading_error_rad = std::abs(WrapAngle(Rigid3ToPlanar(w).theta -
                                                  Rigid3ToPlanar(true_world_from_base).theta));
    } else {
      step.heading_error_rad =
          Eigen::AngleAxisd(w.rotation * true_world_from_base.rotation.inverse()).angle();
    }
    result.steps.push_back(step);
  };

  std::vector<std::string> unavailable;
  auto first = EstimateStation(dataset, DatasetSeeds(dataset, &unavailable), options.station, refine);
  if (!first.ok()) return Status::Error("refinement of the starting images: " + first.message());
  Estimated current = std::move(first).value();
  record(current, options.start_postures, Eigen::VectorXd(),
         std::numeric_limits<double>::quiet_NaN());

  PortableRng noise(seed ^ kImageNoiseSalt);
  const Camera& true_camera = s.camera.camera;
  for (int images = options.start_postures + 1; images <= options.budget; ++images) {
    // Candidates from the current estimate; the policy picks one; the image
    // is taken only where the landmark is truly in view (the estimate can
    // be off by a few pixels near the border).
    bool taken = false;
    for (int retry = 0; retry < kMaxRetriesPerStep && !taken; ++retry) {
      PosturePlannerOptions po = options.planner;
      po.seed = (seed ^ kPlannerSalt) + 1000003ULL * images + 7919ULL * retry;
      if (options.policy == PosturePolicy::kRandom) {
        // The sampler's first posture in view, no search: a fair random pick.
        po.num_candidates = 1;
        po.search_rounds = 0;
      }
      auto plan = PlanNextPosture(dataset, current.estimate, options.station, po);
      if (!plan.ok()) {
        return Status::Error("step " + std::to_string(images) + ": " + plan.message());
      }
      for (const PostureCandidate& c : plan->ranked) {
        const PostureView truly = CheckPosture(s.robot, true_world_from_base, true_camera,
                                               s.landmark, 0.0, 0.0, c.joints);
        if (truly.check != PostureCheck::kAccepted) continue;
        dataset.observations.push_back(SimulateObservation(s, options.station, c.joints, noise));
        auto next = EstimateStation(dataset, {NamedSeed{"previous", current.estimate}},
                                    options.station, refine);
        if (!next.ok()) {
          return Status::Error("step " + std::to_string(images) + ": " + next.message());
        }
        current = std::move(next).value();
        record(current, images, c.joints, c.predicted.sigma_position);
        taken = true;
        break;
      }
    }
    if (!taken) {
      return Status::Error("step " + std::to_string(images) +
                           ": no candidate posture has the landmark in view");
    }
  }
  return result;
}

double ImagesToReach(const PostureLoopResult& result, double sigma_m) {
  const auto& steps = result.steps;
  for (size_t i = 0; i < steps.size(); ++i) {
    const double si = steps[i].sigmas.sigma_position;
    if (!(si <= sigma_m)) continue;
    if (i == 0) return steps[0].images;
    const double sp = steps[i - 1].sigmas.sigma_position;
    if (!std::isfinite(sp) || !(sp > si)) return steps[i].images;
    // Linear in images, log in sigma, between the two steps.
    const double t = (std::log(sp) - std::log(sigma_m)) / (std::log(sp) - std::log(si));
    return steps[i - 1].images + t * (steps[i].images - steps[i - 1].images);
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace activecal

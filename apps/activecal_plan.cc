// activecal_plan --dataset=DIR --station=K --candidates=N --out=FILE(.yaml|.json)
//                [--criterion=trace_xy|det|heading] [--seed=N] [--top=M] [--search_rounds=R]
//
// Active calibration: which arm posture to take next at station K.
// Estimates the current state with the joint refinement (Refine from the
// dataset's seeds, estimation/refine/seeds.h), draws N postures within the
// joint limits (the dataset's `robot.arm_dh[j].limits`, +-pi where a joint
// has none) that keep the whole landmark in view at a usable scale as the
// estimate predicts, predicts the station's covariance after adding each
// (estimation/planning/posture_planner.h) and writes them ranked by the criterion,
// best first, with their predicted sigmas. FILE is written atomically; on
// any error nothing is written, one line goes to stderr, exit status 1.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <yaml-cpp/yaml.h>

#include "apps/common/app.h"
#include "apps/common/interrupt.h"
#include "apps/common/options_flags.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/seeds.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/dataset/yaml_writer.h"
#include "estimation/planning/posture_planner.h"

DEFINE_string(dataset, "", "dataset folder (dataset.yaml or dataset.json)");
DEFINE_int32(station, -1, "the station to plan for (0-based index into the dataset's stations)");
DEFINE_int32(candidates, 50, "candidate postures to draw and rank (at least 1)");
DEFINE_string(out, "", "result file, .yaml or .json");
DEFINE_string(criterion, "trace_xy",
              "ranking: trace_xy (sigma_x^2 + sigma_y^2), det (det of the x, y, theta "
              "covariance) or heading (sigma_theta)");
DEFINE_uint64(seed, 1, "sampler seed: same seed, same candidates and ranking");
DEFINE_int32(top, 0, "write only the best M candidates; 0 writes all");
DEFINE_double(sigma_px, 1.0, "pixel noise sigma of the features (scales every sigma)");
DEFINE_double(aim_jitter_rad, 0.15, "aim the optical axis within this of the landmark's centre");
DEFINE_double(border_px, 10.0, "every landmark point at least this far inside the image");
DEFINE_double(min_extent_px, 8.0, "the landmark at least this many pixels across");
DEFINE_int32(search_rounds, 0,
             "local search rounds after the first ranking: each draws --candidates more postures "
             "around the best 5 so far (0: the plain best of --candidates)");

namespace activecal {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Numbers in the emitter's 10 digits: a report, and in JSON a number
// written as text would be quoted.
constexpr yaml::NumberForm kReport = yaml::NumberForm::kEmitter;

void EmitSigmas(YAML::Emitter& e, const StationSigmas& s) {
  yaml::EmitNumber(e, "sigma_x_m", s.sigma_x, kReport);
  yaml::EmitNumber(e, "sigma_y_m", s.sigma_y, kReport);
  yaml::EmitNumber(e, "sigma_theta_rad", s.sigma_theta, kReport);
  yaml::EmitNumber(e, "sigma_position_m", s.sigma_position, kReport);
}

// YAML, or JSON when every collection is in flow style and every string
// double-quoted (yaml-cpp's flow output is then JSON).
std::string Emit(const PosturePlanSummary& plan, const RefineResult& refined, bool json, int top) {
  YAML::Emitter e;
  e.SetDoublePrecision(10);
  if (json) {
    e.SetMapFormat(YAML::Flow);
    e.SetSeqFormat(YAML::Flow);
    e.SetStringFormat(YAML::DoubleQuoted);
  }
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << "activecal-plan/1";
  e << YAML::Key << "dataset" << YAML::Value << FLAGS_dataset;
  e << YAML::Key << "station" << YAML::Value << plan.station;
  e << YAML::Key << "criterion" << YAML::Value << PostureCriterionName(plan.criterion);
  e << YAML::Key << "seed" << YAML::Value << static_cast<unsigned long long>(FLAGS_seed);
  e << YAML::Key << "sigma_px" << YAML::Value << FLAGS_sigma_px;
  e << YAML::Key << "refinement" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "seed" << YAML::Value << refined.seed;
  e << YAML::Key << "reprojection_rms_px" << YAML::Value << refined.summary.reprojection_rms_px;
  e << YAML::Key << "converged" << YAML::Value << refined.summary.converged;
  e << YAML::EndMap;
  e << YAML::Key << "current" << YAML::Value << YAML::BeginMap;
  EmitSigmas(e, plan.current);
  e << YAML::Key << "criterion_value" << YAML::Value << plan.current_criterion;
  e << YAML::EndMap;
  e << YAML::Key << "sampling" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "drawn" << YAML::Value << plan.draws;
  e << YAML::Key << "accepted" << YAML::Value << static_cast<int>(plan.ranked.size());
  e << YAML::Key << "rejected_outside_limits" << YAML::Value << plan.rejected_limits;
  e << YAML::Key << "rejected_not_in_view" << YAML::Value << plan.rejected_not_in_view;
  e << YAML::EndMap;
  e << YAML::Key << "ranked" << YAML::Value << YAML::BeginSeq;
  int rank = 0;
  for (const PostureCandidate& c : plan.ranked) {
    if (top > 0 && rank >= top) break;
    if (!c.predicted.observable) continue;  // never with a determined current state
    e << YAML::BeginMap;
    e << YAML::Key << "rank" << YAML::Value << ++rank;
    e << YAML::Key << "draw" << YAML::Value << c.draw;
    yaml::EmitVector(e, "joints", c.joints, kReport);
    e << YAML::Key << "criterion_value" << YAML::Value << c.criterion_value;
    EmitSigmas(e, c.predicted);
    yaml::EmitVector(e, "camera_position", c.world_from_camera.translation, kReport);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

// The flags as the planner's options. Errors name the flag.
StatusOr<PosturePlannerOptions> ParseOptions() {
  if (FLAGS_station < 0) return Status::Error("--station: missing or negative (a station index is required)");
  if (FLAGS_candidates < 1) {
    return Status::Error("--candidates: must be at least 1, got " + std::to_string(FLAGS_candidates));
  }
  if (FLAGS_top < 0) return Status::Error("--top: must not be negative");
  if (FLAGS_search_rounds < 0) return Status::Error("--search_rounds: must not be negative");
  if (!(FLAGS_sigma_px > 0.0)) return Status::Error("--sigma_px: must be positive");

  PosturePlannerOptions options;
  app::PlannerFlags planner;
  planner.candidates = FLAGS_candidates;
  planner.search_rounds = FLAGS_search_rounds;
  planner.criterion = FLAGS_criterion;
  if (Status s = app::ApplyPlannerFlags(planner, &options); !s.ok()) return s;
  options.seed = FLAGS_seed;
  options.aim_jitter_rad = FLAGS_aim_jitter_rad;
  options.border_px = FLAGS_border_px;
  options.min_extent_px = FLAGS_min_extent_px;
  options.refine.measurement.sigma_px = FLAGS_sigma_px;
  options.refine.driver.compute_covariance = false;  // the planner's information gives the sigmas
  // A station that is still poorly determined is what the planner is for:
  // only rank deficiencies (and absurd sigmas) stop the estimate, not the
  // refinement's default bounds on the predicted sigmas.
  options.refine.observability.max_sigma_m = 100.0;
  options.refine.observability.max_sigma_rad = M_PI;
  options.refine.driver.should_stop = app::StopRequested();
  if (Status s = options.Validate(); !s.ok()) return s;
  return options;
}

// The current state: the joint refinement from the dataset's own seeds.
StatusOr<RefineResult> EstimateCurrentState(const Dataset& dataset, const RefineOptions& options) {
  std::vector<std::string> unavailable;
  const std::vector<NamedSeed> seeds = DatasetSeeds(dataset, &unavailable);
  if (seeds.empty()) {
    std::string why;
    for (const std::string& u : unavailable) why += (why.empty() ? "" : "; ") + u;
    return Status::Error(FLAGS_dataset + ": the current state cannot be estimated: no seed (" + why + ")");
  }
  auto refined = Refine(dataset, seeds, options);
  if (!refined.ok()) {
    return Status::Error(FLAGS_dataset + ": the current state cannot be estimated: " + refined.message());
  }
  return refined;
}

int Run() {
  if (FLAGS_dataset.empty()) return app::Fail("--dataset: missing (a dataset folder is required)");
  if (FLAGS_out.empty()) return app::Fail("--out: missing (a result file is required)");
  const bool json = EndsWith(FLAGS_out, ".json");
  if (!json && !EndsWith(FLAGS_out, ".yaml") && !EndsWith(FLAGS_out, ".yml")) {
    return app::Fail("--out: '" + FLAGS_out + "' must end in .yaml or .json");
  }
  const auto options = ParseOptions();
  if (!options.ok()) return app::Fail(options.message());

  auto dataset = ReadDataset(FLAGS_dataset);
  if (!dataset.ok()) return app::Fail(dataset.message());
  const int num_stations = static_cast<int>(dataset->stations.size());
  if (FLAGS_station >= num_stations) {
    return app::Fail("--station: " + std::to_string(FLAGS_station) + " is out of range: " +
                     FLAGS_dataset + " has " + std::to_string(num_stations) + " station" +
                     (num_stations == 1 ? "" : "s") + " (0 to " + std::to_string(num_stations - 1) +
                     ")");
  }

  const auto refined = EstimateCurrentState(*dataset, options->refine);
  if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
  if (!refined.ok()) return app::Fail(refined.message());
  auto plan = PlanNextPosture(*dataset, refined->summary.estimate, FLAGS_station, *options);
  if (!plan.ok()) return app::Fail(FLAGS_dataset + ": " + plan.message());

  if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
  const Status written = WriteFileAtomically(FLAGS_out, Emit(*plan, *refined, json, FLAGS_top));
  if (!written.ok()) return app::Fail(written.message());

  const PostureCandidate& best = plan->ranked.front();
  std::cout << std::setprecision(4) << "station " << FLAGS_station << ": sigma_position "
            << plan->current.sigma_position << " m, sigma_theta " << plan->current.sigma_theta
            << " rad now; best of " << plan->ranked.size() << " postures ("
            << PostureCriterionName(options->criterion) << "): " << best.predicted.sigma_position
            << " m, " << best.predicted.sigma_theta << " rad\n"
            << "wrote " << FLAGS_out << "\n";
  return 0;
}

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  activecal::app::Init(&argc, &argv,
                       "Ranks candidate arm postures by the predicted base pose uncertainty.\n"
                       "Usage: activecal_plan --dataset=DIR --station=K --candidates=N --out=FILE "
                       "[--criterion=trace_xy|det|heading] [--seed=N] [--top=M]");
  activecal::app::InstallInterruptHandler();
  return activecal::Run();
}

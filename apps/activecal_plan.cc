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
// best first, with their predicted sigmas. FILE is written through the
// output transaction (apps/common/output_transaction.h), never over an input
// of the run; on any error nothing is written, one line goes to stderr, exit
// status 1.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <yaml-cpp/yaml.h>

#include "apps/common/app.h"
#include "apps/common/interrupt.h"
#include "activecal/options_flags.h"
#include "apps/common/output_transaction.h"
#include "estimation/refine/global_search.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/seeds.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/io/json_emit.h"
#include "estimation/io/yaml_writer.h"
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
DEFINE_bool(separate, true,
            "when the current state has another minimum at --station that the data cannot tell from it "
            "(estimation/refine/global_search.h), rank the postures by how far apart the images the two "
            "predict are (the separation, in noise sigmas squared) instead of by --criterion");
DEFINE_int32(search_rounds, 0,
             "local search rounds after the first ranking: each draws --candidates more postures "
             "around the best 5 so far (0: the plain best of --candidates)");

namespace activecal {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

YAML::Node SigmasNode(const StationSigmas& s) {
  YAML::Node n;
  n["sigma_x_m"] = s.sigma_x;
  n["sigma_y_m"] = s.sigma_y;
  n["sigma_theta_rad"] = s.sigma_theta;
  n["sigma_position_m"] = s.sigma_position;
  return n;
}

void Append(YAML::Node* to, const YAML::Node& from) {
  for (const auto& kv : from) (*to)[kv.first.Scalar()] = kv.second;
}

// The plan as a node tree, written as YAML or JSON with every string quoted
// (estimation/io/json_emit.h: a dataset folder named 1e5 stays a
// string).
// The ambiguity the plan is aimed at, when there is one at the station, and
// each ranked candidate's separation (SeparationOf), in the ranking's order.
struct Separation {
  const AlternativeMinimum* ambiguity = nullptr;
  std::vector<double> value;
};

std::string Emit(const PosturePlanSummary& plan, const RefineResult& refined, const Separation& separation,
                 bool json, int top) {
  YAML::Node doc;
  doc["format"] = StringNode("activecal-plan/1");
  doc["dataset"] = StringNode(FLAGS_dataset);
  doc["station"] = plan.station;
  doc["criterion"] = StringNode(PostureCriterionName(plan.criterion));
  // Extension: what the ranking is by, and the ambiguity it resolves.
  doc["ranked_by"] = StringNode(separation.ambiguity ? "separation" : PostureCriterionName(plan.criterion));
  if (const AlternativeMinimum* a = separation.ambiguity) {
    YAML::Node n;
    const Pose2d q = Rigid3ToPlanar(a->estimate.world_from_base[a->station]);
    n["x"] = q.x;
    n["y"] = q.y;
    n["theta"] = q.theta;
    n["likelihood_ratio"] = a->likelihood_ratio;
    n["threshold"] = a->threshold;
    n["message"] = StringNode(a->message);
    doc["ambiguity"] = n;
  }
  doc["seed"] = static_cast<unsigned long long>(FLAGS_seed);
  doc["sigma_px"] = FLAGS_sigma_px;
  YAML::Node refinement;
  refinement["seed"] = StringNode(refined.seed);
  refinement["reprojection_rms_px"] = refined.summary.reprojection_rms_px;
  refinement["converged"] = refined.summary.converged;
  doc["refinement"] = refinement;
  YAML::Node current = SigmasNode(plan.current);
  current["criterion_value"] = plan.current_criterion;
  doc["current"] = current;
  YAML::Node sampling;
  sampling["drawn"] = plan.draws;
  sampling["accepted"] = static_cast<int>(plan.ranked.size());
  sampling["rejected_outside_limits"] = plan.rejected_limits;
  sampling["rejected_not_in_view"] = plan.rejected_not_in_view;
  doc["sampling"] = sampling;
  YAML::Node ranked(YAML::NodeType::Sequence);
  int rank = 0;
  for (size_t i = 0; i < plan.ranked.size(); ++i) {
    const PostureCandidate& c = plan.ranked[i];
    if (top > 0 && rank >= top) break;
    if (!c.predicted.observable) continue;  // never with a determined current state
    YAML::Node n;
    n["rank"] = ++rank;
    if (i < separation.value.size()) n["separation"] = separation.value[i];
    n["draw"] = c.draw;
    n["joints"] = yaml::VectorNode(std::vector<double>(c.joints.data(), c.joints.data() + c.joints.size()));
    n["criterion_value"] = c.criterion_value;
    Append(&n, SigmasNode(c.predicted));
    const Eigen::Vector3d& p = c.world_from_camera.translation;
    n["camera_position"] = yaml::VectorNode({p.x(), p.y(), p.z()});
    ranked.push_back(n);
  }
  doc["ranked"] = ranked;
  return (json ? ToJson(doc) : ToYaml(doc)) + "\n";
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
  app::SetInterruptedOutputs(FLAGS_out);
  const auto options = ParseOptions();
  if (!options.ok()) return app::Fail(options.message());

  auto dataset = ReadDataset(FLAGS_dataset);
  if (!dataset.ok()) return app::Fail(dataset.message());
  // The plan is written once everything is computed, and never over the
  // dataset's own files (apps/common/output_transaction.h).
  app::OutputTransaction outputs;
  std::vector<std::string> images;
  for (const Observation& o : dataset->observations) images.push_back(o.image);
  outputs.AddDatasetInputs(FLAGS_dataset, images);
  if (Status s = outputs.Declare(FLAGS_out, "the plan"); !s.ok()) return app::Fail("--out: " + s.message());
  const int num_stations = static_cast<int>(dataset->stations.size());
  if (FLAGS_station >= num_stations) {
    return app::Fail("--station: " + std::to_string(FLAGS_station) + " is out of range: " +
                     FLAGS_dataset + " has " + std::to_string(num_stations) + " station" +
                     (num_stations == 1 ? "" : "s") + " (0 to " + std::to_string(num_stations - 1) +
                     ")");
  }

  auto refined = EstimateCurrentState(*dataset, options->refine);
  if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
  if (!refined.ok()) return app::Fail(refined.message());
  // Other minima: a lower one becomes the current state; one as likely at
  // the station is what the next posture should resolve.
  GlobalSearchSummary search;
  if (FLAGS_separate) {
    RefineOptions held = options->refine;
    for (RefineParameter p : refined->fixed_by_observability) held.parameters.Set(p, false);
    auto searched = SearchOtherMinima(*dataset, held, GlobalSearchOptions(), &*refined);
    if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
    if (!searched.ok()) return app::Fail(FLAGS_dataset + ": " + searched.message());
    search = std::move(searched).value();
  }
  auto plan = PlanNextPosture(*dataset, refined->summary.estimate, FLAGS_station, *options);
  if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
  if (!plan.ok()) return app::Fail(FLAGS_dataset + ": " + plan.message());
  Separation separation;
  for (const AlternativeMinimum& a : search.ambiguities) {
    if (a.station != FLAGS_station) continue;
    if (!separation.ambiguity || a.likelihood_ratio < separation.ambiguity->likelihood_ratio) separation.ambiguity = &a;
  }
  if (separation.ambiguity) {
    std::vector<Eigen::VectorXd> joints;
    for (const PostureCandidate& c : plan->ranked) joints.push_back(c.joints);
    const std::vector<double> value = SeparationOf(*dataset, refined->summary.estimate,
                                                   separation.ambiguity->estimate, FLAGS_station, joints,
                                                   FLAGS_sigma_px);
    std::vector<size_t> order(value.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return value[x] > value[y]; });
    std::vector<PostureCandidate> ranked;
    for (size_t i : order) {
      ranked.push_back(plan->ranked[i]);
      separation.value.push_back(value[i]);
    }
    plan->ranked = std::move(ranked);
  }

  if (Status s = outputs.WriteFile(FLAGS_out, Emit(*plan, *refined, separation, json, FLAGS_top)); !s.ok()) {
    if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
    return app::Fail(s.message());
  }
  if (Status s = outputs.Commit(); !s.ok()) {
    if (app::Interrupted()) return app::FailInterrupted(FLAGS_out);
    return app::Fail(s.message());
  }

  const PostureCandidate& best = plan->ranked.front();
  std::cout << std::setprecision(4) << "station " << FLAGS_station << ": sigma_position "
            << plan->current.sigma_position << " m, sigma_theta " << plan->current.sigma_theta
            << " rad now; best of " << plan->ranked.size() << " postures ("
            << PostureCriterionName(options->criterion) << "): " << best.predicted.sigma_position
            << " m, " << best.predicted.sigma_theta << " rad\n";
  if (separation.ambiguity) {
    std::cout << "ranked by separation from the other minimum (" << separation.ambiguity->message
              << "): the best posture's images differ by " << separation.value.front()
              << " noise sigmas squared\n";
  }
  std::cout << "wrote " << FLAGS_out << "\n";
  return 0;
}

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  activecal::app::Help help;
  help.usage =
      "Ranks candidate arm postures by the predicted base pose uncertainty (the paper's active calibration),\n"
      "or by how well they separate two ambiguous minima (--separate).\n"
      "Usage: activecal_plan --dataset=DIR --station=K --candidates=N --out=FILE "
      "[--criterion=trace_xy|det|heading] [--seed=N] [--top=M]";
  help.groups = {
      {"input and output", {"dataset", "station", "out", "top"}},
      {"candidates", {"candidates", "seed", "search_rounds", "aim_jitter_rad", "border_px", "min_extent_px"}},
      {"ranking", {"criterion", "sigma_px", "separate"}},
  };
  help.examples = {
      "# the next postures for station 0 of the bundled corridor",
      "activecal_plan --dataset=datasets/corridor --station=0 --candidates=200 --out=/tmp/plan.yaml",
      "# ranked by the heading's variance, the best 5",
      "activecal_plan --dataset=datasets/corridor --station=1 --candidates=200 --criterion=heading --top=5 "
      "--out=/tmp/plan.json",
  };
  activecal::app::Init(&argc, &argv, help);
  return activecal::Run();
}

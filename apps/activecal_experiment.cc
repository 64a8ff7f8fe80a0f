// activecal_experiment: gflags-driven Monte Carlo over a scenario.
//
//   activecal_experiment --scenario=datasets/scenarios/corridor.yaml
//       --trials=50 --noise_px=0.1,0.5,1 --methods=closed_form,refined,opencv --out=out/exp
//
// Writes OUT/trials.csv (one row a trial and method), OUT/summary.csv and
// OUT/run.yaml (every flag, the seed, the git revision, input hashes), PNG
// plots beside them through gnuplot, and prints the summary table. Same
// flags and seed, same numbers, whatever --threads.
//
// With --postures_policy=planned,random it runs the active-calibration
// loop instead (estimation/experiments/posture_experiment.h): station
// --policy_station starts with --policy_start images and adds one posture at
// a time, planned or random, up to --policy_budget; writes OUT/postures.csv,
// OUT/postures_summary.csv, OUT/postures_reach.csv, OUT/run.yaml and
// OUT/sigma_vs_images.png, and prints the summary.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <type_traits>

#include <gflags/gflags.h>
#include <yaml-cpp/yaml.h>

#include "apps/common/app.h"
#include "apps/common/interrupt.h"
#include "activecal/options_flags.h"
#include "apps/common/output_transaction.h"
#include "estimation/report/plot.h"
#include "apps/common/progress.h"
#include "apps/common/run_info.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/io/json_emit.h"
#include "estimation/io/strict_number.h"
#include "estimation/experiments/experiment.h"
#include "estimation/experiments/posture_experiment.h"

DEFINE_string(scenario, "datasets/scenarios/corridor.yaml", "scenario file");
DEFINE_int32(trials, 10, "Monte Carlo trials per sweep point");
DEFINE_string(noise_px, "", "pixel noise sweep, e.g. 0.05,0.1,0.5,1,2 (empty: the scenario's)");
DEFINE_string(postures, "", "postures per station sweep, e.g. 1,3,6,12,24 (empty: the scenario's)");
DEFINE_string(outlier_rate, "", "outlier rate sweep, e.g. 0,0.05,0.2 (empty: the scenario's)");
DEFINE_string(distance_m, "", "station distance sweep in m, e.g. 2,4,6,8 (empty: the scenario's stations)");
DEFINE_string(methods, "closed_form,refined,opencv", "methods to compare");
DEFINE_int32(threads, 0, "trials run in parallel, 0: the machine's cores (results do not depend on it)");
DEFINE_uint64(seed, 1, "experiment seed");
DEFINE_string(out, "out/experiment", "output folder");
DEFINE_bool(quiet, false, "no progress bar");
DEFINE_string(loss, "huber", "robust loss of the refinement at sweep points with outliers");
DEFINE_double(loss_scale_px, 2.0, "robust loss scale (px)");
DEFINE_bool(coverage, false,
            "refined: also run the uncertainty analysis and report how often the truth lies within 3 sigma on "
            "each hand-eye and station axis, with the estimated robot and pixel noise");
DEFINE_bool(robot_weights, false,
            "--coverage: score the answer with the estimated robot noise in the weights (activecal_calibrate "
            "--robot_weights) instead of the pixel-weighted one");
DEFINE_double(robot_pose_sigma_mm, -1.0,
              "simulate the robot's flange position error per observation and axis (mm; not given: the "
              "scenario's simulation.robot_pose_sigma_m)");
DEFINE_double(robot_pose_sigma_deg, -1.0,
              "simulate the robot's flange orientation error per observation and axis (deg; not given: the "
              "scenario's simulation.robot_pose_sigma_rad)");
DEFINE_bool(crlb, true, "compute the Cramer-Rao bound of every trial");
DEFINE_bool(random_scenes, false,
            "every trial draws its own scene (estimation/experiments/random_scene.h: camera, landmark, arm, "
            "stations, postures, range) instead of --scenario's; the table adds a row per range bucket");
DEFINE_string(random_range_m, "0.8,10", "--random_scenes: the range of the stations' distance to the landmark, m");
DEFINE_bool(search, true,
            "refined: search for other minima along the stations' weakest axes (estimation/refine/global_search.h)");
DEFINE_bool(convergence, false,
            "refined: also refine from the truth and count the trials whose seeded run reached that global "
            "minimum (doubles the refinement's time)");
DEFINE_string(refine_seeds, "nominal,pnp,closed_form,opencv",
              "refined: the seeds of its multi-start (nominal, pnp, closed_form, opencv); "
              "--refine_seeds=closed_form --convergence measures the convergence from the closed form");
DEFINE_double(odometry_sigma_xy_m, 0.0,
              "refined and the bound: odometry prior on the stations' x, y (m; 0: none); with "
              "--odometry_sigma_theta_rad, both or neither. The bound is then Fisher plus prior information");
DEFINE_double(odometry_sigma_theta_rad, 0.0, "refined and the bound: odometry prior on the stations' heading (rad)");
DEFINE_string(table, "summary", "printed table: summary, or stations (the paper's Table 1 for trial 0, then the summary)");
DEFINE_string(paper_errors, "", "the paper's own figures to print beside the stations table");
DEFINE_string(postures_policy, "",
              "active calibration instead of the methods: planned, random or planned,random (same "
              "seeds); writes postures.csv (a row per trial, policy and step), postures_summary.csv "
              "(median and 10-90 % sigma and error RMSE per policy and images), postures_reach.csv "
              "(median images to the target sigma per policy, their ratio) and sigma_vs_images.png");
DEFINE_int32(policy_station, 0, "--postures_policy: the station whose postures are chosen");
DEFINE_int32(policy_start, 2, "--postures_policy: images at the station before the first choice");
DEFINE_int32(policy_budget, 12, "--postures_policy: images at the station at the end (start included)");
DEFINE_int32(policy_candidates, 30, "--postures_policy: candidate postures ranked per planned step");
DEFINE_int32(policy_search_rounds, 0,
              "--postures_policy: planner's local search rounds after the first ranking (each "
              "draws --policy_candidates more postures around the best 5 so far); 0: none");
DEFINE_string(policy_criterion, "trace_xy", "--postures_policy: planner criterion, trace_xy, det or heading");
DEFINE_double(policy_target_sigma_m, 0.0,
              "--postures_policy: station position sigma (m) to count images to; 0: the median "
              "sigma the random policy reaches at the budget");

namespace {

using namespace activecal;

// A comma-separated list of decimal numbers (estimation/dataset/
// strict_number.h: no hex, no octal, finite), at most kMaxSweepValues.
template <typename T>
StatusOr<std::vector<T>> ParseList(const std::string& flag, const std::string& text) {
  std::vector<T> out;
  if (text.empty()) return out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (out.size() >= kMaxSweepValues) {
      return Status::Error("--" + flag + ": more than " + std::to_string(kMaxSweepValues) + " values");
    }
    NumberSyntax syntax;
    T v{};
    if constexpr (std::is_integral_v<T>) {
      int64_t i = 0;
      syntax = ParseDecimalInteger(item, &i);
      if (syntax == NumberSyntax::kOk && (i < INT32_MIN || i > INT32_MAX)) syntax = NumberSyntax::kOutOfRange;
      v = static_cast<T>(i);
    } else {
      double d = 0.0;
      syntax = ParseDecimalNumber(item, &d);
      v = static_cast<T>(d);
    }
    if (syntax != NumberSyntax::kOk) {
      return Status::Error("--" + flag + ": '" + PrintableValue(item) + "' is not a number (" +
                           NumberSyntaxMessage(syntax, item, std::is_integral_v<T> ? "integer" : "number") + ")");
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> SplitNames(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Every string quoted (estimation/io/json_emit.h): a flag value such
// as --out=0x1A stays a string.
std::string RunYaml(const ExperimentOptions& options) {
  YAML::Node doc;
  doc["format"] = StringNode("activecal-experiment-run/1");
  doc["git_revision"] = StringNode(app::GitRevision());
  doc["seed"] = static_cast<unsigned long long>(options.seed);
  YAML::Node flags_node(YAML::NodeType::Map);
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const auto& f : flags) {
    if (f.filename.find("activecal_experiment") == std::string::npos) continue;
    flags_node[f.name] = StringNode(f.current_value);
  }
  doc["flags"] = flags_node;
  YAML::Node inputs(YAML::NodeType::Map);
  inputs[StringNode(FLAGS_scenario)] = StringNode(app::HashFile(FLAGS_scenario));
  for (const std::string& flagfile : app::FlagFiles()) inputs[StringNode(flagfile)] = StringNode(app::HashFile(flagfile));
  doc["inputs"] = inputs;
  return ToYaml(doc) + "\n";
}

// The sweep axis that varies (noise, postures, ...) with the others at their
// first value; plots are drawn along each axis with two or more values.
struct Axis {
  const char* name;
  const char* label;
  double (*get)(const SweepPoint&);
};
const Axis kAxes[] = {
    {"noise", "pixel noise sigma (px)", [](const SweepPoint& p) { return p.noise_px; }},
    {"postures", "postures per station (images)", [](const SweepPoint& p) { return double(p.postures); }},
    {"outliers", "outlier rate", [](const SweepPoint& p) { return p.outlier_rate; }},
    {"distance", "distance to the landmark (m)", [](const SweepPoint& p) { return p.distance_m; }},
};

bool OthersAtFirst(const ExperimentResult& r, const SweepPoint& p, const Axis& axis) {
  const SweepPoint& first = r.sweep.front();
  for (const Axis& other : kAxes) {
    if (&other == &axis) continue;
    if (other.get(p) != other.get(first)) return false;
  }
  return true;
}

std::vector<std::string> DrawPlots(const ExperimentResult& r, const ExperimentOptions& o,
                                   const std::string& dir) {
  std::vector<std::string> warnings;
  const std::string gnuplot = report::FindGnuplot();
  if (gnuplot.empty()) {
    warnings.push_back("gnuplot not found: no plots drawn (the CSVs hold every number)");
    return warnings;
  }
  for (const Axis& axis : kAxes) {
    std::map<double, int> values;
    for (const SweepPoint& p : r.sweep) values[axis.get(p)]++;
    if (values.size() < 2) continue;
    report::Plot error, efficiency;
    error.path = dir + "/error_vs_" + axis.name + ".png";
    error.title = std::string("station position error against ") + axis.label;
    error.x_label = axis.label;
    error.y_label = "station position RMSE (m)";
    error.log_y = true;
    efficiency.path = dir + "/efficiency_vs_" + axis.name + ".png";
    efficiency.title = std::string("efficiency RMSE / sqrt(CRLB) against ") + axis.label;
    efficiency.x_label = axis.label;
    efficiency.y_label = "efficiency (1 = the Cramer-Rao bound), log scale";
    // Log scale: the closed form and OpenCV sit 10-100x above the bound, and
    // the refinement near 1 would be a flat line at the bottom otherwise.
    efficiency.log_y = true;
    report::PlotSeries bound{"sqrt(CRLB)", {}, {}};
    for (const std::string& m : o.methods) {
      report::PlotSeries s{m, {}, {}}, e{m, {}, {}};
      for (const SummaryRow& row : r.summary) {
        if (row.method != m || !OthersAtFirst(r, row.point, axis) || row.trials_ok == 0) continue;
        s.x.push_back(axis.get(row.point));
        s.y.push_back(row.position_rmse_m);
        if (row.efficiency > 0.0) {
          e.x.push_back(axis.get(row.point));
          e.y.push_back(row.efficiency);
        }
        if (m == o.methods.front() && row.sqrt_crlb_position_m > 0.0) {
          bound.x.push_back(axis.get(row.point));
          bound.y.push_back(row.sqrt_crlb_position_m);
        }
      }
      error.series.push_back(s);
      if (!e.x.empty()) efficiency.series.push_back(e);
    }
    if (!bound.x.empty()) error.series.push_back(bound);
    for (report::Plot* p : {&error, &efficiency}) {
      if (p->series.empty()) continue;
      const std::string w = report::WritePlot(*p, gnuplot, app::StopRequested());
      if (!w.empty()) warnings.push_back(w);
    }
  }
  // Closed form against refined, trial by trial.
  const auto& m = o.methods;
  if (std::find(m.begin(), m.end(), "closed_form") != m.end() &&
      std::find(m.begin(), m.end(), "refined") != m.end()) {
    report::Plot scatter;
    scatter.path = dir + "/closed_form_vs_refined.png";
    scatter.title = "station position error per trial: closed form against refinement";
    scatter.x_label = "closed-form position error (m)";
    scatter.y_label = "refined position error (m)";
    scatter.log_x = scatter.log_y = true;
    report::PlotSeries trials{"trials", {}, {}, true}, diagonal{"equal error", {}, {}};
    std::map<std::pair<int, int>, double> closed;
    for (const TrialRecord& t : r.trials) {
      if (t.method == "closed_form" && t.ok) closed[{t.sweep, t.trial}] = t.position_error_m;
    }
    double lo = 1e300, hi = 0.0;
    for (const TrialRecord& t : r.trials) {
      if (t.method != "refined" || !t.ok) continue;
      auto it = closed.find({t.sweep, t.trial});
      if (it == closed.end() || !(it->second > 0.0) || !(t.position_error_m > 0.0)) continue;
      trials.x.push_back(it->second);
      trials.y.push_back(t.position_error_m);
      lo = std::min({lo, it->second, t.position_error_m});
      hi = std::max({hi, it->second, t.position_error_m});
    }
    if (!trials.x.empty()) {
      diagonal.x = {lo, hi};
      diagonal.y = {lo, hi};
      scatter.series = {trials, diagonal};
      const std::string w = report::WritePlot(scatter, gnuplot, app::StopRequested());
      if (!w.empty()) warnings.push_back(w);
    }
  }
  return warnings;
}

// The paper's Table 1 layout: per station (frame), the true distance to the
// landmark, and per method the estimated distance and the position error.
std::string StationsTable(const ExperimentResult& r, const ExperimentOptions& o) {
  std::ostringstream out;
  char line[512];
  for (size_t s = 0; s < r.sweep.size(); ++s) {
    std::snprintf(line, sizeof(line), "noise %.3g px, %d postures per station, trial 0:\n",
                  r.sweep[s].noise_px, r.sweep[s].postures);
    out << line;
    std::vector<const TrialRecord*> records;
    for (const std::string& m : o.methods) {
      for (const TrialRecord& t : r.trials) {
        if (t.sweep == static_cast<int>(s) && t.trial == 0 && t.method == m) records.push_back(&t);
      }
    }
    out << "frame  world_dist_m";
    for (const TrialRecord* t : records) {
      std::snprintf(line, sizeof(line), " | %11s_dist %11s_err", t->method.c_str(), t->method.c_str());
      out << line;
    }
    out << "\n";
    size_t stations = 0;
    for (const TrialRecord* t : records) stations = std::max(stations, t->true_distance_m.size());
    for (size_t k = 0; k < stations; ++k) {
      double truth = 0.0;
      for (const TrialRecord* t : records) {
        if (k < t->true_distance_m.size()) truth = t->true_distance_m[k];
      }
      std::snprintf(line, sizeof(line), "%5zu  %12.3f", k + 1, truth);
      out << line;
      for (const TrialRecord* t : records) {
        if (t->ok && k < t->station_error_m.size()) {
          std::snprintf(line, sizeof(line), " | %16.3f %16.3f", t->estimated_distance_m[k], t->station_error_m[k]);
        } else {
          std::snprintf(line, sizeof(line), " | %16s %16s", "failed", "-");
        }
        out << line;
      }
      out << "\n";
    }
  }
  if (!FLAGS_paper_errors.empty()) out << "paper (Jin, Park and Lee, Table 1): " << FLAGS_paper_errors << "\n";
  return out.str();
}

// Station position sigma against images, one line per policy (median) with
// its 10-90 % band.
std::string DrawPosturesPlot(const PostureExperimentResult& r, const PostureExperimentOptions& o,
                             const std::string& dir) {
  const std::string gnuplot = report::FindGnuplot();
  if (gnuplot.empty()) return "gnuplot not found: no plots drawn (the CSVs hold every number)";
  report::Plot plot;
  plot.path = dir + "/sigma_vs_images.png";
  plot.title = "station " + std::to_string(o.loop.station) +
               " position sigma against images (median over trials, 10-90 % band)";
  plot.x_label = "images at the station (start " + std::to_string(o.loop.start_postures) + " included)";
  plot.y_label = "station position sigma (m)";
  plot.log_y = true;
  for (PosturePolicy p : o.policies) {
    report::PlotSeries s;
    s.title = std::string(PosturePolicyName(p)) + " (median)";
    report::PlotBand band;
    for (const PostureSummaryRow& row : r.summary) {
      if (row.policy != p || row.trials == 0) continue;
      s.x.push_back(row.images);
      s.y.push_back(row.sigma_median_m);
      band.low.push_back(row.sigma_p10_m);
      band.high.push_back(row.sigma_p90_m);
    }
    if (s.x.empty()) continue;
    band.series = plot.series.size();
    band.title = std::string(PosturePolicyName(p)) + " 10-90 %";
    plot.series.push_back(s);
    plot.bands.push_back(band);
  }
  if (r.target_sigma_m > 0.0 && !plot.series.empty()) {
    report::PlotSeries target;
    target.title = "target sigma";
    target.x = {double(o.loop.start_postures), double(o.loop.budget)};
    target.y = {r.target_sigma_m, r.target_sigma_m};
    plot.series.push_back(target);
  }
  if (plot.series.empty()) return "no successful trial: sigma_vs_images.png not drawn";
  return report::WritePlot(plot, gnuplot, app::StopRequested());
}

// The --postures_policy and --policy_* flags; the loop's refinements and
// predictions take the sweep's odometry prior. Errors name the flag.
StatusOr<PostureExperimentOptions> ParsePosturesOptions(const ExperimentOptions& eo) {
  PostureExperimentOptions o;
  auto policies = ParsePosturePolicies(FLAGS_postures_policy);
  if (!policies.ok()) return policies.status();
  o.policies = *policies;
  o.trials = eo.trials;
  o.threads = eo.threads;
  o.seed = eo.seed;
  o.loop.station = FLAGS_policy_station;
  o.loop.start_postures = FLAGS_policy_start;
  o.loop.budget = FLAGS_policy_budget;
  // SIGINT/SIGTERM: every refinement of the loop stops at once (its trial
  // then fails), and nothing is written.
  o.loop.planner.refine.driver.should_stop = app::StopRequested();
  o.loop.planner.refine.priors = eo.priors;
  app::PlannerFlags planner;
  planner.candidates = FLAGS_policy_candidates;
  planner.search_rounds = FLAGS_policy_search_rounds;
  planner.criterion = FLAGS_policy_criterion;
  planner.criterion_flag = "policy_criterion";
  planner.candidates_flag = "policy_candidates";
  planner.search_rounds_flag = "policy_search_rounds";
  if (Status s = app::ApplyPlannerFlags(planner, &o.loop.planner); !s.ok()) return s;
  o.target_sigma_m = FLAGS_policy_target_sigma_m;
  if (Status s = o.Validate(); !s.ok()) return s;
  return o;
}

// The output folder's files are staged and renamed into place together
// (apps/common/output_transaction.h): the plots first, then the CSVs, then
// run.yaml, so that a run.yaml on disk means the whole run finished.
// Nothing, not even the folder, exists before then.
struct Outputs {
  app::OutputTransaction transaction;
  std::string staged;  // the folder's staged copy, where the plots are drawn
};

// Before the run: the folder can be made, and holds no input of the run.
Status DeclareOutputs(Outputs* outputs) {
  outputs->transaction.AddInput(FLAGS_scenario);
  return outputs->transaction.DeclareFolder(FLAGS_out, "the output folder");
}

Status StageOutputs(Outputs* outputs) {
  auto staged = outputs->transaction.StageFolder(FLAGS_out);
  if (!staged.ok()) return staged.status();
  outputs->staged = *staged;
  return Status::Ok();
}

// Writes OUT/<name> for every (name, text), then renames everything into
// place. A signal on the way stops it with nothing written.
int CommitOutputs(Outputs* outputs, const std::vector<std::pair<std::string, std::string>>& files,
                  const std::string& what) {
  for (const auto& [name, text] : files) {
    if (app::Interrupted()) return app::FailInterrupted(what);
    if (Status s = outputs->transaction.WriteFile(FLAGS_out + "/" + name, text); !s.ok()) {
      return app::Fail(outputs->transaction.Describe(s.message()));
    }
  }
  if (Status s = outputs->transaction.Commit(); !s.ok()) {
    if (app::Interrupted()) return app::FailInterrupted(what);
    return app::Fail(outputs->transaction.Describe(s.message()));
  }
  return 0;
}

int RunPosturesMode(const Scenario& scenario_in, const ExperimentOptions& eo, Outputs& outputs) {
  const auto o = ParsePosturesOptions(eo);
  if (!o.ok()) return app::Fail(o.message());
  // One condition: the loop runs at a single sweep point.
  const std::vector<SweepPoint> sweep = BuildSweep(scenario_in, eo);
  if (sweep.size() != 1) {
    return app::Fail("--postures_policy runs at one sweep point; give at most one value to "
                     "--noise_px, --postures, --outlier_rate and --distance_m");
  }
  auto scenario = ScenarioAt(scenario_in, sweep.front());
  if (!scenario.ok()) return app::Fail(scenario.message());
  const std::string what = FLAGS_out + "/postures.csv, postures_summary.csv, postures_reach.csv, run.yaml";
  app::SetInterruptedOutputs(what);

  // One loop per trial and policy.
  app::Progress progress("activecal_experiment", FLAGS_quiet, "loops");
  int total_loops = 0;
  auto result = RunPostureExperiment(*scenario, *o, [&](int done, int total) {
    total_loops = total;
    progress.Update(done, total);
  });
  if (app::Interrupted()) return app::FailInterrupted(what);
  progress.Finish(total_loops, total_loops);
  if (!result.ok()) return app::Fail(result.message());
  int failed = 0;
  const PostureTrialRecord* first_failure = nullptr;
  for (const PostureTrialRecord& t : result->trials) {
    if (!t.ok && !first_failure) first_failure = &t;
    failed += t.ok ? 0 : 1;
  }
  // Nothing to summarise: a table of NaN is no result.
  if (first_failure && failed == static_cast<int>(result->trials.size())) {
    return app::Fail("every loop failed (" + std::to_string(failed) + " of " + std::to_string(failed) +
                     "; the first: " + first_failure->message + "); nothing written");
  }

  if (Status s = StageOutputs(&outputs); !s.ok()) return app::Fail(s.message());
  const std::string w = DrawPosturesPlot(*result, *o, outputs.staged);
  if (app::Interrupted()) return app::FailInterrupted(what);
  if (const int rc = CommitOutputs(&outputs,
                                   {{"postures.csv", PosturesCsv(*result)},
                                    {"postures_summary.csv", PosturesSummaryCsv(*result)},
                                    {"postures_reach.csv", PosturesReachCsv(*result)},
                                    {"run.yaml", RunYaml(eo)}},
                                   what);
      rc != 0) {
    return rc;
  }
  if (!w.empty()) std::cerr << "activecal_experiment: warning: " << outputs.transaction.Describe(w) << "\n";
  if (failed > 0) {
    std::cerr << "activecal_experiment: warning: " << failed
              << " loop(s) failed (see the message column of postures.csv)\n";
  }
  std::cout << PosturesSummaryTable(*result);
  std::cout << "wrote " << FLAGS_out
            << "/postures.csv, postures_summary.csv, postures_reach.csv, run.yaml and "
               "sigma_vs_images.png\n";
  return 0;
}

// The sweep's flags. Errors name the flag.
StatusOr<ExperimentOptions> ParseOptions() {
  ExperimentOptions o;
  o.should_stop = app::StopRequested();
  o.trials = FLAGS_trials;
  o.threads = app::ThreadsFromFlag(FLAGS_threads);
  o.seed = FLAGS_seed;
  const auto loss = app::LossFromFlags(FLAGS_loss, FLAGS_loss_scale_px);
  if (!loss.ok()) return loss.status();
  o.outlier_loss = *loss;
  o.compute_crlb = FLAGS_crlb;
  o.check_convergence = FLAGS_convergence;
  o.search.enabled = FLAGS_search;
  o.random_scenes = FLAGS_random_scenes;
  {
    auto range = ParseList<double>("random_range_m", FLAGS_random_range_m);
    if (!range.ok()) return range.status();
    if (range->size() != 2) return Status::Error("--random_range_m: expected MIN,MAX in metres");
    o.random.min_range_m = (*range)[0];
    o.random.max_range_m = (*range)[1];
  }
  o.check_coverage = FLAGS_coverage;
  o.robot_weights = FLAGS_robot_weights;
  app::ApplyPriorFlags({FLAGS_odometry_sigma_xy_m, FLAGS_odometry_sigma_theta_rad}, &o.priors);
  o.methods = SplitNames(FLAGS_methods);
  const auto seeds = SeedSelection::FromNames(SplitNames(FLAGS_refine_seeds));
  if (!seeds.ok()) return Status::Error("--refine_seeds: " + seeds.message());
  o.refine_seeds = *seeds;
  auto noise = ParseList<double>("noise_px", FLAGS_noise_px);
  auto postures = ParseList<int>("postures", FLAGS_postures);
  auto outliers = ParseList<double>("outlier_rate", FLAGS_outlier_rate);
  auto distance = ParseList<double>("distance_m", FLAGS_distance_m);
  for (const Status* s : {&noise.status(), &postures.status(), &outliers.status(), &distance.status()}) {
    if (!s->ok()) return *s;
  }
  o.noise_px = *noise;
  o.postures = *postures;
  o.outlier_rate = *outliers;
  o.distance_m = *distance;
  if (FLAGS_table != "summary" && FLAGS_table != "stations") {
    return Status::Error("--table: expected summary or stations, got '" + FLAGS_table + "'");
  }
  if (FLAGS_out.empty()) return Status::Error("--out: missing (an output folder is required)");
  if (Status s = o.Validate(); !s.ok()) return s;
  return o;
}

// The Monte Carlo sweep over the methods.
int RunSweepMode(const Scenario& scenario, const ExperimentOptions& o, Outputs& outputs) {
  const std::string what = FLAGS_out + "/trials.csv, summary.csv, run.yaml";
  app::SetInterruptedOutputs(what);
  app::Progress progress("activecal_experiment", FLAGS_quiet);
  int total_trials = 0;
  auto result = RunExperiment(scenario, o, [&](int done, int total) {
    total_trials = total;
    progress.Update(done, total);
  });
  if (app::Interrupted()) return app::FailInterrupted(what);
  progress.Finish(total_trials, total_trials);
  if (!result.ok()) return app::Fail(result.message());
  const TrialRecord* first_failure = nullptr;
  size_t failed = 0;
  for (const TrialRecord& t : result->trials) {
    if (!t.ok && !first_failure) first_failure = &t;
    failed += t.ok ? 0 : 1;
  }
  // Nothing to summarise: an RMSE over no trial is no result.
  if (first_failure && failed == result->trials.size()) {
    return app::Fail("every trial failed (" + std::to_string(failed) + " of " + std::to_string(failed) +
                     "; the first, " + first_failure->method + ": " + first_failure->message + "); nothing written");
  }

  if (Status s = StageOutputs(&outputs); !s.ok()) return app::Fail(s.message());
  const std::vector<std::string> warnings = DrawPlots(*result, o, outputs.staged);
  if (app::Interrupted()) return app::FailInterrupted(what);
  if (const int rc = CommitOutputs(
          &outputs,
          {{"trials.csv", TrialsCsv(*result)}, {"summary.csv", SummaryCsv(*result)}, {"run.yaml", RunYaml(o)}}, what);
      rc != 0) {
    return rc;
  }
  for (const std::string& w : warnings) {
    std::cerr << "activecal_experiment: warning: " << outputs.transaction.Describe(w) << "\n";
  }
  for (const SummaryRow& r : result->summary) {
    if (r.trials_ok == 0) {
      std::cerr << "activecal_experiment: warning: every trial of " << r.method << " failed at noise "
                << r.point.noise_px << " px, " << r.point.postures << " postures (its summary row is nan)\n";
    }
  }
  if (FLAGS_table == "stations") std::cout << StationsTable(*result, o) << "\nover all trials:\n";
  std::cout << SummaryTable(*result);
  std::cout << RandomSceneTable(*result);
  std::cout << "wrote " << FLAGS_out << "/trials.csv, summary.csv, run.yaml and plots\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  app::Help help;
  help.usage =
      "Monte Carlo experiments comparing the closed form, the refinement and OpenCV.\n"
      "Usage: activecal_experiment --scenario=FILE [--trials=N] [--noise_px=LIST] ... --out=DIR\n"
      "Writes OUT/trials.csv, summary.csv, run.yaml and PNG plots (error_vs_*, efficiency_vs_*,\n"
      "closed_form_vs_refined).\n"
      "Active calibration: activecal_experiment --postures_policy=planned,random [--policy_budget=N\n"
      "  --policy_candidates=N --policy_criterion=trace_xy|det|heading ...] --out=DIR runs the\n"
      "  closed loop per trial (both policies on the same seeds) and writes OUT/postures.csv,\n"
      "  postures_summary.csv, postures_reach.csv, run.yaml and sigma_vs_images.png.";
  help.groups = {
      {"input and output", {"scenario", "out", "quiet", "table", "paper_errors"}},
      {"trials and sweeps",
       {"trials", "seed", "threads", "noise_px", "postures", "outlier_rate", "distance_m", "robot_pose_sigma_mm",
        "robot_pose_sigma_deg", "random_scenes", "random_range_m"}},
      {"methods", {"methods", "loss", "loss_scale_px", "robot_weights", "search", "refine_seeds",
                   "odometry_sigma_xy_m", "odometry_sigma_theta_rad"}},
      {"what is measured", {"coverage", "crlb", "convergence"}},
      {"active calibration",
       {"postures_policy", "policy_station", "policy_start", "policy_budget", "policy_candidates",
        "policy_search_rounds", "policy_criterion", "policy_target_sigma_m"}},
  };
  help.examples = {
      "# the paper's Table 1 on the corridor",
      "activecal_experiment --flagfile=datasets/experiments/corridor_table1.flags --out=/tmp/table1",
      "# error and efficiency against the pixel noise, 50 trials a point",
      "activecal_experiment --scenario=datasets/scenarios/corridor.yaml --noise_px=0.25,0.5,1,2 --trials=50 "
      "--out=/tmp/noise",
  };
  app::Init(&argc, &argv, help);
  const auto options = ParseOptions();
  if (!options.ok()) return app::Fail(options.message());
  auto scenario = ReadScenario(FLAGS_scenario);
  if (!scenario.ok()) return app::Fail(scenario.message());
  // The simulated robot pose error, when given, replaces the scenario's (SI units: scale per flag unit).
  const auto robot_sigma = [](const char* flag, double value, double scale, double* out) {
    if (gflags::GetCommandLineFlagInfoOrDie(flag).is_default) return true;
    if (!(value >= 0.0) || !std::isfinite(value)) return false;
    *out = scale * value;
    return true;
  };
  if (!robot_sigma("robot_pose_sigma_mm", FLAGS_robot_pose_sigma_mm, 1e-3, &scenario->robot_pose_sigma_m))
    return app::Fail("--robot_pose_sigma_mm: must be finite and >= 0");
  if (!robot_sigma("robot_pose_sigma_deg", FLAGS_robot_pose_sigma_deg, M_PI / 180.0, &scenario->robot_pose_sigma_rad))
    return app::Fail("--robot_pose_sigma_deg: must be finite and >= 0");
  Outputs outputs;
  if (Status s = DeclareOutputs(&outputs); !s.ok()) return app::Fail("--out: " + s.message());
  if (!FLAGS_postures_policy.empty()) return RunPosturesMode(*scenario, *options, outputs);
  return RunSweepMode(*scenario, *options, outputs);
}

#include "estimation/experiments/posture_experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>

#include "estimation/experiments/experiment.h"
#include "estimation/experiments/parallel_trials.h"

namespace activecal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Linear-interpolated quantile; +inf values sort last, and a quantile that
// touches one is +inf (the median of images-to-reach when most never reach).
double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  if (pos == lo) return v[lo];
  if (std::isinf(v[lo]) || std::isinf(v[hi])) return kInf;
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}


int PolicyIndex(const std::vector<PosturePolicy>& policies, PosturePolicy p) {
  for (size_t i = 0; i < policies.size(); ++i) {
    if (policies[i] == p) return static_cast<int>(i);
  }
  return -1;
}

void Summarize(const PostureExperimentOptions& o, PostureExperimentResult* r) {
  r->start_postures = o.loop.start_postures;
  r->budget = o.loop.budget;
  const int num_policies = static_cast<int>(o.policies.size());
  // Curves: per policy and number of images.
  for (PosturePolicy policy : o.policies) {
    for (int images = o.loop.start_postures; images <= o.loop.budget; ++images) {
      PostureSummaryRow row;
      row.policy = policy;
      row.images = images;
      std::vector<double> sigma, predicted, error, heading;
      for (const PostureTrialRecord& t : r->trials) {
        if (t.policy != policy || !t.ok) continue;
        for (const PostureLoopStep& step : t.result.steps) {
          if (step.images != images) continue;
          sigma.push_back(step.sigmas.sigma_position);
          if (std::isfinite(step.predicted_sigma_position)) predicted.push_back(step.predicted_sigma_position);
          error.push_back(step.position_error_m);
          heading.push_back(step.heading_error_rad);
        }
      }
      row.trials = static_cast<int>(sigma.size());
      row.sigma_median_m = Quantile(sigma, 0.5);
      row.sigma_p10_m = Quantile(sigma, 0.1);
      row.sigma_p90_m = Quantile(sigma, 0.9);
      row.predicted_sigma_median_m = Quantile(predicted, 0.5);
      row.position_error_median_m = Quantile(error, 0.5);
      row.position_error_rmse_m = Rms(error);
      row.heading_error_rmse_rad = Rms(heading);
      r->summary.push_back(row);
    }
  }

  // The target: the flag, or the (upper) median of random's final sigma.
  r->target_from_flag = o.target_sigma_m > 0.0;
  if (r->target_from_flag) {
    r->target_sigma_m = o.target_sigma_m;
  } else {
    const int ref = PolicyIndex(o.policies, PosturePolicy::kRandom) >= 0
                        ? PolicyIndex(o.policies, PosturePolicy::kRandom)
                        : num_policies - 1;
    std::vector<double> finals;
    for (const PostureTrialRecord& t : r->trials) {
      if (t.policy == o.policies[ref] && t.ok) finals.push_back(t.result.steps.back().sigmas.sigma_position);
    }
    std::sort(finals.begin(), finals.end());
    r->target_sigma_m = finals.empty() ? 0.0 : finals[finals.size() / 2];
  }
  for (PostureTrialRecord& t : r->trials) {
    t.images_to_target = t.ok && r->target_sigma_m > 0.0 ? ImagesToReach(t.result, r->target_sigma_m) : kInf;
  }

  // Per policy: images to the target, and the paired ratio against random.
  const int random = PolicyIndex(o.policies, PosturePolicy::kRandom);
  for (int p = 0; p < num_policies; ++p) {
    PostureReachRow row;
    row.policy = o.policies[p];
    std::vector<double> images, paired;
    for (size_t k = 0; k + num_policies <= r->trials.size(); k += num_policies) {
      const PostureTrialRecord& t = r->trials[k + p];
      if (!t.ok) continue;
      images.push_back(t.images_to_target);
      if (t.images_to_target <= o.loop.budget) ++row.trials_reaching;
      if (random >= 0 && r->trials[k + random].ok) {
        const PostureLoopResult& rr = r->trials[k + random].result;
        const double n = ImagesToReach(t.result, rr.steps.back().sigmas.sigma_position);
        if (n > 0.0) paired.push_back(rr.steps.back().images / n);
      }
    }
    row.trials = static_cast<int>(images.size());
    row.median_images = images.empty() ? kInf : Quantile(images, 0.5);
    row.paired_ratio_median = paired.empty() ? 0.0 : Quantile(paired, 0.5);
    r->reach.push_back(row);
  }
  const int planned = PolicyIndex(o.policies, PosturePolicy::kPlanned);
  r->images_ratio = 0.0;
  r->added_images_ratio = 0.0;
  if (planned >= 0 && random >= 0) {
    const double np = r->reach[planned].median_images, nr = r->reach[random].median_images;
    if (std::isfinite(np) && std::isfinite(nr) && np > 0.0) r->images_ratio = nr / np;
    const double start = o.loop.start_postures;
    if (std::isfinite(np) && std::isfinite(nr) && np > start) {
      r->added_images_ratio = (nr - start) / (np - start);
    }
  }
}

}  // namespace

Status PostureExperimentOptions::Validate() const {
  if (policies.empty()) return Status::Error("--postures_policy: at least one policy is needed");
  if (trials < 1) return Status::Error("--trials: must be at least 1");
  if (trials > kMaxTrials || static_cast<int64_t>(trials) * static_cast<int64_t>(policies.size()) > kMaxTrialRuns) {
    return Status::Error("--trials: must be at most " + std::to_string(kMaxTrials) +
                         " and trials x policies at most " + std::to_string(kMaxTrialRuns) +
                         " (datasets/FORMAT.md, Limits), got " + std::to_string(trials));
  }
  if (threads < 1) return Status::Error("--threads: must be at least 1");
  if (threads > kMaxThreads) return Status::Error("--threads: must be at most " + std::to_string(kMaxThreads));
  if (!(target_sigma_m >= 0.0) || !std::isfinite(target_sigma_m)) {
    return Status::Error("--policy_target_sigma_m: must be finite and >= 0 (0: from the random policy)");
  }
  return loop.Validate();
}

StatusOr<std::vector<PosturePolicy>> ParsePosturePolicies(const std::string& list) {
  std::vector<PosturePolicy> out;
  std::stringstream ss(list);
  std::string item;
  std::set<std::string> seen;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    auto p = ParsePosturePolicy(item);
    if (!p.ok()) return Status::Error("--postures_policy: " + p.message());
    if (!seen.insert(item).second) return Status::Error("--postures_policy: '" + item + "' given twice");
    out.push_back(*p);
  }
  if (out.empty()) return Status::Error("--postures_policy: expected planned, random or planned,random");
  return out;
}

StatusOr<PostureExperimentResult> RunPostureExperiment(const Scenario& scenario,
                                                       const PostureExperimentOptions& options,
                                                       const std::function<void(int, int)>& progress) {
  if (Status s = options.Validate(); !s.ok()) return s;
  // The station must exist before any trial runs: every trial would fail on
  // it, leaving a table of NaN.
  const size_t num_stations = scenario.robot.base == BaseType::kPlanar ? scenario.stations.size()
                                                                        : scenario.spatial_stations.size();
  if (options.loop.station < 0 || static_cast<size_t>(options.loop.station) >= num_stations) {
    return Status::Error("--policy_station: " + std::to_string(options.loop.station) +
                         " is out of range: scenario '" + scenario.name + "' has " + std::to_string(num_stations) +
                         " station" + (num_stations == 1 ? "" : "s") + " (0 to " +
                         std::to_string(static_cast<int>(num_stations) - 1) + ")");
  }
  PostureLoopOptions loop = options.loop;
  // The loop's refinement knows the simulation's noise (whitening: the
  // sigmas are then in metres of the real noise), serial (parallel trials).
  if (scenario.noise_px > 0.0) loop.planner.refine.measurement.sigma_px = scenario.noise_px;
  loop.planner.refine.solver.threads = 1;
  const int num_policies = static_cast<int>(options.policies.size());
  const int total = options.trials * num_policies;
  PostureExperimentResult result;
  result.trials.resize(total);
  RunTrials(
      total, options.threads,
      [&](int job) {
        const int trial = job / num_policies, p = job % num_policies;
        PostureTrialRecord& t = result.trials[job];
        t.trial = trial;
        t.seed = ExperimentTrialSeed(options.seed, 0, trial);
        t.policy = options.policies[p];
        PostureLoopOptions lo = loop;
        lo.policy = t.policy;
        auto r = RunPostureLoop(scenario, t.seed, lo);
        if (r.ok()) {
          t.ok = true;
          t.result = std::move(r).value();
        } else {
          t.message = r.message();
        }
      },
      loop.planner.refine.driver.should_stop, progress);
  // Some loops were skipped or cut short: no half-filled table.
  const auto& stop = loop.planner.refine.driver.should_stop;
  if (stop && stop()) return Status::Error("interrupted");
  Summarize(options, &result);
  return result;
}

std::string PosturesCsv(const PostureExperimentResult& result) {
  std::ostringstream out;
  out << "trial,seed,policy,ok,step,images,sigma_position_m,sigma_theta_rad,"
         "predicted_sigma_position_m,position_error_m,heading_error_rad,joints_rad,message\n";
  for (const PostureTrialRecord& t : result.trials) {
    const std::string head = std::to_string(t.trial) + ',' + std::to_string(t.seed) + ',' +
                             PosturePolicyName(t.policy) + ',' + (t.ok ? "1" : "0") + ',';
    if (!t.ok) {
      out << head << ",,,,,,,," << CsvField(t.message) << '\n';
      continue;
    }
    for (size_t s = 0; s < t.result.steps.size(); ++s) {
      const PostureLoopStep& step = t.result.steps[s];
      std::string joints;
      for (int j = 0; j < step.joints.size(); ++j) joints += (j ? " " : "") + CsvNumber(step.joints[j]);
      out << head << s << ',' << step.images << ',' << CsvNumber(step.sigmas.sigma_position) << ','
          << CsvNumber(step.sigmas.sigma_theta) << ',' << CsvNumber(step.predicted_sigma_position) << ','
          << CsvNumber(step.position_error_m) << ',' << CsvNumber(step.heading_error_rad) << ',' << joints
          << ",\n";
    }
  }
  return out.str();
}

std::string PosturesSummaryCsv(const PostureExperimentResult& result) {
  std::ostringstream out;
  out << "policy,images,trials,sigma_position_median_m,sigma_position_p10_m,sigma_position_p90_m,"
         "predicted_sigma_position_median_m,position_error_median_m,position_error_rmse_m,"
         "heading_error_rmse_rad\n";
  for (const PostureSummaryRow& r : result.summary) {
    out << PosturePolicyName(r.policy) << ',' << r.images << ',' << r.trials << ','
        << CsvNumber(r.sigma_median_m) << ',' << CsvNumber(r.sigma_p10_m) << ',' << CsvNumber(r.sigma_p90_m) << ','
        << CsvNumber(r.predicted_sigma_median_m) << ',' << CsvNumber(r.position_error_median_m) << ','
        << CsvNumber(r.position_error_rmse_m) << ',' << CsvNumber(r.heading_error_rmse_rad) << '\n';
  }
  return out.str();
}

std::string PosturesReachCsv(const PostureExperimentResult& result) {
  std::ostringstream out;
  out << "policy,target_sigma_m,target_from,trials,trials_reaching,median_images_to_target,"
         "images_ratio_random_over_planned,added_images_ratio_random_over_planned,"
         "paired_ratio_median\n";
  for (const PostureReachRow& r : result.reach) {
    out << PosturePolicyName(r.policy) << ',' << CsvNumber(result.target_sigma_m) << ','
        << (result.target_from_flag ? "flag" : "random_median_at_budget") << ',' << r.trials << ','
        << r.trials_reaching << ',' << CsvNumber(r.median_images) << ',' << CsvNumber(result.images_ratio)
        << ',' << CsvNumber(result.added_images_ratio) << ',' << CsvNumber(r.paired_ratio_median) << '\n';
  }
  return out.str();
}

std::string PosturesSummaryTable(const PostureExperimentResult& result) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-8s %6s %6s | %11s %11s %11s | %11s | %11s %11s | %10s\n",
                "policy", "images", "trials", "sigma_med_m", "sigma_p10_m", "sigma_p90_m",
                "pred_med_m", "err_med_m", "err_rmse_m", "head_rmse");
  out << line;
  for (const PostureSummaryRow& r : result.summary) {
    std::snprintf(line, sizeof(line),
                  "%-8s %6d %6d | %11.4g %11.4g %11.4g | %11.4g | %11.4g %11.4g | %10.3g\n",
                  PosturePolicyName(r.policy), r.images, r.trials, r.sigma_median_m, r.sigma_p10_m,
                  r.sigma_p90_m, r.predicted_sigma_median_m, r.position_error_median_m,
                  r.position_error_rmse_m, r.heading_error_rmse_rad);
    out << line;
  }
  std::snprintf(line, sizeof(line), "target station position sigma %.4g m (%s)\n",
                result.target_sigma_m,
                result.target_from_flag ? "--policy_target_sigma_m"
                                        : "median of random's sigma at the budget");
  out << line;
  for (const PostureReachRow& r : result.reach) {
    std::snprintf(line, sizeof(line),
                  "%-8s reaches it in %d/%d trials; median images to reach it %.3g",
                  PosturePolicyName(r.policy), r.trials_reaching, r.trials, r.median_images);
    out << line;
    if (r.paired_ratio_median > 0.0) {
      std::snprintf(line, sizeof(line),
                    "; paired ratio (random's images at the budget / its images to random's own "
                    "final sigma) median %.3g",
                    r.paired_ratio_median);
      out << line;
    }
    out << "\n";
  }
  if (result.images_ratio > 0.0) {
    std::snprintf(line, sizeof(line),
                  "images ratio random / planned (medians): %.3g; added images only (the %d "
                  "starting images left out): %.3g\n",
                  result.images_ratio, result.start_postures, result.added_images_ratio);
    out << line;
  }
  return out.str();
}

}  // namespace activecal

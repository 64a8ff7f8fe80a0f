#include "estimation/experiments/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <map>
#include <sstream>

#include "estimation/closed_form/closed_form_seed.h"
#include "estimation/experiments/parallel_trials.h"
#include "estimation/refine/calibration.h"
#include "estimation/refine/cramer_rao.h"
#include "estimation/refine/opencv_baseline.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/seeds.h"
#include "estimation/refine/uncertainty.h"

namespace activecal {
namespace {

// SplitMix64: decorrelates the per-trial seeds derived from one seed.
uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t TrialSeed(uint64_t seed, int sweep, int trial) {
  return Mix(Mix(seed) ^ Mix((static_cast<uint64_t>(sweep) << 32) | static_cast<uint32_t>(trial)));
}

// Fills the error fields of a record from an estimate.
void ScoreEstimate(const Simulation& sim, const CalibrationEstimate& estimate, TrialRecord* r) {
  const EstimateErrors errors = CompareWithTruth(estimate, sim.truth);
  const Eigen::Vector3d landmark = sim.dataset.landmark.world_from_landmark.translation;
  for (size_t k = 0; k < errors.position_m.size(); ++k) {
    const Eigen::Vector3d t = sim.truth.WorldFromBase(k).translation;
    const Eigen::Vector3d e = estimate.world_from_base[k].translation;
    r->station_error_m.push_back(errors.position_m[k]);
    r->true_distance_m.push_back(std::hypot(t.x() - landmark.x(), t.y() - landmark.y()));
    r->estimated_distance_m.push_back(std::hypot(e.x() - landmark.x(), e.y() - landmark.y()));
  }
  r->position_error_m = errors.position_rms_m;
  r->heading_error_rad = errors.heading_rms_rad;
  r->focal_rel_error = errors.focal_rel;
  r->scale_error = errors.scale_x;
  if (!errors.AllFinite()) {
    r->ok = false;
    r->message = "non-finite estimate";
  }
}

RefineOptions RefineOptionsFor(const ExperimentOptions& options, const SweepPoint& point) {
  RefineOptions ro;
  // The experiment knows its noise: whitening and the observability bounds
  // then speak of the real sigma (any sigma gives the same estimate).
  if (point.noise_px > 0.0) ro.measurement.sigma_px = point.noise_px;
  const bool has_outliers = point.outlier_rate > 0.0;
  ro.driver.compute_covariance = false;  // the Monte Carlo spread is the measured quantity
  ro.solver.threads = 1;                 // parallelism is over trials
  ro.driver.should_stop = options.should_stop;
  ro.priors = options.priors;
  if (has_outliers) ro.measurement.SetAllLosses(options.outlier_loss.type, options.outlier_loss.scale_px);
  return ro;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

}  // namespace

namespace {

// Median, 90th percentile and RMS of a sample.
// Of no value at all: NaN (written "nan"), never a 0 that reads as a
// perfect result.
void Spread(const std::vector<double>& v, double* median, double* p90, double* rms) {
  if (v.empty()) {
    *median = *p90 = *rms = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  *median = Quantile(v, 0.5);
  *p90 = Quantile(v, 0.9);
  *rms = Rms(v);
}

}  // namespace

double Rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

std::string CsvNumber(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

uint64_t ExperimentTrialSeed(uint64_t seed, int sweep, int trial) { return TrialSeed(seed, sweep, trial); }

Status ExperimentOptions::Validate() const {
  if (trials < 1) return Status::Error("--trials: must be at least 1");
  if (trials > kMaxTrials) {
    return Status::Error("--trials: must be at most " + std::to_string(kMaxTrials) +
                         " (datasets/FORMAT.md, Limits), got " + std::to_string(trials));
  }
  if (threads < 1) return Status::Error("--threads: must be at least 1");
  if (threads > kMaxThreads) return Status::Error("--threads: must be at most " + std::to_string(kMaxThreads));
  if (methods.empty()) return Status::Error("--methods: at least one method is needed");
  for (const auto& [flag, size] : std::vector<std::pair<const char*, size_t>>{
           {"--noise_px", noise_px.size()}, {"--postures", postures.size()}, {"--outlier_rate", outlier_rate.size()},
           {"--distance_m", distance_m.size()}}) {
    if (size > kMaxSweepValues) {
      return Status::Error(std::string(flag) + ": at most " + std::to_string(kMaxSweepValues) + " values, got " +
                           std::to_string(size));
    }
  }
  const int64_t runs = static_cast<int64_t>(trials) * static_cast<int64_t>(std::max<size_t>(1, noise_px.size())) *
                       static_cast<int64_t>(std::max<size_t>(1, postures.size())) *
                       static_cast<int64_t>(std::max<size_t>(1, outlier_rate.size())) *
                       static_cast<int64_t>(std::max<size_t>(1, distance_m.size())) *
                       static_cast<int64_t>(methods.size());
  if (runs > kMaxTrialRuns) {
    return Status::Error("--trials and the sweep: " + std::to_string(runs) +
                         " runs (trials x sweep points x methods), more than the limit of " +
                         std::to_string(kMaxTrialRuns) + " (datasets/FORMAT.md, Limits)");
  }
  for (const std::string& m : methods) {
    const auto& known = KnownExperimentMethods();
    if (std::find(known.begin(), known.end(), m) == known.end()) {
      return Status::Error("--methods: unknown method '" + m + "' (known: closed_form, refined, opencv)");
    }
  }
  for (double v : noise_px) {
    if (!(v >= 0.0) || !std::isfinite(v)) return Status::Error("--noise_px: values must be finite and >= 0");
  }
  for (int p : postures) {
    if (p < 1) return Status::Error("--postures: values must be at least 1");
  }
  for (double v : outlier_rate) {
    if (!(v >= 0.0 && v <= 1.0)) return Status::Error("--outlier_rate: values must lie in [0, 1]");
  }
  for (double v : distance_m) {
    if (!(v > 0.0) || !std::isfinite(v)) return Status::Error("--distance_m: values must be positive");
  }
  if (!(outlier_loss.scale_px > 0.0) || !std::isfinite(outlier_loss.scale_px)) {
    return Status::Error("--loss_scale_px: must be positive");
  }
  if (!refine_seeds.Any()) return Status::Error("--refine_seeds: at least one seed is needed");
  for (double v : {priors.odometry_sigma_xy_m, priors.odometry_sigma_theta_rad}) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      return Status::Error("--odometry_sigma_xy_m, --odometry_sigma_theta_rad: must be finite and >= 0");
    }
  }
  if ((priors.odometry_sigma_xy_m > 0.0) != (priors.odometry_sigma_theta_rad > 0.0)) {
    return Status::Error("--odometry_sigma_xy_m and --odometry_sigma_theta_rad: give both or neither");
  }
  if (const Status s = priors.Validate(); !s.ok()) return s;
  if (random_scenes) {
    if (!postures.empty() || !distance_m.empty())
      return Status::Error("--random_scenes: each scene draws its own postures and distances (no --postures or "
                           "--distance_m)");
    if (const Status s = random.Validate(); !s.ok()) return s;
  }
  if (const Status s = search.Validate(); !s.ok()) return s;
  return Status::Ok();
}

std::vector<SweepPoint> BuildSweep(const Scenario& s, const ExperimentOptions& o) {
  const std::vector<double> noise = o.noise_px.empty() ? std::vector<double>{s.noise_px} : o.noise_px;
  const std::vector<int> postures =
      o.postures.empty() ? std::vector<int>{s.postures_per_station} : o.postures;
  const std::vector<double> outliers =
      o.outlier_rate.empty() ? std::vector<double>{s.outlier_rate} : o.outlier_rate;
  const std::vector<double> distance = o.distance_m.empty() ? std::vector<double>{0.0} : o.distance_m;
  std::vector<SweepPoint> sweep;
  for (double d : distance) {
    for (double r : outliers) {
      for (int p : postures) {
        for (double n : noise) sweep.push_back(SweepPoint{n, p, r, d});
      }
    }
  }
  return sweep;
}

StatusOr<Scenario> ScenarioAt(const Scenario& scenario, const SweepPoint& point) {
  Scenario s = scenario;
  s.noise_px = point.noise_px;
  s.postures_per_station = point.postures;
  s.outlier_rate = point.outlier_rate;
  if (point.distance_m > 0.0) {
    if (s.robot.base != BaseType::kPlanar) {
      return Status::Error("--distance_m: only planar-base scenarios can be moved");
    }
    const Eigen::Vector3d l = s.landmark.world_from_landmark.translation;
    for (Pose2d& p : s.stations) {
      const Eigen::Vector2d dir(p.x - l.x(), p.y - l.y());
      if (!(dir.norm() > 1e-9)) return Status::Error("a station stands under the landmark");
      const Eigen::Vector2d moved = Eigen::Vector2d(l.x(), l.y()) + point.distance_m * dir.normalized();
      p.x = moved.x();
      p.y = moved.y();
    }
  }
  return s;
}

// Whether the truth lies within `k` of the uncertainty analysis' sigmas on
// each axis: rotations as the left perturbation the sigmas are about
// (R_est = Exp(e) R_true, e about the parent's axes), translations along the
// parent's axes, planar stations x, y and heading.
void CheckCoverage(const Simulation& sim, const CalibrationRun& run, const RefineOptions& refine, double k,
                   bool robot_weights, TrialRecord* r) {
  UncertaintyOptions uo;
  uo.robot.reweight = robot_weights;
  for (const AlternativeMinimum& a : run.search.ambiguities) uo.ambiguous_alternatives.push_back({a.estimate, a.message});
  auto u = AnalyzeUncertainty(sim.dataset, run.refine, refine, uo);
  if (!u.ok() || !u->has_covariance) return;
  r->robot_sigma_m = u->noise.robot_sigma_translation_m;
  r->robot_sigma_rad = u->noise.robot_sigma_rotation_rad;
  r->noise_sigma_px = u->noise.sigma_px;
  const auto within = [k](double error, double sigma) { return std::abs(error) <= k * sigma; };
  const auto pose = [&](const PoseSigma& p, const Rigid3d& truth, int* axes, int* in) {
    const Eigen::AngleAxisd aa(p.pose.RotationMatrix() * truth.RotationMatrix().transpose());
    const Eigen::Vector3d rot = aa.angle() * aa.axis();
    const Eigen::Vector3d t = p.pose.translation - truth.translation;
    for (int i = 0; i < 3; ++i) {
      if (p.translation_sigma_m[i] > 0.0) {
        ++*axes;
        *in += within(t[i], p.translation_sigma_m[i]);
      }
      if (p.rotation_sigma_rad[i] > 0.0) {
        ++*axes;
        *in += within(rot[i], p.rotation_sigma_rad[i]);
      }
    }
  };
  r->hand_eye_axes = 0;
  if (u->hand_eye.has_sigma) pose(u->hand_eye, sim.truth.hand_from_camera, &r->hand_eye_axes, &r->hand_eye_within);
  r->station_axes = 0;
  for (size_t s = 0; s < u->stations.size() && s < static_cast<size_t>(sim.truth.num_stations()); ++s) {
    const PoseSigma& p = u->stations[s];
    if (!p.has_sigma) continue;
    const Rigid3d truth = sim.truth.WorldFromBase(static_cast<int>(s));
    if (p.planar) {
      const Pose2d e = Rigid3ToPlanar(p.pose), t = Rigid3ToPlanar(truth);
      const double dtheta = std::remainder(e.theta - t.theta, 2.0 * M_PI);
      const double err[3] = {e.x - t.x, e.y - t.y, dtheta};
      for (int i = 0; i < 3; ++i) {
        if (!(p.planar_sigma[i] > 0.0)) continue;
        ++r->station_axes;
        r->station_within += within(err[i], p.planar_sigma[i]);
      }
    } else {
      pose(p, truth, &r->station_axes, &r->station_within);
    }
  }
}

TrialRecord RunMethod(const std::string& method, const Simulation& sim,
                      const ExperimentOptions& options, const SweepPoint& point) {
  TrialRecord r;
  r.method = method;
  const auto start = std::chrono::steady_clock::now();
  const Dataset& d = sim.dataset;
  if (method == "closed_form") {
    auto cf = BestClosedForm(d, CalibrationOptions());
    if (!cf.ok()) {
      r.message = cf.message();
    } else {
      r.ok = true;
      ScoreEstimate(sim, cf->estimate, &r);
    }
  } else if (method == "refined") {
    CalibrationOptions co;
    co.refine = RefineOptionsFor(options, point);
    co.seeds.kinds = options.refine_seeds;
    co.search = options.search;
    auto result = CalibrateDataset(d, co);
    if (!result.ok()) {
      r.message = result.message();
    } else {
      r.ok = true;
      r.iterations = result->refine.summary.iterations;
      const CalibrationEstimate& e = result->refine.summary.estimate;
      ScoreEstimate(sim, e, &r);
      r.final_cost = result->refine.summary.final_cost;
      r.ambiguities = static_cast<int>(result->search.ambiguities.size());
      r.search_improved = result->search.improved ? 1 : 0;
      if (options.check_coverage) {
        CheckCoverage(sim, *result, co.refine, options.coverage_sigmas, options.robot_weights, &r);
      }
      if (options.check_convergence) {
        // The minimum nearest the truth: seeded with the truth itself.
        RefineOptions ro = co.refine;
        ro.driver.compute_covariance = false;
        auto truth = Refine(d, {NamedSeed{"truth", EstimateFromTruth(d, sim.truth)}}, ro);
        if (truth.ok()) {
          r.truth_seeded_cost = truth->summary.final_cost;
          TrialRecord scored;
          ScoreEstimate(sim, truth->summary.estimate, &scored);
          r.truth_seeded_position_error_m = scored.position_error_m;
          r.reached_global =
              r.final_cost <= r.truth_seeded_cost * (1.0 + kConvergenceCostTolerance) + 1e-12 ? 1 : 0;
        }
      }
    }
  } else if (method == "opencv") {
    auto result = RunOpenCvBaseline(d);
    if (!result.ok()) {
      r.message = result.message();
    } else {
      r.ok = true;
      CalibrationEstimate e = NominalCalibration(d);
      e.camera = result->camera;
      e.hand_from_camera = result->hand_from_camera;
      e.world_from_base = result->world_from_base;
      ScoreEstimate(sim, e, &r);
    }
  } else {
    r.message = "unknown method";
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

StatusOr<ExperimentResult> RunExperiment(const Scenario& scenario, const ExperimentOptions& options,
                                         const std::function<void(int, int)>& progress) {
  const Status valid = options.Validate();
  if (!valid.ok()) return valid;
  ExperimentResult result;
  result.sweep = BuildSweep(scenario, options);
  std::vector<Scenario> scenarios;
  for (const SweepPoint& p : result.sweep) {
    auto s = ScenarioAt(scenario, p);
    if (!s.ok()) return s.status();
    scenarios.push_back(*s);
  }
  const int num_methods = static_cast<int>(options.methods.size());
  const int total = static_cast<int>(result.sweep.size()) * options.trials;
  result.trials.resize(static_cast<size_t>(total) * num_methods);

  RunTrials(
      total, options.threads,
      [&](int job) {
        const int sweep = job / options.trials, trial = job % options.trials;
        const uint64_t seed = TrialSeed(options.seed, sweep, trial);
        StatusOr<Simulation> sim = Status::Error("no scene");
        std::string scene;
        if (options.random_scenes) {
          RandomSceneOptions ro = options.random;
          ro.noise_px = result.sweep[sweep].noise_px;
          ro.outlier_rate = result.sweep[sweep].outlier_rate;
          auto drawn = DrawRandomScene(ro, seed);
          if (drawn.ok()) {
            scene = drawn->name;
            sim = Simulate(*drawn, seed);
          } else {
            sim = drawn.status();
          }
        } else {
          sim = Simulate(scenarios[sweep], seed);
        }
        double crlb_pos = 0.0, crlb_head = 0.0;
        std::vector<double> station_sigma;
        if (sim.ok() && options.compute_crlb) {
          SweepPoint clean = result.sweep[sweep];
          clean.outlier_rate = 0.0;
          auto bound = ComputeCramerRaoBound(sim->dataset, sim->truth, RefineOptionsFor(options, clean));
          if (bound.ok()) {
            crlb_pos = Rms(bound->station_position_sigma_m);
            crlb_head = Rms(bound->station_heading_sigma_rad);
            station_sigma = bound->station_position_sigma_m;
          }
        }
        for (int m = 0; m < num_methods; ++m) {
          TrialRecord r;
          if (sim.ok()) {
            r = RunMethod(options.methods[m], *sim, options, result.sweep[sweep]);
          } else {
            r.method = options.methods[m];
            r.message = "simulation failed: " + sim.message();
          }
          r.sweep = sweep;
          r.trial = trial;
          r.seed = seed;
          r.scene = scene;
          r.crlb_position_m = crlb_pos;
          r.crlb_heading_rad = crlb_head;
          if (!r.true_distance_m.empty()) {
            std::vector<double> d = r.true_distance_m;
            std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
            r.range_m = d[d.size() / 2];
          }
          if (r.ok && station_sigma.size() == r.station_error_m.size() && !station_sigma.empty()) {
            double worst = 0.0;
            for (size_t k = 0; k < station_sigma.size(); ++k)
              if (station_sigma[k] > 0.0) worst = std::max(worst, r.station_error_m[k] / station_sigma[k]);
            r.worst_station_sigmas = worst;
          }
          result.trials[static_cast<size_t>(job) * num_methods + m] = std::move(r);
        }
      },
      options.should_stop, progress);
  // Some trials were skipped or cut short: no half-filled table.
  if (options.should_stop && options.should_stop()) return Status::Error("interrupted");

  result.summary = Summarize(result.sweep, result.trials, options.methods);
  return result;
}

std::vector<SummaryRow> Summarize(const std::vector<SweepPoint>& sweep,
                                  const std::vector<TrialRecord>& trials,
                                  const std::vector<std::string>& methods) {
  std::vector<SummaryRow> rows;
  for (size_t s = 0; s < sweep.size(); ++s) {
    for (const std::string& method : methods) {
      SummaryRow row;
      row.point = sweep[s];
      row.method = method;
      std::vector<double> pos, head, focal, scale, secs, crlb_pos, crlb_head, robot_m, robot_rad, noise_px;
      int he_axes = 0, he_in = 0, st_axes = 0, st_in = 0;
      for (const TrialRecord& t : trials) {
        if (t.sweep != static_cast<int>(s) || t.method != method) continue;
        if (t.ok && t.hand_eye_axes >= 0) {
          he_axes += t.hand_eye_axes;
          he_in += t.hand_eye_within;
          st_axes += t.station_axes;
          st_in += t.station_within;
          robot_m.push_back(t.robot_sigma_m);
          robot_rad.push_back(t.robot_sigma_rad);
          noise_px.push_back(t.noise_sigma_px);
        }
        if (t.crlb_position_m > 0.0) crlb_pos.push_back(t.crlb_position_m);
        if (t.crlb_heading_rad > 0.0) crlb_head.push_back(t.crlb_heading_rad);
        if (t.reached_global >= 0) {
          ++row.convergence_checked;
          row.convergence_reached += t.reached_global;
        }
        if (!t.ok) {
          ++row.trials_failed;
          continue;
        }
        ++row.trials_ok;
        pos.push_back(t.position_error_m);
        head.push_back(t.heading_error_rad);
        focal.push_back(std::abs(t.focal_rel_error));
        scale.push_back(std::abs(t.scale_error));
        secs.push_back(t.seconds);
      }
      Spread(pos, &row.position_median_m, &row.position_p90_m, &row.position_rmse_m);
      Spread(head, &row.heading_median_rad, &row.heading_p90_rad, &row.heading_rmse_rad);
      Spread(focal, &row.focal_median, &row.focal_p90, &row.focal_rmse);
      Spread(scale, &row.scale_median, &row.scale_p90, &row.scale_rmse);
      row.sqrt_crlb_position_m = Rms(crlb_pos);
      row.sqrt_crlb_heading_rad = Rms(crlb_head);
      row.efficiency = row.trials_ok == 0 ? std::numeric_limits<double>::quiet_NaN()
                       : row.sqrt_crlb_position_m > 0.0 ? row.position_rmse_m / row.sqrt_crlb_position_m
                                                        : 0.0;
      row.seconds_median = secs.empty() ? std::numeric_limits<double>::quiet_NaN() : Quantile(secs, 0.5);
      if (he_axes > 0) row.hand_eye_coverage = static_cast<double>(he_in) / he_axes;
      if (st_axes > 0) row.station_coverage = static_cast<double>(st_in) / st_axes;
      if (!robot_m.empty()) {
        row.robot_sigma_median_m = Quantile(robot_m, 0.5);
        row.robot_sigma_median_rad = Quantile(robot_rad, 0.5);
        row.noise_sigma_median_px = Quantile(noise_px, 0.5);
      }
      rows.push_back(row);
    }
  }
  return rows;
}

std::string TrialsCsv(const ExperimentResult& result) {
  std::ostringstream out;
  out << "sweep,noise_px,postures,outlier_rate,distance_m,trial,seed,method,ok,position_error_m,"
         "heading_error_rad,focal_rel_error,scale_error,seconds,iterations,crlb_position_m,"
         "crlb_heading_rad,message,final_cost,truth_seeded_cost,truth_seeded_position_error_m,"
         "reached_global_minimum,hand_eye_axes,hand_eye_within,station_axes,station_within,robot_sigma_m,"
         "robot_sigma_rad,noise_sigma_px,ambiguities,search_improved,worst_station_sigmas,range_m,scene\n";
  for (const TrialRecord& t : result.trials) {
    const SweepPoint& p = result.sweep[t.sweep];
    out << t.sweep << ',' << CsvNumber(p.noise_px) << ',' << p.postures << ',' << CsvNumber(p.outlier_rate) << ','
        << CsvNumber(p.distance_m) << ',' << t.trial << ',' << t.seed << ',' << t.method << ','
        << (t.ok ? 1 : 0) << ',' << CsvNumber(t.position_error_m) << ',' << CsvNumber(t.heading_error_rad) << ','
        << CsvNumber(t.focal_rel_error) << ',' << CsvNumber(t.scale_error) << ',' << CsvNumber(t.seconds) << ','
        << t.iterations << ',' << CsvNumber(t.crlb_position_m) << ',' << CsvNumber(t.crlb_heading_rad) << ','
        << CsvField(t.message) << ',' << CsvNumber(t.final_cost) << ',' << CsvNumber(t.truth_seeded_cost) << ','
        << CsvNumber(t.truth_seeded_position_error_m) << ',' << t.reached_global << ',' << t.hand_eye_axes << ','
        << t.hand_eye_within << ',' << t.station_axes << ',' << t.station_within << ',' << CsvNumber(t.robot_sigma_m)
        << ',' << CsvNumber(t.robot_sigma_rad) << ',' << CsvNumber(t.noise_sigma_px) << ',' << t.ambiguities << ','
        << t.search_improved << ',' << CsvNumber(t.worst_station_sigmas) << ',' << CsvNumber(t.range_m) << ','
        << CsvField(t.scene) << '\n';
  }
  return out.str();
}

std::string SummaryCsv(const ExperimentResult& result) {
  std::ostringstream out;
  out << "noise_px,postures,outlier_rate,distance_m,method,trials_ok,trials_failed,"
         "position_median_m,position_p90_m,position_rmse_m,heading_median_rad,heading_p90_rad,"
         "heading_rmse_rad,focal_median,focal_p90,focal_rmse,scale_median,scale_p90,scale_rmse,"
         "sqrt_crlb_position_m,sqrt_crlb_heading_rad,efficiency,seconds_median,convergence_checked,"
         "convergence_reached,hand_eye_coverage,station_coverage,robot_sigma_median_m,robot_sigma_median_rad,"
         "noise_sigma_median_px\n";
  for (const SummaryRow& r : result.summary) {
    out << CsvNumber(r.point.noise_px) << ',' << r.point.postures << ',' << CsvNumber(r.point.outlier_rate) << ','
        << CsvNumber(r.point.distance_m) << ',' << r.method << ',' << r.trials_ok << ',' << r.trials_failed
        << ',' << CsvNumber(r.position_median_m) << ',' << CsvNumber(r.position_p90_m) << ','
        << CsvNumber(r.position_rmse_m) << ',' << CsvNumber(r.heading_median_rad) << ','
        << CsvNumber(r.heading_p90_rad) << ',' << CsvNumber(r.heading_rmse_rad) << ',' << CsvNumber(r.focal_median)
        << ',' << CsvNumber(r.focal_p90) << ',' << CsvNumber(r.focal_rmse) << ',' << CsvNumber(r.scale_median) << ','
        << CsvNumber(r.scale_p90) << ',' << CsvNumber(r.scale_rmse) << ',' << CsvNumber(r.sqrt_crlb_position_m) << ','
        << CsvNumber(r.sqrt_crlb_heading_rad) << ',' << CsvNumber(r.efficiency) << ','
        << CsvNumber(r.seconds_median) << ',' << r.convergence_checked << ',' << r.convergence_reached << ','
        << CsvNumber(r.hand_eye_coverage) << ',' << CsvNumber(r.station_coverage) << ','
        << CsvNumber(r.robot_sigma_median_m) << ',' << CsvNumber(r.robot_sigma_median_rad) << ','
        << CsvNumber(r.noise_sigma_median_px) << '\n';
  }
  return out.str();
}

std::string SummaryTable(const ExperimentResult& result) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof(line), "%8s %4s %6s %6s  %-11s %5s | %9s %9s %9s | %9s %9s | %9s %9s | %9s %6s\n",
                "noise_px", "post", "outl", "dist_m", "method", "ok", "pos_med_m", "pos_p90_m",
                "pos_rmse", "head_med", "head_rmse", "f_rel_med", "S_med", "sqrtCRLB", "eff");
  out << line;
  for (const SummaryRow& r : result.summary) {
    std::snprintf(line, sizeof(line),
                  "%8.3g %4d %6.3g %6.3g  %-11s %2d/%-2d | %9.4g %9.4g %9.4g | %9.3g %9.3g | %9.3g %9.3g | %9.4g %6.3g\n",
                  r.point.noise_px, r.point.postures, r.point.outlier_rate, r.point.distance_m,
                  r.method.c_str(), r.trials_ok, r.trials_ok + r.trials_failed, r.position_median_m,
                  r.position_p90_m, r.position_rmse_m, r.heading_median_rad, r.heading_rmse_rad,
                  r.focal_median, r.scale_median, r.sqrt_crlb_position_m, r.efficiency);
    out << line;
  }
  for (const SummaryRow& r : result.summary) {
    if (std::isnan(r.hand_eye_coverage) && std::isnan(r.station_coverage)) continue;
    std::snprintf(line, sizeof(line),
                  "coverage at noise %.3g px, %d postures, %s: hand-eye axes within the sigmas %.4f, station axes "
                  "%.4f; estimated robot noise (median) %.3g mm, %.3g deg, pixel noise %.3g px\n",
                  r.point.noise_px, r.point.postures, r.method.c_str(), r.hand_eye_coverage, r.station_coverage,
                  1e3 * r.robot_sigma_median_m, r.robot_sigma_median_rad * 180.0 / M_PI, r.noise_sigma_median_px);
    out << line;
  }
  for (const SummaryRow& r : result.summary) {
    if (r.convergence_checked == 0) continue;
    std::snprintf(line, sizeof(line),
                  "convergence at noise %.3g px, %d postures: %d of %d trials reached the global minimum "
                  "(the one found from the truth, cost to %.0e relative)\n",
                  r.point.noise_px, r.point.postures, r.convergence_reached, r.convergence_checked,
                  kConvergenceCostTolerance);
    out << line;
  }
  return out.str();
}

std::string RandomSceneTable(const ExperimentResult& result) {
  static const char* kBuckets[3] = {"under 2.5 m", "2.5-5 m", "over 5 m"};
  const auto bucket = [](double range) { return range < 2.5 ? 0 : range <= 5.0 ? 1 : 2; };
  std::ostringstream out;
  bool any = false;
  for (size_t p = 0; p < result.sweep.size(); ++p) {
    for (int b = 0; b < 3; ++b) {
      struct Tally {
        int trials = 0, checked = 0, reached = 0, far = 0, far_flagged = 0, flagged = 0, improved = 0;
        std::vector<double> error, crlb;
      };
      std::map<std::string, Tally> by_method;
      for (const TrialRecord& t : result.trials) {
        if (t.sweep != static_cast<int>(p) || !t.ok || !(t.range_m > 0.0) || bucket(t.range_m) != b) continue;
        Tally& y = by_method[t.method];
        ++y.trials;
        if (t.reached_global >= 0) {
          ++y.checked;
          y.reached += t.reached_global;
        }
        const bool flagged = t.ambiguities > 0;
        y.flagged += flagged;
        y.improved += t.search_improved > 0;
        if (t.worst_station_sigmas > kFarSigmas) {
          ++y.far;
          y.far_flagged += flagged;
        }
        if (t.crlb_position_m > 0.0) {
          y.error.push_back(t.position_error_m);
          y.crlb.push_back(t.crlb_position_m);
        }
      }
      for (const auto& [method, y] : by_method) {
        if (y.trials == 0) continue;
        any = true;
        char line[512];
        const double ratio = y.crlb.empty() ? std::numeric_limits<double>::quiet_NaN() : Rms(y.error) / Rms(y.crlb);
        std::snprintf(line, sizeof(line), "%8.3g  %-12s %-12s %6d | %7s | %4d %8s | %4d %5d | %8.3g\n",
                      result.sweep[p].noise_px, kBuckets[b], method.c_str(), y.trials,
                      y.checked ? (std::to_string(y.reached) + "/" + std::to_string(y.checked)).c_str() : "-", y.far,
                      method == "refined" ? (std::to_string(y.far_flagged) + "/" + std::to_string(y.far)).c_str()
                                          : "-",
                      y.flagged, y.improved, ratio);
        out << line;
      }
    }
  }
  if (!any) return "";
  return "random scenes by range (far: worst station > " + std::to_string(static_cast<int>(kFarSigmas)) +
         " Cramer-Rao sigmas from the truth; flagged: ambiguity reported; lower: the search found a lower minimum)\n"
         "noise_px  range        method       trials | reached |  far  flagged | flag lower | rmse/sqrtCRLB\n" +
         out.str();
}

}  // namespace activecal

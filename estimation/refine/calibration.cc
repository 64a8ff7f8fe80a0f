#include "estimation/refine/calibration.h"

#include "estimation/refine/chi_square.h"

#include <utility>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace activecal {

Status CalibrationOptions::Validate() const {
  for (const Status& s : {refine.Validate(), closed_form.Validate(), seeds.Validate(), search.Validate()}) {
    if (!s.ok()) return s;
  }
  if (!(distortion_trial_confidence > 0.5) || !(distortion_trial_confidence < 1.0))
    return Status::Error("distortion_trial_confidence must be in (0.5, 1)");
  return Status::Ok();
}

StatusOr<ChainClosedForm> BestClosedForm(const Dataset& dataset, const CalibrationOptions& options) {
  ChainClosedFormOptions closed_form = options.closed_form;
  // The closed form estimates k1, k2 when the refinement will estimate the
  // distortion; otherwise the refinement keeps the seed's distortion, which
  // must then stay the nominal one.
  closed_form.estimate_distortion =
      closed_form.estimate_distortion || options.refine.parameters.IsFree(RefineParameter::kDistortion);
  // What the refinement holds fixed, the closed form holds at the nominal
  // value too (the refinement starts from the closed form's values).
  const ParameterSelection& free = options.refine.parameters;
  closed_form.hold_focal_length = !free.IsFree(RefineParameter::kFocalLength);
  closed_form.hold_scale_x = !free.IsFree(RefineParameter::kScaleX);
  closed_form.hold_principal_point = !free.IsFree(RefineParameter::kPrincipalPoint);
  closed_form.hold_hand_from_camera = !free.IsFree(RefineParameter::kHandFromCamera);
  closed_form.threads = std::max(closed_form.threads, options.refine.solver.threads);
  return SolveChainClosedForm(dataset, closed_form);
}

std::string ClosedFormDescription(const ChainClosedForm& c) {
  return "intrinsics: " + c.intrinsics_source + "; hand-eye: " + c.hand_eye_source + "; stations: " +
         c.stations_source;
}

double StationSpread(const RefineSummary& s, double sigma_px, int* station) {
  if (!s.has_covariance || !(sigma_px > 0.0) || !std::isfinite(s.reprojection_rms_px)) return 0.0;
  // The covariance holds at sigma_px; at the measured noise it scales by
  // (RMS / sigma_px)^2.
  const double scale = (s.reprojection_rms_px / sigma_px) * (s.reprojection_rms_px / sigma_px);
  const Eigen::Vector3d landmark = s.estimate.world_from_landmark.translation;
  double worst = 0.0;
  const size_t n = std::min(s.station_covariance.size(), s.estimate.world_from_base.size());
  for (size_t k = 0; k < n; ++k) {
    const Eigen::MatrixXd& c = s.station_covariance[k];
    // Planar (x, y, theta): the first two; spatial (rotation, translation): the last three.
    Eigen::MatrixXd position;
    if (c.rows() == 3 && c.cols() == 3) {
      position = c.topLeftCorner(2, 2);
    } else if (c.rows() == 6 && c.cols() == 6) {
      position = c.bottomRightCorner(3, 3);
    } else {
      continue;
    }
    if (!position.allFinite()) continue;
    const double distance = (s.estimate.world_from_base[k].translation - landmark).norm();
    if (!(distance > 1e-6)) continue;
    const double largest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(position).eigenvalues().maxCoeff();
    const double fraction = std::sqrt(std::max(0.0, largest * scale)) / distance;
    if (fraction > worst) {
      worst = fraction;
      if (station != nullptr) *station = static_cast<int>(k);
    }
  }
  return worst;
}

namespace {

std::pair<double, int> WorstStation(const RefineSummary& s, double sigma_px) {
  int station = -1;
  const double spread = StationSpread(s, sigma_px, &station);
  return {spread, station};
}

}  // namespace

bool CredibleResult(const Dataset& dataset, const RefineResult& result, double sigma_px, std::string* why) {
  const RefineSummary& s = result.summary;
  std::ostringstream w;
  size_t features = 0;
  for (const Observation& o : dataset.observations) features += o.points.size() + o.segments.size() + o.conics.size();
  if (!s.converged) {
    w << "it did not converge (" << s.termination << ")";
  } else if (!(s.reprojection_rms_px <= kMisfitFactor * sigma_px)) {
    w << "its reprojection RMS " << s.reprojection_rms_px << " px exceeds " << kMisfitFactor << " x sigma_px "
      << sigma_px;
  } else if (features > 0 && s.outliers.size() > kOutlierFractionWarn * features) {
    w << s.outliers.size() << " of " << features << " features are outliers";
  } else if (const auto [spread, station] = WorstStation(s, sigma_px); spread > kFlatStationFraction) {
    w << "station " << station << "'s position is uncertain to " << std::to_string(100.0 * spread).substr(0, 4)
      << " % of its distance to the landmark (above " << 100.0 * kFlatStationFraction
      << " %: the cost may have several minima)";
  }
  if (why != nullptr) *why = w.str();
  return w.str().empty();
}

namespace {

// "p1, p2, k3" (or "p1,p2,k3" for a flag) of coefficient indices.
std::string CoefficientNames(const std::vector<int>& coefficients, const char* separator = ", ") {
  std::string out;
  for (int k : coefficients) out += (out.empty() ? "" : separator) + std::string(DistortionCoefficientName(k));
  return out;
}

// CalibrationOptions::distortion_trial on a finished run.
void TryRicherDistortion(const Dataset& dataset, const CalibrationOptions& options, CalibrationRun* run) {
  RefineOptions richer = options.refine;
  for (RefineParameter p : run->refine.fixed_by_observability) richer.parameters.Set(p, false);
  if (!richer.parameters.IsFree(RefineParameter::kDistortion)) return;
  std::vector<int> tried;
  for (int k = 0; k < kNumDistortionCoefficients; ++k) {
    if (!options.distortion_trial[k] || !richer.parameters.distortion_held[k]) continue;
    bool by_observability = false;
    for (const std::string& name : run->refine.fixed_distortion_by_observability)
      by_observability |= name == DistortionCoefficientName(k);
    if (by_observability) continue;  // the data cannot determine it anyway
    richer.parameters.distortion_held[k] = false;
    tried.push_back(k);
  }
  if (tried.empty()) return;
  std::string names = CoefficientNames(tried);
  // A robust loss makes the cost no sum of squares: no test.
  if (richer.measurement.AnyRobustLoss()) {
    run->distortion_trial = names + " not tried (a robust loss: the likelihood-ratio test needs squares)";
    return;
  }
  if (!run->refine.summary.converged) {
    run->distortion_trial = names + " not tried (the refinement did not converge)";
    return;
  }
  richer.observability.fix_undetermined_distortion = true;
  // The five-coefficient model (OpenCV's) whatever the answer's.
  CalibrationEstimate seed = run->refine.summary.estimate;
  seed.num_distortion = 5;
  auto trial = Refine(dataset, {NamedSeed{run->refine.seed.empty() ? "distortion_trial" : run->refine.seed, seed}},
                      richer);
  if (!trial.ok()) {
    run->distortion_trial = names + " tried, refinement failed (" + trial.message() + "): held";
    return;
  }
  ++run->solves;
  // What the data cannot determine the trial held by name: the test counts
  // only the coefficients it freed.
  std::string undetermined;
  for (const std::string& held : trial->fixed_distortion_by_observability) {
    for (size_t i = 0; i < tried.size(); ++i) {
      if (held != DistortionCoefficientName(tried[i])) continue;
      undetermined += (undetermined.empty() ? "" : ", ") + held;
      richer.parameters.distortion_held[tried[i]] = true;
      tried.erase(tried.begin() + static_cast<long>(i));
      break;
    }
  }
  if (!undetermined.empty()) {
    if (tried.empty()) {
      run->distortion_trial = names + " tried: the data cannot determine " + undetermined + ": held";
      return;
    }
    names = CoefficientNames(tried) + " (" + undetermined + " undetermined, held)";
  }
  if (!trial->summary.converged) {
    run->distortion_trial = names + " tried: the refinement did not converge: held";
    return;
  }
  auto problem = BuildProblem(dataset, trial->summary.estimate, richer);
  if (!problem.ok()) {
    run->distortion_trial = names + " tried: " + problem.message() + ": held";
    return;
  }
  const int residuals = (*problem)->problem().NumResiduals();
  const int columns = static_cast<int>((*problem)->columns().size());
  const double a = 2.0 * run->refine.summary.final_cost, b = 2.0 * trial->summary.final_cost;
  if (residuals <= columns || !(b > 0.0)) return;
  const double variance_factor = std::max(b / (residuals - columns), kMinVarianceFactor);
  const double statistic = (a - b) / variance_factor;
  const double threshold = ChiSquareQuantile(static_cast<int>(tried.size()), options.distortion_trial_confidence);
  char buf[256];
  std::snprintf(buf, sizeof(buf), "likelihood ratio %.4g against %.3g (chi-square, %d dof, %.4g %%)", statistic,
                threshold, static_cast<int>(tried.size()), 100.0 * options.distortion_trial_confidence);
  if (!(statistic > threshold)) {
    run->distortion_trial = names + " tried, not called for: " + buf + ": held";
    return;
  }
  // The answer keeps the model asked for; the richer fit is the
  // alternative whose difference the sigmas take in (uncertainty.h).
  run->distortion_trial = names + " tried: the data call for them, " + std::string(buf) +
                          "; the answer keeps the lens model asked for and its sigmas include the difference "
                          "(--free=" + CoefficientNames(tried, ",") + " solves with them)";
  run->lens_alternative = trial->summary.estimate;
  run->lens_alternative_name = names;
}

StatusOr<CalibrationRun> CalibrateOnce(const Dataset& dataset, const CalibrationOptions& options) {
  const Status valid = options.Validate();
  if (!valid.ok()) return valid;
  CalibrationRun run;
  auto closed_form = BestClosedForm(dataset, options);
  if (closed_form.ok()) {
    run.closed_form_ok = true;
    run.closed_form = *closed_form;
    run.closed_form_estimate = closed_form->estimate;
    run.closed_form_variant = ClosedFormDescription(*closed_form);
  } else {
    run.closed_form_message = closed_form.message();
  }
  // Between stages, the caller's stop predicate (the stages themselves poll
  // it where they can: RANSAC and the solver; OpenCV's calibration cannot).
  if (options.refine.driver.StopRequested()) return Status::Error("interrupted");

  // First the closed form alone.
  const bool from_closed_form = run.closed_form_ok && options.seeds.kinds.Uses(SeedKind::kClosedForm);
  RefineOptions refine = options.refine;
  std::string why_not;
  if (from_closed_form) {
    run.seeds.push_back(NamedSeed{"closed_form", run.closed_form_estimate});
    // The credibility test reads the stations' covariance.
    RefineOptions first_options = refine;
    if (options.other_seeds_only_when_needed) first_options.driver.compute_covariance = true;
    auto first = Refine(dataset, run.seeds, first_options);
    if (!first.ok() && first.message() == "interrupted") return first.status();
    if (first.ok()) {
      run.refine = std::move(first).value();
      run.solves = 1;
      if (CredibleResult(dataset, run.refine, refine.measurement.sigma_px, &why_not) &&
          options.other_seeds_only_when_needed) {
        run.seed_policy = "the closed form's refinement is credible (converged, RMS within " +
                          std::to_string(kMisfitFactor).substr(0, 3) + " x sigma_px, outliers within 20%, "
                          "stations within " + std::to_string(100.0 * kFlatStationFraction).substr(0, 3) +
                          " % of their distance): no other seed refined";
        return run;
      }
      if (!options.other_seeds_only_when_needed) why_not = "every seed is refined (multi-start)";
    } else {
      why_not = "its refinement failed: " + first.message();
      run.unavailable_seeds.push_back("closed_form: " + first.message());
    }
  } else if (!run.closed_form_ok) {
    why_not = "the closed form failed: " + run.closed_form_message;
  } else {
    why_not = "the closed form is not among the selected seeds";
  }
  if (options.refine.driver.StopRequested()) return Status::Error("interrupted");

  // Then the other seeds; the same parameters fixed as in the first solve.
  SeedOptions others = options.seeds;
  others.kinds.Set(SeedKind::kClosedForm, false);
  std::vector<NamedSeed> more = MakeSeeds(dataset, others, nullptr, "", &run.unavailable_seeds);
  if (!run.closed_form_ok && options.seeds.kinds.Uses(SeedKind::kClosedForm)) {
    run.unavailable_seeds.insert(run.unavailable_seeds.begin(), "closed_form: " + run.closed_form_message);
  }
  if (options.refine.driver.StopRequested()) return Status::Error("interrupted");
  if (more.empty()) {
    if (run.solves > 0) {
      run.seed_policy = "the closed form's refinement is not credible (" + why_not + "), and no other seed can be made";
      return run;
    }
    std::string why;
    for (const std::string& u : run.unavailable_seeds) why += (why.empty() ? "" : "; ") + u;
    return Status::Error("no seed can be made (" + why + ")");
  }
  for (RefineParameter p : run.refine.fixed_by_observability) refine.parameters.Set(p, false);
  auto second = Refine(dataset, more, refine);
  if (!second.ok()) {
    if (second.message() == "interrupted" || run.solves == 0) return second.status();
    run.seed_policy = "the closed form's refinement is not credible (" + why_not +
                      "); the other seeds failed too (" + second.message() + ")";
    return run;
  }
  run.solves += refine.driver.refine_every_seed ? static_cast<int>(more.size()) : 1;
  const bool first_wins = run.solves > 0 && from_closed_form && run.refine.summary.final_cost <= second->summary.final_cost &&
                          !run.refine.seed.empty();
  run.seeds.insert(run.seeds.end(), more.begin(), more.end());
  if (!first_wins) {
    std::vector<RefineParameter> fixed = run.refine.fixed_by_observability;
    const std::vector<std::pair<std::string, double>> first_costs = run.refine.seed_costs;
    run.refine = std::move(second).value();
    run.refine.seed_costs.insert(run.refine.seed_costs.begin(), first_costs.begin(), first_costs.end());
    if (!fixed.empty() && run.refine.fixed_by_observability.empty()) run.refine.fixed_by_observability = fixed;
  } else {
    run.refine.seed_costs.insert(run.refine.seed_costs.end(), second->seed_costs.begin(), second->seed_costs.end());
  }
  run.seed_policy = (from_closed_form ? "the closed form's refinement is not credible (" + why_not + ")"
                                      : why_not) +
                    ": " + std::to_string(more.size()) + " other seed(s) refined, '" + run.refine.seed + "' won";
  return run;
}

}  // namespace

StatusOr<CalibrationRun> CalibrateDataset(const Dataset& dataset, const CalibrationOptions& options) {
  auto run = CalibrateOnce(dataset, options);
  if (!run.ok()) return run;
  // The search solves with what the refinement held held.
  RefineOptions held = options.refine;
  for (RefineParameter p : run->refine.fixed_by_observability) held.parameters.Set(p, false);
  for (const std::string& name : run->refine.fixed_distortion_by_observability)
    for (int k = 0; k < kNumDistortionCoefficients; ++k)
      if (name == DistortionCoefficientName(k)) held.parameters.distortion_held[k] = true;
  auto searched = SearchOtherMinima(dataset, held, options.search, &run->refine);
  if (!searched.ok()) return searched.status();
  run->search = std::move(searched).value();
  run->solves += run->search.full_solves;
  TryRicherDistortion(dataset, options, &*run);
  return run;
}

}  // namespace activecal

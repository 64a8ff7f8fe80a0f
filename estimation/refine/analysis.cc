#include "estimation/refine/analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

namespace activecal {
namespace {

// Components of a null direction at least this fraction of its largest
// name the parameter.
constexpr double kNullComponentFraction = 0.1;
// Up to this many Jacobian entries (rows x columns) the rank and condition
// come from a dense SVD of the column-scaled J (80 MB of doubles).
constexpr double kDenseSvdMaxEntries = 1e7;

struct SymmetricInverse {
  Eigen::MatrixXd pinv;
  std::vector<Eigen::VectorXd> null_vectors;
  double min_eig = 0.0, max_eig = 0.0;
};

// Pseudo-inverse of a symmetric PSD matrix dropping eigenvalues below
// tol2 * reference (tol2 = rank_tolerance^2: eigenvalues of J^T J are
// squared singular values of J).
SymmetricInverse Invert(const Eigen::MatrixXd& a, double tol2, double reference) {
  SymmetricInverse out;
  const int n = static_cast<int>(a.rows());
  out.pinv = Eigen::MatrixXd::Zero(n, n);
  if (n == 0) return out;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(a);
  const Eigen::VectorXd& w = eig.eigenvalues();
  out.min_eig = w(0);
  out.max_eig = w(n - 1);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd v = eig.eigenvectors().col(i);
    if (w(i) <= tol2 * reference) {
      out.null_vectors.push_back(v);
    } else {
      out.pinv += v * v.transpose() / w(i);
    }
  }
  return out;
}

bool IsAngleColumn(const std::string& name) {
  return name.find("rotation") != std::string::npos || name.find(".theta") != std::string::npos ||
         name.find("joint") != std::string::npos;
}

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

StatusOr<InformationResult> ComputeInformation(BundleProblem* bp) {
  const RefineOptions& options = bp->options();
  InformationResult out;
  out.columns = bp->columns();
  const int n = static_cast<int>(out.columns.size());
  out.num_columns = n;
  const int num_stations = static_cast<int>(bp->dataset().stations.size());
  out.station_covariance.assign(num_stations, Eigen::MatrixXd());
  if (n == 0) {
    out.sigmas.resize(0);
    return out;
  }

  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = bp->free_blocks();
  eo.apply_loss_function = false;
  eo.num_threads = options.threads;
  ceres::CRSMatrix j;
  if (!bp->problem().Evaluate(eo, nullptr, nullptr, nullptr, &j)) {
    return Status::Error("the Jacobian cannot be evaluated at the seed");
  }
  if (j.num_cols != n) {
    return Status::Error("internal: Jacobian has " + std::to_string(j.num_cols) + " columns, " +
                         std::to_string(n) + " names");
  }

  // Column partition: station-local or global.
  std::vector<int> col_station(n), col_local(n);
  std::vector<int> station_size(num_stations, 0);
  std::vector<int> station_first(num_stations, -1);
  std::vector<int> globals;
  for (int c = 0; c < n; ++c) {
    const int s = out.columns[c].station;
    col_station[c] = s;
    if (s >= 0) {
      if (station_first[s] < 0) station_first[s] = c;
      col_local[c] = station_size[s]++;
    } else {
      col_local[c] = static_cast<int>(globals.size());
      globals.push_back(c);
    }
  }
  const int g = static_cast<int>(globals.size());
  std::vector<Eigen::MatrixXd> hss(num_stations), hsg(num_stations);
  for (int s = 0; s < num_stations; ++s) {
    hss[s] = Eigen::MatrixXd::Zero(station_size[s], station_size[s]);
    hsg[s] = Eigen::MatrixXd::Zero(station_size[s], g);
  }
  Eigen::MatrixXd hgg = Eigen::MatrixXd::Zero(g, g);
  for (int r = 0; r < j.num_rows; ++r) {
    for (int a = j.rows[r]; a < j.rows[r + 1]; ++a) {
      const int ca = j.cols[a];
      const double va = j.values[a];
      if (va == 0.0) continue;
      for (int b = j.rows[r]; b < j.rows[r + 1]; ++b) {
        const int cb = j.cols[b];
        const double v = va * j.values[b];
        const int sa = col_station[ca], sb = col_station[cb];
        if (sa >= 0 && sb >= 0) {
          if (sa == sb) hss[sa](col_local[ca], col_local[cb]) += v;
          // Different stations never share a residual.
        } else if (sa >= 0) {
          hsg[sa](col_local[ca], col_local[cb]) += v;
        } else if (sb < 0) {
          hgg(col_local[ca], col_local[cb]) += v;
        }
      }
    }
  }

  // Column scaling to unit diagonal.
  Eigen::VectorXd d(n);
  for (int c = 0; c < n; ++c) {
    const int s = col_station[c];
    const double h = s >= 0 ? hss[s](col_local[c], col_local[c]) : hgg(col_local[c], col_local[c]);
    d[c] = h > 0.0 ? 1.0 / std::sqrt(h) : 1.0;
  }
  Eigen::VectorXd dg(g);
  for (int i = 0; i < g; ++i) dg[i] = d[globals[i]];
  hgg = dg.asDiagonal() * hgg * dg.asDiagonal();
  std::vector<Eigen::VectorXd> ds(num_stations);
  for (int s = 0; s < num_stations; ++s) {
    ds[s].resize(station_size[s]);
    for (int i = 0; i < station_size[s]; ++i) ds[s][i] = d[station_first[s] + i];
    hss[s] = ds[s].asDiagonal() * hss[s] * ds[s].asDiagonal();
    hsg[s] = ds[s].asDiagonal() * hsg[s] * dg.asDiagonal();
  }

  // The scaled H has unit diagonal (or zero for an empty column), so its
  // largest eigenvalue lies in [1, n]; use the largest diagonal-block
  // eigenvalue as the reference.
  const double tol2 = options.rank_tolerance * options.rank_tolerance;
  double max_eig = 0.0;
  for (int s = 0; s < num_stations; ++s) {
    if (hss[s].size() == 0) continue;
    max_eig = std::max(max_eig, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                    hss[s], Eigen::EigenvaluesOnly).eigenvalues().maxCoeff());
  }
  if (g > 0) {
    max_eig = std::max(max_eig, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                    hgg, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff());
  }
  if (!(max_eig > 0.0)) max_eig = 1.0;
  double min_eig = std::numeric_limits<double>::infinity();

  std::vector<SymmetricInverse> inv(num_stations);
  Eigen::MatrixXd schur = hgg;
  for (int s = 0; s < num_stations; ++s) {
    if (station_size[s] == 0) continue;
    inv[s] = Invert(hss[s], tol2, max_eig);
    min_eig = std::min(min_eig, inv[s].min_eig);
    if (g > 0) schur -= hsg[s].transpose() * inv[s].pinv * hsg[s];
    for (const Eigen::VectorXd& v : inv[s].null_vectors) {
      Eigen::VectorXd full = Eigen::VectorXd::Zero(n);
      for (int i = 0; i < station_size[s]; ++i) full[station_first[s] + i] = v[i];
      out.null_directions.push_back(full);
    }
  }
  SymmetricInverse sinv = Invert(schur, tol2, max_eig);
  if (g > 0) min_eig = std::min(min_eig, sinv.min_eig);
  const bool dense = static_cast<double>(j.num_rows) * n <= kDenseSvdMaxEntries;
  if (dense) {
    // Small enough: the SVD of the column-scaled J itself, which resolves
    // condition numbers up to ~1e15 (the normal equations only ~1e7).
    Eigen::MatrixXd js = Eigen::MatrixXd::Zero(j.num_rows, n);
    for (int r = 0; r < j.num_rows; ++r) {
      for (int a = j.rows[r]; a < j.rows[r + 1]; ++a) js(r, j.cols[a]) = j.values[a] * d[j.cols[a]];
    }
    Eigen::BDCSVD<Eigen::MatrixXd> svd(js, Eigen::ComputeFullV);
    const Eigen::VectorXd& sv = svd.singularValues();
    out.null_directions.clear();
    for (int i = 0; i < sv.size(); ++i) {
      if (sv[i] <= options.rank_tolerance * sv[0]) out.null_directions.push_back(svd.matrixV().col(i));
    }
    for (int i = static_cast<int>(sv.size()); i < n; ++i) {
      out.null_directions.push_back(svd.matrixV().col(i));  // fewer rows than columns
    }
    out.condition = sv[sv.size() - 1] > 0.0 ? sv[0] / sv[sv.size() - 1]
                                            : std::numeric_limits<double>::infinity();
    if (sv.size() < n) out.condition = std::numeric_limits<double>::infinity();
  }
  for (const Eigen::VectorXd& vg : dense ? std::vector<Eigen::VectorXd>{} : sinv.null_vectors) {
    Eigen::VectorXd full = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < g; ++i) full[globals[i]] = vg[i];
    for (int s = 0; s < num_stations; ++s) {
      if (station_size[s] == 0) continue;
      const Eigen::VectorXd vs = -inv[s].pinv * hsg[s] * vg;
      for (int i = 0; i < station_size[s]; ++i) full[station_first[s] + i] = vs[i];
    }
    out.null_directions.push_back(full.normalized());
  }
  out.rank = n - static_cast<int>(out.null_directions.size());
  if (!dense) {
    out.condition = min_eig > 0.0 ? std::sqrt(max_eig / min_eig)
                                  : std::numeric_limits<double>::infinity();
  }

  // Covariance in parameter units.
  out.sigmas.resize(n);
  for (int i = 0; i < g; ++i) {
    out.sigmas[globals[i]] = dg[i] * std::sqrt(std::max(0.0, sinv.pinv(i, i)));
  }
  for (int s = 0; s < num_stations; ++s) {
    if (station_size[s] == 0) continue;
    Eigen::MatrixXd c = inv[s].pinv;
    if (g > 0) {
      const Eigen::MatrixXd b = inv[s].pinv * hsg[s];
      c += b * sinv.pinv * b.transpose();
    }
    c = ds[s].asDiagonal() * c * ds[s].asDiagonal();
    out.station_covariance[s] = c;
    for (int i = 0; i < station_size[s]; ++i) {
      out.sigmas[station_first[s] + i] = std::sqrt(std::max(0.0, c(i, i)));
    }
  }
  for (const Eigen::VectorXd& v : out.null_directions) {
    const double m = v.cwiseAbs().maxCoeff();
    for (int c = 0; c < n; ++c) {
      if (std::abs(v[c]) >= kNullComponentFraction * m) {
        out.sigmas[c] = std::numeric_limits<double>::infinity();
      }
    }
  }
  return out;
}

StatusOr<ObservabilityReport> AnalyzeObservability(BundleProblem* bp) {
  auto info = ComputeInformation(bp);
  if (!info.ok()) return info.status();
  ObservabilityReport report;
  report.information = std::move(info).value();
  const InformationResult& in = report.information;
  const RefineOptions& options = bp->options();
  std::set<int> groups;
  std::vector<std::string> parts;

  for (const Eigen::VectorXd& v : in.null_directions) {
    const double m = v.cwiseAbs().maxCoeff();
    std::vector<std::string> names;
    std::set<int> direction_groups;
    for (int c = 0; c < in.num_columns; ++c) {
      if (std::abs(v[c]) < kNullComponentFraction * m) continue;
      names.push_back(in.columns[c].name);
      direction_groups.insert(static_cast<int>(in.columns[c].group));
    }
    std::string group_list;
    for (int gi : direction_groups) {
      group_list += (group_list.empty() ? "" : ", ") +
                    std::string(RefineParameterName(static_cast<RefineParameter>(gi)));
      groups.insert(gi);
    }
    std::string columns;
    const size_t shown = std::min<size_t>(names.size(), 8);
    for (size_t i = 0; i < shown; ++i) columns += (i ? ", " : "") + names[i];
    if (names.size() > shown) columns += ", ... (" + std::to_string(names.size()) + " in all)";
    parts.push_back(group_list + " (they trade off along one direction: " + columns + ")");
  }
  // Predicted sigmas over the bounds (only where the rank test has not
  // already named the column).
  const CalibrationEstimate e = bp->Estimate();
  for (int c = 0; c < in.num_columns; ++c) {
    const ParameterColumn& col = in.columns[c];
    const double sigma = in.sigmas[c];
    // Stations are what is being estimated: their sigmas are reported (the
    // covariance), only a rank deficiency makes them "undetermined".
    if (!std::isfinite(sigma) || col.group == RefineParameter::kStations) continue;
    double bound = 0.0;
    std::string what;
    if (col.name == "focal_length" || col.name == "scale_x") {
      const double value = col.name == "focal_length" ? e.camera.focal_length : e.camera.scale_x;
      bound = options.max_relative_sigma * std::abs(value);
      what = FormatNumber(100.0 * sigma / std::abs(value)) + "% of its value";
    } else if (col.group == RefineParameter::kPrincipalPoint) {
      bound = options.max_sigma_px;
      what = FormatNumber(sigma) + " px";
    } else if (col.group == RefineParameter::kDistortion) {
      bound = options.max_sigma_distortion;
      what = FormatNumber(sigma);
    } else if (IsAngleColumn(col.name)) {
      bound = options.max_sigma_rad;
      what = FormatNumber(sigma) + " rad";
    } else {
      bound = options.max_sigma_m;
      what = FormatNumber(sigma) + " m";
    }
    if (sigma > bound) {
      groups.insert(static_cast<int>(col.group));
      parts.push_back(std::string(RefineParameterName(col.group)) + " (" + col.name +
                      ": predicted sigma " + what + " at sigma_px " +
                      FormatNumber(options.sigma_px) + ")");
    }
  }
  for (int gi : groups) report.undetermined.push_back(static_cast<RefineParameter>(gi));
  if (!parts.empty()) {
    std::string msg = "the data cannot determine ";
    for (size_t i = 0; i < parts.size(); ++i) msg += (i ? "; " : "") + parts[i];
    msg += " [Jacobian rank " + std::to_string(in.rank) + " of " +
           std::to_string(in.num_columns) + ", condition " + FormatNumber(in.condition) + "]";
    report.message = msg;
  }
  return report;
}

StatusOr<CramerRaoBound> ComputeCramerRaoBound(const Dataset& dataset, const GroundTruth& truth,
                                               const RefineOptions& options) {
  // The bound is for the Gaussian model: no robust loss.
  RefineOptions o = options;
  o.SetAllLosses(LossType::kNone, 1.0);
  auto bp = BuildProblem(dataset, EstimateFromTruth(dataset, truth), o);
  if (!bp.ok()) return bp.status();
  auto info = ComputeInformation(bp->get());
  if (!info.ok()) return info.status();
  CramerRaoBound out;
  out.information = std::move(info).value();
  const int num_stations = static_cast<int>(dataset.stations.size());
  for (int s = 0; s < num_stations; ++s) {
    const Eigen::MatrixXd& c = out.information.station_covariance[s];
    if (c.rows() == 3) {
      out.station_position_sigma_m.push_back(std::sqrt(c(0, 0) + c(1, 1)));
      out.station_heading_sigma_rad.push_back(std::sqrt(c(2, 2)));
    } else if (c.rows() == 6) {
      out.station_position_sigma_m.push_back(std::sqrt(c(3, 3) + c(4, 4) + c(5, 5)));
      out.station_heading_sigma_rad.push_back(std::sqrt(c(2, 2)));
    } else {
      out.station_position_sigma_m.push_back(0.0);
      out.station_heading_sigma_rad.push_back(0.0);
    }
  }
  for (int c = 0; c < out.information.num_columns; ++c) {
    if (out.information.columns[c].name == "focal_length") {
      out.focal_length_sigma = out.information.sigmas[c];
    }
    if (out.information.columns[c].name == "scale_x") out.scale_x_sigma = out.information.sigmas[c];
  }
  return out;
}

StatusOr<RefineResult> Refine(const Dataset& dataset, const std::vector<NamedSeed>& seeds,
                              const RefineOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (seeds.empty()) return Status::Error("no seed to start the refinement from");
  RefineResult result;
  std::vector<std::pair<std::unique_ptr<BundleProblem>, std::string>> candidates;
  for (const NamedSeed& seed : seeds) {
    auto bp = BuildProblem(dataset, seed.estimate, options);
    if (!bp.ok()) {
      result.rejected_seeds.push_back(seed.name + ": " + bp.message());
      continue;
    }
    const double cost = (*bp)->Cost();
    if (!std::isfinite(cost)) {
      result.rejected_seeds.push_back(seed.name + ": cost is not finite");
      continue;
    }
    result.seed_costs.emplace_back(seed.name, cost);
    candidates.emplace_back(std::move(bp).value(), seed.name);
  }
  if (candidates.empty()) {
    std::string why;
    for (const std::string& r : result.rejected_seeds) why += (why.empty() ? "" : "; ") + r;
    return Status::Error("no usable seed: " + why);
  }
  // Lowest initial cost first.
  std::stable_sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) {
    return a.first->Cost() < b.first->Cost();
  });
  if (!options.refine_every_seed) candidates.resize(1);
  BundleProblem* first = candidates.front().first.get();
  if (options.check_observability) {
    for (int attempt = 0; attempt < kNumRefineParameters + 1; ++attempt) {
      auto report = AnalyzeObservability(first);
      if (!report.ok()) return report.status();
      result.observability = std::move(report).value();
      if (result.observability.ok()) break;
      if (!options.fix_unobservable) return Status::Error(result.observability.message);
      bool fixed_any = false;
      for (RefineParameter p : result.observability.undetermined) {
        if (p == RefineParameter::kStations || !first->IsFree(p)) continue;
        for (auto& c : candidates) c.first->Fix(p);
        result.fixed_by_observability.push_back(p);
        fixed_any = true;
        break;  // one at a time: fixing one often settles the rest
      }
      if (!fixed_any) {
        return Status::Error(result.observability.message +
                             " (nothing left that may be fixed: the stations themselves)");
      }
    }
    if (!result.observability.ok()) return Status::Error(result.observability.message);
  }
  // Solve from each candidate (or only the lowest-cost one) and keep the
  // lowest final cost: a seed's initial cost does not always tell which
  // basin it lies in (e.g. per-view PnP vs odometry at 6 m).
  double best_cost = std::numeric_limits<double>::infinity();
  for (auto& c : candidates) {
    if (options.should_stop && options.should_stop()) return Status::Error("interrupted");
    RefineSummary s = Solve(c.first.get());
    if (s.interrupted) return Status::Error("interrupted");
    if (s.final_cost < best_cost) {
      best_cost = s.final_cost;
      result.summary = std::move(s);
      result.seed = c.second;
    }
  }
  return result;
}

}  // namespace activecal

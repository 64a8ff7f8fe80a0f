#include "estimation/refine/observability.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace activecal {
namespace {

bool IsAngleColumn(const std::string& name) {
  return name.find("rotation") != std::string::npos || name.find(".theta") != std::string::npos ||
         name.find("joint") != std::string::npos;
}

// The coefficient of a "distortion.k3" column, or -1.
int DistortionCoefficientOf(const std::string& column) {
  for (int k = 0; k < kNumDistortionCoefficients; ++k) {
    if (column == std::string("distortion.") + DistortionCoefficientName(k)) return k;
  }
  return -1;
}

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

StatusOr<ObservabilityReport> AnalyzeObservability(BundleProblem* bp) {
  auto info = ComputeInformation(bp);
  if (!info.ok()) return info.status();
  ObservabilityReport report;
  report.information = std::move(info).value();
  const InformationResult& in = report.information;
  const RefineOptions& options = bp->options();
  std::set<int> groups;
  std::set<int> coefficients;
  std::vector<std::string> parts;

  for (const Eigen::VectorXd& v : in.null_directions) {
    const double m = v.cwiseAbs().maxCoeff();
    std::vector<std::string> names;
    std::set<int> direction_groups;
    for (int c = 0; c < in.num_columns; ++c) {
      if (std::abs(v[c]) < kNullComponentFraction * m) continue;
      names.push_back(in.columns[c].name);
      direction_groups.insert(static_cast<int>(in.columns[c].group));
      if (const int k = DistortionCoefficientOf(in.columns[c].name); k >= 0) coefficients.insert(k);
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
      bound = options.observability.max_relative_sigma * std::abs(value);
      what = FormatNumber(100.0 * sigma / std::abs(value)) + "% of its value";
    } else if (col.group == RefineParameter::kPrincipalPoint) {
      bound = options.observability.max_sigma_px;
      what = FormatNumber(sigma) + " px";
    } else if (col.group == RefineParameter::kDistortion) {
      bound = options.observability.max_sigma_distortion;
      what = FormatNumber(sigma);
    } else if (IsAngleColumn(col.name)) {
      bound = options.observability.max_sigma_rad;
      what = FormatNumber(sigma) + " rad";
    } else {
      bound = options.observability.max_sigma_m;
      what = FormatNumber(sigma) + " m";
    }
    if (sigma > bound) {
      groups.insert(static_cast<int>(col.group));
      if (const int k = DistortionCoefficientOf(col.name); k >= 0) coefficients.insert(k);
      parts.push_back(std::string(RefineParameterName(col.group)) + " (" + col.name +
                      ": predicted sigma " + what + " at sigma_px " +
                      FormatNumber(options.measurement.sigma_px) + ")");
    }
  }
  for (int gi : groups) report.undetermined.push_back(static_cast<RefineParameter>(gi));
  report.undetermined_distortion.assign(coefficients.begin(), coefficients.end());
  if (!parts.empty()) {
    std::string msg = "the data cannot determine ";
    for (size_t i = 0; i < parts.size(); ++i) msg += (i ? "; " : "") + parts[i];
    msg += " [Jacobian rank " + std::to_string(in.rank) + " of " +
           std::to_string(in.num_columns) + ", condition " + FormatNumber(in.condition) + "]";
    report.message = msg;
  }
  return report;
}

}  // namespace activecal

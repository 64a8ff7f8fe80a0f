#include "estimation/refine/motion_strength.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace activecal {
namespace {

// Pairs of views whose angles are listed (the statistics only; G is exact).
constexpr size_t kMaxViewsForPairs = 2000;

double RelativeAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = 0.5 * ((a.transpose() * b).trace() - 1.0);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

MotionStrength AnalyzeMotionStrength(const std::vector<std::vector<Eigen::Matrix3d>>& rotations_by_station,
                                     bool planar_base) {
  MotionStrength out;
  // What the base absorbs: all of a common offset, or its horizontal part.
  Eigen::Matrix3d absorbed = Eigen::Matrix3d::Identity();
  if (planar_base) absorbed(2, 2) = 0.0;
  Eigen::Matrix3d g = Eigen::Matrix3d::Zero();
  double views = 0.0;
  std::vector<double> angles;
  for (const std::vector<Eigen::Matrix3d>& station : rotations_by_station) {
    const size_t n = station.size();
    if (n == 0 || (n < 2 && !planar_base)) continue;
    Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
    for (const Eigen::Matrix3d& r : station) mean += r;
    mean /= static_cast<double>(n);
    // sum_i |R_i u|^2 = n |u|^2; minus what the base absorbs, n |P Rbar u|^2.
    g += static_cast<double>(n) * (Eigen::Matrix3d::Identity() - mean.transpose() * absorbed * mean);
    views += static_cast<double>(n);
    const size_t m = std::min(n, kMaxViewsForPairs);
    for (size_t i = 0; i < m; ++i)
      for (size_t j = i + 1; j < m; ++j) angles.push_back(RelativeAngle(station[i], station[j]));
  }
  if (views == 0.0) return out;
  out.computed = true;
  out.pairs = static_cast<int>(angles.size());
  if (!angles.empty()) {
    out.max_relative_rad = *std::max_element(angles.begin(), angles.end());
    std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
    out.median_relative_rad = angles[angles.size() / 2];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (g + g.transpose()));
  for (int k = 0; k < 3; ++k) {
    // The mean squared chord 2 G(u) / n, as an angle (header).
    const double chord = std::sqrt(std::max(0.0, 2.0 * eig.eigenvalues()[k] / views));
    out.effective_rad[k] = 2.0 * std::asin(std::min(1.0, 0.5 * chord));
  }
  out.directions = eig.eigenvectors();
  return out;
}

}  // namespace activecal

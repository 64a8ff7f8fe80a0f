#include "estimation/closed_form/point_thinning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace activecal {

std::vector<PointObservation> SpreadPoints(const std::vector<PointObservation>& points, size_t n) {
  if (points.size() <= n) return points;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const PointObservation& p : points) {
    if (!p.uv.allFinite()) continue;
    lo = lo.cwiseMin(p.uv);
    hi = hi.cwiseMax(p.uv);
  }
  if (!(lo.allFinite() && hi.allFinite())) return {points.begin(), points.begin() + static_cast<std::ptrdiff_t>(n)};
  const Eigen::Vector2d size = (hi - lo).cwiseMax(Eigen::Vector2d::Constant(1e-9));
  const double aspect = size.x() / size.y();
  const int cols = std::clamp(static_cast<int>(std::lround(std::sqrt(n * aspect))), 1, static_cast<int>(n));
  const int rows = std::max(1, static_cast<int>(n) / cols);
  std::vector<int> best(static_cast<size_t>(rows * cols), -1);
  std::vector<double> best_d2(best.size(), std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].uv.allFinite()) continue;
    const Eigen::Vector2d t = (points[i].uv - lo).cwiseQuotient(size);  // in [0, 1]^2
    const int c = std::min(cols - 1, static_cast<int>(t.x() * cols));
    const int r = std::min(rows - 1, static_cast<int>(t.y() * rows));
    const Eigen::Vector2d centre((c + 0.5) / cols, (r + 0.5) / rows);
    const double d2 = (t - centre).squaredNorm();
    const size_t cell = static_cast<size_t>(r * cols + c);
    if (d2 < best_d2[cell]) {
      best_d2[cell] = d2;
      best[cell] = static_cast<int>(i);
    }
  }
  std::vector<char> keep(points.size(), 0);
  size_t kept = 0;
  for (int i : best) {
    if (i >= 0) {
      keep[static_cast<size_t>(i)] = 1;
      ++kept;
    }
  }
  size_t stride = 7919;  // prime: coprime with any row length below it
  while (std::gcd(stride, points.size()) != 1) stride += 2;
  for (size_t i = 0; i < points.size() && kept < n; ++i) {
    const size_t j = (i * stride) % points.size();
    if (!keep[j]) {
      keep[j] = 1;
      ++kept;
    }
  }
  std::vector<PointObservation> out;
  for (size_t i = 0; i < points.size(); ++i) {
    if (keep[i]) out.push_back(points[i]);
  }
  return out;
}

std::optional<Dataset> ThinnedPoints(const Dataset& dataset, size_t n) {
  bool thin = false;
  for (const Observation& o : dataset.observations) thin = thin || o.points.size() > n;
  if (!thin) return std::nullopt;
  std::optional<Dataset> out = dataset;
  for (Observation& o : out->observations) o.points = SpreadPoints(o.points, n);
  return out;
}

}  // namespace activecal

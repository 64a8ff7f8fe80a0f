// One generic RANSAC (Fischler and Bolles 1981) for every estimator of the
// project: a model type, a minimal sample size, a solver callback (from a set
// of data indices to zero or more models) and a residual callback (model,
// datum index -> residual in pixels), an inlier threshold in pixels, a fixed
// seed, an adaptive number of iterations (stopping once the probability of
// having drawn an all-inlier sample reaches `confidence`), each new best
// model refitted on its inliers (local optimisation), and a final refit of
// the best model on all its inliers (kept when it does not lose inliers).
// With the linear-size line sets of the line solver (line_solver.h
// LinesFromPoints) a refit costs O(data), so a search is bounded by
// max_iterations samples of O(data) each.
//
// The solver is called with minimal samples and, for the refit, with all
// inliers; it may return no model for a degenerate sample.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_RANSAC_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_RANSAC_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "geometry/status.h"

namespace activecal {

struct RansacOptions {
  double inlier_threshold_px = 2.0;  // a datum is an inlier when residual <= this
  int min_iterations = 10;           // draw at least this many samples
  int max_iterations = 10000;        // and at most this many
  double confidence = 0.999;         // adaptive stop: P(an all-inlier sample drawn)
  uint64_t seed = 42;                // fixed seed: same data, same result
  bool refit = true;                 // final refit on all inliers of the best model
  // Local optimisation (Chum, Matas and Kittler 2003): each new best model
  // is refitted on its inliers at once, and the refit kept when it has more
  // inliers (or as many at a lower cost). A minimal sample's model is only as
  // good as its few data; the refit's inlier ratio is the data's, so the
  // adaptive stop comes after the samples the true ratio needs rather than
  // those a noisy sample's ratio asks for (thousands on a large target).
  bool local_optimization = true;
  // Polled before every sample; true ends the search with "interrupted"
  // (e.g. on SIGINT: a hopeless view draws all max_iterations samples).
  std::function<bool()> should_stop;

  Status Validate() const {
    if (!(inlier_threshold_px > 0)) return Status::Error("inlier_threshold_px must be > 0");
    if (min_iterations < 0 || max_iterations < 1 || min_iterations > max_iterations)
      return Status::Error("need 0 <= min_iterations <= max_iterations, max_iterations >= 1");
    if (!(confidence > 0 && confidence < 1)) return Status::Error("confidence must be in (0, 1)");
    return Status::Ok();
  }
};

template <typename Model>
struct RansacSummary {
  bool found = false;        // a model with >= sample_size inliers was found
  std::string message;       // why not, when !found
  Model model{};             // best model (after the refit)
  std::vector<int> inliers;  // indices of its inliers, increasing
  int iterations = 0;        // samples drawn
  int num_data = 0;
  double inlier_ratio() const { return num_data > 0 ? double(inliers.size()) / num_data : 0.0; }
};

// Iterations needed to draw an all-inlier sample with probability
// `confidence` at the given inlier ratio.
inline int RansacIterationsNeeded(double inlier_ratio, int sample_size, double confidence) {
  const double p_good = std::pow(std::clamp(inlier_ratio, 0.0, 1.0), sample_size);
  if (p_good >= 1.0) return 0;
  if (p_good <= 0.0) return std::numeric_limits<int>::max();
  const double log_miss = std::log1p(-p_good);  // < 0; -0 when p_good underflows
  if (!(log_miss < 0.0)) return std::numeric_limits<int>::max();
  const double n = std::log1p(-confidence) / log_miss;
  return !(n < 1e9) ? std::numeric_limits<int>::max() : static_cast<int>(std::ceil(n));
}

template <typename Model>
RansacSummary<Model> Ransac(
    int num_data, int sample_size,
    const std::function<std::vector<Model>(const std::vector<int>& sample)>& solver,
    const std::function<double(const Model& model, int index)>& residual,
    const RansacOptions& options) {
  RansacSummary<Model> summary;
  summary.num_data = num_data;
  if (const Status valid = options.Validate(); !valid.ok()) {
    summary.message = "invalid RANSAC options: " + valid.message();
    return summary;
  }
  if (sample_size < 1 || num_data < sample_size) {
    summary.message = "RANSAC needs >= " + std::to_string(sample_size) + " data, got " + std::to_string(num_data);
    return summary;
  }
  std::mt19937_64 rng(options.seed);
  std::vector<int> all(num_data);
  std::iota(all.begin(), all.end(), 0);

  auto inliers_of = [&](const Model& model, double* cost) {
    std::vector<int> in;
    double c = 0.0;  // MSAC-style tie break among equal counts
    const double t = options.inlier_threshold_px;
    for (int i = 0; i < num_data; ++i) {
      const double r = residual(model, i);
      if (r <= t) {
        in.push_back(i);
        c += r * r;
      } else {
        c += t * t;
      }
    }
    *cost = c;
    return in;
  };

  double best_cost = std::numeric_limits<double>::infinity();
  int needed = options.max_iterations;
  std::vector<int> sample(sample_size);
  for (int it = 0; it < options.max_iterations; ++it) {
    if (it >= options.min_iterations && it >= needed) break;
    if (options.should_stop && options.should_stop()) {
      summary.found = false;
      summary.message = "interrupted";
      return summary;
    }
    ++summary.iterations;
    // Partial Fisher-Yates: the first sample_size entries become the sample.
    for (int k = 0; k < sample_size; ++k) {
      std::uniform_int_distribution<int> pick(k, num_data - 1);
      std::swap(all[k], all[pick(rng)]);
      sample[k] = all[k];
    }
    bool improved = false;
    for (const Model& model : solver(sample)) {
      double cost;
      std::vector<int> in = inliers_of(model, &cost);
      if (in.size() > summary.inliers.size() ||
          (in.size() == summary.inliers.size() && cost < best_cost)) {
        best_cost = cost;
        summary.inliers = std::move(in);
        summary.model = model;
        improved = true;
      }
    }
    if (improved && options.local_optimization && static_cast<int>(summary.inliers.size()) > sample_size) {
      for (const Model& model : solver(summary.inliers)) {
        double cost;
        std::vector<int> in = inliers_of(model, &cost);
        if (in.size() > summary.inliers.size() || (in.size() == summary.inliers.size() && cost < best_cost)) {
          best_cost = cost;
          summary.inliers = std::move(in);
          summary.model = model;
        }
      }
    }
    if (improved) {
      summary.found = static_cast<int>(summary.inliers.size()) >= sample_size;
      needed = RansacIterationsNeeded(double(summary.inliers.size()) / num_data, sample_size, options.confidence);
    }
  }
  if (!summary.found) {
    summary.message = "RANSAC found no model with >= " + std::to_string(sample_size) + " inliers in " +
                      std::to_string(summary.iterations) + " samples";
    return summary;
  }
  if (options.refit) {
    // Refit on the inliers; iterate while the inlier set grows.
    for (int round = 0; round < 3; ++round) {
      bool improved = false;
      for (const Model& model : solver(summary.inliers)) {
        double cost;
        std::vector<int> in = inliers_of(model, &cost);
        if (in.size() >= summary.inliers.size()) {
          improved = in != summary.inliers;
          summary.inliers = std::move(in);
          summary.model = model;
          best_cost = cost;
          break;
        }
      }
      if (!improved) break;
    }
  }
  return summary;
}

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_RANSAC_H_

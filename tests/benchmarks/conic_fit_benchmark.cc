// Ellipse fit time for 50 and 500 edge points: ours (algebraic, direct,
// geometric) beside OpenCV's fitEllipse, fitEllipseAMS, fitEllipseDirect.
// Edge points: an 80 x 60 px ellipse, full arc, 0.5 px Gaussian noise.
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "estimation/closed_form/conic_refine.h"
#include "geometry/conic_fit.h"

namespace activecal {
namespace {

std::vector<Eigen::Vector2d> EdgePoints(int n) {
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<Eigen::Vector2d> points;
  const double ca = std::cos(0.3), sa = std::sin(0.3);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    const double x = 80.0 * std::cos(t), y = 60.0 * std::sin(t);
    points.emplace_back(320.0 + ca * x - sa * y + noise(rng), 240.0 + sa * x + ca * y + noise(rng));
  }
  return points;
}

std::vector<cv::Point2f> ToCv(const std::vector<Eigen::Vector2d>& points) {
  std::vector<cv::Point2f> out;
  for (const auto& p : points) out.emplace_back(float(p.x()), float(p.y()));
  return out;
}

void BM_OursAlgebraic(benchmark::State& state) {
  const auto points = EdgePoints(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(FitConicAlgebraic(points));
}
void BM_OursDirect(benchmark::State& state) {
  const auto points = EdgePoints(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(FitEllipseDirect(points));
}
void BM_OursGeometric(benchmark::State& state) {
  const auto points = EdgePoints(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(FitEllipseGeometric(points));
}
void BM_OursGeometricFromDirect(benchmark::State& state) {
  // One refinement from the direct fit (FitEllipseGeometric runs two starts).
  const auto points = EdgePoints(state.range(0));
  for (auto _ : state) {
    const auto start = FitEllipseDirect(points);
    benchmark::DoNotOptimize(RefineEllipse(points, start->ellipse));
  }
}
void BM_CvFitEllipse(benchmark::State& state) {
  const auto points = ToCv(EdgePoints(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(cv::fitEllipse(points));
}
void BM_CvFitEllipseAMS(benchmark::State& state) {
  const auto points = ToCv(EdgePoints(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(cv::fitEllipseAMS(points));
}
void BM_CvFitEllipseDirect(benchmark::State& state) {
  const auto points = ToCv(EdgePoints(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(cv::fitEllipseDirect(points));
}

BENCHMARK(BM_OursAlgebraic)->Arg(50)->Arg(500);
BENCHMARK(BM_OursDirect)->Arg(50)->Arg(500);
BENCHMARK(BM_OursGeometric)->Arg(50)->Arg(500);
BENCHMARK(BM_OursGeometricFromDirect)->Arg(50)->Arg(500);
BENCHMARK(BM_CvFitEllipse)->Arg(50)->Arg(500);
BENCHMARK(BM_CvFitEllipseAMS)->Arg(50)->Arg(500);
BENCHMARK(BM_CvFitEllipseDirect)->Arg(50)->Arg(500);

}  // namespace
}  // namespace activecal

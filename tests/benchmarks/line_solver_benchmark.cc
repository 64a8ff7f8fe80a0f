// Time per solve of the line closed form (estimation/closed_form/line_solver.h) beside
// OpenCV's solvePnP (EPNP, SQPNP, true intrinsics) on the same scenes: N
// segments for the line solver (its translation from their 2N end points),
// the same 2N end points for solvePnP. 0.5 px noise, general landmark.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>

#include "estimation/closed_form/line_solver.h"
#include "tests/estimation/closed_form/line_scene.h"

namespace activecal {
namespace {

constexpr int kScenes = 16;

std::vector<testing::LineScene> Scenes(int n, bool planar) {
  std::mt19937 rng(77 + n);
  std::vector<testing::LineScene> scenes;
  for (int i = 0; i < kScenes; ++i) scenes.push_back(testing::MakeLineScene(rng, n, planar, 0.5));
  return scenes;
}

void BM_LinesUnknownIntrinsics(benchmark::State& state) {
  const auto scenes = Scenes(static_cast<int>(state.range(0)), state.range(1) != 0);
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = scenes[i++ % scenes.size()];
    benchmark::DoNotOptimize(SolveLandmarkPose(s.lines, s.points, s.camera));
  }
}

void BM_LinesKnownIntrinsics(benchmark::State& state) {
  const auto scenes = Scenes(static_cast<int>(state.range(0)), state.range(1) != 0);
  LineSolverOptions o;
  o.estimate_intrinsics = false;
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = scenes[i++ % scenes.size()];
    benchmark::DoNotOptimize(SolveLandmarkPose(s.lines, s.points, s.camera, o));
  }
}

void BM_LinesUnknownIntrinsicsNoPoints(benchmark::State& state) {
  const auto scenes = Scenes(static_cast<int>(state.range(0)), state.range(1) != 0);
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = scenes[i++ % scenes.size()];
    benchmark::DoNotOptimize(SolveLandmarkPose(s.lines, {}, s.camera));
  }
}

void SolvePnp(benchmark::State& state, int method) {
  const auto scenes = Scenes(static_cast<int>(state.range(0)), state.range(1) != 0);
  struct Data {
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    cv::Mat k;
  };
  std::vector<Data> data;
  for (const auto& s : scenes) {
    Data d;
    for (const auto& p : s.endpoints) d.obj.emplace_back(p.x(), p.y(), p.z());
    for (const auto& p : s.endpoint_pixels) d.img.emplace_back(p.x(), p.y());
    d.k = cv::Mat(ToOpenCvCameraMatrix(s.camera));
    data.push_back(d);
  }
  const cv::Mat dist = cv::Mat::zeros(5, 1, CV_64F);
  size_t i = 0;
  for (auto _ : state) {
    const auto& d = data[i++ % data.size()];
    cv::Mat rvec, tvec;
    benchmark::DoNotOptimize(cv::solvePnP(d.obj, d.img, d.k, dist, rvec, tvec, false, method));
  }
}
void BM_OpenCvEpnp(benchmark::State& state) { SolvePnp(state, cv::SOLVEPNP_EPNP); }
void BM_OpenCvSqpnp(benchmark::State& state) { SolvePnp(state, cv::SOLVEPNP_SQPNP); }

// Args: {N lines, planar}.
#define LINE_ARGS ->Args({8, 0})->Args({32, 0})->Args({128, 0})->Args({8, 1})->Args({32, 1})->Args({128, 1})
BENCHMARK(BM_LinesUnknownIntrinsics) LINE_ARGS;
BENCHMARK(BM_LinesUnknownIntrinsicsNoPoints) LINE_ARGS;
BENCHMARK(BM_LinesKnownIntrinsics) LINE_ARGS;
BENCHMARK(BM_OpenCvEpnp) LINE_ARGS;
BENCHMARK(BM_OpenCvSqpnp) LINE_ARGS;

}  // namespace
}  // namespace activecal

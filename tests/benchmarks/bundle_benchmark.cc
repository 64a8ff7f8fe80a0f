// Solve time of the joint refinement: the corridor scenario (simulator,
// datasets/scenarios/corridor.yaml) and synthetic scenes of ~1k, 10k and
// 100k observations (6 postures per station, 8 points + 8 segments each),
// beside the OpenCV pipeline (calibrateCamera + calibrateRobotWorldHandEye,
// estimation/refine/opencv_baseline.h) on the same data, with both accuracies.
// Counters: observations, residuals, iterations, station position RMS vs
// truth (m), peak resident memory (MiB, process high-water mark so far).
//
//   build/bench/bundle_benchmark --benchmark_filter=Refine
// The exponent of time against size is fitted from the 1k/10k/100k rows
// (the refinement) and the 30/100/300 rows (OpenCV).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "estimation/refine/refine.h"
#include "estimation/refine/problem.h"
#include "estimation/refine/seeds.h"
#include "estimation/refine/opencv_baseline.h"
#include "estimation/simulation/simulate.h"
#include "tests/benchmarks/minimal_ceres_reference.h"
#include "tests/estimation/refine/bundle_scene.h"

namespace activecal {
namespace {

// The source tree, from this file's path (benchmarks get no
// ACTIVECAL_SOURCE_DIR definition; this avoids a CMake edit).
// __FILE__ may be relative to the build folder, so fall back to the working
// directory (run from the repository root) or $ACTIVECAL_SOURCE_DIR.
std::string SourceDir() {
  if (const char* env = std::getenv("ACTIVECAL_SOURCE_DIR")) return env;
  const std::string file = __FILE__;
  const std::string tail = "/tests/benchmarks/bundle_benchmark.cc";
  const std::string from_file =
      file.size() > tail.size() ? file.substr(0, file.size() - tail.size()) : ".";
  if (std::filesystem::exists(from_file + "/datasets/scenarios/corridor.yaml")) return from_file;
  return ".";
}

double PeakRssMiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

struct BenchScene {
  Dataset dataset;
  GroundTruth truth;
};

const BenchScene& Corridor() {
  static const BenchScene scene = [] {
    auto scenario =
        ReadScenario(SourceDir() + "/datasets/scenarios/corridor.yaml");
    if (!scenario.ok()) {
      std::fprintf(stderr, "%s (source dir %s)\n", scenario.message().c_str(), SourceDir().c_str());
      std::abort();
    }
    auto sim = Simulate(*scenario, 1);
    if (!sim.ok()) {
      std::fprintf(stderr, "%s\n", sim.message().c_str());
      std::abort();
    }
    return BenchScene{sim->dataset, sim->truth};
  }();
  return scene;
}

// Synthetic scene with about `observations` observations.
const BenchScene& Synthetic(int observations) {
  static std::map<int, BenchScene> cache;
  auto it = cache.find(observations);
  if (it != cache.end()) return it->second;
  testing::SceneSpec spec;
  spec.segments = true;
  spec.noise_px = 0.5;
  spec.postures = 6;
  spec.num_stations = std::max(1, observations / spec.postures);
  const testing::Scene s = testing::MakeScene(spec);
  return cache.emplace(observations, BenchScene{s.dataset, s.truth}).first->second;
}

// The truth perturbed (a seed of the quality the closed form gives).
CalibrationEstimate Seed(const BenchScene& scene) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CalibrationEstimate e = EstimateFromTruth(scene.dataset, scene.truth);
  e.camera.focal_length *= 1.0 + 0.02 * u(rng);
  e.hand_from_camera =
      e.hand_from_camera * Rigid3d::FromAngleAxis(0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                                                  0.005 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  for (Rigid3d& w : e.world_from_base) {
    Pose2d p = Rigid3ToPlanar(w);
    p.x += 0.05 * u(rng);
    p.y += 0.05 * u(rng);
    p.theta += 0.02 * u(rng);
    w = PlanarToRigid3(p);
  }
  return e;
}

double StationRms(const std::vector<Rigid3d>& est, const GroundTruth& t) {
  double s = 0;
  for (size_t k = 0; k < t.planar_stations.size(); ++k) {
    const Pose2d p = Rigid3ToPlanar(est[k]);
    s += std::pow(p.x - t.planar_stations[k].x, 2) + std::pow(p.y - t.planar_stations[k].y, 2);
  }
  return std::sqrt(s / std::max<size_t>(1, t.planar_stations.size()));
}

void RunRefine(benchmark::State& state, const BenchScene& scene) {
  RefineOptions options;
  options.measurement.sigma_px = scene.dataset.observations.size() > 0 ? 0.5 : 1.0;
  options.driver.compute_covariance = false;
  const CalibrationEstimate seed = Seed(scene);
  RefineSummary summary;
  int residuals = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto bp = BuildProblem(scene.dataset, seed, options);
    if (!bp.ok()) {
      state.SkipWithError(bp.message().c_str());
      return;
    }
    residuals = (*bp)->problem().NumResiduals();
    state.ResumeTiming();
    summary = Solve(bp->get());
  }
  state.counters["observations"] = static_cast<double>(scene.dataset.observations.size());
  state.counters["residuals"] = residuals;
  state.counters["iterations"] = summary.iterations;
  state.counters["station_rms_m"] = StationRms(summary.estimate.world_from_base, scene.truth);
  state.counters["peak_rss_MiB"] = PeakRssMiB();
}

void BM_RefineCorridor(benchmark::State& state) { RunRefine(state, Corridor()); }
BENCHMARK(BM_RefineCorridor)->Unit(benchmark::kMillisecond);

void BM_RefineObservations(benchmark::State& state) {
  RunRefine(state, Synthetic(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_RefineObservations)
    ->Arg(30)  // 30-300: beside OpenCV's rows
    ->Arg(100)
    ->Arg(300)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// One solve of the refinement beside one of the minimal Ceres program of
// the same structure (tests/benchmarks/minimal_ceres_reference.h), same
// scene, same seed, same tolerances, in the same run: both solve times, the
// ratio, iterations and both station errors.
void BM_PerSolveVsMinimalCeres(benchmark::State& state) {
  const BenchScene& scene = Synthetic(static_cast<int>(state.range(0)));
  const CalibrationEstimate seed = Seed(scene);
  RefineOptions options;
  options.measurement.sigma_px = 0.5;
  options.driver.compute_covariance = false;
  double ours_s = 0, minimal_s = 0;
  RefineSummary ours;
  ceres::Solver::Summary minimal;
  minimal::Problem reference;
  for (auto _ : state) {
    auto bp = BuildProblem(scene.dataset, seed, options);
    if (!bp.ok()) {
      state.SkipWithError(bp.message().c_str());
      return;
    }
    auto start = std::chrono::steady_clock::now();
    ours = Solve(bp->get());
    ours_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    reference = minimal::BuildProblem(scene.dataset, seed, 0.5);
    start = std::chrono::steady_clock::now();
    minimal = minimal::Solve(&reference);
    minimal_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(ours_s);
  }
  std::vector<Rigid3d> stations;
  for (const auto& s : reference.parameters->stations) stations.push_back(PlanarToRigid3(Pose2d{s[0], s[1], s[2]}));
  state.counters["observations"] = static_cast<double>(scene.dataset.observations.size());
  state.counters["ours_s"] = ours_s;
  state.counters["minimal_s"] = minimal_s;
  state.counters["ratio"] = ours_s / minimal_s;
  state.counters["ours_iterations"] = ours.iterations;
  state.counters["minimal_iterations"] = static_cast<double>(minimal.iterations.size());
  state.counters["ours_station_rms_m"] = StationRms(ours.estimate.world_from_base, scene.truth);
  state.counters["minimal_station_rms_m"] = StationRms(stations, scene.truth);
}
BENCHMARK(BM_PerSolveVsMinimalCeres)
    ->Arg(1000)
    ->Arg(10000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void RunOpenCv(benchmark::State& state, const BenchScene& scene) {
  OpenCvBaselineSummary summary;
  for (auto _ : state) {
    auto r = RunOpenCvBaseline(scene.dataset);
    if (!r.ok()) {
      state.SkipWithError(r.message().c_str());
      return;
    }
    summary = *r;
  }
  state.counters["observations"] = static_cast<double>(scene.dataset.observations.size());
  state.counters["station_rms_m"] = StationRms(summary.world_from_base, scene.truth);
  state.counters["focal_rel_err"] =
      std::abs(summary.camera.focal_length / scene.truth.camera.focal_length - 1.0);
}

void BM_OpenCvCorridor(benchmark::State& state) { RunOpenCv(state, Corridor()); }
BENCHMARK(BM_OpenCvCorridor)->Unit(benchmark::kMillisecond);

void BM_OpenCvObservations(benchmark::State& state) {
  RunOpenCv(state, Synthetic(static_cast<int>(state.range(0))));
}
// calibrateCamera's Levenberg-Marquardt is dense over every view's six pose
// parameters ((6N)^2 normal equations, cubic solve), so 10k and 100k views
// are out of reach (10k: 29 GB for the matrix alone) and even 1k would take
// hours; its exponent is fitted from 30 to 300 views instead.
BENCHMARK(BM_OpenCvObservations)
    ->Arg(30)
    ->Arg(100)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace activecal

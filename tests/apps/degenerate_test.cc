// Degenerate but valid data through activecal_calibrate. A single
// observation, every posture the same, the landmark seen edge-on (every
// image point on one line), every feature an outlier: each must give a
// result with a warning on stderr or a clear one-line refusal with exit 1,
// never an abort and never NaN or Inf in the output. The datasets are a
// small simulated corridor edited in memory (estimation/dataset/dataset_io.h).
#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/simulation/simulate.h"
#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

const std::string kCorridor = ACTIVECAL_SOURCE_DIR "/datasets/scenarios/corridor.yaml";

Dataset Corridor(int postures) {
  auto scenario = ReadScenario(kCorridor);
  EXPECT_TRUE(scenario.ok()) << scenario.message();
  scenario->postures_per_station = postures;
  auto sim = Simulate(*scenario, 21);
  EXPECT_TRUE(sim.ok()) << sim.message();
  return sim->dataset;
}

// Runs activecal_calibrate on `dataset` and checks the outcome: a result
// with a warning, or a clean refusal. Returns the run for further checks.
Result CalibrateDegenerate(const Dataset& dataset, const std::string& extra_flags = "") {
  TempDir tmp("activecal_degenerate");
  const Status written = WriteDataset(dataset, tmp.Sub("data"));
  EXPECT_TRUE(written.ok()) << written.message();
  const std::string out = tmp.Sub("out/result.yaml");
  const Result r =
      RunProgram("activecal_calibrate", "--dataset=" + Quote(tmp.Sub("data")) + " --out=" + Quote(out) + " " + extra_flags);
  EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal << ": " << r.err;
  if (r.exit_code == 0) {
    EXPECT_NE(r.err.find("activecal_calibrate: warning: "), std::string::npos)
        << "a result from degenerate data needs a warning; stderr:\n" << r.err;
    const std::string text = ReadAll(out);
    EXPECT_FALSE(HasNonFinite(text)) << text;
    EXPECT_FALSE(HasNonFinite(ReadAll(tmp.Sub("out/result_camera.yml"))));
    EXPECT_FALSE(HasNonFinite(r.out)) << r.out;
    const YAML::Node doc = YAML::Load(text);
    EXPECT_EQ(doc["format"].as<std::string>(), "activecal-result/1");
  } else {
    // 3: the result ran but is unusable (README, exit codes).
    ExpectCleanFailure(r, "activecal_calibrate", {tmp.Sub("data")}, r.exit_code == 3 ? 3 : 1);
    EXPECT_TRUE(ListTree(tmp.Sub("out")).empty());
  }
  std::printf("exit %d, stderr: %s", r.exit_code, r.err.c_str());
  return r;
}

TEST(Degenerate, SingleObservation) {
  Dataset d = Corridor(2);
  d.observations.resize(1);
  d.observations[0].station = 0;
  d.stations.resize(1);
  CalibrateDegenerate(d);
}

TEST(Degenerate, SingleObservationFixUnobservable) {
  Dataset d = Corridor(2);
  d.observations.resize(1);
  d.observations[0].station = 0;
  d.stations.resize(1);
  CalibrateDegenerate(d, "--fix_unobservable");
}

TEST(Degenerate, AllPosturesTheSame) {
  Dataset d = Corridor(4);
  // Every observation of a station becomes a copy of its first.
  std::vector<int> first(d.stations.size(), -1);
  for (size_t i = 0; i < d.observations.size(); ++i) {
    const int s = d.observations[i].station;
    if (first[s] < 0) {
      first[s] = static_cast<int>(i);
    } else {
      d.observations[i] = d.observations[first[s]];
    }
  }
  CalibrateDegenerate(d);
}

TEST(Degenerate, LandmarkSeenEdgeOn) {
  // Seen edge-on, the landmark's plane passes through the optical centre
  // and every image point lies on one line: here the row of the points'
  // mean v, in every view.
  Dataset d = Corridor(2);
  for (Observation& o : d.observations) {
    double v = 0.0;
    for (const PointObservation& p : o.points) v += p.uv.y() / o.points.size();
    for (PointObservation& p : o.points) p.uv.y() = v;
    for (SegmentObservation& s : o.segments) s.uv1.y() = s.uv2.y() = v;
  }
  CalibrateDegenerate(d);
}

// Two stations, two postures each: RANSAC draws its 10000 samples in every
// hopeless view (about 0.9 s a view), so the dataset is kept small.
Dataset FirstStations(Dataset d, int stations) {
  d.stations.resize(stations);
  std::vector<Observation> kept;
  for (const Observation& o : d.observations) {
    if (o.station < stations) kept.push_back(o);
  }
  d.observations = kept;
  return d;
}

TEST(Degenerate, EveryFeatureAnOutlier) {
  Dataset d = FirstStations(Corridor(2), 2);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0.0, d.camera.width - 1.0), v(0.0, d.camera.height - 1.0);
  for (Observation& o : d.observations) {
    for (PointObservation& p : o.points) p.uv = Eigen::Vector2d(u(rng), v(rng));
    for (SegmentObservation& s : o.segments) {
      s.uv1 = Eigen::Vector2d(u(rng), v(rng));
      s.uv2 = Eigen::Vector2d(u(rng), v(rng));
    }
  }
  CalibrateDegenerate(d, "--loss=cauchy");
}

}  // namespace
}  // namespace activecal::apptest

// A Monte Carlo of one's own scene: a scenario file (datasets/FORMAT.md,
// activecal-scenario/1: camera, landmark, arm, stations, noise) simulated
// `trials` times with fixed seeds and calibrated as activecal_calibrate
// does (the closed form, then one refinement); the hand-eye's error against
// the truth beside the sigma each run claimed. For sweeps, methods and
// plots, activecal_experiment does this at scale.
//
//   monte_carlo [--trials=N] [scenario.yaml]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "estimation/refine/calibration.h"
#include "estimation/refine/options.h"
#include "estimation/simulation/simulate.h"

int main(int argc, char** argv) {
  using namespace activecal;
  int trials = 10;
  std::string path = std::string(ACTIVECAL_DATA_DIR) + "/scenarios/fixed_arm.yaml";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--trials=", 9) == 0) {
      trials = std::atoi(argv[i] + 9);
    } else {
      path = argv[i];
    }
  }
  if (trials < 2) return std::fprintf(stderr, "--trials: at least 2\n"), 1;
  auto scenario = ReadScenario(path);
  if (!scenario.ok()) return std::fprintf(stderr, "%s\n", scenario.message().c_str()), 1;
  CalibrationOptions options;
  options.refine = ProgramDefaultOptions();
  options.refine.measurement.sigma_px = scenario->noise_px;  // the noise simulated
  double squared_error = 0.0, squared_sigma = 0.0;
  int inside = 0, done = 0;
  for (int t = 0; t < trials; ++t) {
    auto sim = Simulate(*scenario, /*seed=*/1000 + t);
    if (!sim.ok()) return std::fprintf(stderr, "%s\n", sim.message().c_str()), 1;
    auto run = CalibrateDataset(sim->dataset, options);
    if (!run.ok()) {
      std::fprintf(stderr, "trial %d: %s\n", t, run.message().c_str());
      continue;
    }
    const RefineSummary& s = run->refine.summary;
    // The hand-eye's x translation and its sigma (the covariance's column).
    double sigma = NAN;
    for (size_t c = 0; c < s.column_names.size(); ++c)
      if (s.column_names[c] == "hand_from_camera.translation.x") sigma = s.column_sigmas[c];
    const double error = s.estimate.hand_from_camera.translation.x() - sim->truth.hand_from_camera.translation.x();
    squared_error += error * error;
    squared_sigma += sigma * sigma;
    inside += std::abs(error) <= 2.0 * sigma;
    ++done;
  }
  if (done == 0) return 1;
  std::printf("%s, %d trials: hand-eye x error RMS %.3f mm, claimed sigma RMS %.3f mm, %d of %d within 2 sigma\n",
              scenario->name.c_str(), done, 1e3 * std::sqrt(squared_error / done),
              1e3 * std::sqrt(squared_sigma / done), inside, done);
  return 0;
}

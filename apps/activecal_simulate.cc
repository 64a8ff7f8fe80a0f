// activecal_simulate --scenario=FILE --out=DIR --seed=N
//
// Writes a dataset (DIR/dataset.yaml) and its ground truth
// (DIR/ground_truth.yaml) simulated from a scenario file. Same scenario and
// seed, same bytes.
#include <cmath>
#include <iostream>

#include <gflags/gflags.h>

#include "apps/common/app.h"
#include "estimation/dataset_io.h"
#include "estimation/simulate.h"

DEFINE_string(scenario, "", "scenario file (datasets/scenarios/*.yaml)");
DEFINE_string(out, "", "output dataset folder (created if needed)");
DEFINE_uint64(seed, 1, "random seed: same seed, same dataset");
DEFINE_double(noise_px, -1.0, "override the scenario's pixel noise sigma (px); < 0 keeps it");
DEFINE_double(outlier_rate, -1.0, "override the scenario's outlier rate in [0, 1]; < 0 keeps it");
DEFINE_int32(postures, 0, "override postures per station; 0 keeps the scenario's");

int main(int argc, char** argv) {
  using namespace activecal;
  app::Init(&argc, &argv,
            "Simulates a dataset and its ground truth from a scenario.\n"
            "Usage: activecal_simulate --scenario=FILE --out=DIR [--seed=N]");
  if (FLAGS_scenario.empty()) return app::Fail("--scenario: missing (a scenario file is required)");
  if (FLAGS_out.empty()) return app::Fail("--out: missing (an output folder is required)");
  // gflags reads "nan" and "inf" as doubles; a NaN would fail every comparison
  // below and silently keep the scenario's value.
  if (!std::isfinite(FLAGS_noise_px)) return app::Fail("--noise_px: must be a finite number");
  if (!std::isfinite(FLAGS_outlier_rate)) return app::Fail("--outlier_rate: must be a finite number");
  if (FLAGS_outlier_rate > 1.0) return app::Fail("--outlier_rate: must be at most 1");
  if (FLAGS_postures < 0) return app::Fail("--postures: must not be negative");

  auto scenario = ReadScenario(FLAGS_scenario);
  if (!scenario.ok()) return app::Fail(scenario.message());
  if (FLAGS_noise_px >= 0.0) scenario->noise_px = FLAGS_noise_px;
  if (FLAGS_outlier_rate >= 0.0) scenario->outlier_rate = FLAGS_outlier_rate;
  if (FLAGS_postures > 0) scenario->postures_per_station = FLAGS_postures;

  auto sim = Simulate(*scenario, FLAGS_seed);
  if (!sim.ok()) return app::Fail(FLAGS_scenario + ": " + sim.message());

  // Ground truth first: a dataset folder never holds a dataset without the
  // truth it was made from.
  const Status truth = WriteGroundTruth(sim->truth, FLAGS_out);
  if (!truth.ok()) return app::Fail(truth.message());
  const Status written = WriteDataset(sim->dataset, FLAGS_out);
  if (!written.ok()) return app::Fail(written.message());

  std::cout << "simulated '" << scenario->name << "' (seed " << FLAGS_seed << "): "
            << sim->truth.num_stations() << " stations, " << sim->dataset.observations.size()
            << " observations, " << sim->outliers.size() << " outliers\n"
            << "wrote " << FLAGS_out << "/dataset.yaml and " << FLAGS_out << "/ground_truth.yaml\n";
  return 0;
}

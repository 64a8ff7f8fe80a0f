// activecal_simulate --scenario=FILE --out=DIR --seed=N
//
// Writes a dataset (DIR/dataset.yaml) and its ground truth
// (DIR/ground_truth.yaml) simulated from a scenario file. Same scenario and
// seed, same bytes. With --render, every observation's image is rendered
// (estimation/simulation/render_dataset.h) into DIR/images/ and the features dropped,
// giving an image dataset (the outliers of the scenario do not apply to it).
// Everything is written at the end, together, or nothing is
// (apps/common/output_transaction.h).
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <utility>

#include <gflags/gflags.h>

#include "apps/common/app.h"
#include "apps/common/interrupt.h"
#include "apps/common/output_transaction.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/io/input_guard.h"
#include "estimation/simulation/render_dataset.h"
#include "estimation/simulation/simulate.h"

DEFINE_string(scenario, "", "scenario file (datasets/scenarios/*.yaml)");
DEFINE_string(out, "", "output dataset folder (created if needed)");
DEFINE_uint64(seed, 1, "random seed: same seed, same dataset");
DEFINE_double(noise_px, -1.0, "override the scenario's pixel noise sigma (px); < 0 keeps it");
DEFINE_double(outlier_rate, -1.0, "override the scenario's outlier rate in [0, 1]; < 0 keeps it");
DEFINE_int32(postures, 0, "override postures per station; 0 keeps the scenario's");
DEFINE_bool(render, false,
            "also render every observation's image (DIR/images/NNN.png) from the truth, and drop the "
            "features: an image dataset for activecal_calibrate to detect in");
DEFINE_bool(render_keep_features, false, "with --render, keep the simulated features beside the images");
DEFINE_double(render_blur_px, 0.8, "with --render: Gaussian optical blur sigma (px)");
DEFINE_double(render_noise, 2.0, "with --render: sensor noise sigma (grey levels)");
DEFINE_double(render_vignetting, 0.0, "with --render: fall-off at the farthest corner, 0..1");
DEFINE_int32(render_supersampling, 4, "with --render: samples per pixel along each axis");

int main(int argc, char** argv) {
  using namespace activecal;
  app::Help help;
  help.usage =
      "Simulates a dataset and its ground truth from a scenario.\n"
      "Usage: activecal_simulate --scenario=FILE --out=DIR [--seed=N]";
  help.groups = {
      {"input and output", {"scenario", "out", "seed"}},
      {"measurement", {"noise_px", "outlier_rate", "postures"}},
      {"rendered images",
       {"render", "render_keep_features", "render_blur_px", "render_noise", "render_vignetting",
        "render_supersampling"}},
  };
  help.examples = {
      "# the paper's corridor at 1 px",
      "activecal_simulate --scenario=datasets/scenarios/corridor.yaml --noise_px=1 --out=/tmp/corridor",
      "# a fixed arm's chessboard, drawn as images",
      "activecal_simulate --scenario=datasets/scenarios/fixed_arm.yaml --render --out=/tmp/fixed_arm",
  };
  app::Init(&argc, &argv, help);
  if (FLAGS_scenario.empty()) return app::Fail("--scenario: missing (a scenario file is required)");
  if (FLAGS_out.empty()) return app::Fail("--out: missing (an output folder is required)");
  // gflags reads "nan" and "inf" as doubles; a NaN would fail every comparison
  // below and silently keep the scenario's value.
  if (!std::isfinite(FLAGS_noise_px)) return app::Fail("--noise_px: must be a finite number");
  if (!std::isfinite(FLAGS_outlier_rate)) return app::Fail("--outlier_rate: must be a finite number");
  if (FLAGS_outlier_rate > 1.0) return app::Fail("--outlier_rate: must be at most 1");
  if (FLAGS_postures < 0) return app::Fail("--postures: must not be negative");
  if (!(FLAGS_render_blur_px >= 0.0)) return app::Fail("--render_blur_px: must not be negative");
  if (!(FLAGS_render_noise >= 0.0)) return app::Fail("--render_noise: must not be negative");
  if (!(FLAGS_render_vignetting >= 0.0 && FLAGS_render_vignetting <= 1.0))
    return app::Fail("--render_vignetting: must be in [0, 1]");
  if (FLAGS_render_supersampling < 1 || FLAGS_render_supersampling > 16)
    return app::Fail("--render_supersampling: must be in [1, 16]");

  if (FLAGS_postures > static_cast<int>(limits::kMaxObservations)) {
    return app::Fail("--postures: must be at most " + std::to_string(limits::kMaxObservations) +
                     " (datasets/FORMAT.md, Limits)");
  }
  const std::string what = FLAGS_out + "/dataset.yaml, ground_truth.yaml" + (FLAGS_render ? ", images/" : "");
  app::SetInterruptedOutputs(what);

  auto scenario = ReadScenario(FLAGS_scenario);
  if (!scenario.ok()) return app::Fail(scenario.message());
  if (FLAGS_noise_px >= 0.0) scenario->noise_px = FLAGS_noise_px;
  if (FLAGS_outlier_rate >= 0.0) scenario->outlier_rate = FLAGS_outlier_rate;
  if (FLAGS_postures > 0) scenario->postures_per_station = FLAGS_postures;

  // Every output staged and renamed into place together
  // (apps/common/output_transaction.h): the images, then ground_truth.yaml,
  // then dataset.yaml, so that a dataset on disk has its truth and images.
  app::OutputTransaction outputs;
  outputs.AddInput(FLAGS_scenario);
  const std::string truth_path = FLAGS_out + "/ground_truth.yaml", dataset_path = FLAGS_out + "/dataset.yaml";
  for (const auto& [path, role] : {std::pair<std::string, const char*>{truth_path, "the ground truth"},
                                   std::pair<std::string, const char*>{dataset_path, "the dataset"}}) {
    if (Status s = outputs.Declare(path, role); !s.ok()) return app::Fail("--out: " + s.message());
  }

  auto sim = Simulate(*scenario, FLAGS_seed);
  if (!sim.ok()) return app::Fail(FLAGS_scenario + ": " + sim.message());

  const auto staged = outputs.StageFolder(FLAGS_out);
  if (!staged.ok()) return app::Fail(staged.message());
  int rendered = 0;
  if (FLAGS_render) {
    DatasetRenderOptions render;
    render.keep_features = FLAGS_render_keep_features;
    render.render.blur_sigma_px = FLAGS_render_blur_px;
    render.render.noise_sigma = FLAGS_render_noise;
    render.render.vignetting = FLAGS_render_vignetting;
    render.render.supersampling = FLAGS_render_supersampling;
    render.render.should_stop = app::StopRequested();
    auto images = RenderDatasetImages(&*sim, *staged, render, FLAGS_seed);
    if (app::Interrupted()) return app::FailInterrupted(what);
    if (!images.ok()) return app::Fail(FLAGS_scenario + ": --render: " + outputs.Describe(images.message()));
    rendered = images->images;
  }
  for (const auto& [path, write] :
       {std::pair<std::string, std::function<Status(const std::string&)>>{
            truth_path, [&](const std::string& dir) { return WriteGroundTruth(sim->truth, dir); }},
        std::pair<std::string, std::function<Status(const std::string&)>>{
            dataset_path, [&](const std::string& dir) { return WriteDataset(sim->dataset, dir); }}}) {
    if (app::Interrupted()) return app::FailInterrupted(what);
    const auto file = outputs.StageFile(path);
    if (!file.ok()) return app::Fail(file.message());
    if (Status s = write(std::filesystem::path(*file).parent_path().string()); !s.ok()) {
      return app::Fail(outputs.Describe(s.message()));
    }
  }
  if (Status s = outputs.Commit(); !s.ok()) {
    if (app::Interrupted()) return app::FailInterrupted(what);
    return app::Fail(outputs.Describe(s.message()));
  }

  std::cout << "simulated '" << scenario->name << "' (seed " << FLAGS_seed << "): "
            << sim->truth.num_stations() << " stations, " << sim->dataset.observations.size()
            << " observations, " << sim->outliers.size() << " outliers";
  if (FLAGS_render) std::cout << ", " << rendered << " images rendered to " << FLAGS_out << "/images";
  std::cout << "\n"
            << "wrote " << FLAGS_out << "/dataset.yaml and " << FLAGS_out << "/ground_truth.yaml\n";
  return 0;
}

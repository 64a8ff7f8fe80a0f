// activecal_check --dataset=DIR: validates a dataset folder against the
// contract (datasets/FORMAT.md) and prints a summary. Exit 0 when the dataset
// (and its ground truth, when present) is valid; otherwise one line on stderr
// naming the file, the key path and the reason, and exit 1.
#include <cstdio>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "apps/common/app.h"
#include "estimation/dataset/dataset_io.h"

DEFINE_string(dataset, "", "dataset folder holding dataset.yaml or dataset.json (required)");
DEFINE_bool(check_images, true, "require every referenced image file to exist");

namespace activecal {
namespace {

int Run() {
  if (FLAGS_dataset.empty()) {
    return app::Fail("--dataset is required: the folder holding dataset.yaml or dataset.json");
  }
  DatasetReadOptions options;
  options.check_images = FLAGS_check_images;
  const StatusOr<Dataset> read = ReadDataset(FLAGS_dataset, options);
  if (!read.ok()) return app::Fail(read.message());
  const Dataset& d = *read;

  // Ground truth is optional, but when present it must be valid too.
  const std::optional<std::string> truth_path = FindGroundTruth(FLAGS_dataset);
  if (truth_path) {
    const StatusOr<GroundTruth> truth = ReadGroundTruth(FLAGS_dataset, d);
    if (!truth.ok()) return app::Fail(truth.message());
  }

  size_t points = 0, segments = 0, circles = 0, spheres = 0, with_joints = 0;
  std::set<std::string> images;
  for (const Observation& o : d.observations) {
    points += o.points.size();
    segments += o.segments.size();
    for (const ConicObservation& c : o.conics) {
      (c.kind == ConicObservation::Kind::kCircle ? circles : spheres) += 1;
    }
    if (o.joints) ++with_joints;
    if (!o.image.empty()) images.insert(o.image);
  }
  const Camera& c = d.camera.camera;
  std::printf("dataset:      %s (%s)\n", FLAGS_dataset.c_str(), d.name.c_str());
  std::printf("camera:       %dx%d px, f %g %s, %d distortion coefficients\n", d.camera.width,
              d.camera.height, c.focal_length, d.camera.has_pixel_pitch ? "m" : "px",
              d.camera.num_distortion);
  std::printf("robot:        base %s, %d-joint arm\n",
              d.robot.model.base == BaseType::kPlanar ? "planar" : "spatial",
              d.robot.model.arm.num_joints());
  std::printf("landmark:     %zu points, %zu segments, %zu circles, %zu spheres\n",
              d.landmark.points.size(), d.landmark.segments.size(), d.landmark.circles.size(),
              d.landmark.spheres.size());
  std::printf("stations:     %zu\n", d.stations.size());
  std::printf("observations: %zu (%zu with joints, %zu with base_from_hand)\n",
              d.observations.size(), with_joints, d.observations.size() - with_joints);
  std::printf("features:     %zu points, %zu segments, %zu conics (%zu circles, %zu spheres)\n",
              points, segments, circles + spheres, circles, spheres);
  if (FLAGS_check_images) {
    std::printf("images:       %zu referenced, %zu found\n", images.size(), images.size());
  } else {
    std::printf("images:       %zu referenced, not checked\n", images.size());
  }
  if (truth_path) {
    std::printf("ground truth: %s (valid)\n", truth_path->c_str());
  } else {
    std::printf("ground truth: none\n");
  }
  // Keys outside the contract are allowed (extensions) but listed: a
  // misspelt optional key would otherwise go unnoticed.
  const std::vector<std::string> unknown = UnknownDatasetKeys(FLAGS_dataset);
  if (!unknown.empty()) {
    std::printf("unknown keys: %zu, ignored (misspelt?):", unknown.size());
    constexpr size_t kShown = 10;
    for (size_t i = 0; i < unknown.size() && i < kShown; ++i) std::printf(" %s", unknown[i].c_str());
    if (unknown.size() > kShown) std::printf(" ...");
    std::printf("\n");
  }
  std::printf("valid\n");
  return 0;
}

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  activecal::app::Help help;
  help.usage =
      "Validates an activecal dataset folder and prints a summary.\n"
      "usage: activecal_check --dataset=DIR";
  help.groups = {{"input", {"dataset", "check_images"}}};
  help.examples = {
      "# the bundled corridor",
      "activecal_check --dataset=datasets/corridor",
      "# an image dataset, without opening its images",
      "activecal_check --dataset=datasets/corridor_images --check_images=false",
  };
  activecal::app::Init(&argc, &argv, help);
  return activecal::Run();
}

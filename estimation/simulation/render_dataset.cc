#include "estimation/simulation/render_dataset.h"

#include <cstdio>
#include <filesystem>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>

#include "estimation/io/image_codec.h"

namespace activecal {

StatusOr<PlanarPattern> TargetPattern(const TargetDescription& target) {
  switch (target.type) {
    case TargetType::kIrl2001:
      return Irl2001Pattern();
    case TargetType::kChessboard:
      return ChessboardPattern(target.rows, target.cols, target.square);
    default:
      return Status::Error(std::string("the renderer draws irl2001 and chessboard targets only, not ") +
                           (target.type == TargetType::kCharuco    ? "charuco"
                            : target.type == TargetType::kAprilTag ? "apriltag"
                                                                   : "circle_grid"));
  }
}

StatusOr<DatasetRenderSummary> RenderDatasetImages(Simulation* simulation, const std::string& dataset_dir,
                                                   const DatasetRenderOptions& options, uint64_t seed) {
  Dataset& dataset = simulation->dataset;
  if (!dataset.landmark.target) {
    return Status::Error("the landmark is not a target the renderer can draw (use landmark preset: irl2001 "
                         "with no other features)");
  }
  const auto pattern = TargetPattern(*dataset.landmark.target);
  if (!pattern.ok()) return pattern.status();
  if (simulation->world_from_camera.size() != dataset.observations.size()) {
    return Status::Error("the simulation has no true camera pose for every observation");
  }

  namespace fs = std::filesystem;
  const fs::path folder = fs::path(dataset_dir) / options.image_folder;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return Status::Error(folder.string() + ": cannot create the image folder (" + ec.message() + ")");

  Camera camera = simulation->truth.camera;
  camera.width = dataset.camera.width;
  camera.height = dataset.camera.height;
  const Rigid3d& world_from_landmark = dataset.landmark.world_from_landmark;

  DatasetRenderSummary summary;
  for (size_t i = 0; i < dataset.observations.size(); ++i) {
    const Rigid3d camera_from_landmark = simulation->world_from_camera[i].Inverse() * world_from_landmark;
    // One seed per image, so an image does not depend on how many precede it.
    const uint64_t image_seed = seed * 1000003ULL + i;
    if (options.render.should_stop && options.render.should_stop()) return Status::Error("interrupted");
    const cv::Mat image = RenderObservation(camera, camera_from_landmark, *pattern, options.render, image_seed);
    if (image.empty()) return Status::Error("interrupted");
    char name[32];
    std::snprintf(name, sizeof(name), "%03zu.png", i);
    const fs::path relative = fs::path(options.image_folder) / name;
    const fs::path path = fs::path(dataset_dir) / relative;
    if (Status written = WriteImageFile(path.string(), image); !written.ok()) return written;
    summary.mean_intensity += cv::mean(image)[0];
    Observation& o = dataset.observations[i];
    o.image = relative.generic_string();
    if (!options.keep_features) {
      o.points.clear();
      o.segments.clear();
      o.conics.clear();
    }
    ++summary.images;
  }
  if (summary.images > 0) summary.mean_intensity /= summary.images;
  return summary;
}

}  // namespace activecal

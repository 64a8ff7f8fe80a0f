// Rendering a simulated dataset's images (activecal_simulate --render): every
// observation's image is drawn from the simulation's truth (the true camera,
// with distortion, at the true world_from_camera) by RenderObservation
// (estimation/simulation/render.h), written to DIR/images/NNN.png, and named in the
// observation. Without keep_features the features are dropped, so the dataset
// is an image dataset that a detector must read (activecal_calibrate does).
#ifndef ACTIVECAL_ESTIMATION_SIMULATION_RENDER_DATASET_H_
#define ACTIVECAL_ESTIMATION_SIMULATION_RENDER_DATASET_H_

#include <cstdint>
#include <string>

#include "estimation/simulation/render.h"
#include "estimation/simulation/simulate.h"
#include "estimation/dataset/target_description.h"
#include "geometry/status.h"

namespace activecal {

// The pattern the renderer draws for a target: irl2001 and chessboard (the
// renderer draws black polygons); other targets are an error naming them.
StatusOr<PlanarPattern> TargetPattern(const TargetDescription& target);

struct DatasetRenderOptions {
  RenderOptions render;        // image formation (blur, noise, supersampling, ...)
  bool keep_features = false;  // keep the simulated features beside the images
  std::string image_folder = "images";  // relative to the dataset folder
};

struct DatasetRenderSummary {
  int images = 0;
  double mean_intensity = 0.0;  // over all images: a cheap check that something was drawn
};

// Renders the images of `simulation` into `dataset_dir`/image_folder
// (created) and rewrites simulation->dataset's observations to name them.
// Image i's noise is seeded by (seed, i), so the same seed gives the same
// bytes. Errors: a landmark without a drawable target, an unwritable folder.
StatusOr<DatasetRenderSummary> RenderDatasetImages(Simulation* simulation, const std::string& dataset_dir,
                                                   const DatasetRenderOptions& options, uint64_t seed);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_SIMULATION_RENDER_DATASET_H_

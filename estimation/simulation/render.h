// A renderer for planar landmarks: draws the image a camera (the full model
// of geometry/camera.h, distortion included) takes of a white rectangular
// board carrying black convex polygons, e.g. the paper's IRL-2001 landmark
// (a 0.10 m and a 0.05 m black square) or a chessboard.
//
// Image formation, in order:
//   1. Geometry by inverse mapping: every sub-pixel sample is unprojected
//      (geometry/camera.h Unproject, which inverts the distortion), its ray is
//      intersected with the landmark plane z = 0 and the hit point is tested
//      against the board and the polygons. Anti-aliasing is by supersampling
//      (factor x factor samples per pixel); to stay fast only pixels near an
//      edge are supersampled (pixels whose four corners all hit the same
//      region, and whose neighbours' do too, take that region's level).
//   2. Optical blur: a Gaussian of sigma px (cv::GaussianBlur).
//   3. Optional vignetting: the irradiance falls off as 1 - v (r / r_max)^2,
//      r the distance to the principal point, r_max that of the farthest
//      image corner.
//   4. Sensor noise: additive Gaussian of sigma grey levels, from a fixed seed.
//   5. Rounded and clamped to 8 bits.
// So the truth of every feature is the camera model's projection of the
// landmark's corners, which is what detectors are measured against.
#ifndef ACTIVECAL_ESTIMATION_SIMULATION_RENDER_H_
#define ACTIVECAL_ESTIMATION_SIMULATION_RENDER_H_

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/target_layout.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"

namespace activecal {

struct RenderOptions {
  int supersampling = 4;          // samples per pixel along each axis (>= 1)
  double blur_sigma_px = 0.8;     // Gaussian optical blur; 0 for none
  double noise_sigma = 2.0;       // Gaussian sensor noise, grey levels; 0 for none
  double vignetting = 0.0;        // fall-off at the farthest image corner, 0..1
  double black_level = 30.0;      // grey level of the black polygons
  double white_level = 220.0;     // grey level of the white board
  double background_level = 110.0;  // grey level off the board
  // Polled every few rows (an image of 100 Mpx takes minutes): true stops
  // the rendering, which then returns an empty image.
  std::function<bool()> should_stop;
};

// Renders the image (camera.width x camera.height, CV_8UC1) of the pattern
// seen from camera_from_landmark. The noise is a function of `seed` only.
// Requires camera.width, camera.height > 0 (checked). Empty when
// options.should_stop asked for a stop.
cv::Mat RenderObservation(const Camera& camera, const Rigid3d& camera_from_landmark,
                          const PlanarPattern& pattern, const RenderOptions& options,
                          uint64_t seed);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_SIMULATION_RENDER_H_

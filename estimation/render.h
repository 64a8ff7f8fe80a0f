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
#ifndef ACTIVECAL_ESTIMATION_RENDER_H_
#define ACTIVECAL_ESTIMATION_RENDER_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "estimation/dataset.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"

namespace activecal {

// A planar landmark in the plane z = 0 of the landmark frame: black convex
// polygons (vertices in order, either orientation) on a white rectangle.
struct PlanarPattern {
  std::vector<std::vector<Eigen::Vector2d>> black_polygons;
  Eigen::Vector2d board_min = Eigen::Vector2d::Zero();  // white board, metres
  Eigen::Vector2d board_max = Eigen::Vector2d::Zero();
};

// The paper's IRL-2001 landmark (the layout this project fixes; the paper
// gives the two squares' sizes only). Landmark frame: origin at the big
// square's top-left corner, x right, y down, z into the board (the camera
// looks at it from z < 0), so that a camera with camera_from_landmark
// rotation identity sees x right and y down.
//   big square   (side kIrlBigSide):   [0, 0.10] x [0, 0.10]
//   small square (side kIrlSmallSide): [0.15, 0.20] x [0.025, 0.075]
//   white board: [-0.05, 0.25] x [-0.05, 0.15]
// Point ids: 0-3 big square corners, 4-7 small square corners, each square in
// the order top-left, top-right, bottom-right, bottom-left (clockwise as
// seen from the front, x right and y down). Segment ids: 0-3 the big
// square's sides (0-1, 1-2, 2-3, 3-0), 4-7 the small square's (4-5, 5-6,
// 6-7, 7-4). So side 1 of the big square faces the small square, side 7 of
// the small square faces the big one.
inline constexpr double kIrlBigSide = 0.10;
inline constexpr double kIrlSmallSide = 0.05;
inline constexpr int kIrlNumPoints = 8;
inline constexpr int kIrlNumSegments = 8;
PlanarPattern Irl2001Pattern();
// The landmark section (points, segments; world_from_landmark identity).
LandmarkSection Irl2001Landmark();

// A chessboard of (rows x cols) inner corners and the given square side, with
// a white margin of `margin` squares around the outer squares. Inner corner
// (r, c) is at (c * square, r * square); the square whose top-left corner
// is inner corner (-1, -1) is black.
PlanarPattern ChessboardPattern(int rows, int cols, double square, double margin = 1.0);

struct RenderOptions {
  int supersampling = 4;          // samples per pixel along each axis (>= 1)
  double blur_sigma_px = 0.8;     // Gaussian optical blur; 0 for none
  double noise_sigma = 2.0;       // Gaussian sensor noise, grey levels; 0 for none
  double vignetting = 0.0;        // fall-off at the farthest image corner, 0..1
  double black_level = 30.0;      // grey level of the black polygons
  double white_level = 220.0;     // grey level of the white board
  double background_level = 110.0;  // grey level off the board
};

// Renders the image (camera.width x camera.height, CV_8UC1) of the pattern
// seen from camera_from_landmark. The noise is a function of `seed` only.
// Requires camera.width, camera.height > 0 (checked).
cv::Mat RenderObservation(const Camera& camera, const Rigid3d& camera_from_landmark,
                          const PlanarPattern& pattern, const RenderOptions& options,
                          uint64_t seed);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_RENDER_H_

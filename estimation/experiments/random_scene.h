// Random scenes: the project's own held-out generator (docs/minima.md). Each
// scene is drawn whole from its seed, across what users meet, rather than
// perturbed from one bundled scenario, so that no figure is tuned to one
// named scene:
//  - camera: 640 x 480, 1024 x 768 or 1280 x 960 pixels, pitch 4-10 um, a
//    horizontal field of view of 35-75 deg, S in [0.99, 1.02], the centre up
//    to 3 % off, radial distortion (k1, k2) in half of the scenes;
//  - landmark on a wall, its size in proportion to the range (4-15 % of
//    it, 0.1-1.5 m): a planar grid of points, the paper's irl2001 target
//    (points and segments), a box corner (non-planar points and
//    segments) or a disc with four points beside it (conics);
//  - robot: a 5-joint arm of the paper's kind, its links 0.7-1.3 x the
//    corridor arm's and its hand-eye drawn; a mobile (planar) base with
//    2-8 stations, or in a quarter of the scenes a fixed arm (one spatial
//    station), 3-20 postures per station;
//  - range: every station's base at the scene's range x [0.85, 1.15] from
//    the landmark, the range log-uniform in [min_range_m, max_range_m], at
//    bearings up to 50 deg off the wall's normal.
// Not drawn (yet): eye-to-hand, URDF arms; the noise and outlier rate are
// the sweep's (RandomSceneOptions).
#ifndef ACTIVECAL_ESTIMATION_EXPERIMENTS_RANDOM_SCENE_H_
#define ACTIVECAL_ESTIMATION_EXPERIMENTS_RANDOM_SCENE_H_

#include <cstdint>
#include <string>

#include "estimation/simulation/simulate.h"
#include "geometry/status.h"

namespace activecal {

struct RandomSceneOptions {
  double min_range_m = 0.8;   // stations' distance from the landmark, m
  double max_range_m = 10.0;
  int min_stations = 2, max_stations = 8;    // mobile base
  int min_postures = 3, max_postures = 20;   // per station
  double fixed_arm_fraction = 0.25;          // scenes with a fixed arm
  double distortion_fraction = 0.5;          // scenes with lens distortion
  double noise_px = 0.5;                     // the scene's pixel noise
  double outlier_rate = 0.0;

  Status Validate() const;
};

// The scene of `seed`; its name says what was drawn ("random 17: planar grid
// 7 x 5 0.42 m, mobile 4 stations x 12, range 5.3 m, 1024 x 768, fov 52 deg").
StatusOr<Scenario> DrawRandomScene(const RandomSceneOptions& options, uint64_t seed);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_EXPERIMENTS_RANDOM_SCENE_H_

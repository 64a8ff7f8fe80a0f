// The rendered image set the import tests share: 12 views of a 6 x 9
// chessboard (40 mm squares) at 960 x 600, f = 825 px, no lens distortion,
// the renderer's own noise and blur only, written under `dir` (its images/
// folder), with the scene they were rendered from.
#ifndef ACTIVECAL_TESTS_APPS_RENDERED_CHESSBOARD_SET_H_
#define ACTIVECAL_TESTS_APPS_RENDERED_CHESSBOARD_SET_H_

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimation/simulation/render_dataset.h"
#include "tests/estimation/refine/chessboard_scene.h"

namespace activecal::apptest {

// The scene; `images` (may be null) receives the image paths in view order
// (relative to `dir`, as the renderer writes them).
inline testing::ChessboardScene RenderChessboardSet(const std::string& dir, std::vector<std::string>* images) {
  testing::ChessboardSceneSpec spec;
  spec.views = 12;
  spec.rows = 6;
  spec.cols = 9;
  spec.square_m = 0.04;
  spec.width = 960;
  spec.height = 600;
  spec.focal_px = 825.0;
  spec.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  spec.noise_px = 0.0;  // the renderer's own noise and blur only
  testing::ChessboardScene scene = testing::MakeChessboardScene(spec);
  Simulation sim;
  sim.dataset = scene.dataset;
  sim.truth = scene.truth;
  sim.world_from_camera = scene.world_from_camera;
  auto rendered = RenderDatasetImages(&sim, dir, DatasetRenderOptions(), 3);
  EXPECT_TRUE(rendered.ok()) << rendered.message();
  if (images != nullptr) {
    for (const Observation& o : sim.dataset.observations) images->push_back(o.image);
  }
  return scene;
}

// A result file's pose node ({rotation: 3 x 3, translation: 3}).
inline Rigid3d ResultPose(const YAML::Node& pose) {
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  for (int i = 0; i < 3; ++i) {
    t(i) = pose["translation"][i].as<double>();
    for (int j = 0; j < 3; ++j) r(i, j) = pose["rotation"][i][j].as<double>();
  }
  return Rigid3d(r, t);
}

// A result file's refined.hand_from_camera.
inline Rigid3d ResultHandFromCamera(const std::string& result) {
  return ResultPose(YAML::LoadFile(result)["refined"]["hand_from_camera"]);
}

// A result file's refined station 0 of a spatial base (world_from_base; for
// a fixed arm the world is the target's frame).
inline Rigid3d ResultStation(const std::string& result) {
  return ResultPose(YAML::LoadFile(result)["refined"]["stations"][0]["world_from_base"]);
}

// How far apart two result files' refined hand-eye and station 0 are.
struct ResultsApart {
  double hand_eye_m, hand_eye_rad, station_m, station_rad;
};
inline ResultsApart CompareResults(const std::string& a, const std::string& b) {
  const Rigid3d he_a = ResultHandFromCamera(a), he_b = ResultHandFromCamera(b);
  const Rigid3d st_a = ResultStation(a), st_b = ResultStation(b);
  return {(he_a.translation - he_b.translation).norm(), RotationAngleBetween(he_a.rotation, he_b.rotation),
          (st_a.translation - st_b.translation).norm(), RotationAngleBetween(st_a.rotation, st_b.rotation)};
}

}  // namespace activecal::apptest

#endif  // ACTIVECAL_TESTS_APPS_RENDERED_CHESSBOARD_SET_H_

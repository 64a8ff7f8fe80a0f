// The whole chain's closed form (estimation/closed_form/chain_closed_form.h)
// on exact and noisy scenes. It lives beside the refinement's tests because
// its scenes come from the refinement's scene builder (bundle_scene.h) and
// the simulator's conventions; the closed form itself links no refinement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "estimation/closed_form/chain_closed_form.h"
#include "estimation/closed_form/chain_residuals.h"
#include "estimation/dataset/estimate.h"
#include "tests/estimation/refine/bundle_scene.h"
#include "tests/estimation/refine/chessboard_scene.h"

namespace activecal {
namespace {

using testing::MakeScene;
using testing::Scene;
using testing::SceneSpec;

// Exact data: stations, hand-eye and f to 1e-6 relative (metres relative to
// the camera-landmark distance, radians absolute).
constexpr double kExactRelTol = 1e-6;
constexpr double kExactAngleTolRad = 1e-6;

struct ChainErrors {
  double station_rel = 0, station_rad = 0, hand_eye_m = 0, hand_eye_rad = 0, focal_rel = 0,
         scale_rel = 0, center_px = 0;
};

ChainErrors Errors(const CalibrationEstimate& e, const GroundTruth& t, double distance_m) {
  ChainErrors r;
  for (size_t k = 0; k < t.num_stations(); ++k) {
    const Rigid3d est = e.world_from_base[k], truth = t.WorldFromBase(k);
    r.station_rel = std::max(r.station_rel, (est.translation - truth.translation).norm() / distance_m);
    r.station_rad = std::max(r.station_rad, RotationAngleBetween(est.rotation, truth.rotation));
  }
  r.hand_eye_m = (e.hand_from_camera.translation - t.hand_from_camera.translation).norm();
  r.hand_eye_rad = RotationAngleBetween(e.hand_from_camera.rotation, t.hand_from_camera.rotation);
  r.focal_rel = std::abs(e.camera.focal_length / t.camera.focal_length - 1.0);
  r.scale_rel = std::abs(e.camera.scale_x / t.camera.scale_x - 1.0);
  r.center_px = std::hypot(e.camera.cx - t.camera.cx, e.camera.cy - t.camera.cy);
  return r;
}

void ExpectExact(const Dataset& dataset, const GroundTruth& truth, double distance_m,
                 const ChainClosedFormOptions& options, const char* what, bool intrinsics_known) {
  auto cf = SolveChainClosedForm(dataset, options);
  ASSERT_TRUE(cf.ok()) << what << ": " << cf.message();
  const ChainErrors e = Errors(cf->estimate, truth, distance_m);
  std::printf("%s: %s / %s / %s, RMS %.2e px; station %.1e rel %.1e rad, hand-eye %.1e m %.1e rad, "
              "f %.1e, S %.1e, centre %.1e px\n",
              what, cf->intrinsics_source.c_str(), cf->hand_eye_source.c_str(),
              cf->stations_source.c_str(), cf->reprojection_rms_px, e.station_rel, e.station_rad,
              e.hand_eye_m, e.hand_eye_rad, e.focal_rel, e.scale_rel, e.center_px);
  EXPECT_LT(cf->reprojection_rms_px, 1e-4) << what;
  EXPECT_LT(e.station_rel, kExactRelTol) << what;
  EXPECT_LT(e.station_rad, kExactAngleTolRad) << what;
  EXPECT_LT(e.hand_eye_m / distance_m, kExactRelTol) << what;
  EXPECT_LT(e.hand_eye_rad, kExactAngleTolRad) << what;
  if (!intrinsics_known) {
    EXPECT_LT(e.focal_rel, kExactRelTol) << what;
    EXPECT_LT(e.scale_rel, kExactRelTol) << what;
  }
}

// The nominal camera replaced by the truth (the conics-only case: a circle's
// outline cannot give f, S and a pose at once).
void KnowIntrinsics(Scene* scene) { scene->dataset.camera.camera = scene->truth.camera; }

double MeanDistance(const SceneSpec& spec) { return 0.5 * (spec.distance_min + spec.distance_max); }

TEST(ChainClosedFormExact, PlanarPoints) {
  SceneSpec spec;
  spec.num_stations = 3;
  spec.postures = 8;
  const Scene scene = MakeScene(spec);
  ExpectExact(scene.dataset, scene.truth, MeanDistance(spec), {}, "planar points", false);
}

TEST(ChainClosedFormExact, PlanarSegmentsOnly) {
  SceneSpec spec;
  spec.points = false;
  spec.segments = true;
  spec.postures = 8;
  Scene scene = MakeScene(spec);
  // Lines alone give no translation scale with free intrinsics in the
  // paper's solution (eq. 26 needs points), so the intrinsics are known here.
  KnowIntrinsics(&scene);
  ChainClosedFormOptions options;
  ExpectExact(scene.dataset, scene.truth, MeanDistance(spec), options, "planar segments", true);
}

TEST(ChainClosedFormExact, BoxPointsAndSegments) {
  SceneSpec spec;
  spec.planar_landmark = false;
  spec.segments = true;
  spec.postures = 8;
  const Scene scene = MakeScene(spec);
  ExpectExact(scene.dataset, scene.truth, MeanDistance(spec), {}, "box points+segments", false);
}

TEST(ChainClosedFormExact, GivenBaseFromHand) {
  SceneSpec spec;
  spec.planar_landmark = false;
  spec.give_base_from_hand = true;
  spec.postures = 8;
  const Scene scene = MakeScene(spec);
  ExpectExact(scene.dataset, scene.truth, MeanDistance(spec), {}, "box, base_from_hand given", false);
}

TEST(ChainClosedFormExact, ConicsOnlyWithKnownIntrinsics) {
  SceneSpec spec;
  spec.points = false;
  spec.circles = true;
  spec.postures = 8;
  Scene scene = MakeScene(spec);
  // A second circle off the first's plane: one circle alone leaves its
  // rotation about the normal free.
  Dataset& d = scene.dataset;
  const double s = spec.landmark_size / 2;
  d.landmark.circles.push_back(Circle3d{Eigen::Vector3d(0.6 * s, 0.5 * s, 0.0), Eigen::Vector3d::UnitZ(),
                                        0.2 * s});
  // Re-image the second circle in every view with the true chain.
  for (size_t i = 0; i < d.observations.size(); ++i) {
    const Rigid3d camera_from_landmark =
        scene.world_from_camera[i].Inverse() * d.landmark.world_from_landmark;
    ConicObservation co;
    co.id = 1;
    const Circle3d& c = d.landmark.circles[1];
    for (int e = 0; e < 24; ++e) {
      const double a = 2 * M_PI * e / 24;
      const Eigen::Vector3d p = c.center + c.radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
      Eigen::Vector2d u = Eigen::Vector2d::Zero();
      ASSERT_TRUE(scene.truth.camera.Project(camera_from_landmark * p, &u));
      co.edge.push_back(u);
    }
    d.observations[i].conics.push_back(co);
  }
  KnowIntrinsics(&scene);
  ExpectExact(d, scene.truth, MeanDistance(spec), {}, "conics only", true);
}

// A fixed arm (spatial base) looking at a planar grid, eye-in-hand or, by
// FORMAT.md's duality, eye-to-hand: the camera fixed in the robot's base and
// the grid on the hand, read as base_from_hand := hand_from_base,
// hand_from_camera := base_from_camera and the station := grid_from_hand.
struct FixedArmScene {
  Dataset dataset;
  GroundTruth truth;
};

FixedArmScene MakeFixedArmScene(bool eye_to_hand, int views, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FixedArmScene s;
  Dataset& d = s.dataset;
  d.name = eye_to_hand ? "eye_to_hand" : "eye_in_hand";
  Camera camera = testing::TestCamera();
  camera.focal_length = 0.006;
  d.camera.width = camera.width;
  d.camera.height = camera.height;
  d.camera.has_pixel_pitch = true;
  d.camera.camera = camera;
  d.camera.camera.focal_length *= 1.03;
  d.camera.camera.scale_x = 1.0;
  d.camera.camera.cx = 320;
  d.camera.camera.cy = 240;
  // A 7 x 5 grid of 4 cm squares.
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) d.landmark.points.push_back({0.04 * (c - 3), 0.04 * (r - 2), 0.0});
  d.landmark.world_from_landmark = Rigid3d();
  d.robot.model.base = BaseType::kSpatial;
  d.stations.resize(1);

  // The camera's pose relative to the grid in every view: 0.5-0.7 m in front
  // of it, tilted up to 25 degrees about varied axes.
  const Rigid3d grid_from_base = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.1, -0.2, 0.3),
                                                        Eigen::Vector3d(0.3, -0.1, 0.9));
  const Rigid3d hand_from_camera = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.05, 0.1, -1.4),
                                                          Eigen::Vector3d(0.02, -0.04, 0.09));
  for (int i = 0; i < views; ++i) {
    const Eigen::Vector3d tilt = 0.45 * Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng));
    const double depth = 0.5 + 0.1 * u(rng);
    // grid_from_camera: the camera at -depth along its look direction.
    const Eigen::Matrix3d r = Rigid3d::FromAngleAxis(tilt, Eigen::Vector3d::Zero()).RotationMatrix() *
                              Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Vector3d centre = -depth * r.col(2) + Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.0);
    const Rigid3d grid_from_camera(r, centre);
    Observation o;
    o.station = 0;
    const Rigid3d camera_from_grid = grid_from_camera.Inverse();
    for (size_t p = 0; p < d.landmark.points.size(); ++p) {
      Eigen::Vector2d uv = Eigen::Vector2d::Zero();
      if (!camera.Project(camera_from_grid * d.landmark.points[p], &uv)) continue;
      o.points.push_back({static_cast<int>(p), uv});
    }
    if (!eye_to_hand) {
      // grid_from_camera = grid_from_base * base_from_hand * hand_from_camera.
      o.base_from_hand = grid_from_base.Inverse() * grid_from_camera * hand_from_camera.Inverse();
    } else {
      // The camera fixed: base_from_camera := hand_from_camera above; the
      // grid on the hand: hand_from_grid := grid_from_base read as a
      // constant. grid_from_camera = grid_from_hand * hand_from_base * base_from_camera.
      const Rigid3d& base_from_camera = hand_from_camera;
      const Rigid3d hand_from_grid = grid_from_base;
      const Rigid3d base_from_hand_true = base_from_camera * grid_from_camera.Inverse() * hand_from_grid.Inverse();
      o.base_from_hand = base_from_hand_true.Inverse();  // the dataset holds hand_from_base
    }
    d.observations.push_back(o);
  }
  s.truth.camera = camera;
  s.truth.base = BaseType::kSpatial;
  s.truth.hand_from_camera = hand_from_camera;
  s.truth.spatial_stations = {eye_to_hand ? grid_from_base.Inverse() : grid_from_base};
  // The nominal hand-eye 2 cm and 3 degrees off.
  d.robot.model.hand_from_camera =
      hand_from_camera * Rigid3d::FromAngleAxis(Eigen::Vector3d(0.03, -0.03, 0.03),
                                                Eigen::Vector3d(0.01, 0.015, -0.01));
  return s;
}

TEST(ChainClosedFormExact, FixedArmEyeInHand) {
  const FixedArmScene s = MakeFixedArmScene(false, 12, 3);
  ExpectExact(s.dataset, s.truth, 0.6, {}, "fixed arm, eye-in-hand", false);
}

TEST(ChainClosedFormExact, FixedArmEyeToHand) {
  const FixedArmScene s = MakeFixedArmScene(true, 12, 4);
  ExpectExact(s.dataset, s.truth, 0.6, {}, "fixed arm, eye-to-hand", false);
}

// Every posture of every station differs in the first joint only (a rotation
// about one axis): the hand-eye translation along that axis is not
// determined by AX = XB, and the closed form says so and keeps the nominal
// value for it.
TEST(ChainClosedForm, NamesDegenerateMotion) {
  SceneSpec spec;
  spec.only_first_joint = true;
  spec.postures = 6;
  const Scene scene = MakeScene(spec);
  auto cf = SolveChainClosedForm(scene.dataset);
  ASSERT_TRUE(cf.ok()) << cf.message();
  bool named = false;
  for (const std::string& n : cf->notes) {
    std::printf("note: %s\n", n.c_str());
    named = named || n.find("axis") != std::string::npos;
  }
  EXPECT_TRUE(named) << "no note names the single rotation axis";
  EXPECT_FALSE(cf->notes.empty());
}

// With noise the whole chain reprojects at about the noise level and every
// variant tried is listed with its RMS.
TEST(ChainClosedForm, NoisyNearSceneReprojectsAtTheNoise) {
  SceneSpec spec;
  spec.noise_px = 0.5;
  spec.postures = 8;
  spec.segments = true;
  const Scene scene = MakeScene(spec);
  auto cf = SolveChainClosedForm(scene.dataset);
  ASSERT_TRUE(cf.ok()) << cf.message();
  EXPECT_LT(cf->reprojection_rms_px, 3 * spec.noise_px);
  EXPECT_GE(cf->variants.size(), 4u);
  const ChainErrors e = Errors(cf->estimate, scene.truth, MeanDistance(spec));
  std::printf("0.5 px: RMS %.3f px, station %.2e rel, hand-eye %.2e m %.2e rad, f %.2e\n",
              cf->reprojection_rms_px, e.station_rel, e.hand_eye_m, e.hand_eye_rad, e.focal_rel);
  // Loose bounds (the refinement's tests hold the tight ones): a closed form
  // within a few centimetres of the truth at 2 m seeds a converging solve.
  EXPECT_LT(e.station_rel, 0.02);
  EXPECT_LT(e.hand_eye_rad, 0.02);
}

// Step 5's searches run on several threads with results identical to one
// thread's, to the last bit.
TEST(ChainClosedForm, SameResultOnAnyThreadCount) {
  SceneSpec spec;
  spec.noise_px = 0.5;
  spec.postures = 6;
  const Scene scene = MakeScene(spec);
  ChainClosedFormOptions one, three;
  three.threads = 3;
  auto a = SolveChainClosedForm(scene.dataset, one);
  auto b = SolveChainClosedForm(scene.dataset, three);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message() << b.message();
  EXPECT_EQ(a->reprojection_rms_px, b->reprojection_rms_px);
  EXPECT_EQ(a->intrinsics_source, b->intrinsics_source);
  EXPECT_EQ(a->estimate.camera.focal_length, b->estimate.camera.focal_length);
  EXPECT_EQ(a->estimate.hand_from_camera.translation, b->estimate.hand_from_camera.translation);
  ASSERT_EQ(a->estimate.world_from_base.size(), b->estimate.world_from_base.size());
  for (size_t k = 0; k < a->estimate.world_from_base.size(); ++k) {
    EXPECT_EQ(a->estimate.world_from_base[k].translation, b->estimate.world_from_base[k].translation);
  }
  ASSERT_EQ(a->variants.size(), b->variants.size());
  for (size_t i = 0; i < a->variants.size(); ++i) EXPECT_EQ(a->variants[i].rms_px, b->variants[i].rms_px);
}

// A later pass runs only where step 5's search moved the intrinsics: on the
// 28-view 24 x 17 chessboard the homographies' intrinsics win unmoved, the
// later pass is skipped, and running it anyway changes nothing; on a small
// noisy landmark the search moves f and the later pass runs from it.
TEST(ChainClosedForm, LaterPassOnlyAfterASearchMovedTheIntrinsics) {
  testing::ChessboardSceneSpec board;
  board.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  const testing::ChessboardScene chessboard = testing::MakeChessboardScene(board);
  ChainClosedFormOptions always;
  always.later_pass_only_after_search = false;
  auto skipped = SolveChainClosedForm(chessboard.dataset);
  auto run = SolveChainClosedForm(chessboard.dataset, always);
  ASSERT_TRUE(skipped.ok() && run.ok()) << skipped.message() << run.message();
  EXPECT_FALSE(skipped->intrinsics_searched) << skipped->intrinsics_source;
  EXPECT_EQ(skipped->intrinsics_source, run->intrinsics_source);
  EXPECT_EQ(skipped->reprojection_rms_px, run->reprojection_rms_px);
  EXPECT_EQ(skipped->estimate.camera.focal_length, run->estimate.camera.focal_length);
  EXPECT_EQ(skipped->estimate.hand_from_camera.translation, run->estimate.hand_from_camera.translation);
  EXPECT_EQ(skipped->passes_run, 1);
  EXPECT_EQ(run->passes_run, 2);

  SceneSpec spec;
  spec.noise_px = 0.5;
  spec.postures = 6;
  const Scene scene = MakeScene(spec);
  auto near = SolveChainClosedForm(scene.dataset);
  ASSERT_TRUE(near.ok()) << near.message();
  bool later_pass = false;
  for (const ChainVariant& v : near->variants) later_pass = later_pass || v.intrinsics.rfind("pass 1's", 0) == 0;
  EXPECT_TRUE(later_pass);
  EXPECT_TRUE(near->intrinsics_searched);
  EXPECT_EQ(near->passes_run, 2);
}

// Where Zhang's intrinsics lead on views thinned for the searches (the
// 28-view 24 x 17 board, with and without the distortion pass), step 5's
// searches are left out: with them the winner is the same combination,
// unmoved. Views of few points keep their searches.
TEST(ChainClosedForm, NoSearchWhereTheHomographiesLeadOnThinnedViews) {
  const testing::ChessboardScene chessboard = testing::MakeChessboardScene({});
  for (const bool distortion : {false, true}) {
    ChainClosedFormOptions skipping, searching;
    skipping.estimate_distortion = searching.estimate_distortion = distortion;
    searching.search_only_off_homographies = false;
    auto skipped = SolveChainClosedForm(chessboard.dataset, skipping);
    auto searched = SolveChainClosedForm(chessboard.dataset, searching);
    ASSERT_TRUE(skipped.ok() && searched.ok()) << skipped.message() << searched.message();
    EXPECT_TRUE(skipped->views_thinned);
    EXPECT_TRUE(skipped->search_skipped) << skipped->intrinsics_source;
    EXPECT_FALSE(searched->search_skipped);
    EXPECT_FALSE(searched->intrinsics_searched) << searched->intrinsics_source;
    EXPECT_EQ(skipped->intrinsics_source, searched->intrinsics_source);
    EXPECT_EQ(skipped->hand_eye_source, searched->hand_eye_source);
    EXPECT_EQ(skipped->estimate.camera.focal_length, searched->estimate.camera.focal_length);
    EXPECT_EQ(skipped->reprojection_rms_px, searched->reprojection_rms_px);
  }
  SceneSpec spec;
  spec.noise_px = 0.5;
  spec.postures = 6;
  auto near = SolveChainClosedForm(MakeScene(spec).dataset);
  ASSERT_TRUE(near.ok()) << near.message();
  EXPECT_FALSE(near->search_skipped);
}

// A large board (408 corners a view): the candidates are scored and the
// search profiles on each view's corners thinned to a few spread over the
// image. Listed row by row or column by column, the thinned corners must
// still fix every pose: exact data give the exact chain either way (a
// stride over the list would keep one column of a column-major list,
// collinear corners that fix no pose).
TEST(ChainClosedFormExact, LargeBoardEitherCornerOrder) {
  testing::ChessboardSceneSpec spec;
  spec.views = 10;
  spec.noise_px = 0.0;
  spec.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  const testing::ChessboardScene scene = testing::MakeChessboardScene(spec);
  const double distance_m = 0.5 * (spec.distance_min_m + spec.distance_max_m);
  ExpectExact(scene.dataset, scene.truth, distance_m, {}, "row-major corners", false);
  Dataset by_columns = scene.dataset;
  for (Observation& o : by_columns.observations) {
    std::stable_sort(o.points.begin(), o.points.end(), [&](const PointObservation& a, const PointObservation& b) {
      return std::make_pair(a.id % spec.cols, a.id / spec.cols) < std::make_pair(b.id % spec.cols, b.id / spec.cols);
    });
  }
  ExpectExact(by_columns, scene.truth, distance_m, {}, "column-major corners", false);
}

}  // namespace
}  // namespace activecal

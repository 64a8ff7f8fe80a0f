// Exact data (noise 0): the refinement returns the truth.
#include <gtest/gtest.h>

#include "estimation/refine/refine.h"
#include "estimation/refine/problem.h"
#include "estimation/refine/seeds.h"
#include "tests/estimation/refine/bundle_scene.h"

namespace activecal {
namespace {

using testing::MakeScene;
using testing::Scene;
using testing::SceneSpec;

// Refined equals the truth to 1e-8 m and 1e-9 rad on exact data.
constexpr double kExactPositionTolM = 1e-8;
constexpr double kExactAngleTolRad = 1e-9;
constexpr double kExactRelativeFocalTol = 1e-9;

// The truth perturbed: a seed a few cm / degrees / percent off.
CalibrationEstimate PerturbedTruth(const Scene& scene, uint32_t seed, double scale = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CalibrationEstimate e = EstimateFromTruth(scene.dataset, scene.truth);
  e.camera.focal_length *= 1.0 + 0.03 * scale * u(rng);
  e.camera.scale_x *= 1.0 + 0.02 * scale * u(rng);
  e.camera.cx += 5.0 * scale * u(rng);
  e.camera.cy += 5.0 * scale * u(rng);
  e.hand_from_camera =
      e.hand_from_camera *
      Rigid3d::FromAngleAxis(0.03 * scale * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                             0.02 * scale * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  for (Rigid3d& w : e.world_from_base) {
    Pose2d p = Rigid3ToPlanar(w);
    p.x += 0.1 * scale * u(rng);
    p.y += 0.1 * scale * u(rng);
    p.theta += 0.03 * scale * u(rng);
    w = PlanarToRigid3(p);
  }
  return e;
}

struct Errors {
  double position_m = 0, heading_rad = 0, focal_rel = 0, scale_rel = 0, hand_eye_rot = 0,
         hand_eye_trans = 0, center_px = 0;
};

Errors Compare(const CalibrationEstimate& e, const GroundTruth& t) {
  Errors r;
  for (size_t k = 0; k < t.planar_stations.size(); ++k) {
    const Pose2d p = Rigid3ToPlanar(e.world_from_base[k]);
    r.position_m = std::max(r.position_m, std::hypot(p.x - t.planar_stations[k].x,
                                                     p.y - t.planar_stations[k].y));
    r.heading_rad = std::max(r.heading_rad, std::abs(WrapAngle(p.theta - t.planar_stations[k].theta)));
  }
  r.focal_rel = std::abs(e.camera.focal_length / t.camera.focal_length - 1.0);
  r.scale_rel = std::abs(e.camera.scale_x / t.camera.scale_x - 1.0);
  r.center_px = std::hypot(e.camera.cx - t.camera.cx, e.camera.cy - t.camera.cy);
  r.hand_eye_rot = RotationAngleBetween(e.hand_from_camera.rotation, t.hand_from_camera.rotation);
  r.hand_eye_trans = (e.hand_from_camera.translation - t.hand_from_camera.translation).norm();
  return r;
}

void ExpectExact(const SceneSpec& spec) {
  const Scene scene = MakeScene(spec);
  ASSERT_EQ(scene.dataset.stations.size(), static_cast<size_t>(spec.num_stations));
  RefineOptions options;
  options.driver.compute_covariance = false;
  auto result = Refine(scene.dataset, {NamedSeed{"perturbed", PerturbedTruth(scene, spec.seed)}},
                       options);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_TRUE(result->summary.converged) << result->summary.termination;
  const Errors e = Compare(result->summary.estimate, scene.truth);
  EXPECT_LT(e.position_m, kExactPositionTolM);
  EXPECT_LT(e.heading_rad, kExactAngleTolRad);
  EXPECT_LT(e.hand_eye_rot, kExactAngleTolRad);
  EXPECT_LT(e.hand_eye_trans, kExactPositionTolM);
  EXPECT_LT(e.focal_rel, kExactRelativeFocalTol);
  EXPECT_LT(e.scale_rel, kExactRelativeFocalTol);
  std::printf("exact %s %s: pos %.2e m, heading %.2e rad, f %.2e, S %.2e, he rot %.2e, he t %.2e, %d it\n",
              spec.planar_landmark ? "planar" : "non-planar",
              spec.segments ? "points+segments" : (spec.points ? "points" : "segments"),
              e.position_m, e.heading_rad, e.focal_rel, e.scale_rel, e.hand_eye_rot,
              e.hand_eye_trans, result->summary.iterations);
}

TEST(BundleExact, PlanarPoints) {
  SceneSpec spec;
  ExpectExact(spec);
}
TEST(BundleExact, PlanarPointsAndSegments) {
  SceneSpec spec;
  spec.segments = true;
  ExpectExact(spec);
}
TEST(BundleExact, NonPlanarPoints) {
  SceneSpec spec;
  spec.planar_landmark = false;
  ExpectExact(spec);
}
TEST(BundleExact, NonPlanarPointsAndSegments) {
  SceneSpec spec;
  spec.planar_landmark = false;
  spec.segments = true;
  ExpectExact(spec);
}

}  // namespace
}  // namespace activecal

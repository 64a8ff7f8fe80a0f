#include "estimation/closed_form/station_pose.h"

#include <random>

#include <gtest/gtest.h>

namespace activecal {
namespace {

// Exact rays give the station to rounding.
constexpr double kExactM = 1e-9, kExactRad = 1e-9;
// The Gram matrix's answer against the QR's on well-conditioned rows
// (eps x cond^2, cond a few to a hundred).
constexpr double kPathsAgree = 1e-10;

double AngleBetween(const Rigid3d& a, const Rigid3d& b) { return a.rotation.angularDistance(b.rotation); }

struct Scene {
  StationFeatures features;
  Rigid3d world_from_base;
  Rigid3d world_from_landmark;
};

// `views` cameras around a landmark about `distance` m away (their centres
// spread over `spread` m), each seeing a 24 x 17 grid (planar) or a
// 6 x 6 x 4 block of points; rays perturbed by `noise` (normalized).
Scene MakeScene(BaseType base, bool planar_landmark, int views, double distance, double spread, double noise,
                unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  Scene s;
  s.world_from_landmark = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.1, -0.2, 0.05), Eigen::Vector3d(2.0, 0.5, 0.8));
  if (base == BaseType::kPlanar) {
    s.world_from_base = PlanarToRigid3(Pose2d{0.3, -0.4, 0.7});
  } else {
    s.world_from_base = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.05, 0.02, 0.7), Eigen::Vector3d(0.3, -0.4, 0.1));
  }
  std::vector<Eigen::Vector3d> points;
  if (planar_landmark) {
    for (int r = 0; r < 17; ++r)
      for (int c = 0; c < 24; ++c) points.emplace_back(0.03 * c - 0.35, 0.03 * r - 0.25, 0.0);
  } else {
    for (int x = 0; x < 6; ++x)
      for (int y = 0; y < 6; ++y)
        for (int z = 0; z < 4; ++z) points.emplace_back(0.1 * x - 0.25, 0.1 * y - 0.25, 0.1 * z);
  }
  const Rigid3d base_from_landmark = s.world_from_base.Inverse() * s.world_from_landmark;
  for (int v = 0; v < views; ++v) {
    // A camera at `distance` in front of the landmark (its -z side... any
    // side with the points in front), looking at its centre.
    const Eigen::Vector3d centre_l(spread * u(rng), spread * u(rng), -distance);
    const Eigen::Vector3d z = (-centre_l).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d(0.1 * u(rng), 1.0, 0.1 * u(rng))).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d landmark_r_camera;
    landmark_r_camera << x, y, z;
    const Rigid3d landmark_from_camera(landmark_r_camera, centre_l);
    const Rigid3d camera_from_base = (base_from_landmark * landmark_from_camera).Inverse();
    s.features.camera_from_base.push_back(camera_from_base);
    const Rigid3d camera_from_landmark = camera_from_base * base_from_landmark;
    for (const Eigen::Vector3d& p : points) {
      const Eigen::Vector3d pc = camera_from_landmark * p;
      Eigen::Vector3d ray(pc.x() / pc.z(), pc.y() / pc.z(), 1.0);
      ray.x() += noise * n(rng);
      ray.y() += noise * n(rng);
      s.features.rays.push_back({v, ray, p});
    }
  }
  return s;
}

StationPoseOptions WithQrOnly() {
  StationPoseOptions o;
  o.gram_when_well_conditioned = false;
  return o;
}

TEST(StationPose, ExactRaysGiveTheStation) {
  for (BaseType base : {BaseType::kPlanar, BaseType::kSpatial}) {
    for (bool planar_landmark : {true, false}) {
      for (const StationPoseOptions& options : {StationPoseOptions(), WithQrOnly()}) {
        const Scene s = MakeScene(base, planar_landmark, 6, 1.0, 0.4, 0.0, 1u);
        auto got = SolveStationPose(s.features, s.world_from_landmark, base, options);
        ASSERT_TRUE(got.ok()) << got.message();
        EXPECT_LT((got->world_from_base.translation - s.world_from_base.translation).norm(), kExactM)
            << static_cast<int>(base) << planar_landmark << options.gram_when_well_conditioned;
        EXPECT_LT(AngleBetween(got->world_from_base, s.world_from_base), kExactRad)
            << static_cast<int>(base) << planar_landmark << options.gram_when_well_conditioned;
      }
    }
  }
}

// The Gram matrix's fast path and the QR give one answer on noisy rows of
// a large station (28 views of a 408-point board) and on a small one.
TEST(StationPose, GramAndQrAgreeOnNoisyStations) {
  for (BaseType base : {BaseType::kPlanar, BaseType::kSpatial}) {
    for (int views : {28, 3}) {
      const Scene s = MakeScene(base, true, views, 1.2, 0.5, 2e-4, 2u);
      auto gram = SolveStationPose(s.features, s.world_from_landmark, base);
      auto qr = SolveStationPose(s.features, s.world_from_landmark, base, WithQrOnly());
      ASSERT_TRUE(gram.ok() && qr.ok());
      EXPECT_TRUE(gram->by_gram);
      EXPECT_FALSE(qr->by_gram);
      EXPECT_LT((gram->world_from_base.translation - qr->world_from_base.translation).norm(), kPathsAgree);
      EXPECT_LT(AngleBetween(gram->world_from_base, qr->world_from_base), kPathsAgree);
      // And both near the truth (0.2 mrad rays at 1.2 m: about a millimetre).
      EXPECT_LT((gram->world_from_base.translation - s.world_from_base.translation).norm(), 5e-3);
    }
  }
}

// Far views close together make the rows ill-conditioned: the QR decides,
// and exact rays still give the station (the Gram matrix alone would lose
// cond^2 of it).
TEST(StationPose, IllConditionedRowsStillSolveExactly) {
  const Scene s = MakeScene(BaseType::kSpatial, true, 3, 40.0, 0.05, 0.0, 3u);
  auto got = SolveStationPose(s.features, s.world_from_landmark, BaseType::kSpatial);
  auto qr = SolveStationPose(s.features, s.world_from_landmark, BaseType::kSpatial, WithQrOnly());
  ASSERT_TRUE(got.ok() && qr.ok()) << got.message() << " / " << qr.message();
  EXPECT_FALSE(got->by_gram);
  EXPECT_LT((got->world_from_base.translation - s.world_from_base.translation).norm(), 1e-6);
  EXPECT_LT((got->world_from_base.translation - qr->world_from_base.translation).norm(), 1e-9);
}

// One view of a planar landmark's collinear points cannot fix the station.
TEST(StationPose, CollinearPointsInOneViewAreRefused) {
  Scene s = MakeScene(BaseType::kSpatial, true, 1, 1.0, 0.2, 0.0, 4u);
  std::vector<StationFeatures::Ray> line;
  for (const auto& r : s.features.rays) {
    if (r.landmark_point.y() == s.features.rays.front().landmark_point.y()) line.push_back(r);
  }
  s.features.rays = line;
  for (const StationPoseOptions& options : {StationPoseOptions(), WithQrOnly()}) {
    auto got = SolveStationPose(s.features, s.world_from_landmark, BaseType::kSpatial, options);
    EXPECT_FALSE(got.ok());
  }
}

}  // namespace
}  // namespace activecal

// The random-scene generator (estimation/experiments/random_scene.h): a
// scene is a function of its seed, stays within the options' ranges, and
// simulates.
#include "estimation/experiments/random_scene.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace activecal {
namespace {

TEST(RandomScene, SameSeedSameSceneAndWithinTheRanges) {
  RandomSceneOptions o;
  o.noise_px = 0.1;
  std::set<std::string> names;
  int simulated = 0, fixed_arms = 0;
  constexpr int kScenes = 40;
  for (uint64_t seed = 1; seed <= kScenes; ++seed) {
    auto a = DrawRandomScene(o, seed), b = DrawRandomScene(o, seed);
    ASSERT_TRUE(a.ok()) << a.message();
    ASSERT_TRUE(b.ok()) << b.message();
    EXPECT_EQ(a->name, b->name);
    names.insert(a->name);
    EXPECT_GE(a->postures_per_station, o.min_postures);
    EXPECT_LE(a->postures_per_station, o.max_postures);
    EXPECT_EQ(a->noise_px, 0.1);
    const Eigen::Vector3d l = a->landmark.world_from_landmark.translation;
    if (a->robot.base == BaseType::kSpatial) {
      ++fixed_arms;
      EXPECT_EQ(a->spatial_stations.size(), 1u);
    } else {
      EXPECT_GE(static_cast<int>(a->stations.size()), o.min_stations);
      EXPECT_LE(static_cast<int>(a->stations.size()), o.max_stations);
      for (const Pose2d& p : a->stations) {
        const double range = std::hypot(p.x - l.x(), p.y - l.y());
        EXPECT_GE(range, 0.85 * o.min_range_m - 1e-9);
        EXPECT_LE(range, 1.15 * o.max_range_m + 1e-9);
      }
    }
    auto sim = Simulate(*a, seed);
    simulated += sim.ok();
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(kScenes));  // no two alike
  EXPECT_GT(fixed_arms, 0);
  EXPECT_LT(fixed_arms, kScenes / 2);
  // A scene whose postures cannot all keep the landmark in view fails to
  // simulate (a trial then reports it); nearly all do.
  EXPECT_GE(simulated, kScenes * 9 / 10);
}

TEST(RandomScene, InvalidOptionsAreRefused) {
  RandomSceneOptions o;
  o.min_range_m = 5.0;
  o.max_range_m = 2.0;
  EXPECT_FALSE(DrawRandomScene(o, 1).ok());
  o = RandomSceneOptions();
  o.min_stations = 0;
  EXPECT_FALSE(DrawRandomScene(o, 1).ok());
  o = RandomSceneOptions();
  o.fixed_arm_fraction = 1.5;
  EXPECT_FALSE(DrawRandomScene(o, 1).ok());
}

}  // namespace
}  // namespace activecal

#include "estimation/closed_form/planar_pose.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "geometry/rigid3.h"

namespace activecal {
namespace {

// Exact data: the pose to rounding.
constexpr double kExactM = 1e-9, kExactRad = 1e-9;
// 1 px of noise at f = 1000 px: our pose and OpenCV's SOLVEPNP_IPPE on the
// same points differ only by the homography's estimator (normalised DLT
// here, Harker and O'Leary's there), far below the pose's own error.
constexpr double kNoise = 1e-3;
constexpr double kAgreeRad = 1e-2, kAgreeRel = 1e-2;
constexpr double kSameAccuracy = 1.05;

struct Scene {
  std::vector<Eigen::Vector3d> landmark;
  std::vector<Eigen::Vector2d> normalized;
  Rigid3d camera_from_landmark;
};

// A planar landmark tilted out of z = 0 (so that its frame must be found),
// seen from 1-6 m at up to 60 degrees.
Scene MakeScene(std::mt19937* rng, int points, double noise) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Scene s;
  const Rigid3d landmark_from_plane =
      Rigid3d::FromAngleAxis(Eigen::Vector3d(u(*rng), u(*rng), u(*rng)), Eigen::Vector3d(u(*rng), u(*rng), u(*rng)));
  const double size = 0.2 + 0.3 * (u(*rng) + 1.0);
  for (int i = 0; i < points; ++i) {
    s.landmark.push_back(landmark_from_plane * Eigen::Vector3d(size * u(*rng), size * u(*rng), 0.0));
  }
  const double depth = 1.0 + 2.5 * (u(*rng) + 1.0);
  const Eigen::Vector3d tilt = 0.5 * Eigen::Vector3d(u(*rng), u(*rng), 0.3 * u(*rng));
  const Rigid3d camera_from_plane = Rigid3d::FromAngleAxis(tilt, Eigen::Vector3d(0.3 * u(*rng), 0.3 * u(*rng), depth));
  s.camera_from_landmark = camera_from_plane * landmark_from_plane.Inverse();
  for (const Eigen::Vector3d& x : s.landmark) {
    const Eigen::Vector3d p = s.camera_from_landmark * x;
    s.normalized.push_back(p.head<2>() / p.z() + noise * Eigen::Vector2d(g(*rng), g(*rng)));
  }
  return s;
}

Rigid3d OpenCvIppe(const Scene& s) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t i = 0; i < s.landmark.size(); ++i) {
    object.emplace_back(s.landmark[i].x(), s.landmark[i].y(), s.landmark[i].z());
    image.emplace_back(s.normalized[i].x(), s.normalized[i].y());
  }
  cv::Mat rvec, tvec;
  EXPECT_TRUE(cv::solvePnP(object, image, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE));
  return Rigid3d::FromAngleAxis(Eigen::Vector3d(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)),
                                Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

TEST(PlanarPose, ExactDataGiveThePose) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Scene s = MakeScene(&rng, 4 + trial % 20, 0.0);
    const auto solved = SolvePlanarPose(s.landmark, s.normalized);
    ASSERT_TRUE(solved.ok()) << solved.message();
    ASSERT_EQ(solved->size(), 2u);
    const Rigid3d& best = solved->front().camera_from_landmark;
    EXPECT_LT((best.translation - s.camera_from_landmark.translation).norm(), kExactM) << trial;
    EXPECT_LT(RotationAngleBetween(best.rotation, s.camera_from_landmark.rotation), kExactRad) << trial;
    EXPECT_LT(solved->front().rms, 1e-12);
    EXPECT_LE(solved->front().rms, solved->back().rms);
  }
}

TEST(PlanarPose, AgreesWithOpenCvsIppeUnderNoise) {
  std::mt19937 rng(11);
  double ours_rad = 0.0, theirs_rad = 0.0, ours_m = 0.0, theirs_m = 0.0, apart_rad = 0.0;
  constexpr int kTrials = 200;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Scene s = MakeScene(&rng, 8 + trial % 40, kNoise);
    const auto solved = SolvePlanarPose(s.landmark, s.normalized);
    ASSERT_TRUE(solved.ok()) << solved.message();
    const Rigid3d& ours = solved->front().camera_from_landmark;
    const Rigid3d theirs = OpenCvIppe(s);
    const double apart = RotationAngleBetween(ours.rotation, theirs.rotation);
    EXPECT_LT(apart, kAgreeRad) << trial;
    EXPECT_LT((ours.translation - theirs.translation).norm(), kAgreeRel * theirs.translation.norm()) << trial;
    apart_rad += apart / kTrials;
    ours_rad += RotationAngleBetween(ours.rotation, s.camera_from_landmark.rotation) / kTrials;
    theirs_rad += RotationAngleBetween(theirs.rotation, s.camera_from_landmark.rotation) / kTrials;
    ours_m += (ours.translation - s.camera_from_landmark.translation).norm() / kTrials;
    theirs_m += (theirs.translation - s.camera_from_landmark.translation).norm() / kTrials;
  }
  // As accurate as OpenCV's on average (to kSameAccuracy), and nearer to it
  // than either is to the truth.
  EXPECT_LT(ours_rad, kSameAccuracy * theirs_rad);
  EXPECT_LT(ours_m, kSameAccuracy * theirs_m);
  EXPECT_LT(apart_rad, 0.1 * theirs_rad);
  std::printf("mean rotation error %.3g (OpenCV %.3g) rad, translation %.3g (OpenCV %.3g) m, apart %.3g rad\n",
              ours_rad, theirs_rad, ours_m, theirs_m, apart_rad);
}

TEST(PlanarPose, RefusesWhatGivesNoPose) {
  std::mt19937 rng(3);
  const Scene s = MakeScene(&rng, 8, 0.0);
  // Too few points, or a length mismatch.
  EXPECT_FALSE(SolvePlanarPose({s.landmark.begin(), s.landmark.begin() + 3},
                               {s.normalized.begin(), s.normalized.begin() + 3})
                   .ok());
  EXPECT_FALSE(SolvePlanarPose(s.landmark, {s.normalized.begin(), s.normalized.begin() + 7}).ok());
  // Not coplanar.
  std::vector<Eigen::Vector3d> bent = s.landmark;
  bent[0] += 0.1 * Eigen::Vector3d::Ones();
  const auto off_plane = SolvePlanarPose(bent, s.normalized);
  ASSERT_FALSE(off_plane.ok());
  EXPECT_NE(off_plane.message().find("not coplanar"), std::string::npos);
  // Collinear points, and coincident ones.
  std::vector<Eigen::Vector3d> line, same(8, Eigen::Vector3d(1, 2, 3));
  for (int i = 0; i < 8; ++i) line.push_back(Eigen::Vector3d(0.1 * i, 0.0, 0.0));
  EXPECT_FALSE(SolvePlanarPose(line, s.normalized).ok());
  EXPECT_FALSE(SolvePlanarPose(same, s.normalized).ok());
}

}  // namespace
}  // namespace activecal

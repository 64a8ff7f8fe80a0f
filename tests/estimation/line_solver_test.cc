#include "estimation/line_solver.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "tests/estimation/line_scene.h"

namespace activecal {
namespace {

using testing::BestErrors;
using testing::LineScene;
using testing::MakeLineScene;
using testing::PoseErrors;

// Exact data: errors of the best returned solution (issue 3).
constexpr double kExactRotationTolRad = 1e-6;
constexpr double kExactRelativeTol = 1e-6;  // f, S, and translation / distance
constexpr int kExactTrials = 1000;

void ExpectExact(const PoseErrors& e, bool check_intrinsics, int trial) {
  EXPECT_LT(e.rotation_rad, kExactRotationTolRad) << "trial " << trial;
  EXPECT_LT(e.translation_rel, kExactRelativeTol) << "trial " << trial;
  if (check_intrinsics) {
    EXPECT_LT(e.focal_rel, kExactRelativeTol) << "trial " << trial;
    EXPECT_LT(e.scale_rel, kExactRelativeTol) << "trial " << trial;
  }
}

TEST(LineSolverExact, GeneralLandmarkHomogeneous) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < kExactTrials; ++trial) {
    const int n = 8 + trial % 25;
    const LineScene s = MakeLineScene(rng, n, /*planar=*/false, 0.0);
    const LineSolverSummary r = SolveLandmarkPose(s.lines, {}, s.camera);
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.message;
    EXPECT_EQ(r.shape, LandmarkShape::kGeneral);
    EXPECT_EQ(r.solutions.size(), 1u);
    ExpectExact(BestErrors(s, r), true, trial);
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(LineSolverExact, GeneralLandmarkPaperR5FormAndPoints) {
  std::mt19937 rng(2);
  LineSolverOptions paper;
  paper.use_paper_r5_form = true;
  for (int trial = 0; trial < kExactTrials; ++trial) {
    const LineScene s = MakeLineScene(rng, 8 + trial % 9, false, 0.0);
    const LineSolverSummary r = SolveLandmarkPose(s.lines, s.points, s.camera, paper);
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.message;
    ExpectExact(BestErrors(s, r), true, trial);
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(LineSolverExact, PlanarLandmarkInItsOwnPlane) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < kExactTrials; ++trial) {
    const LineScene s = MakeLineScene(rng, 5 + trial % 20, /*planar=*/true, 0.0);
    const LineSolverSummary r = SolveLandmarkPose(s.lines, trial % 2 ? s.points : std::vector<PointCorrespondence>{},
                                                  s.camera);
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.message;
    EXPECT_EQ(r.shape, LandmarkShape::kPlanar);
    ExpectExact(BestErrors(s, r), true, trial);
    // The points-in-front test removes the sign twin: one solution remains.
    EXPECT_EQ(r.solutions.size(), 1u) << "trial " << trial;
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(LineSolverExact, KnownIntrinsicsRotation) {
  std::mt19937 rng(4);
  LineSolverOptions known;
  known.estimate_intrinsics = false;
  for (int trial = 0; trial < kExactTrials; ++trial) {
    const bool planar = trial % 2 == 1;
    const LineScene s = MakeLineScene(rng, (planar ? 5 : 8) + trial % 10, planar, 0.0);
    const LineSolverSummary r = SolveLandmarkPose(s.lines, s.points, s.camera, known);
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.message;
    ExpectExact(BestErrors(s, r), false, trial);
    if (::testing::Test::HasFailure()) break;
  }
}

// The minimal known-intrinsics case: 2 parallel lines and one more (3 lines
// in 2 directions), translation from the points.
TEST(LineSolverExact, KnownIntrinsicsThreeLinesTwoDirections) {
  std::mt19937 rng(5);
  LineSolverOptions known;
  known.estimate_intrinsics = false;
  for (int trial = 0; trial < 200; ++trial) {
    LineScene s = MakeLineScene(rng, 3, trial % 2 == 0, 0.0);
    // Make line 1 parallel to line 0, re-imaging its second end point.
    s.endpoints[3] = s.endpoints[2] + (s.endpoints[1] - s.endpoints[0]);
    Eigen::Vector2d uv;
    ASSERT_TRUE(s.camera.Project(s.camera_from_landmark * s.endpoints[3], &uv));
    s.lines[1].uv2 = uv;
    s.lines[1].direction = s.lines[0].direction;
    s.points[3].point = s.endpoints[3];
    s.points[3].uv = uv;
    const LineSolverSummary r = SolveLandmarkPose(s.lines, s.points, s.camera, known);
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.message;
    ExpectExact(BestErrors(s, r), false, trial);
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(LineSolverExact, PointsOnlyThroughLinesFromPoints) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 200; ++trial) {
    const bool planar = trial % 2 == 1;
    LineScene s = MakeLineScene(rng, 3, planar, 0.0);  // 6 points
    const LineSolverSummary r = SolveLandmarkPoseFromPoints(s.points, s.camera);
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.message;
    ExpectExact(BestErrors(s, r), true, trial);
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(LineSolver, LinesFromPointsSkipsCoincidentPairs) {
  std::vector<PointCorrespondence> p(3);
  p[0].point = {0, 0, 0};
  p[0].uv = {1, 1};
  p[1].point = {1, 0, 0};
  p[1].uv = {2, 1};
  p[2].point = {1, 0, 0};  // same 3-D point as p[1]
  p[2].uv = {3, 1};
  const auto lines = LinesFromPoints(p);
  ASSERT_EQ(lines.size(), 2u);  // (0,1) and (0,2)
  EXPECT_NEAR(lines[0].direction.x(), 1.0, 1e-15);
}

// r5 = R(1,1) = 0: the paper's division by r5 (eq. 20) cannot represent the
// solution; the homogeneous form still recovers it exactly.
TEST(LineSolver, PaperR5FormFailsWhenR5VanishesHomogeneousDoesNot) {
  std::mt19937 rng(7);
  LineScene s = MakeLineScene(rng, 20, false, 0.0);
  // Roll the camera about its optical axis until r5 = R(1,1) = 0.
  Eigen::Matrix3d r = s.camera_from_landmark.RotationMatrix();
  // Choose a roll about the optical axis that zeroes R(1,1).
  // Row 1 after a roll phi about z is sin(phi) row0 + cos(phi) row1.
  const double phi = std::atan2(-r(1, 1), r(0, 1));
  const Eigen::Matrix3d roll = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Rigid3d pose(Eigen::Matrix3d(roll * r), roll * s.camera_from_landmark.translation);
  ASSERT_NEAR(pose.RotationMatrix()(1, 1), 0.0, 1e-12);
  for (auto& l : s.lines) {
    const Eigen::Vector3d p2 = l.point + l.direction;
    ASSERT_TRUE(s.camera.Project(pose * l.point, &l.uv1));
    ASSERT_TRUE(s.camera.Project(pose * p2, &l.uv2));
  }
  s.camera_from_landmark = pose;
  const LineSolverSummary homogeneous = SolveLandmarkPose(s.lines, {}, s.camera);
  ASSERT_TRUE(homogeneous.ok()) << homogeneous.message;
  ExpectExact(BestErrors(s, homogeneous), true, 0);
  LineSolverOptions paper;
  paper.use_paper_r5_form = true;
  const LineSolverSummary divided = SolveLandmarkPose(s.lines, {}, s.camera, paper);
  if (divided.ok()) {
    EXPECT_GT(BestErrors(s, divided).rotation_rad, 1e-3) << "eq. (20) should not survive r5 = 0";
  } else {
    SUCCEED() << ToString(divided.status);
  }
}

// ---- Degenerate inputs, each with its status. ----

TEST(LineSolverDegenerate, ParallelLinesOnly) {
  std::mt19937 rng(8);
  LineScene s = MakeLineScene(rng, 10, false, 0.0);
  for (auto& l : s.lines) {
    l.direction = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
    const Eigen::Vector3d p2 = l.point + l.direction;
    ASSERT_TRUE(s.camera.Project(s.camera_from_landmark * p2, &l.uv2));
  }
  for (bool estimate : {true, false}) {
    LineSolverOptions o;
    o.estimate_intrinsics = estimate;
    const LineSolverSummary r = SolveLandmarkPose(s.lines, s.points, s.camera, o);
    EXPECT_EQ(r.status, LineSolverStatus::kAllDirectionsParallel) << r.message;
    EXPECT_TRUE(r.solutions.empty());
  }
}

TEST(LineSolverDegenerate, CoplanarLinesThroughOnePoint) {
  std::mt19937 rng(9);
  LineScene s = MakeLineScene(rng, 12, true, 0.0, /*random_plane_frame=*/false);
  const Eigen::Vector3d centre(0.05, -0.1, 0.0);
  for (size_t i = 0; i < s.lines.size(); ++i) {
    const double ang = M_PI * (i + 0.3) / s.lines.size();
    auto& l = s.lines[i];
    l.point = centre;
    l.direction = Eigen::Vector3d(std::cos(ang), std::sin(ang), 0.0);
    ASSERT_TRUE(s.camera.Project(s.camera_from_landmark * (centre - 0.3 * l.direction), &l.uv1));
    ASSERT_TRUE(s.camera.Project(s.camera_from_landmark * (centre + 0.3 * l.direction), &l.uv2));
  }
  const LineSolverSummary r = SolveLandmarkPose(s.lines, {}, s.camera);
  EXPECT_EQ(r.status, LineSolverStatus::kRankDeficient) << r.message;
  EXPECT_TRUE(r.solutions.empty());
  // A square's edges alone (2 directions): f and S undetermined.
  std::vector<LineCorrespondence> square;
  const Eigen::Vector3d c[4] = {{0, 0, 0}, {0.1, 0, 0}, {0.1, 0.1, 0}, {0, 0.1, 0}};
  for (int i = 0; i < 4; ++i) {
    LineCorrespondence l;
    l.point = c[i];
    l.direction = c[(i + 1) % 4] - c[i];
    ASSERT_TRUE(s.camera.Project(s.camera_from_landmark * c[i], &l.uv1));
    ASSERT_TRUE(s.camera.Project(s.camera_from_landmark * c[(i + 1) % 4], &l.uv2));
    square.push_back(l);
  }
  const LineSolverSummary sq = SolveLandmarkPose(square, {}, s.camera);
  EXPECT_EQ(sq.status, LineSolverStatus::kIntrinsicsUndetermined) << sq.message;
  // ... while with known intrinsics the square fixes the pose.
  LineSolverOptions known;
  known.estimate_intrinsics = false;
  const LineSolverSummary sqk = SolveLandmarkPose(square, {}, s.camera, known);
  ASSERT_TRUE(sqk.ok()) << sqk.message;
  EXPECT_LT(BestErrors(s, sqk).rotation_rad, kExactRotationTolRad);
}

TEST(LineSolverDegenerate, TooFew) {
  std::mt19937 rng(10);
  const LineScene g = MakeLineScene(rng, 7, false, 0.0);
  EXPECT_EQ(SolveLandmarkPose(g.lines, g.points, g.camera).status, LineSolverStatus::kTooFewCorrespondences);
  const LineScene p = MakeLineScene(rng, 4, true, 0.0);
  EXPECT_EQ(SolveLandmarkPose(p.lines, p.points, p.camera).status, LineSolverStatus::kTooFewCorrespondences);
  const std::vector<LineCorrespondence> two(g.lines.begin(), g.lines.begin() + 2);
  LineSolverOptions known;
  known.estimate_intrinsics = false;
  EXPECT_EQ(SolveLandmarkPose(two, {}, g.camera, known).status, LineSolverStatus::kTooFewCorrespondences);
  EXPECT_EQ(SolveLandmarkPose({}, {}, g.camera).status, LineSolverStatus::kTooFewCorrespondences);
}

TEST(LineSolverDegenerate, DuplicatedPoints) {
  std::mt19937 rng(11);
  LineScene s = MakeLineScene(rng, 5, false, 0.0);
  std::vector<PointCorrespondence> pts = s.points;
  pts.push_back(pts[3]);
  EXPECT_EQ(SolveLandmarkPoseFromPoints(pts, s.camera).status, LineSolverStatus::kDuplicatedPoints);
  // A line whose two image points coincide.
  LineScene g = MakeLineScene(rng, 10, false, 0.0);
  g.lines[4].uv2 = g.lines[4].uv1;
  EXPECT_EQ(SolveLandmarkPose(g.lines, {}, g.camera).status, LineSolverStatus::kDuplicatedPoints);
}

TEST(LineSolverDegenerate, BehindCameraAndBadInput) {
  std::mt19937 rng(12);
  LineScene s = MakeLineScene(rng, 12, false, 0.0);
  // Mirror the landmark through the camera centre: every line images the
  // same, but the points lie behind the camera.
  const Rigid3d mirrored(s.camera_from_landmark.rotation, s.camera_from_landmark.translation);
  std::vector<PointCorrespondence> none;
  std::vector<LineCorrespondence> lines = s.lines;
  for (auto& l : lines) l.point = -2.0 * (mirrored.rotation.inverse() * mirrored.translation) - l.point;
  for (auto& l : lines) l.direction = -l.direction;
  const LineSolverSummary r = SolveLandmarkPose(lines, none, s.camera);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.status == LineSolverStatus::kBehindCamera) << ToString(r.status) << " " << r.message;
  LineScene bad = MakeLineScene(rng, 10, false, 0.0);
  bad.lines[2].point.x() = std::nan("");
  EXPECT_EQ(SolveLandmarkPose(bad.lines, {}, bad.camera).status, LineSolverStatus::kInvalidInput);
  LineSolverOptions o;
  o.max_condition_number = 0.5;
  EXPECT_EQ(SolveLandmarkPose(s.lines, {}, s.camera, o).status, LineSolverStatus::kInvalidOptions);
  o = LineSolverOptions();
  o.max_condition_number = 2.0;  // every real system is worse than this
  EXPECT_EQ(SolveLandmarkPose(s.lines, {}, s.camera, o).status, LineSolverStatus::kIllConditioned);
}

}  // namespace
}  // namespace activecal

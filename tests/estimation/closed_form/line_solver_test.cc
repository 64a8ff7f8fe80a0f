#include "estimation/closed_form/line_solver.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "tests/estimation/closed_form/line_scene.h"

namespace activecal {
namespace {

using testing::BestErrors;
using testing::LineScene;
using testing::MakeLineScene;
using testing::PoseErrors;

// Exact data: errors of the best returned solution.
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

// Large targets: the lines from n points grow linearly (each point with
// kLineAnchors anchors, the anchors' pairs once) instead of n (n - 1) / 2,
// and the closed form stays exact on them, planar and not.
TEST(LineSolverExact, LargeTargetsThroughLinearLineSets) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const bool planar = trial % 2 == 1;
    LineScene s = MakeLineScene(rng, 100, planar, 0.0);  // 200 points
    const size_t n = s.points.size();
    const std::vector<LineCorrespondence> lines = LinesFromPoints(s.points);
    ASSERT_EQ(lines.size(), kLineAnchors * (n - 1) - kLineAnchors * (kLineAnchors - 1) / 2) << "trial " << trial;
    const LineSolverSummary r = SolveLandmarkPoseFromPoints(s.points, s.camera);
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.message;
    EXPECT_EQ(r.shape, planar ? LandmarkShape::kPlanar : LandmarkShape::kGeneral);
    ExpectExact(BestErrors(s, r), true, trial);
    if (::testing::Test::HasFailure()) break;
  }
}

// Up to 2 kLineAnchors + 1 points every pair is a line, as the paper's
// eqs. (16)-(17) read.
TEST(LineSolver, LinesFromFewPointsAreEveryPair) {
  std::mt19937 rng(12);
  LineScene s = MakeLineScene(rng, kLineAnchors, true, 0.0);
  s.points.push_back(s.points.front());
  s.points.back().point += Eigen::Vector3d(0.01, 0.02, 0.0);
  s.points.back().uv += Eigen::Vector2d(3.0, 1.0);
  const size_t n = s.points.size();
  ASSERT_EQ(n, static_cast<size_t>(2 * kLineAnchors + 1));
  EXPECT_EQ(LinesFromPoints(s.points).size(), n * (n - 1) / 2);
}

// The duplicate check is a grid lookup: on 2,000 points it finds the one
// coincident pair (3-D or pixel), naming the same pair as a scan would.
TEST(LineSolver, DuplicatedPointsFoundAmongMany) {
  std::vector<PointCorrespondence> p;
  for (int r = 0; r < 40; ++r)
    for (int c = 0; c < 50; ++c) {
      PointCorrespondence q;
      q.point = Eigen::Vector3d(0.01 * c, 0.01 * r, 0.0);
      q.uv = Eigen::Vector2d(100.0 + 3.0 * c, 80.0 + 3.0 * r);
      p.push_back(q);
    }
  Camera camera;
  camera.cx = 320;
  camera.cy = 240;
  std::vector<PointCorrespondence> same_3d = p;
  same_3d[1500].point = same_3d[37].point + Eigen::Vector3d(1e-13, 0.0, 0.0);
  LineSolverSummary r = SolveLandmarkPoseFromPoints(same_3d, camera);
  EXPECT_EQ(r.status, LineSolverStatus::kDuplicatedPoints);
  EXPECT_EQ(r.message, "points 37 and 1500 coincide");
  std::vector<PointCorrespondence> same_pixel = p;
  same_pixel[1999].uv = same_pixel[2].uv + Eigen::Vector2d(0.0, 5e-10);
  r = SolveLandmarkPoseFromPoints(same_pixel, camera);
  EXPECT_EQ(r.status, LineSolverStatus::kDuplicatedPoints);
  EXPECT_EQ(r.message, "points 2 and 1999 coincide");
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

// ---- Noise: the closed forms beside OpenCV on the same scenes. ----
namespace noise {

struct Stats {
  std::vector<double> rot, trans, focal;
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

std::vector<cv::Point3d> ObjectPoints(const LineScene& s) {
  std::vector<cv::Point3d> out;
  for (const auto& p : s.endpoints) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}
std::vector<cv::Point2d> ImagePoints(const LineScene& s) {
  std::vector<cv::Point2d> out;
  for (const auto& p : s.endpoint_pixels) out.emplace_back(p.x(), p.y());
  return out;
}
Rigid3d FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r;
  rvec.convertTo(r, CV_64F);
  cv::Mat t;
  tvec.convertTo(t, CV_64F);
  return Rigid3d::FromAngleAxis(Eigen::Vector3d(r.at<double>(0), r.at<double>(1), r.at<double>(2)),
                                Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
}

void Add(Stats* st, const LineScene& s, const Rigid3d& pose, double f, bool with_f) {
  const PoseErrors e = testing::ErrorsOf(s, pose, f, s.camera.scale_x);
  st->rot.push_back(e.rotation_rad);
  st->trans.push_back(e.translation_rel);
  if (with_f) st->focal.push_back(e.focal_rel);
}

constexpr int kNoiseTrials = 50;
// Loose bounds (2.5-3x what the table shows) at 0.5 px, N = 32.
constexpr double kGeneralMedianRotBoundRad = 0.06;
constexpr double kGeneralMedianFocalBound = 0.06;
constexpr double kPlanarMedianRotBoundRad = 0.15;
constexpr double kPlanarMedianFocalBound = 0.25;
constexpr double kKnownMedianRotBoundRad = 0.02;

TEST(LineSolverNoise, TableBesideOpenCv) {
  std::printf("\nmethod                 shape   N  sigma | rot med   rot p90   | t/d med   t/d p90   | f med     f p90     | fails\n");
  for (bool planar : {false, true}) {
    for (int n : {8, 16, 32}) {
      for (double sigma : {0.1, 0.5, 1.0}) {
        std::mt19937 rng(1000 + n + static_cast<int>(10 * sigma) + (planar ? 7 : 0));
        const char* names[] = {"lines f,S unknown", "lines K known", "cv SQPNP (true K)", "cv EPNP (true K)",
                               planar ? "cv IPPE (true K)" : "", "cv calibrateCamera"};
        Stats st[6];
        int fails[6] = {0, 0, 0, 0, 0, 0};
        for (int trial = 0; trial < kNoiseTrials; ++trial) {
          const LineScene s = MakeLineScene(rng, n, planar, sigma);
          // Lines from the segments, translation from their end points.
          const LineSolverSummary a = SolveLandmarkPose(s.lines, s.points, s.camera);
          if (a.ok()) Add(&st[0], s, a.solutions[0].camera_from_landmark, a.solutions[0].focal_length, true);
          else ++fails[0];
          LineSolverOptions known;
          known.estimate_intrinsics = false;
          const LineSolverSummary b = SolveLandmarkPose(s.lines, s.points, s.camera, known);
          if (b.ok()) Add(&st[1], s, b.solutions[0].camera_from_landmark, s.camera.focal_length, false);
          else ++fails[1];
          const std::vector<cv::Point3d> obj = ObjectPoints(s);
          const std::vector<cv::Point2d> img = ImagePoints(s);
          const cv::Mat k(ToOpenCvCameraMatrix(s.camera));
          const cv::Mat dist = cv::Mat::zeros(5, 1, CV_64F);
          const int methods[3] = {cv::SOLVEPNP_SQPNP, cv::SOLVEPNP_EPNP, cv::SOLVEPNP_IPPE};
          for (int m = 0; m < 3; ++m) {
            if (m == 2 && !planar) continue;
            cv::Mat rvec, tvec;
            // IPPE needs the object plane z = 0: give it the plane's own frame.
            std::vector<cv::Point3d> o = obj;
            Rigid3d l_from_p = Rigid3d::Identity();
            if (m == 2) {
              const Eigen::Vector3d c = s.endpoints[0];
              Eigen::Vector3d e1 = (s.endpoints[1] - c).normalized();
              Eigen::Vector3d nrm = e1.cross(s.endpoints[2] - c).normalized();
              Eigen::Matrix3d r;
              r << e1, nrm.cross(e1), nrm;
              l_from_p = Rigid3d(r, c);
              for (size_t i = 0; i < o.size(); ++i) {
                const Eigen::Vector3d q = l_from_p.Inverse() * s.endpoints[i];
                o[i] = cv::Point3d(q.x(), q.y(), 0.0);
              }
            }
            bool ok = false;
            try {
              ok = cv::solvePnP(o, img, k, dist, rvec, tvec, false, methods[m]);
            } catch (const cv::Exception&) {
              ok = false;
            }
            if (ok) Add(&st[2 + m], s, FromRvecTvec(rvec, tvec) * l_from_p.Inverse(), s.camera.focal_length, false);
            else ++fails[2 + m];
          }
          // Single-view calibrateCamera: f (and S) free, centre fixed, no
          // distortion; a non-planar target needs an initial guess (+5%).
          {
            cv::Mat kk = k.clone();
            int flags = cv::CALIB_FIX_PRINCIPAL_POINT | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K1 |
                        cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3;
            std::vector<cv::Point3f> o;
            Rigid3d l_from_p = Rigid3d::Identity();
            if (planar) {
              const Eigen::Vector3d c = s.endpoints[0];
              Eigen::Vector3d e1 = (s.endpoints[1] - c).normalized();
              Eigen::Vector3d nrm = e1.cross(s.endpoints[2] - c).normalized();
              Eigen::Matrix3d r;
              r << e1, nrm.cross(e1), nrm;
              l_from_p = Rigid3d(r, c);
            }
            for (const auto& p : s.endpoints) {
              const Eigen::Vector3d q = l_from_p.Inverse() * p;
              o.emplace_back(q.x(), q.y(), planar ? 0.0f : static_cast<float>(q.z()));
            }
            std::vector<cv::Point2f> im;
            for (const auto& p : s.endpoint_pixels) im.emplace_back(p.x(), p.y());
            flags |= cv::CALIB_USE_INTRINSIC_GUESS;
            kk.at<double>(0, 0) *= 1.05;
            kk.at<double>(1, 1) *= 1.05;
            std::vector<cv::Mat> rv, tv;
            cv::Mat dd = cv::Mat::zeros(5, 1, CV_64F);
            bool ok = true;
            try {
              cv::calibrateCamera(std::vector<std::vector<cv::Point3f>>{o}, std::vector<std::vector<cv::Point2f>>{im},
                                  cv::Size(640, 480), kk, dd, rv, tv, flags);
            } catch (const cv::Exception&) {
              ok = false;
            }
            if (ok) Add(&st[5], s, FromRvecTvec(rv[0], tv[0]) * l_from_p.Inverse(),
                        kk.at<double>(1, 1) * s.camera.pixel_pitch_y, true);
            else ++fails[5];
          }
        }
        for (int m = 0; m < 6; ++m) {
          if (names[m][0] == '\0') continue;
          std::printf("%-22s %-7s %2d  %4.1f  | %.3e %.3e | %.3e %.3e | %.3e %.3e | %d\n", names[m],
                      planar ? "planar" : "general", n, sigma, Quantile(st[m].rot, 0.5), Quantile(st[m].rot, 0.9),
                      Quantile(st[m].trans, 0.5), Quantile(st[m].trans, 0.9), Quantile(st[m].focal, 0.5),
                      Quantile(st[m].focal, 0.9), fails[m]);
        }
        if (n == 32 && sigma == 0.5) {
          EXPECT_LT(Quantile(st[0].rot, 0.5), planar ? kPlanarMedianRotBoundRad : kGeneralMedianRotBoundRad);
          EXPECT_LT(Quantile(st[0].focal, 0.5), planar ? kPlanarMedianFocalBound : kGeneralMedianFocalBound);
          EXPECT_LT(Quantile(st[1].rot, 0.5), kKnownMedianRotBoundRad);
          EXPECT_LE(fails[0], kNoiseTrials / 10);
        }
      }
    }
  }
}

}  // namespace noise
}  // namespace
}  // namespace activecal

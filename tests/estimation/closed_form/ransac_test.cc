#include "estimation/closed_form/ransac.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/closed_form/line_solver.h"
#include "tests/estimation/closed_form/line_scene.h"

namespace activecal {
namespace {

using testing::BestErrors;
using testing::LineScene;
using testing::MakeLineScene;

// A 2-D line y = a x + b through samples of two points.
struct Line2 {
  double a = 0, b = 0;
};

TEST(Ransac, FitsALineThroughOutliersDeterministically) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-10, 10);
  std::normal_distribution<double> g(0, 0.1);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 100; ++i) {
    const double x = u(rng);
    pts.emplace_back(x, i % 10 < 6 ? 0.5 * x - 1.0 + g(rng) : u(rng) * 5);  // 40% outliers
  }
  const std::function<std::vector<Line2>(const std::vector<int>&)> solver = [&](const std::vector<int>& s) {
    // Least squares through the sample (exact through a minimal one).
    Eigen::MatrixXd a(s.size(), 2);
    Eigen::VectorXd b(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
      a.row(i) << pts[s[i]].x(), 1.0;
      b(i) = pts[s[i]].y();
    }
    if (s.size() == 2 && std::abs(pts[s[0]].x() - pts[s[1]].x()) < 1e-12) return std::vector<Line2>{};
    const Eigen::Vector2d x = a.colPivHouseholderQr().solve(b);
    return std::vector<Line2>{{x(0), x(1)}};
  };
  const std::function<double(const Line2&, int)> residual = [&](const Line2& m, int i) {
    return std::abs(m.a * pts[i].x() + m.b - pts[i].y());
  };
  RansacOptions o;
  o.inlier_threshold_px = 0.5;
  const auto r1 = Ransac<Line2>(100, 2, solver, residual, o);
  const auto r2 = Ransac<Line2>(100, 2, solver, residual, o);
  ASSERT_TRUE(r1.found) << r1.message;
  EXPECT_NEAR(r1.model.a, 0.5, 0.01);
  EXPECT_NEAR(r1.model.b, -1.0, 0.05);
  EXPECT_GE(r1.inliers.size(), 58u);
  EXPECT_LE(r1.inliers.size(), 66u);
  EXPECT_EQ(r1.inliers, r2.inliers);  // fixed seed: same result
  EXPECT_EQ(r1.model.a, r2.model.a);
  // Adaptive stop: far fewer samples than the maximum.
  EXPECT_LT(r1.iterations, 100);
  EXPECT_GE(r1.iterations, o.min_iterations);
}

TEST(Ransac, ReportsTooFewDataAndBadOptions) {
  const std::function<std::vector<Line2>(const std::vector<int>&)> solver = [](const std::vector<int>&) {
    return std::vector<Line2>{};
  };
  const std::function<double(const Line2&, int)> residual = [](const Line2&, int) { return 0.0; };
  const auto r = Ransac<Line2>(1, 2, solver, residual, RansacOptions());
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.message.empty());
  RansacOptions bad;
  bad.confidence = 1.0;
  EXPECT_FALSE(Ransac<Line2>(10, 2, solver, residual, bad).found);
  // A solver that never returns a model: not found, with a message.
  const auto none = Ransac<Line2>(10, 2, solver, residual, RansacOptions());
  EXPECT_FALSE(none.found);
  EXPECT_FALSE(none.message.empty());
}

TEST(Ransac, IterationsNeeded) {
  EXPECT_EQ(RansacIterationsNeeded(1.0, 5, 0.99), 0);
  // 0.5^2 = 0.25: log(0.01) / log(0.75) = 16.0...
  EXPECT_EQ(RansacIterationsNeeded(0.5, 2, 0.99), 17);
}

// 30% gross outliers among lines and points: RANSAC's pose is as good as the
// solver's on the same noisy data without the outliers.
constexpr double kNoisePx = 0.5;
constexpr double kOutlierFraction = 0.3;
// RANSAC median error / median error of the solver on the same data with
// its outliers removed (the noise-only error).
constexpr double kMedianRatioBoundKnown = 1.25;
constexpr double kMedianRatioBoundUnknown = 1.5;
constexpr double kWorstRotationBoundKnownRad = 0.04;  // every trial, known intrinsics
constexpr int kOutlierTrials = 15;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void RunOutlierTrials(bool planar, bool estimate_intrinsics) {
  std::mt19937 rng(planar ? 21 : 22);
  LineSolverOptions so;
  so.estimate_intrinsics = estimate_intrinsics;
  std::uniform_real_distribution<double> u01(0, 1);
  std::vector<double> clean_rot, ransac_rot, clean_t, ransac_t;
  int skipped = 0;
  for (int trial = 0; trial < kOutlierTrials; ++trial) {
    const LineScene s = MakeLineScene(rng, 32, planar, kNoisePx);
    std::vector<LineCorrespondence> lines = s.lines;
    std::vector<PointCorrespondence> points = s.points;
    std::vector<bool> line_out(lines.size()), point_out(points.size());
    auto displace = [&](Eigen::Vector2d* uv) {
      const double r = 20 + 40 * u01(rng), a = 2 * M_PI * u01(rng);
      *uv += r * Eigen::Vector2d(std::cos(a), std::sin(a));
    };
    for (size_t i = 0; i < lines.size(); ++i)
      if (u01(rng) < kOutlierFraction) displace(u01(rng) < 0.5 ? &lines[i].uv1 : &lines[i].uv2);
    for (size_t i = 0; i < points.size(); ++i)
      if (u01(rng) < kOutlierFraction) displace(&points[i].uv);
    RansacOptions ro;
    ro.inlier_threshold_px = 4 * kNoisePx;
    // Outliers: off the true pose by more than the threshold (a displacement
    // along its own line leaves a line consistent).
    for (size_t i = 0; i < lines.size(); ++i)
      line_out[i] = LineResidualPx(s.camera, s.camera_from_landmark, lines[i]) > ro.inlier_threshold_px;
    for (size_t i = 0; i < points.size(); ++i)
      point_out[i] = PointResidualPx(s.camera, s.camera_from_landmark, points[i]) > ro.inlier_threshold_px;
    // The noise-only reference: the solver on the same data without its outliers.
    std::vector<LineCorrespondence> good_lines;
    std::vector<PointCorrespondence> good_points;
    for (size_t i = 0; i < lines.size(); ++i)
      if (!line_out[i]) good_lines.push_back(lines[i]);
    for (size_t i = 0; i < points.size(); ++i)
      if (!point_out[i]) good_points.push_back(points[i]);
    const LineSolverSummary clean = SolveLandmarkPose(good_lines, good_points, s.camera, so);
    if (!clean.ok()) {  // a noisy planar view can leave f undetermined even without outliers
      EXPECT_TRUE(estimate_intrinsics && planar) << clean.message;
      EXPECT_LE(++skipped, 2);
      continue;
    }
    const RobustLineSolverSummary r = SolveLandmarkPoseRansac(lines, points, s.camera, so, ro);
    ASSERT_TRUE(r.ok()) << r.solve.message;
    // Gross outliers (3x the threshold off the true pose) are rejected.
    for (int i : r.line_inliers)
      EXPECT_LT(LineResidualPx(s.camera, s.camera_from_landmark, lines[i]), 3 * ro.inlier_threshold_px) << "line " << i;
    for (int i : r.point_inliers)
      EXPECT_LT(PointResidualPx(s.camera, s.camera_from_landmark, points[i]), 3 * ro.inlier_threshold_px)
          << "point " << i;
    const auto ec = BestErrors(s, clean), er = BestErrors(s, r.solve);
    if (!estimate_intrinsics) {
      EXPECT_LT(er.rotation_rad, kWorstRotationBoundKnownRad) << "trial " << trial;
    }
    clean_rot.push_back(ec.rotation_rad);
    ransac_rot.push_back(er.rotation_rad);
    clean_t.push_back(ec.translation_rel);
    ransac_t.push_back(er.translation_rel);
  }
  std::printf("%s, %s, 32 lines + 64 points, %.1f px, 30%% outliers: median rotation error %.2e rad "
              "(noise only %.2e), translation/distance %.2e (noise only %.2e)\n",
              planar ? "planar" : "general", estimate_intrinsics ? "f, S unknown" : "K known", kNoisePx, Median(ransac_rot), Median(clean_rot), Median(ransac_t),
              Median(clean_t));
  const double bound = estimate_intrinsics ? kMedianRatioBoundUnknown : kMedianRatioBoundKnown;
  EXPECT_LT(Median(ransac_rot), bound * Median(clean_rot));
  EXPECT_LT(Median(ransac_t), bound * Median(clean_t));
}

TEST(LineRansac, ThirtyPercentOutliersGeneralUnknownIntrinsics) { RunOutlierTrials(false, true); }
TEST(LineRansac, ThirtyPercentOutliersPlanarUnknownIntrinsics) { RunOutlierTrials(true, true); }
TEST(LineRansac, ThirtyPercentOutliersGeneralKnownIntrinsics) { RunOutlierTrials(false, false); }
TEST(LineRansac, ThirtyPercentOutliersPlanarKnownIntrinsics) { RunOutlierTrials(true, false); }

TEST(LineRansac, PointsOnlyWithOutliers) {
  std::mt19937 rng(23);
  const LineScene s = MakeLineScene(rng, 10, false, 0.2);  // 20 points
  std::vector<PointCorrespondence> points = s.points;
  for (int i : {1, 5, 9, 13, 17, 19}) points[i].uv += Eigen::Vector2d(35, -20);
  RansacOptions ro;
  ro.inlier_threshold_px = 1.5;
  const RobustLineSolverSummary r = SolveLandmarkPoseRansac({}, points, s.camera, LineSolverOptions(), ro);
  ASSERT_TRUE(r.ok()) << r.solve.message;
  EXPECT_EQ(r.point_inliers.size(), 14u);
  EXPECT_LT(BestErrors(s, r.solve).rotation_rad, 0.02);
}

}  // namespace
}  // namespace activecal

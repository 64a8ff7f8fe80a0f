// Detection accuracy of the IRL-2001 landmark detector on rendered images:
// 640x480, blur 0.8 px, noise sigma 2 grey levels, landmark 40-200
// px across, random poses, fixed seeds. Corner RMS error against the camera
// model's projection of the true corners, for our edge-line refinement beside
// cv::cornerSubPix; and for a chessboard, cv::findChessboardCornersSB on
// renders made the same way.
#include <cmath>
#include <cstdio>
#include <random>

#include <glog/logging.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "estimation/detection/irl_detector.h"
#include "estimation/simulation/render.h"

namespace activecal {
namespace {

constexpr double kCornerRmsTolerancePx = 0.05;  // our detector's RMS
constexpr int kAccuracyRenders = 16;
constexpr int kChessboardRenders = 6;  // findChessboardCornersSB takes ~1 s a render
constexpr int kSmallRenders = 12;
// 20-40 px landmarks (small squares 5-10 px): a detection test, not an
// accuracy test. A detection counts when every corner lies within this
// fraction of the small square's side of its own true corner (a wrong
// correspondence lies a side or more away); the RMS is printed.
constexpr double kSmallCornerToleranceSides = 0.4;

Camera TestCamera() {
  Camera c;
  c.focal_length = 800.0;  // pixels (pitch 1)
  c.cx = 322.5;
  c.cy = 238.0;
  c.distortion = {-0.08, 0.02, 0.0, 0.0, 0.0};
  c.width = 640;
  c.height = 480;
  return c;
}

RenderOptions TestRenderOptions() {
  RenderOptions o;
  o.supersampling = 4;
  o.blur_sigma_px = 0.8;
  o.noise_sigma = 2.0;
  return o;
}

// A random pose that puts the pattern's centre `center` (landmark frame) at a
// random pixel with the pattern about `extent_px` across (its width `width`
// metres), tilted up to 40 degrees, any in-plane rotation, fully in view.
bool RandomPose(const Camera& cam, const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& center,
                double width, double extent_px, std::mt19937* rng, Rigid3d* camera_from_landmark) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int attempt = 0; attempt < 200; ++attempt) {
    const double roll = 2.0 * M_PI * uni(*rng);
    const double tilt = 40.0 * M_PI / 180.0 * uni(*rng);
    const double axis = 2.0 * M_PI * uni(*rng);
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0.0)) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    const double z = cam.fx() * width / extent_px;
    const Eigen::Vector2d uv(40 + uni(*rng) * (cam.width - 80), 40 + uni(*rng) * (cam.height - 80));
    const Eigen::Vector3d ray = *Unproject(cam, uv);
    const Eigen::Vector3d t = z * ray - r * center;
    const Rigid3d pose(r, t);
    bool in_view = true;
    for (const auto& p : points) {
      Eigen::Vector2d q;
      if (!cam.Project(pose * p, &q) || !cam.InImage(q, 12.0)) in_view = false;
    }
    if (!in_view) continue;
    *camera_from_landmark = pose;
    return true;
  }
  return false;
}

struct Errors {
  double sum2 = 0.0;
  int n = 0;
  void Add(const Eigen::Vector2d& e) {
    sum2 += e.squaredNorm();
    ++n;
  }
  double Rms() const { return n ? std::sqrt(sum2 / n) : NAN; }
};

// Size buckets of the printed table (landmark extent, px).
const double kBucketEdges[] = {40.0, 80.0, 140.0, 200.0};

int Bucket(double extent) {
  for (int b = 0; b < 3; ++b)
    if (extent < kBucketEdges[b + 1]) return b;
  return 2;
}

std::vector<Eigen::Vector2d> TrueCorners(const Camera& cam, const Rigid3d& pose,
                                         const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector2d> truth;
  for (const auto& p : points) {
    Eigen::Vector2d q;
    CHECK(cam.Project(pose * p, &q));
    truth.push_back(q);
  }
  return truth;
}

TEST(IrlDetector, CornerAccuracyOnRenders) {
  const Camera cam = TestCamera();
  const LandmarkSection landmark = Irl2001Landmark();
  const PlanarPattern pattern = Irl2001Pattern();
  std::mt19937 rng(2001);
  std::uniform_real_distribution<double> size(0.0, 1.0);
  IrlDetectorOptions edge_lines;
  edge_lines.camera = cam;
  IrlDetectorOptions edge_lines_no_camera;
  IrlDetectorOptions corner_sub_pix;
  corner_sub_pix.refinement = CornerRefinement::kCornerSubPix;
  IrlDetectorOptions none;
  none.refinement = CornerRefinement::kNone;
  // [method][bucket], bucket 3 = all.
  Errors errors[4][4];
  int renders[4] = {0, 0, 0, 0};
  for (int i = 0; i < kAccuracyRenders; ++i) {
    Rigid3d pose;
    // Sizes stratified over 40-200 px so that every bucket gets renders.
    const double extent = 40.0 + 160.0 * (i + size(rng)) / kAccuracyRenders;
    ASSERT_TRUE(RandomPose(cam, landmark.points, Eigen::Vector3d(0.10, 0.05, 0), 0.20, extent, &rng, &pose));
    const cv::Mat img = RenderObservation(cam, pose, pattern, TestRenderOptions(), 100 + i);
    const std::vector<Eigen::Vector2d> truth = TrueCorners(cam, pose, landmark.points);
    const int bucket = Bucket((truth[5] - truth[0]).norm());
    ++renders[bucket];
    ++renders[3];
    const IrlDetectorOptions* methods[4] = {&edge_lines, &edge_lines_no_camera, &corner_sub_pix, &none};
    for (int m = 0; m < 4; ++m) {
      const auto det = DetectIrlLandmark(img, *methods[m]);
      ASSERT_TRUE(det.ok()) << "render " << i << ", method " << m << ": " << det.message();
      ASSERT_EQ(det->points.size(), 8u);
      for (int k = 0; k < 8; ++k) {
        ASSERT_EQ(det->points[k].id, k);
        errors[m][bucket].Add(det->points[k].uv - truth[k]);
        errors[m][3].Add(det->points[k].uv - truth[k]);
      }
    }
  }
  std::printf("IRL-2001 corner RMS error (px) vs truth; %d renders 640x480, blur 0.8 px, noise 2 grey, "
              "k1 = -0.08, k2 = 0.02, random poses (tilt <= 40 deg)\n", renders[3]);
  std::printf("  %-46s %10s %10s %10s %10s\n", "extent (px) [renders]", "40-80", "80-140", "140-200", "all");
  std::printf("  %-46s %10d %10d %10d %10d\n", "", renders[0], renders[1], renders[2], renders[3]);
  const char* names[4] = {"ours: edge lines, undistorted (camera given)", "ours: edge lines, pixel space (no camera)",
                          "cv::cornerSubPix on the polygon corners", "polygon corners (approxPolyDP)"};
  for (int m = 0; m < 4; ++m)
    std::printf("  %-46s %10.4f %10.4f %10.4f %10.4f\n", names[m], errors[m][0].Rms(), errors[m][1].Rms(),
                errors[m][2].Rms(), errors[m][3].Rms());
  EXPECT_LE(errors[0][3].Rms(), kCornerRmsTolerancePx);
  EXPECT_LE(errors[1][3].Rms(), kCornerRmsTolerancePx);
  // The default is the better refinement (the header says so: keep it true).
  EXPECT_LT(errors[0][3].Rms(), errors[2][3].Rms());
}

// Same conditions for a chessboard (6 x 5 inner corners, 30 mm squares):
// cv::findChessboardCornersSB, and cornerSubPix run on its corners.
TEST(IrlDetector, ChessboardBaselineOnRenders) {
  const Camera cam = TestCamera();
  constexpr int kRows = 5, kCols = 6;
  constexpr double kSquare = 0.03;
  const PlanarPattern pattern = ChessboardPattern(kRows, kCols, kSquare);
  std::vector<Eigen::Vector3d> corners3;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c) corners3.emplace_back(c * kSquare, r * kSquare, 0.0);
  // The outer corners of the outer squares must be in view too.
  std::vector<Eigen::Vector3d> extent3 = {{-kSquare, -kSquare, 0}, {kCols * kSquare, -kSquare, 0},
                                          {kCols * kSquare, kRows * kSquare, 0}, {-kSquare, kRows * kSquare, 0}};
  const double width = (kCols + 1) * kSquare;
  std::mt19937 rng(2002);
  std::uniform_real_distribution<double> size(0.0, 1.0);
  Errors errors[3][4];
  int renders[4] = {0, 0, 0, 0}, found[4] = {0, 0, 0, 0}, found_classic[4] = {0, 0, 0, 0};
  for (int i = 0; i < kChessboardRenders; ++i) {
    Rigid3d pose;
    const double extent = 40.0 + 160.0 * (i + size(rng)) / kChessboardRenders;
    ASSERT_TRUE(RandomPose(cam, extent3, Eigen::Vector3d((kCols - 1) * kSquare / 2, (kRows - 1) * kSquare / 2, 0),
                           width, extent, &rng, &pose));
    const cv::Mat img = RenderObservation(cam, pose, pattern, TestRenderOptions(), 300 + i);
    const std::vector<Eigen::Vector2d> truth = TrueCorners(cam, pose, corners3);
    const int bucket = Bucket((TrueCorners(cam, pose, extent3)[1] - TrueCorners(cam, pose, extent3)[0]).norm());
    ++renders[bucket];
    ++renders[3];
    std::vector<cv::Point2f> classic;
    if (cv::findChessboardCorners(img, cv::Size(kCols, kRows), classic,
                                  cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      ++found_classic[bucket];
      ++found_classic[3];
      cv::cornerSubPix(img, classic, cv::Size(3, 3), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
    } else {
      classic.clear();
    }
    std::vector<cv::Point2f> sb;
    if (!cv::findChessboardCornersSB(img, cv::Size(kCols, kRows), sb, cv::CALIB_CB_ACCURACY)) sb.clear();
    if (!sb.empty()) {
      ++found[bucket];
      ++found[3];
    }
    std::vector<cv::Point2f> refined = sb;
    if (!refined.empty())
      cv::cornerSubPix(img, refined, cv::Size(3, 3), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
    for (int m = 0; m < 3; ++m) {
      for (const auto& p : (m == 0 ? sb : m == 1 ? refined : classic)) {
        // Corner order may start at either end of the board: match by nearest.
        Eigen::Vector2d best(1e9, 1e9);
        for (const auto& t : truth)
          if ((Eigen::Vector2d(p.x, p.y) - t).norm() < best.norm()) best = Eigen::Vector2d(p.x, p.y) - t;
        errors[m][bucket].Add(best);
        errors[m][3].Add(best);
      }
    }
  }
  std::printf("Chessboard 6x5 inner corners, same conditions; extent = board width (px)\n");
  std::printf("  %-46s %10s %10s %10s %10s\n", "extent (px) [found/renders]", "40-80", "80-140", "140-200", "all");
  std::printf("  %-46s %6d/%-3d %6d/%-3d %6d/%-3d %6d/%-3d\n", "", found[0], renders[0], found[1], renders[1],
              found[2], renders[2], found[3], renders[3]);
  std::printf("  %-46s %6d/%-3d %6d/%-3d %6d/%-3d %6d/%-3d\n", "  (classic found)", found_classic[0], renders[0],
              found_classic[1], renders[1], found_classic[2], renders[2], found_classic[3], renders[3]);
  const char* names[3] = {"cv::findChessboardCornersSB (ACCURACY)", "  then cv::cornerSubPix (3x3 half-window)",
                          "findChessboardCorners + cornerSubPix (3x3)"};
  for (int m = 0; m < 3; ++m)
    std::printf("  %-46s %10.4f %10.4f %10.4f %10.4f\n", names[m], errors[m][0].Rms(), errors[m][1].Rms(),
                errors[m][2].Rms(), errors[m][3].Rms());
  EXPECT_GT(found[3], 0);
}

// Detection rate: 100% when the landmark is fully in view and >= 20 px across.
TEST(IrlDetector, DetectsSmallLandmarksFullyInView) {
  const Camera cam = TestCamera();
  const LandmarkSection landmark = Irl2001Landmark();
  const PlanarPattern pattern = Irl2001Pattern();
  std::mt19937 rng(2003);
  std::uniform_real_distribution<double> size(20.0, 40.0);
  IrlDetectorOptions options;
  options.camera = cam;
  Errors errors;
  for (int i = 0; i < kSmallRenders; ++i) {
    Rigid3d pose;
    ASSERT_TRUE(RandomPose(cam, landmark.points, Eigen::Vector3d(0.10, 0.05, 0), 0.20, size(rng), &rng, &pose));
    const cv::Mat img = RenderObservation(cam, pose, pattern, TestRenderOptions(), 500 + i);
    const auto det = DetectIrlLandmark(img, options);
    ASSERT_TRUE(det.ok()) << "render " << i << ": " << det.message();
    const std::vector<Eigen::Vector2d> truth = TrueCorners(cam, pose, landmark.points);
    const double small_side = (truth[5] - truth[4]).norm();
    for (int k = 0; k < 8; ++k) {
      EXPECT_LT((det->points[k].uv - truth[k]).norm(), kSmallCornerToleranceSides * small_side)
          << "render " << i << " corner " << k << " extent " << (truth[5] - truth[0]).norm();
      errors.Add(det->points[k].uv - truth[k]);
    }
  }
  std::printf("IRL-2001 at 20-40 px across: %d/%d detected, corner RMS %.3f px\n", kSmallRenders, kSmallRenders,
              errors.Rms());
}

TEST(IrlDetector, ReportsBadImages) {
  EXPECT_FALSE(DetectIrlLandmark(cv::Mat()).ok());
  EXPECT_FALSE(DetectIrlLandmark(cv::Mat(480, 640, CV_32FC1, cv::Scalar(0))).ok());
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(200));
  const auto none = DetectIrlLandmark(blank);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("not found"), std::string::npos) << none.message();

  // Cut off by the border: the small square straddles the right edge.
  const Camera cam = TestCamera();
  Rigid3d pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0));
  const Eigen::Vector3d ray = *Unproject(cam, Eigen::Vector2d(632, 240));
  pose.translation = 1.0 * ray - Eigen::Vector3d(0.175, 0.05, 0.0);  // small square's centre at u = 632
  const cv::Mat cut = RenderObservation(cam, pose, Irl2001Pattern(), TestRenderOptions(), 7);
  const auto cut_det = DetectIrlLandmark(cut);
  ASSERT_FALSE(cut_det.ok());
  EXPECT_NE(cut_det.message().find("not found"), std::string::npos) << cut_det.message();

  // Two landmarks: ambiguous, never one picked silently.
  cv::Mat two = RenderObservation(cam, Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.25, -0.05, 1.0)),
                                  Irl2001Pattern(), TestRenderOptions(), 8);
  const cv::Mat other = RenderObservation(cam, Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.02, 0.0, 1.0)),
                                          Irl2001Pattern(), TestRenderOptions(), 9);
  two(cv::Rect(320, 0, 320, 480)).setTo(0);
  cv::Mat mask(480, 640, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(320, 0, 320, 480)).setTo(255);
  other.copyTo(two, mask);
  const auto two_det = DetectIrlLandmark(two);
  ASSERT_FALSE(two_det.ok());
  EXPECT_NE(two_det.message().find("ambiguous"), std::string::npos) << two_det.message();
}

}  // namespace
}  // namespace activecal

// Chessboards a person would call readable that OpenCV's classic detector
// alone misses (estimation/detection/targets.h): a board printed with a
// black frame touching its outer squares, and one shown in inverted
// contrast, each found with its corners where they are and, for a board not
// symmetric under a half turn, in the same order as the plain board's; and
// a symmetric board's corner order made to agree with the robot's motion
// the same way whatever order the views come in (real_import.h
// DisambiguateSymmetricBoards).
#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "estimation/dataset/target_layout.h"
#include "estimation/detection/real_import.h"
#include "estimation/detection/targets.h"
#include "estimation/simulation/render.h"

namespace activecal {
namespace {

// The classic detector's corners on renders blurred 0.8 px
// (tests/estimation/detection/targets_test.cc kChessboardCornerTolerancePx).
constexpr double kCornerTolerancePx = 0.15;

Camera TestCamera() {
  Camera c;
  c.focal_length = 900.0;
  c.cx = 479.5;
  c.cy = 299.5;
  c.width = 960;
  c.height = 600;
  return c;
}

Rigid3d LookingAt(const Eigen::Vector3d& center, double distance, double tilt, double spin) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(tilt, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() *
                            Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3d(r, Eigen::Vector3d(0, 0, distance) - r * center);
}

// The worst distance of detected corner i from the projection of board
// point i (or of point n - 1 - i when `reversed`).
double WorstCornerError(const Camera& cam, const Rigid3d& pose, const LandmarkSection& l, const TargetDetection& d,
                        bool reversed) {
  const int n = static_cast<int>(l.points.size());
  double worst = 0.0;
  for (const auto& p : d.points) {
    Eigen::Vector2d uv;
    if (!cam.Project(pose * l.points[reversed ? n - 1 - p.id : p.id], &uv)) return 1e9;
    worst = std::max(worst, (p.uv - uv).norm());
  }
  return worst;
}

TEST(FramedBoard, FramedAndInvertedBoardsAreFoundInTheirOrder) {
  RenderOptions o;
  o.blur_sigma_px = 0.8;
  o.noise_sigma = 2.0;
  const Camera cam = TestCamera();
  for (const auto& [rows, cols] : std::vector<std::pair<int, int>>{{6, 9}, {5, 7}}) {
    TargetDescription t;
    t.type = TargetType::kChessboard;
    t.rows = rows;
    t.cols = cols;
    t.square = 0.03;
    const LandmarkSection l = TargetLandmark(t);
    const Eigen::Vector3d centre(0.5 * (cols - 1) * t.square, 0.5 * (rows - 1) * t.square, 0.0);
    for (const double spin : {0.2, 1.8, 3.3, 4.9}) {
      SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(cols) + " spin " + std::to_string(spin));
      const Rigid3d pose = LookingAt(centre, 0.6, 0.3, spin);
      const cv::Mat plain = RenderObservation(cam, pose, ChessboardPattern(rows, cols, t.square), o, 1);
      const cv::Mat framed = RenderObservation(cam, pose, ChessboardPattern(rows, cols, t.square, 1.0, 0.5), o, 1);
      const auto reference = DetectTarget(plain, t);
      ASSERT_TRUE(reference.ok()) << reference.message();
      const bool reference_reversed = WorstCornerError(cam, pose, l, *reference, true) < kCornerTolerancePx;
      for (const bool inverted : {false, true}) {
        const cv::Mat image = inverted ? cv::Mat(255 - plain) : framed;
        // The importers' order once a set's image needed the inverse (the
        // first image's, with its own image's full search first, below).
        TargetDetectOptions set_seen_inverted;
        set_seen_inverted.chessboard_inverted_first = true;
        const auto found = DetectTarget(image, t, set_seen_inverted);
        ASSERT_TRUE(found.ok()) << found.message() << (inverted ? " (inverted)" : " (framed)");
        EXPECT_EQ(found->points.size(), l.points.size());
        const double as_found = WorstCornerError(cam, pose, l, *found, false);
        const double reversed = WorstCornerError(cam, pose, l, *found, true);
        EXPECT_LT(std::min(as_found, reversed), kCornerTolerancePx) << found->detector;
        if (!IsHalfTurnSymmetric(t)) {
          // OpenCV's order starts at the board's black outer corner square
          // as the image shows it: the framed board's is the plain board's;
          // the inverted board's black square is the plain board's white
          // one, at the other end.
          EXPECT_EQ(reversed < as_found, reference_reversed != inverted) << found->detector;
        }
      }
    }
  }
}

// With the default options (the first image of a set): the image's own
// classic search fails, slowly, then the inverse is tried. A small render
// keeps that failure short.
TEST(FramedBoard, FoundWithTheDefaultOptions) {
  Camera cam;
  cam.focal_length = 450.0;
  cam.cx = 239.5;
  cam.cy = 149.5;
  cam.width = 480;
  cam.height = 300;
  RenderOptions o;
  o.blur_sigma_px = 0.8;
  o.noise_sigma = 2.0;
  TargetDescription t;
  t.type = TargetType::kChessboard;
  t.rows = 6;
  t.cols = 9;
  t.square = 0.03;
  const Rigid3d pose = LookingAt(Eigen::Vector3d(0.12, 0.075, 0.0), 0.6, 0.3, 0.2);
  const cv::Mat framed = RenderObservation(cam, pose, ChessboardPattern(t.rows, t.cols, t.square, 1.0, 0.5), o, 1);
  const auto found = DetectTarget(framed, t);
  ASSERT_TRUE(found.ok()) << found.message();
  EXPECT_NE(found->detector.find("(inverted image)"), std::string::npos) << found->detector;
  EXPECT_LT(WorstCornerError(cam, pose, TargetLandmark(t), *found, false), kCornerTolerancePx);
}

// Exact projections of a 5 x 7 board (symmetric under a half turn) seen by
// a camera on the hand in 9 views, each view's order reversed at random as
// a detector may give it: the corners of every image end the same whatever
// order the views are given in.
TEST(FramedBoard, SymmetricBoardOrderDoesNotDependOnTheViewsOrder) {
  TargetDescription t;
  t.type = TargetType::kChessboard;
  t.rows = 5;
  t.cols = 7;
  t.square = 0.03;
  ASSERT_TRUE(IsHalfTurnSymmetric(t));
  const LandmarkSection l = TargetLandmark(t);
  const Camera cam = TestCamera();
  const Rigid3d hand_from_camera = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.05, -0.1, 0.3), Eigen::Vector3d(0.03, 0.01, 0.08));
  const Rigid3d base_from_board = Rigid3d::FromAngleAxis(Eigen::Vector3d(3.0, 0.1, 0.2), Eigen::Vector3d(0.6, 0.1, 0.0));
  const Eigen::Vector3d centre(0.09, 0.06, 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Rigid3d> base_from_hand;
  std::vector<TargetDetection> detections;
  for (int v = 0; v < 9; ++v) {
    const Rigid3d camera_from_board = LookingAt(centre, 0.5 + 0.1 * u(rng), 0.3 * u(rng), 0.5 * u(rng));
    base_from_hand.push_back(base_from_board * camera_from_board.Inverse() * hand_from_camera.Inverse());
    TargetDetection d;
    for (int i = 0; i < static_cast<int>(l.points.size()); ++i) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.Project(camera_from_board * l.points[i], &uv));
      d.points.push_back({i, uv});
    }
    detections.push_back(rng() % 2 ? ReverseChessboardOrder(t, d) : d);
  }
  const auto corners = [](const TargetDetection& d) {
    std::map<int, Eigen::Vector2d> m;
    for (const auto& p : d.points) m[p.id] = p.uv;
    return m;
  };
  const cv::Size size(cam.width, cam.height);
  std::vector<TargetDetection> in_order = detections;
  DisambiguateSymmetricBoards(t, base_from_hand, size, &in_order);
  for (const uint32_t seed : {1u, 2u, 3u}) {
    std::vector<size_t> order(detections.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937(seed));
    std::vector<TargetDetection> shuffled;
    std::vector<Rigid3d> poses;
    for (const size_t k : order) {
      shuffled.push_back(detections[k]);
      poses.push_back(base_from_hand[k]);
    }
    DisambiguateSymmetricBoards(t, poses, size, &shuffled);
    for (size_t j = 0; j < order.size(); ++j) {
      const auto a = corners(in_order[order[j]]), b = corners(shuffled[j]);
      ASSERT_EQ(a.size(), b.size());
      EXPECT_LT((a.at(0) - b.at(0)).norm(), 1e-9) << "seed " << seed << " view " << order[j];
    }
  }
}

}  // namespace
}  // namespace activecal

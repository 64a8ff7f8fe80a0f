// Standard targets: expansion to landmark features and detection on rendered
// (chessboard, circle grid) or OpenCV-drawn (AprilTag, ChArUco) images,
// against the true corners, centres and circles.
#include <cmath>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/simulation/render.h"
#include "estimation/dataset/target_layout.h"
#include "estimation/detection/targets.h"

namespace activecal {
namespace {

constexpr double kChessboardCornerTolerancePx = 0.15;
// The default detector on the 24 x 17 board at 1920 x 1200 (blur 0.8 px,
// noise 2 grey levels). It measures 0.035 px mean and 0.21 px worst over
// four views of the hand-eye scene (tests/benchmarks/
// chessboard_detector_benchmark.cc), SB with CALIB_CB_ACCURACY 0.074 and
// 0.38: the bounds hold the default to SB's accuracy.
constexpr double kLargeBoardMeanTolerancePx = 0.075;
constexpr double kLargeBoardMaxTolerancePx = 0.4;
constexpr double kCircleCenterTolerancePx = 0.3;     // blob centres (perspective bias included)
// Edge points to the true image ellipse. Blur moves a curved edge's step
// towards its centre by about sigma^2 / (2 R), 0.03 px for these 12 px circles.
constexpr double kEllipseEdgeRmsTolerancePx = 0.08;
constexpr double kTagCornerTolerancePx = 0.6;
// CharucoBoard::draw resamples the board, so its corners are placed to a
// pixel only: this checks ids, not accuracy.
constexpr double kCharucoCornerTolerancePx = 1.0;

Camera TestCamera() {
  Camera c;
  c.focal_length = 700.0;
  c.cx = 321.0;
  c.cy = 241.0;
  c.distortion = {-0.05, 0.0, 0.0, 0.0, 0.0};
  c.width = 640;
  c.height = 480;
  return c;
}

RenderOptions Options() {
  RenderOptions o;
  o.blur_sigma_px = 0.8;
  o.noise_sigma = 2.0;
  return o;
}

Rigid3d LookingAt(const Eigen::Vector3d& center, double distance, double tilt) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(tilt, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() *
                            Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3d(r, Eigen::Vector3d(0, 0, distance) - r * center);
}

TEST(Targets, ChessboardExpandsAndDetects) {
  TargetDescription t;
  t.type = TargetType::kChessboard;
  t.rows = 5;
  t.cols = 6;
  t.square = 0.03;
  const LandmarkSection l = TargetLandmark(t);
  ASSERT_EQ(l.points.size(), 30u);
  ASSERT_EQ(l.segments.size(), 11u);
  EXPECT_EQ(l.segments[1], std::make_pair(6, 11));   // row 1
  EXPECT_EQ(l.segments[5 + 2], std::make_pair(2, 26));  // column 2
  EXPECT_DOUBLE_EQ(l.points[7].x(), 0.03);
  EXPECT_DOUBLE_EQ(l.points[7].y(), 0.03);

  const Camera cam = TestCamera();
  const Rigid3d pose = LookingAt(Eigen::Vector3d(0.075, 0.06, 0), 0.6, 0.3);
  const cv::Mat img = RenderObservation(cam, pose, ChessboardPattern(t.rows, t.cols, t.square), Options(), 1);
  const auto det = DetectTarget(img, t);
  ASSERT_TRUE(det.ok()) << det.message();
  ASSERT_EQ(det->points.size(), 30u);
  // OpenCV orders a board that is not symmetric under a half turn uniquely;
  // its origin may still be either end: compare with both orders.
  double err_fwd = 0.0, err_rev = 0.0;
  for (int i = 0; i < 30; ++i) {
    Eigen::Vector2d a, b;
    ASSERT_TRUE(cam.Project(pose * l.points[i], &a));
    ASSERT_TRUE(cam.Project(pose * l.points[29 - i], &b));
    err_fwd = std::max(err_fwd, (det->points[i].uv - a).norm());
    err_rev = std::max(err_rev, (det->points[i].uv - b).norm());
  }
  EXPECT_LT(std::min(err_fwd, err_rev), kChessboardCornerTolerancePx) << det->detector;
  EXPECT_EQ(det->segments.size(), 11u);
}

TEST(Targets, DefaultChessboardDetectorOnTheLargeBoard) {
  TargetDescription t;
  t.type = TargetType::kChessboard;
  t.rows = 17;
  t.cols = 24;
  t.square = 0.03;
  const LandmarkSection l = TargetLandmark(t);
  // The hand-eye chessboard scene's camera (tests/estimation/refine/chessboard_scene.h).
  Camera cam;
  cam.focal_length = 1650.0;
  cam.scale_x = 1.0008;
  cam.cx = 966.8;
  cam.cy = 595.4;
  cam.distortion = {-0.11, 0.085, 0.0004, -0.0003, -0.02};
  cam.width = 1920;
  cam.height = 1200;
  const Eigen::Vector3d centre(0.5 * (t.cols - 1) * t.square, 0.5 * (t.rows - 1) * t.square, 0.0);
  for (const auto& [distance, tilt] : std::vector<std::pair<double, double>>{{1.0, 0.3}, {1.2, 0.55}}) {
    const Rigid3d pose = LookingAt(centre, distance, tilt);
    const int n = t.rows * t.cols;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.Project(pose * l.points[i], &uv) && cam.InImage(uv, 15.0)) << distance << " " << i;
    }
    const cv::Mat img = RenderObservation(cam, pose, ChessboardPattern(t.rows, t.cols, t.square), Options(), 10);
    const auto det = DetectTarget(img, t);
    ASSERT_TRUE(det.ok()) << det.message();
    EXPECT_EQ(det->detector, "findChessboardCorners+cornerSubPix");
    ASSERT_EQ(det->points.size(), static_cast<size_t>(n));
    double sum_fwd = 0, sum_rev = 0, max_fwd = 0, max_rev = 0;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d a, b;
      ASSERT_TRUE(cam.Project(pose * l.points[i], &a));
      ASSERT_TRUE(cam.Project(pose * l.points[n - 1 - i], &b));
      const double ea = (det->points[i].uv - a).norm(), eb = (det->points[i].uv - b).norm();
      sum_fwd += ea;
      sum_rev += eb;
      max_fwd = std::max(max_fwd, ea);
      max_rev = std::max(max_rev, eb);
    }
    const bool fwd = sum_fwd <= sum_rev;
    const double mean = (fwd ? sum_fwd : sum_rev) / n, max = fwd ? max_fwd : max_rev;
    std::printf("24 x 17 board at %.1f m, tilt %.2f rad: corner error mean %.4f px, max %.4f px\n", distance, tilt,
                mean, max);
    EXPECT_LT(mean, kLargeBoardMeanTolerancePx) << distance;
    EXPECT_LT(max, kLargeBoardMaxTolerancePx) << distance;
  }
}

// Each detector on its own name (the fallback only runs when the chosen one fails).
TEST(Targets, ChessboardDetectorAndFallback) {
  TargetDescription t;
  t.type = TargetType::kChessboard;
  t.rows = 5;
  t.cols = 6;
  t.square = 0.03;
  const Camera cam = TestCamera();
  const Rigid3d pose = LookingAt(Eigen::Vector3d(0.075, 0.06, 0), 0.6, 0.3);
  const cv::Mat img = RenderObservation(cam, pose, ChessboardPattern(t.rows, t.cols, t.square), Options(), 1);
  TargetDetectOptions o;
  o.chessboard_detector = ChessboardDetector::kSectorBased;
  auto det = DetectTarget(img, t, o);
  ASSERT_TRUE(det.ok()) << det.message();
  EXPECT_EQ(det->detector, "findChessboardCornersSB");
  o.chessboard_detector = ChessboardDetector::kClassic;
  det = DetectTarget(img, t, o);
  ASSERT_TRUE(det.ok()) << det.message();
  EXPECT_EQ(det->detector, "findChessboardCorners+cornerSubPix");
}

TEST(Targets, CircleGridCentersAndEllipseEdges) {
  TargetDescription t;
  t.type = TargetType::kCircleGrid;
  t.rows = 4;
  t.cols = 5;
  t.square = 0.03;
  t.radius = 0.009;
  const LandmarkSection l = TargetLandmark(t);
  ASSERT_EQ(l.circles.size(), 20u);
  PlanarPattern pattern;
  for (const auto& c : l.circles) {
    std::vector<Eigen::Vector2d> poly;
    for (int k = 0; k < 256; ++k)
      poly.push_back(c.center.head<2>() + c.radius * Eigen::Vector2d(std::cos(2 * M_PI * k / 256), std::sin(2 * M_PI * k / 256)));
    pattern.black_polygons.push_back(poly);
  }
  pattern.board_min = Eigen::Vector2d(-0.03, -0.03);
  pattern.board_max = Eigen::Vector2d(0.15, 0.12);
  const Camera cam = TestCamera();
  const Rigid3d pose = LookingAt(Eigen::Vector3d(0.06, 0.045, 0), 0.5, 0.25);
  const cv::Mat img = RenderObservation(cam, pose, pattern, Options(), 2);
  const auto det = DetectTarget(img, t);
  ASSERT_TRUE(det.ok()) << det.message();
  ASSERT_EQ(det->points.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    Eigen::Vector2d a;
    ASSERT_TRUE(cam.Project(pose * l.points[i], &a));
    EXPECT_LT((det->points[i].uv - a).norm(), kCircleCenterTolerancePx) << i;
  }
  // Edge points against the true circle: back-project each onto the board
  // plane and compare it with the image of the circle's point on that radius.
  ASSERT_EQ(det->conics.size(), 20u);
  const Rigid3d landmark_from_camera = pose.Inverse();
  double sum2 = 0.0;
  int n = 0;
  for (const auto& conic : det->conics) {
    const Eigen::Vector3d center = l.circles[conic.id].center;
    for (const auto& e : conic.edge) {
      const Eigen::Vector3d d = landmark_from_camera.rotation * *Unproject(cam, e);
      const Eigen::Vector3d o = landmark_from_camera.translation;
      const Eigen::Vector3d x = o - o.z() / d.z() * d;
      // The circle's point on the same radius, imaged: for an ellipse this
      // close to a circle the radial direction is nearly the edge normal.
      Eigen::Vector2d on_circle;
      ASSERT_TRUE(cam.Project(pose * (center + t.radius * (x - center).normalized()), &on_circle));
      const double err = (on_circle - e).norm();
      sum2 += err * err;
      ++n;
    }
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("circle grid: %d ellipse edge points, RMS distance to the true ellipse %.4f px\n", n, rms);
  EXPECT_LT(rms, kEllipseEdgeRmsTolerancePx);
}

TEST(Targets, AprilTagCornersAndIds) {
  TargetDescription t;
  t.type = TargetType::kAprilTag;
  t.rows = 1;
  t.cols = 2;
  t.square = 0.06;
  t.marker = 0.048;
  t.first_id = 3;
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(255));
  const int side = 160;  // px: 36h11's 8 x 8 cells (6 x 6 bits and the black border), 20 px each
  const int x0[2] = {100, 360}, y0 = 150;
  for (int k = 0; k < 2; ++k) {
    cv::Mat m;
    cv::aruco::drawMarker(dict, t.first_id + k, side, m, 1);
    m.copyTo(img(cv::Rect(x0[k], y0, side, side)));
  }
  cv::GaussianBlur(img, img, cv::Size(5, 5), 0.8);
  const auto det = DetectTarget(img, t);
  ASSERT_TRUE(det.ok()) << det.message();
  ASSERT_EQ(det->points.size(), 8u);
  ASSERT_EQ(det->segments.size(), 8u);
  for (int k = 0; k < 2; ++k) {
    // The marker's outer corners at pixel edges: centre convention -0.5.
    const Eigen::Vector2d tl(x0[k] - 0.5, y0 - 0.5);
    const Eigen::Vector2d expect[4] = {tl, tl + Eigen::Vector2d(side, 0), tl + Eigen::Vector2d(side, side),
                                       tl + Eigen::Vector2d(0, side)};
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(det->points[4 * k + i].id, 4 * k + i);
      EXPECT_LT((det->points[4 * k + i].uv - expect[i]).norm(), kTagCornerTolerancePx) << k << " " << i;
    }
  }
  const LandmarkSection l = TargetLandmark(t);
  ASSERT_EQ(l.points.size(), 8u);
  EXPECT_NEAR(l.points[5].x(), 0.06 + 0.024, 1e-12);
  EXPECT_NEAR(l.points[5].y(), -0.024, 1e-12);
}

TEST(Targets, CharucoCornersWithIds) {
  TargetDescription t;
  t.type = TargetType::kCharuco;
  t.rows = 5;
  t.cols = 7;
  t.square = 0.04;
  t.marker = 0.03;
  const LandmarkSection l = TargetLandmark(t);
  ASSERT_EQ(l.points.size(), 24u);
  ASSERT_EQ(l.segments.size(), 4u + 6u);
  const auto board = cv::aruco::CharucoBoard::create(t.cols, t.rows, 0.04f, 0.03f,
                                                     cv::aruco::getPredefinedDictionary(0));
  cv::Mat img;
  board->draw(cv::Size(700, 500), img, 0, 1);  // 100 px squares, board fills the image
  cv::GaussianBlur(img, img, cv::Size(5, 5), 0.8);
  const auto det = DetectTarget(img, t);
  ASSERT_TRUE(det.ok()) << det.message();
  ASSERT_EQ(det->points.size(), 24u);
  for (const auto& p : det->points) {
    // Inner corner id at ((x + 1) square, (y + 1) square): 100 px per square.
    const Eigen::Vector2d expect(l.points[p.id].x() / 0.04 * 100.0 - 0.5, l.points[p.id].y() / 0.04 * 100.0 - 0.5);
    EXPECT_LT((p.uv - expect).norm(), kCharucoCornerTolerancePx) << p.id;
  }
}

// The dataset layer writes the ChArUco layout without OpenCV; it must be
// OpenCV's board to the bit (the ids and positions the detector reports).
TEST(Targets, CharucoLayoutIsOpenCvsBoard) {
  TargetDescription t;
  t.type = TargetType::kCharuco;
  t.marker = 0.021;
  for (const auto& [rows, cols, square] : std::vector<std::tuple<int, int, double>>{
           {5, 7, 0.04}, {3, 3, 0.0285}, {8, 11, 0.015}, {12, 9, 0.1}}) {
    t.rows = rows;
    t.cols = cols;
    t.square = square;
    t.marker = 0.7 * square;
    const LandmarkSection l = TargetLandmark(t);
    const auto board = cv::aruco::CharucoBoard::create(cols, rows, static_cast<float>(square),
                                                       static_cast<float>(t.marker),
                                                       cv::aruco::getPredefinedDictionary(0));
    ASSERT_EQ(l.points.size(), board->chessboardCorners.size());
    for (size_t i = 0; i < l.points.size(); ++i) {
      const cv::Point3f& p = board->chessboardCorners[i];
      EXPECT_EQ(l.points[i], Eigen::Vector3d(p.x, p.y, p.z)) << rows << "x" << cols << " corner " << i;
    }
  }
}

TEST(Targets, ParseReportsBadDescriptions) {
  const auto ok = ParseTarget(YAML::Load("{type: chessboard, rows: 6, cols: 8, square: 0.0285}"), "landmark.target");
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ(ok->cols, 8);
  const auto unknown = ParseTarget(YAML::Load("{type: dartboard, rows: 6, cols: 8, square: 1}"), "landmark.target");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("landmark.target.type"), std::string::npos) << unknown.message();
  const auto missing = ParseTarget(YAML::Load("{type: charuco, rows: 6, cols: 8, square: 0.04}"), "landmark.target");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("landmark.target.marker: missing"), std::string::npos) << missing.message();
  const auto bad = ParseTarget(YAML::Load("{type: circle_grid, rows: 6, cols: 6, square: 0.03, radius: 0.02}"), "t");
  ASSERT_FALSE(bad.ok());
  const auto nan = ParseTarget(YAML::Load("{type: chessboard, rows: x, cols: 8, square: 0.03}"), "t");
  ASSERT_FALSE(nan.ok());
}

TEST(Targets, ReportsNotFound) {
  TargetDescription t;
  t.rows = 5;
  t.cols = 6;
  t.square = 0.03;
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(200));
  for (TargetType type : {TargetType::kChessboard, TargetType::kAprilTag, TargetType::kCircleGrid}) {
    t.type = type;
    t.marker = 0.02;
    t.radius = 0.01;
    const auto det = DetectTarget(blank, t);
    ASSERT_FALSE(det.ok());
    EXPECT_NE(det.message().find("not found"), std::string::npos) << det.message();
  }
  EXPECT_FALSE(DetectTarget(cv::Mat(), t).ok());
}


// Dictionaries by OpenCV's name, as board generators print them, each the
// id OpenCV's enum gives it; an id or a name that is none refused by name.
TEST(ArucoDictionary, ByOpenCvNameOrId) {
  const std::pair<const char*, int> names[] = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},       {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"dict_6x6_250", cv::aruco::DICT_6X6_250},     {"7X7_1000", cv::aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11}, {"12", 12}};
  for (const auto& [name, id] : names) {
    SCOPED_TRACE(name);
    const StatusOr<int> parsed = ParseArucoDictionary(name);
    ASSERT_TRUE(parsed.ok()) << parsed.message();
    EXPECT_EQ(*parsed, id);
  }
  for (int id = 0; id <= kMaxArucoDictionaryId; ++id) EXPECT_EQ(*ParseArucoDictionary(ArucoDictionaryName(id)), id);
  const StatusOr<int> wrong = ParseArucoDictionary("DICT_5X5_99");
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("'DICT_5X5_99' is not an OpenCV aruco predefined dictionary"), std::string::npos)
      << wrong.message();
  EXPECT_FALSE(ParseArucoDictionary("21").ok());
}

}  // namespace
}  // namespace activecal

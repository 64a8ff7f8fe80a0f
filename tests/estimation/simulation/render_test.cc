// The renderer against hand computations: the black area it draws equals the
// projected area of the landmark's squares, noise is a function of the seed,
// and vignetting darkens the corners.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "estimation/simulation/render.h"

namespace activecal {
namespace {

// Supersampling 8x8 quantises each edge pixel's coverage to 1/64.
constexpr double kAreaTolerance = 2e-3;  // relative

Camera PinholeCamera() {
  Camera c;
  c.focal_length = 500.0;
  c.cx = 319.5;
  c.cy = 239.5;
  c.width = 640;
  c.height = 480;
  return c;
}

TEST(Render, BlackAreaMatchesProjectedArea) {
  const Camera cam = PinholeCamera();
  RenderOptions o;
  o.supersampling = 8;
  o.blur_sigma_px = 0.0;
  o.noise_sigma = 0.0;
  o.black_level = 0.0;
  o.white_level = 200.0;
  // Fronto-parallel at 1 m: 1 m = 500 px, so the squares are 50 and 25 px,
  // total 3125 px^2 of black; the board is [-25, 125] x [-25, 75] px.
  const Rigid3d pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.1, -0.05, 1.0));
  const cv::Mat img = RenderObservation(cam, pose, Irl2001Pattern(), o, 0);
  ASSERT_EQ(img.type(), CV_8UC1);
  ASSERT_EQ(img.cols, 640);
  // Darkness over the board's pixels, in units of full black pixels (8-bit
  // rounding adds at most 0.5 / 200 per pixel, unbiased on average).
  const cv::Rect board(320 - 50 - 25, 240 - 25 - 25, 150, 100);
  double darkness = 0.0;
  for (int y = board.y; y < board.y + board.height; ++y)
    for (int x = board.x; x < board.x + board.width; ++x) darkness += (200.0 - img.at<uint8_t>(y, x)) / 200.0;
  EXPECT_NEAR(darkness, 3125.0, kAreaTolerance * 3125.0);
  // Pixel centres inside the big square are black, on the board white, off it background.
  EXPECT_EQ(img.at<uint8_t>(240, 300), 0);
  EXPECT_EQ(img.at<uint8_t>(240, 290), 0);
  EXPECT_EQ(img.at<uint8_t>(200, 320), 200);
  EXPECT_EQ(img.at<uint8_t>(10, 10), static_cast<uint8_t>(std::lround(o.background_level)));
}

TEST(Render, NoiseIsAFunctionOfTheSeed) {
  Camera cam = PinholeCamera();
  cam.distortion = {-0.1, 0.01, 0.0, 0.0, 0.0};
  const Rigid3d pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.1, -0.05, 1.0));
  const RenderOptions o;
  const cv::Mat a = RenderObservation(cam, pose, Irl2001Pattern(), o, 5);
  const cv::Mat b = RenderObservation(cam, pose, Irl2001Pattern(), o, 5);
  const cv::Mat c = RenderObservation(cam, pose, Irl2001Pattern(), o, 6);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(Render, VignettingDarkensTheCorners) {
  const Camera cam = PinholeCamera();
  RenderOptions o;
  o.noise_sigma = 0.0;
  o.vignetting = 0.5;
  // The board fills the view: fronto-parallel and close.
  const Rigid3d pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.1, -0.05, 0.1));
  PlanarPattern white;
  white.board_min = Eigen::Vector2d(-10, -10);
  white.board_max = Eigen::Vector2d(10, 10);
  const cv::Mat img = RenderObservation(cam, pose, white, o, 0);
  EXPECT_EQ(img.at<uint8_t>(240, 320), 220);
  EXPECT_NEAR(img.at<uint8_t>(0, 0), 110.0, 1.0);  // 220 (1 - 0.5) at the farthest corner
}

}  // namespace
}  // namespace activecal

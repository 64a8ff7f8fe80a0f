// Tests for geometry/camera.h: the paper's camera (eqs. 1-5) with the
// paper's radial and OpenCV's 5-coefficient distortion, unprojection, the
// OpenCV conversion (checked against cv::projectPoints) and Ceres Jets.
#include "geometry/camera.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "geometry/rigid3.h"

namespace activecal {
namespace {

// Pixel agreement between two evaluations of the same formula.
constexpr double kPixelTol = 1e-9;
// Normalised-coordinate agreement after an unprojection round trip.
constexpr double kNormalizedTol = 1e-12;
// Relative agreement of a Jet derivative with a central finite difference.
constexpr double kDerivativeRelTol = 1e-6;
constexpr int kTrials = 500;

// The paper's corridor camera: 8 mm lens, 9.9 um x 10 um pixels, S = 1.02.
Camera PaperCamera(double k1 = 0.0, double k2 = 0.0) {
  Camera c;
  c.focal_length = 0.008;
  c.scale_x = 1.02;
  c.pixel_pitch_x = 9.9e-6;
  c.pixel_pitch_y = 1.0e-5;
  c.cx = 320.5;
  c.cy = 240.25;
  c.distortion = {k1, k2, 0.0, 0.0, 0.0};
  c.width = 640;
  c.height = 480;
  return c;
}

Camera OpenCvCamera() {
  Camera c = PaperCamera();
  c.distortion = {-0.28, 0.09, 1.2e-3, -7e-4, -0.015};
  return c;
}

std::vector<Camera> TestCameras() {
  return {PaperCamera(), PaperCamera(-0.2, 0.05), OpenCvCamera()};
}

// A random point in front of the camera, inside the field of view of the
// 640 x 480 image (|x/z| < 0.4, |y/z| < 0.3).
Eigen::Vector3d RandomPointInView(std::mt19937* rng) {
  std::uniform_real_distribution<double> depth(0.5, 10.0), ux(-0.38, 0.38), uy(-0.28, 0.28);
  const double z = depth(*rng);
  return Eigen::Vector3d(ux(*rng) * z, uy(*rng) * z, z);
}

TEST(Camera, ProjectionMatchesHandComputationRadial) {
  const Camera camera = PaperCamera(-0.2, 0.05);
  // p = (0.3, -0.2, 2): (x/z, y/z) = (0.15, -0.1), r^2 = 0.0325,
  // 1 + k1 r^2 + k2 r^4 = 0.9935528125,
  // u = 320.5 + (1.02 * 0.008 / 9.9e-6) * 0.15 * 0.9935528125,
  // v = 240.25 + (0.008 / 1e-5) * (-0.1) * 0.9935528125 = 160.765775.
  Eigen::Vector2d uv;
  ASSERT_TRUE(camera.Project(Eigen::Vector3d(0.3, -0.2, 2.0), &uv));
  EXPECT_NEAR(uv.x(), 443.3392568181818, kPixelTol);
  EXPECT_NEAR(uv.y(), 160.765775, kPixelTol);
  EXPECT_NEAR(camera.fx(), 1.02 * 0.008 / 9.9e-6, 1e-12);
  EXPECT_NEAR(camera.fy(), 800.0, 1e-12);
}

TEST(Camera, ProjectionMatchesHandComputationOpenCv5) {
  Camera camera = PaperCamera(-0.2, 0.05);
  camera.distortion[2] = 0.001;   // p1
  camera.distortion[3] = -0.002;  // p2
  camera.distortion[4] = 0.01;    // k3
  // As above, with radial 1 + k1 r^2 + k2 r^4 + k3 r^6 and the tangential
  // terms 2 p1 x y + p2 (r^2 + 2 x^2), p1 (r^2 + 2 y^2) + 2 p2 x y.
  Eigen::Vector2d uv;
  ASSERT_TRUE(camera.Project(Eigen::Vector3d(0.3, -0.2, 2.0), &uv));
  EXPECT_NEAR(uv.x(), 443.18681441174243, kPixelTol);
  EXPECT_NEAR(uv.y(), 160.8557475375, kPixelTol);
}

TEST(Camera, ProjectionWithoutDistortionIsPinhole) {
  const Camera camera = PaperCamera();
  std::mt19937 rng(11);
  const Eigen::Matrix3d k = CalibrationMatrix(camera);
  EXPECT_EQ(k(0, 1), 0.0);
  EXPECT_EQ(k.row(2), Eigen::RowVector3d(0, 0, 1));
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Vector3d p = RandomPointInView(&rng);
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.Project(p, &uv));
    const Eigen::Vector3d h = k * p;
    EXPECT_LT((uv - h.hnormalized()).norm(), kPixelTol);
  }
}

TEST(Camera, ProjectionFailsBehindTheCamera) {
  const Camera camera = PaperCamera(-0.2, 0.05);
  const Eigen::Vector2d sentinel(-7.0, -7.0);
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.1, 0.2, -1.0), Eigen::Vector3d(0.1, 0.2, 0.0),
        Eigen::Vector3d(0.0, 0.0, -1e-3),
        Eigen::Vector3d(0.0, 0.0, std::numeric_limits<double>::quiet_NaN())}) {
    Eigen::Vector2d uv = sentinel;
    EXPECT_FALSE(camera.Project(p, &uv)) << p.transpose();
    EXPECT_EQ(uv, sentinel);  // left untouched
  }
  // A custom minimum depth.
  Eigen::Vector2d uv;
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(0, 0, 0.05), &uv, 0.1));
  EXPECT_TRUE(camera.Project(Eigen::Vector3d(0, 0, 0.15), &uv, 0.1));
  EXPECT_LT((uv - Eigen::Vector2d(camera.cx, camera.cy)).norm(), kPixelTol);
}

TEST(Camera, UnprojectionRoundTripFromPoints) {
  std::mt19937 rng(12);
  for (const Camera& camera : TestCameras()) {
    for (int i = 0; i < kTrials; ++i) {
      const Eigen::Vector3d p = RandomPointInView(&rng);
      Eigen::Vector2d uv;
      ASSERT_TRUE(camera.Project(p, &uv));
      const auto ray = Unproject(camera, uv);
      ASSERT_TRUE(ray.has_value()) << uv.transpose();
      EXPECT_EQ(ray->z(), 1.0);
      EXPECT_LT((ray->head<2>() - p.head<2>() / p.z()).norm(), kNormalizedTol);
      Eigen::Vector2d again;
      ASSERT_TRUE(camera.Project(*ray, &again));
      EXPECT_LT((again - uv).norm(), kPixelTol);
    }
  }
}

TEST(Camera, UnprojectionRoundTripFromPixels) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-0.5, 639.5), v(-0.5, 479.5);
  for (const Camera& camera : TestCameras()) {
    std::vector<Eigen::Vector2d> pixels = {{-0.5, -0.5}, {639.5, 479.5}, {camera.cx, camera.cy}};
    for (int i = 0; i < kTrials; ++i) pixels.emplace_back(u(rng), v(rng));
    for (const Eigen::Vector2d& uv : pixels) {
      const auto xn = PixelToNormalized(camera, uv);
      ASSERT_TRUE(xn.has_value()) << uv.transpose();
      const Eigen::Vector2d back = camera.NormalizedToPixel(xn->x(), xn->y());
      EXPECT_LT((back - uv).norm(), kPixelTol) << uv.transpose();
    }
  }
}

TEST(Camera, ParameterBlockRoundTrip) {
  const Camera camera = OpenCvCamera();
  double block[kIntrinsicsSize];
  camera.ToParameters(block);
  EXPECT_EQ(block[kFocalLength], camera.focal_length);
  EXPECT_EQ(block[kScaleX], camera.scale_x);
  EXPECT_EQ(block[kCx], camera.cx);
  EXPECT_EQ(block[kCy], camera.cy);
  EXPECT_EQ(block[kK1], camera.distortion[0]);
  EXPECT_EQ(block[kK3], camera.distortion[4]);
  const Camera back =
      Camera::FromParameters(block, camera.pixel_pitch_x, camera.pixel_pitch_y);
  Eigen::Vector2d a, b;
  const Eigen::Vector3d p(0.4, 0.2, 3.0);
  ASSERT_TRUE(camera.Project(p, &a));
  ASSERT_TRUE(back.Project(p, &b));
  EXPECT_EQ(a, b);
}

TEST(Camera, InImage) {
  const Camera camera = PaperCamera();
  EXPECT_TRUE(camera.InImage(Eigen::Vector2d(-0.5, -0.5)));
  EXPECT_TRUE(camera.InImage(Eigen::Vector2d(639.5, 479.5)));
  EXPECT_FALSE(camera.InImage(Eigen::Vector2d(-0.51, 10)));
  EXPECT_FALSE(camera.InImage(Eigen::Vector2d(10, 479.6)));
  EXPECT_FALSE(camera.InImage(Eigen::Vector2d(1, 1), 2.0));
  Camera unknown = camera;
  unknown.width = 0;
  EXPECT_TRUE(unknown.InImage(Eigen::Vector2d(-100, -100)));
}

TEST(Camera, OpenCvConversionRoundTrip) {
  for (const Camera& camera : TestCameras()) {
    const cv::Matx33d k = ToOpenCvCameraMatrix(camera);
    EXPECT_NEAR(k(0, 0), camera.scale_x * camera.focal_length / camera.pixel_pitch_x, 1e-12);
    EXPECT_NEAR(k(1, 1), camera.focal_length / camera.pixel_pitch_y, 1e-12);
    EXPECT_EQ(k(0, 2), camera.cx);
    EXPECT_EQ(k(1, 2), camera.cy);
    EXPECT_EQ(k(0, 1), 0.0);
    EXPECT_EQ(k(2, 2), 1.0);
    const std::vector<double> d = ToOpenCvDistortion(camera);
    ASSERT_EQ(d.size(), 5u);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(d[i], camera.distortion[i]);

    const auto back =
        FromOpenCv(k, d, camera.pixel_pitch_x, camera.pixel_pitch_y, camera.width, camera.height);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->focal_length, camera.focal_length, 1e-15);
    EXPECT_NEAR(back->scale_x, camera.scale_x, 1e-14);
    EXPECT_EQ(back->cx, camera.cx);
    EXPECT_EQ(back->cy, camera.cy);
    EXPECT_EQ(back->width, camera.width);
    EXPECT_EQ(back->height, camera.height);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(back->distortion[i], camera.distortion[i]);
  }
}

TEST(Camera, ProjectionAgreesWithOpenCvProjectPoints) {
  std::mt19937 rng(14);
  for (const Camera& camera : TestCameras()) {
    // A camera_from_world pose, so that the OpenCV rvec/tvec path is used too.
    const Rigid3d camera_from_world =
        Rigid3d::FromAngleAxis(Eigen::Vector3d(0.1, -0.2, 0.05), Eigen::Vector3d(0.2, -0.1, 0.3));
    std::vector<cv::Point3d> object;
    std::vector<Eigen::Vector2d> ours;
    for (int i = 0; i < kTrials; ++i) {
      const Eigen::Vector3d p_camera = RandomPointInView(&rng);
      const Eigen::Vector3d p_world = camera_from_world.Inverse() * p_camera;
      object.emplace_back(p_world.x(), p_world.y(), p_world.z());
      Eigen::Vector2d uv;
      ASSERT_TRUE(camera.Project(camera_from_world * p_world, &uv));
      ours.push_back(uv);
    }
    const Eigen::Vector3d w = camera_from_world.AngleAxis();
    const cv::Vec3d rvec(w.x(), w.y(), w.z());
    const cv::Vec3d tvec(camera_from_world.translation.x(), camera_from_world.translation.y(),
                         camera_from_world.translation.z());
    std::vector<cv::Point2d> theirs;
    cv::projectPoints(object, rvec, tvec, ToOpenCvCameraMatrix(camera), ToOpenCvDistortion(camera),
                      theirs);
    ASSERT_EQ(theirs.size(), ours.size());
    double worst = 0.0;
    for (size_t i = 0; i < ours.size(); ++i) {
      worst = std::max(worst, (ours[i] - Eigen::Vector2d(theirs[i].x, theirs[i].y)).norm());
    }
    EXPECT_LT(worst, kPixelTol);

    // And a camera built from OpenCV's numbers projects the same.
    const auto from_cv = FromOpenCv(ToOpenCvCameraMatrix(camera), ToOpenCvDistortion(camera),
                                    camera.pixel_pitch_x, camera.pixel_pitch_y);
    ASSERT_TRUE(from_cv.has_value());
    for (size_t i = 0; i < ours.size(); ++i) {
      Eigen::Vector2d uv;
      const Eigen::Vector3d p_world(object[i].x, object[i].y, object[i].z);
      ASSERT_TRUE(from_cv->Project(camera_from_world * p_world, &uv));
      EXPECT_LT((uv - Eigen::Vector2d(theirs[i].x, theirs[i].y)).norm(), kPixelTol);
    }
  }
}

TEST(Camera, FromOpenCvAcceptsShortAndLongZeroPaddedVectors) {
  const cv::Matx33d k(800, 0, 320, 0, 780, 240, 0, 0, 1);
  EXPECT_TRUE(FromOpenCv(k, {}, 1.0, 1.0).has_value());
  const auto four = FromOpenCv(k, {0.1, -0.01, 1e-3, 2e-3}, 1.0, 1.0);
  ASSERT_TRUE(four.has_value());
  EXPECT_EQ(four->distortion[3], 2e-3);
  EXPECT_EQ(four->distortion[4], 0.0);
  EXPECT_TRUE(FromOpenCv(k, {0.1, -0.01, 0, 0, 0.001, 0, 0, 0}, 1.0, 1.0).has_value());
  EXPECT_TRUE(FromOpenCv(k, std::vector<double>(14, 0.0), 1.0, 1.0).has_value());
  // Without a pitch (dx = dy = 1) f is in pixels: f = fy, S = fx / fy.
  EXPECT_EQ(four->focal_length, 780.0);
  EXPECT_NEAR(four->scale_x, 800.0 / 780.0, 1e-15);
}

TEST(Camera, FromOpenCvRejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const cv::Matx33d good(800, 0, 320, 0, 780, 240, 0, 0, 1);
  const std::vector<double> d5 = {0.1, -0.01, 0, 0, 0};
  ASSERT_TRUE(FromOpenCv(good, d5, 1e-5, 1e-5).has_value());

  const std::vector<cv::Matx33d> bad_matrices = {
      cv::Matx33d(800, 0.5, 320, 0, 780, 240, 0, 0, 1),   // skew
      cv::Matx33d(800, 0, 320, 0.5, 780, 240, 0, 0, 1),   // lower entry
      cv::Matx33d(-800, 0, 320, 0, 780, 240, 0, 0, 1),    // negative fx
      cv::Matx33d(800, 0, 320, 0, 0, 240, 0, 0, 1),       // zero fy
      cv::Matx33d(800, 0, 320, 0, 780, 240, 0, 0, 2),     // not normalised
      cv::Matx33d(800, 0, 320, 0, 780, 240, 1e-3, 0, 1),  // projective last row
      cv::Matx33d(800, 0, nan, 0, 780, 240, 0, 0, 1),     // NaN centre
      cv::Matx33d(nan, 0, 320, 0, 780, 240, 0, 0, 1),     // NaN focal length
      cv::Matx33d(800, 0, 320, 0, 780, inf, 0, 0, 1),     // infinite centre
  };
  for (const cv::Matx33d& k : bad_matrices) {
    EXPECT_FALSE(FromOpenCv(k, d5, 1e-5, 1e-5).has_value()) << k;
  }
  // Bad pitch.
  EXPECT_FALSE(FromOpenCv(good, d5, 0.0, 1e-5).has_value());
  EXPECT_FALSE(FromOpenCv(good, d5, 1e-5, -1e-5).has_value());
  EXPECT_FALSE(FromOpenCv(good, d5, nan, 1e-5).has_value());
  EXPECT_FALSE(FromOpenCv(good, d5, 1e-5, inf).has_value());
  // Bad distortion vectors: too short, extra non-zero coefficients, NaN.
  EXPECT_FALSE(FromOpenCv(good, {0.1}, 1e-5, 1e-5).has_value());
  EXPECT_FALSE(FromOpenCv(good, {0.1, 0.2, 0.3}, 1e-5, 1e-5).has_value());
  EXPECT_FALSE(FromOpenCv(good, {0.1, -0.01, 0, 0, 0, 0.2, 0, 0}, 1e-5, 1e-5).has_value());
  EXPECT_FALSE(FromOpenCv(good, {nan, 0, 0, 0, 0}, 1e-5, 1e-5).has_value());
  EXPECT_FALSE(FromOpenCv(good, {0, 0, 0, 0, 0, nan, 0, 0}, 1e-5, 1e-5).has_value());
  EXPECT_FALSE(FromOpenCv(good, {0, 0, inf, 0}, 1e-5, 1e-5).has_value());
}

// The camera templated on ceres::Jet: derivatives of the projection with
// respect to the point and to the intrinsics against central differences.
TEST(Camera, JetDerivativesMatchFiniteDifferences) {
  using Jet3 = ceres::Jet<double, 3>;
  using Jet9 = ceres::Jet<double, kIntrinsicsSize>;
  const Camera camera = OpenCvCamera();
  const Eigen::Vector3d p(0.7, -0.45, 2.5);
  Eigen::Vector2d uv0;
  ASSERT_TRUE(camera.Project(p, &uv0));

  auto check = [](double analytic, double numeric, const char* what, int k) {
    EXPECT_NEAR(analytic, numeric, kDerivativeRelTol * std::max(1.0, std::abs(analytic)))
        << what << " " << k;
  };

  // d uv / d p.
  const CameraT<Jet3> jet_camera = camera.Cast<Jet3>();
  Eigen::Matrix<Jet3, 3, 1> p_jet;
  for (int k = 0; k < 3; ++k) p_jet[k] = Jet3(p[k], k);
  Eigen::Matrix<Jet3, 2, 1> uv_jet;
  ASSERT_TRUE(jet_camera.Project(p_jet, &uv_jet));
  EXPECT_NEAR(uv_jet.x().a, uv0.x(), kPixelTol);
  EXPECT_NEAR(uv_jet.y().a, uv0.y(), kPixelTol);
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-6;
    Eigen::Vector3d pp = p, pm = p;
    pp[k] += h;
    pm[k] -= h;
    Eigen::Vector2d up, um;
    ASSERT_TRUE(camera.Project(pp, &up));
    ASSERT_TRUE(camera.Project(pm, &um));
    const Eigen::Vector2d fd = (up - um) / (2.0 * h);
    check(uv_jet.x().v[k], fd.x(), "du/dp", k);
    check(uv_jet.y().v[k], fd.y(), "dv/dp", k);
  }

  // d uv / d intrinsics, through the parameter block layout.
  double block[kIntrinsicsSize];
  camera.ToParameters(block);
  Jet9 block_jet[kIntrinsicsSize];
  for (int k = 0; k < kIntrinsicsSize; ++k) block_jet[k] = Jet9(block[k], k);
  const CameraT<Jet9> param_camera =
      CameraT<Jet9>::FromParameters(block_jet, camera.pixel_pitch_x, camera.pixel_pitch_y);
  Eigen::Matrix<Jet9, 2, 1> uv9;
  ASSERT_TRUE(param_camera.Project(p.cast<Jet9>(), &uv9));
  for (int k = 0; k < kIntrinsicsSize; ++k) {
    // The projection is linear in every intrinsic but the product S f, so a
    // large step costs no truncation error and keeps round-off small.
    const double h = 1e-4 * std::max(1.0, std::abs(block[k]));
    double bp[kIntrinsicsSize], bm[kIntrinsicsSize];
    std::copy(block, block + kIntrinsicsSize, bp);
    std::copy(block, block + kIntrinsicsSize, bm);
    bp[k] += h;
    bm[k] -= h;
    Eigen::Vector2d up, um;
    ASSERT_TRUE(Camera::FromParameters(bp, camera.pixel_pitch_x, camera.pixel_pitch_y)
                    .Project(p, &up));
    ASSERT_TRUE(Camera::FromParameters(bm, camera.pixel_pitch_x, camera.pixel_pitch_y)
                    .Project(p, &um));
    const Eigen::Vector2d fd = (up - um) / (2.0 * h);
    check(uv9.x().v[k], fd.x(), "du/dK", k);
    check(uv9.y().v[k], fd.y(), "dv/dK", k);
  }
  // Hand checks: du/dcx = 1, dv/dcx = 0, du/df = (u - cx) / f.
  EXPECT_NEAR(uv9.x().v[kCx], 1.0, 1e-15);
  EXPECT_NEAR(uv9.y().v[kCx], 0.0, 1e-15);
  EXPECT_NEAR(uv9.x().v[kFocalLength], (uv0.x() - camera.cx) / camera.focal_length, 1e-6);
}

}  // namespace
}  // namespace activecal

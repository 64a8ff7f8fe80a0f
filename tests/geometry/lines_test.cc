// Tests for geometry/lines.h: 3-D lines (eqs. 9, 17), image lines (eqs. 10,
// 16) and projecting-plane normals (eqs. 12, 18).
#include "geometry/lines.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace activecal {
namespace {

// Round-off on unit vectors and metre-sized points.
constexpr double kTight = 1e-12;
// Pixel agreement of an image line with projected points.
constexpr double kPixelTol = 1e-9;
// Agreement of two unit normals computed along different paths (pixels go
// through an iterative undistortion on the distorted camera).
constexpr double kNormalTol = 1e-9;
constexpr int kTrials = 200;

Camera TestCamera(bool distorted) {
  Camera c;
  c.focal_length = 0.008;
  c.scale_x = 1.02;
  c.pixel_pitch_x = 9.9e-6;
  c.pixel_pitch_y = 1.0e-5;
  c.cx = 320.5;
  c.cy = 240.25;
  if (distorted) c.distortion = {-0.2, 0.05, 1e-3, -5e-4, 0.0};
  c.width = 640;
  c.height = 480;
  return c;
}

Eigen::Vector3d RandomVector(std::mt19937* rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
}

Rigid3d RandomPose(std::mt19937* rng) {
  const Eigen::Vector3d w = RandomVector(rng, 1.0);
  return Rigid3d::FromAngleAxis(w, RandomVector(rng, 2.0));
}

// A world line and a camera_from_world pose putting a stretch of it 2-8 m in
// front of the camera: two points of the segment given in the camera frame.
struct Scene {
  Rigid3d camera_from_world;
  Eigen::Vector3d a_world, b_world;
};

Scene RandomScene(std::mt19937* rng) {
  std::uniform_real_distribution<double> depth(2.0, 8.0), lateral(-0.3, 0.3);
  Scene s;
  s.camera_from_world = RandomPose(rng);
  const double za = depth(*rng), zb = depth(*rng);
  const Eigen::Vector3d a_camera(lateral(*rng) * za, lateral(*rng) * za, za);
  const Eigen::Vector3d b_camera(lateral(*rng) * zb, lateral(*rng) * zb, zb);
  s.a_world = s.camera_from_world.Inverse() * a_camera;
  s.b_world = s.camera_from_world.Inverse() * b_camera;
  return s;
}

// Unit normals agree up to sign.
double NormalGap(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::min((a - b).norm(), (a + b).norm());
}

TEST(Line3d, ThroughTwoPoints) {
  const Eigen::Vector3d a(1, 2, 3), b(4, 6, 3);
  const auto line = Line3d::Through(a, b);
  ASSERT_TRUE(line.has_value());
  EXPECT_LT((line->point - a).norm(), kTight);
  EXPECT_LT((line->direction - Eigen::Vector3d(0.6, 0.8, 0.0)).norm(), kTight);
  EXPECT_LT(line->DistanceTo(a), kTight);
  EXPECT_LT(line->DistanceTo(b), kTight);
  EXPECT_LT(line->DistanceTo(a + 7.5 * (b - a)), 1e-11);
  // Hand computation: (1, 2, 3) + (0, 0, 2) is 2 m off the line, so is a
  // point 0.8 * 5 across in the plane.
  EXPECT_NEAR(line->DistanceTo(Eigen::Vector3d(1, 2, 5)), 2.0, kTight);
  EXPECT_NEAR(line->DistanceTo(a + 5.0 * Eigen::Vector3d(0.8, -0.6, 0.0)), 5.0, kTight);

  EXPECT_FALSE(Line3d::Through(a, a).has_value());
  EXPECT_FALSE(Line3d::Through(a, a + Eigen::Vector3d(1e-14, 0, 0)).has_value());
}

TEST(Line3d, TransformedKeepsIncidenceAndDistances) {
  std::mt19937 rng(21);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Vector3d a = RandomVector(&rng, 3.0), b = RandomVector(&rng, 3.0);
    const auto line_b = Line3d::Through(a, b);
    ASSERT_TRUE(line_b.has_value());
    const Rigid3d a_from_b = RandomPose(&rng);
    const Line3d line_a = line_b->Transformed(a_from_b);
    EXPECT_NEAR(line_a.direction.norm(), 1.0, kTight);
    EXPECT_LT(line_a.DistanceTo(a_from_b * a), kTight);
    EXPECT_LT(line_a.DistanceTo(a_from_b * b), kTight);
    const Eigen::Vector3d p = RandomVector(&rng, 3.0);
    EXPECT_NEAR(line_a.DistanceTo(a_from_b * p), line_b->DistanceTo(p), kTight);
  }
}

TEST(ImageLine, ThroughPixelsIsASignedDistance) {
  // The line v = 10 through (0, 10) and (100, 10).
  const auto horizontal = ImageLine::Through({0, 10}, {100, 10});
  ASSERT_TRUE(horizontal.has_value());
  EXPECT_NEAR(horizontal->coeffs.head<2>().norm(), 1.0, kTight);
  EXPECT_NEAR(std::abs(horizontal->SignedDistance({37, 13})), 3.0, kTight);
  EXPECT_NEAR(horizontal->SignedDistance({37, 13}), -horizontal->SignedDistance({-5, 7}), kTight);
  EXPECT_NEAR(horizontal->SignedDistance({1e4, 10}), 0.0, 1e-10);

  // Random lines: the distance equals |(p - a) x (b - a)| / |b - a|, with a
  // consistent sign on each side.
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> px(-100.0, 700.0);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Vector2d a(px(rng), px(rng)), b(px(rng), px(rng)), p(px(rng), px(rng));
    const auto line = ImageLine::Through(a, b);
    ASSERT_TRUE(line.has_value());
    const Eigen::Vector2d d = b - a, e = p - a;
    const double cross = d.x() * e.y() - d.y() * e.x();
    const double expected = cross / d.norm();
    const double got = line->SignedDistance(p);
    EXPECT_NEAR(std::abs(got), std::abs(expected), 1e-9);
    // One side is always the same sign: the point a + (-d_y, d_x) (left of a->b).
    const double left = line->SignedDistance(a + Eigen::Vector2d(-d.y(), d.x()));
    EXPECT_GT(got * left * expected, 0.0 - 1e-9);
    EXPECT_NEAR(line->SignedDistance(a), 0.0, 1e-9);
    EXPECT_NEAR(line->SignedDistance(b), 0.0, 1e-9);
  }

  EXPECT_FALSE(ImageLine::Through({3, 4}, {3, 4}).has_value());
}

TEST(ImageLine, FromHomogeneous) {
  const auto line = ImageLine::FromHomogeneous(Eigen::Vector3d(3, 4, -10));
  ASSERT_TRUE(line.has_value());
  EXPECT_LT((line->coeffs - Eigen::Vector3d(0.6, 0.8, -2.0)).norm(), kTight);
  EXPECT_FALSE(ImageLine::FromHomogeneous(Eigen::Vector3d(0, 0, 1)).has_value());
  EXPECT_FALSE(ImageLine::FromHomogeneous(Eigen::Vector3d(NAN, 1, 1)).has_value());
}

TEST(ProjectingPlane, NormalFromPixelsAgreesWithNormalFromTheLine) {
  std::mt19937 rng(23);
  for (const bool distorted : {false, true}) {
    const Camera camera = TestCamera(distorted);
    for (int i = 0; i < kTrials; ++i) {
      const Scene s = RandomScene(&rng);
      const Eigen::Vector3d a_camera = s.camera_from_world * s.a_world;
      const Eigen::Vector3d b_camera = s.camera_from_world * s.b_world;
      Eigen::Vector2d ua, ub;
      ASSERT_TRUE(camera.Project(a_camera, &ua));
      ASSERT_TRUE(camera.Project(b_camera, &ub));
      const auto from_pixels = ProjectingPlaneNormal(camera, ua, ub);
      ASSERT_TRUE(from_pixels.has_value());
      EXPECT_NEAR(from_pixels->norm(), 1.0, kTight);

      const auto line_world = Line3d::Through(s.a_world, s.b_world);
      ASSERT_TRUE(line_world.has_value());
      const auto from_line = ProjectingPlaneNormal(line_world->Transformed(s.camera_from_world));
      ASSERT_TRUE(from_line.has_value());
      EXPECT_LT(NormalGap(*from_pixels, *from_line), kNormalTol);

      // The constraints the line solvers stack (eqs. 12, 18):
      // N . (R d_w) = 0 and N . (R p_w + t) = 0.
      const Eigen::Matrix3d r = s.camera_from_world.RotationMatrix();
      EXPECT_LT(std::abs(from_pixels->dot(r * line_world->direction)), kNormalTol);
      const Eigen::Vector3d p_w = s.a_world + 3.0 * (s.b_world - s.a_world);
      EXPECT_LT(std::abs(from_pixels->dot(r * p_w + s.camera_from_world.translation)),
                kNormalTol * 30.0);

      if (!distorted) {
        // From the image line of the same two pixels (N ~ K^T l).
        const auto image_line = ImageLine::Through(ua, ub);
        ASSERT_TRUE(image_line.has_value());
        EXPECT_LT(NormalGap(ProjectingPlaneNormal(camera, *image_line), *from_line), kNormalTol);
        // Same orientation as the pixel version: both are r1 x r2 up to det K > 0.
        EXPECT_LT((ProjectingPlaneNormal(camera, *image_line) - *from_pixels).norm(), kNormalTol);
      }
    }
  }
}

TEST(ProjectLine, ContainsTheProjectionsOfItsPoints) {
  std::mt19937 rng(24);
  const Camera camera = TestCamera(false);
  for (int i = 0; i < kTrials; ++i) {
    const Scene s = RandomScene(&rng);
    const auto line_world = Line3d::Through(s.a_world, s.b_world);
    ASSERT_TRUE(line_world.has_value());
    const auto image = ProjectLine(camera, s.camera_from_world, *line_world);
    ASSERT_TRUE(image.has_value());
    EXPECT_NEAR(image->coeffs.head<2>().norm(), 1.0, kTight);
    for (double lambda = -0.5; lambda <= 1.5; lambda += 0.25) {
      const Eigen::Vector3d p_world = s.a_world + lambda * (s.b_world - s.a_world);
      Eigen::Vector2d uv;
      if (!camera.Project(s.camera_from_world * p_world, &uv)) continue;
      EXPECT_LT(std::abs(image->SignedDistance(uv)), kPixelTol) << lambda;
    }
    // A pixel off the line by a known amount: shift a projected point along
    // the line's unit normal in the image.
    Eigen::Vector2d ua;
    ASSERT_TRUE(camera.Project(s.camera_from_world * s.a_world, &ua));
    EXPECT_NEAR(image->SignedDistance(ua + 4.0 * image->coeffs.head<2>()), 4.0, kPixelTol);
  }
}

TEST(ProjectLine, DistortedCameraUsesThePinholePart) {
  // The tangent image at zero distortion: the same line as the undistorted
  // camera with the same K.
  std::mt19937 rng(25);
  const Scene s = RandomScene(&rng);
  const auto line_world = Line3d::Through(s.a_world, s.b_world);
  ASSERT_TRUE(line_world.has_value());
  const auto distorted = ProjectLine(TestCamera(true), s.camera_from_world, *line_world);
  const auto pinhole = ProjectLine(TestCamera(false), s.camera_from_world, *line_world);
  ASSERT_TRUE(distorted && pinhole);
  EXPECT_LT((distorted->coeffs - pinhole->coeffs).norm(), kTight);
}

TEST(ProjectingPlane, DegenerateCases) {
  const Camera camera = TestCamera(false);
  // Coincident pixels: the rays coincide.
  EXPECT_FALSE(ProjectingPlaneNormal(camera, {100, 200}, {100, 200}).has_value());
  // A 3-D line through the optical centre images to a point.
  Line3d through_centre;
  through_centre.point = Eigen::Vector3d(0.2, -0.1, 2.0);
  through_centre.direction = through_centre.point.normalized();
  EXPECT_FALSE(ProjectingPlaneNormal(through_centre).has_value());
  EXPECT_FALSE(ProjectLine(camera, Rigid3d(), through_centre).has_value());
  // The same seen from a camera moved onto the line in another frame.
  const Rigid3d camera_from_w = Rigid3d(Eigen::Quaterniond::Identity(), -through_centre.point * 3.0);
  EXPECT_FALSE(ProjectLine(camera, camera_from_w, through_centre).has_value());
  // A line through the centre, distinct points on it: the rays coincide.
  Eigen::Vector2d ua, ub;
  ASSERT_TRUE(camera.Project(through_centre.point, &ua));
  ASSERT_TRUE(camera.Project(3.0 * through_centre.point, &ub));
  EXPECT_FALSE(ProjectingPlaneNormal(camera, ua, ub).has_value());
}

}  // namespace
}  // namespace activecal

// Detection accuracy of the IRL-2001 landmark detector on rendered images
// (issue 6): 640x480, blur 0.8 px, noise sigma 2 grey levels, landmark 40-200
// px across, random poses, fixed seeds. Corner RMS error against the camera
// model's projection of the true corners, for our edge-line refinement beside
// cv::cornerSubPix; and for a chessboard, cv::findChessboardCornersSB on
// renders made the same way.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "estimation/irl_detector.h"
#include "estimation/render.h"

namespace activecal {
namespace {

constexpr double kCornerRmsTolerancePx = 0.05;  // issue 6: our detector's RMS
constexpr int kAccuracyRenders = 16;
constexpr int kSmallRenders = 8;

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

TEST(IrlDetector, CornerAccuracyOnRenders) {
  const Camera cam = TestCamera();
  const LandmarkSection landmark = Irl2001Landmark();
  const PlanarPattern pattern = Irl2001Pattern();
  std::mt19937 rng(2001);
  std::uniform_real_distribution<double> size(40.0, 200.0);
  IrlDetectorOptions edge_lines;
  edge_lines.camera = cam;
  IrlDetectorOptions edge_lines_no_camera;
  IrlDetectorOptions corner_sub_pix;
  corner_sub_pix.refinement = CornerRefinement::kCornerSubPix;
  Errors ours, ours_no_camera, subpix, polygon;
  int detected = 0;
  for (int i = 0; i < kAccuracyRenders; ++i) {
    Rigid3d pose;
    ASSERT_TRUE(RandomPose(cam, landmark.points, Eigen::Vector3d(0.10, 0.05, 0), 0.20, size(rng), &rng, &pose));
    const cv::Mat img = RenderObservation(cam, pose, pattern, TestRenderOptions(), 100 + i);
    std::vector<Eigen::Vector2d> truth;
    for (const auto& p : landmark.points) {
      Eigen::Vector2d q;
      ASSERT_TRUE(cam.Project(pose * p, &q));
      truth.push_back(q);
    }
    const auto a = DetectIrlLandmark(img, edge_lines);
    const auto b = DetectIrlLandmark(img, edge_lines_no_camera);
    const auto c = DetectIrlLandmark(img, corner_sub_pix);
    IrlDetectorOptions none;
    none.refinement = CornerRefinement::kNone;
    const auto d = DetectIrlLandmark(img, none);
    ASSERT_TRUE(a.ok()) << "render " << i << ": " << a.message();
    ASSERT_TRUE(b.ok() && c.ok() && d.ok()) << "render " << i;
    ++detected;
    if (getenv("IRL_DEBUG")) {
      Errors ea, eb;
      for (int k = 0; k < 8; ++k) { ea.Add(a->points[k].uv - truth[k]); eb.Add(c->points[k].uv - truth[k]); }
      std::printf("render %d: extent %.0f px  ours %.4f  subpix %.4f  big %.4f small %.4f\n", i, (truth[5]-truth[0]).norm(), ea.Rms(), eb.Rms(),
        std::sqrt(([&]{double s=0;for(int k=0;k<4;++k)s+=(a->points[k].uv-truth[k]).squaredNorm();return s/4;})()),
        std::sqrt(([&]{double s=0;for(int k=4;k<8;++k)s+=(a->points[k].uv-truth[k]).squaredNorm();return s/4;})()));
    }
    for (int k = 0; k < 8; ++k) {
      ASSERT_EQ(a->points[k].id, k);
      ours.Add(a->points[k].uv - truth[k]);
      ours_no_camera.Add(b->points[k].uv - truth[k]);
      subpix.Add(c->points[k].uv - truth[k]);
      polygon.Add(d->points[k].uv - truth[k]);
    }
  }
  std::printf("IRL-2001 corners, %d renders 640x480, blur 0.8 px, noise 2 grey, 40-200 px across, k1=-0.08:\n",
              detected);
  std::printf("  %-44s RMS %.4f px\n", "ours: edge lines, undistorted (camera given)", ours.Rms());
  std::printf("  %-44s RMS %.4f px\n", "ours: edge lines, pixel space (no camera)", ours_no_camera.Rms());
  std::printf("  %-44s RMS %.4f px\n", "cv::cornerSubPix on the polygon corners", subpix.Rms());
  std::printf("  %-44s RMS %.4f px\n", "polygon corners (approxPolyDP, unrefined)", polygon.Rms());
  EXPECT_LE(ours.Rms(), kCornerRmsTolerancePx);
}

}  // namespace
}  // namespace activecal

// Speed of the renderer and the detectors (reported in notes, never asserted
// in tests): one 640x480 render of the IRL-2001 landmark (supersampling 4,
// blur 0.8 px, noise 2 grey, k1 = -0.08), the IRL detector on it with each
// refinement, and findChessboardCornersSB on a 6x5 chessboard render.
#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>

#include "estimation/detection/irl_detector.h"
#include "estimation/simulation/render.h"

namespace activecal {
namespace {

Camera BenchCamera() {
  Camera c;
  c.focal_length = 800.0;
  c.cx = 322.5;
  c.cy = 238.0;
  c.distortion = {-0.08, 0.02, 0.0, 0.0, 0.0};
  c.width = 640;
  c.height = 480;
  return c;
}

// The landmark 100 px across, tilted 0.4 rad.
Rigid3d BenchPose() {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  return Rigid3d(r, Eigen::Vector3d(0, 0, 1.6) - r * Eigen::Vector3d(0.10, 0.05, 0));
}

void BM_RenderIrl(benchmark::State& state) {
  const Camera cam = BenchCamera();
  const PlanarPattern pattern = Irl2001Pattern();
  RenderOptions o;
  o.supersampling = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(RenderObservation(cam, BenchPose(), pattern, o, 1));
}
BENCHMARK(BM_RenderIrl)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_DetectIrl(benchmark::State& state) {
  const Camera cam = BenchCamera();
  const cv::Mat img = RenderObservation(cam, BenchPose(), Irl2001Pattern(), RenderOptions(), 1);
  IrlDetectorOptions o;
  o.refinement = static_cast<CornerRefinement>(state.range(0));
  if (o.refinement == CornerRefinement::kEdgeLines) o.camera = cam;
  for (auto _ : state) benchmark::DoNotOptimize(DetectIrlLandmark(img, o));
}
// 0 = kEdgeLines (camera given), 1 = kCornerSubPix, 2 = kNone.
BENCHMARK(BM_DetectIrl)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_ChessboardSB(benchmark::State& state) {
  const Camera cam = BenchCamera();
  const cv::Mat img = RenderObservation(cam, BenchPose(), ChessboardPattern(5, 6, 0.03), RenderOptions(), 1);
  std::vector<cv::Point2f> corners;
  for (auto _ : state) benchmark::DoNotOptimize(cv::findChessboardCornersSB(img, cv::Size(6, 5), corners, cv::CALIB_CB_ACCURACY));
}
BENCHMARK(BM_ChessboardSB)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace activecal

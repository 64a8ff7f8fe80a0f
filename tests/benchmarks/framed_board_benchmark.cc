// Framed and inverted chessboards (estimation/detection/targets.h): the time
// to detect a set of rendered views, ours against what a user runs instead
// on the same images (OpenCV's calibration sample: findChessboardCorners
// with ADAPTIVE_THRESH | NORMALIZE_IMAGE | FAST_CHECK, then cornerSubPix;
// and findChessboardCornersSB), with how many views each finds (counter
// "found"). Reported in notes, never asserted.
//
//   build/bench/framed_board_benchmark
//
// Arg: 0 plain board, 1 black frame around it, 2 inverted contrast. The
// board is 5 x 7 inner corners (symmetric under a half turn), 8 views at
// 960 x 600, blur 0.8 px, noise 2 grey levels.
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "estimation/dataset/target_layout.h"
#include "estimation/detection/targets.h"
#include "estimation/simulation/render.h"

namespace activecal {
namespace {

TargetDescription Board() {
  TargetDescription t;
  t.type = TargetType::kChessboard;
  t.rows = 5;
  t.cols = 7;
  t.square = 0.03;
  return t;
}

std::vector<cv::Mat> Views(int kind) {
  Camera cam;
  cam.focal_length = 900.0;
  cam.cx = 479.5;
  cam.cy = 299.5;
  cam.width = 960;
  cam.height = 600;
  RenderOptions o;
  o.blur_sigma_px = 0.8;
  o.noise_sigma = 2.0;
  const TargetDescription t = Board();
  const Eigen::Vector3d centre(0.5 * (t.cols - 1) * t.square, 0.5 * (t.rows - 1) * t.square, 0.0);
  std::vector<cv::Mat> out;
  for (int v = 0; v < 8; ++v) {
    const double tilt = 0.15 + 0.05 * v, spin = 0.8 * v;
    const Eigen::Matrix3d r = Eigen::AngleAxisd(tilt, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() *
                              Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Rigid3d pose(r, Eigen::Vector3d(0, 0, 0.5 + 0.03 * v) - r * centre);
    const cv::Mat image =
        RenderObservation(cam, pose, ChessboardPattern(t.rows, t.cols, t.square, 1.0, kind == 1 ? 0.5 : 0.0), o, v + 1);
    out.push_back(kind == 2 ? cv::Mat(255 - image) : image);
  }
  return out;
}

void BM_Activecal(benchmark::State& state) {
  const std::vector<cv::Mat> views = Views(static_cast<int>(state.range(0)));
  int found = 0;
  for (auto _ : state) {
    found = 0;
    // As the importer: once an image needed the inverse, the later ones try
    // it first (TargetDetectOptions::chessboard_inverted_first).
    TargetDetectOptions o;
    for (const cv::Mat& v : views) {
      const auto d = DetectTarget(v, Board(), o);
      found += d.ok() ? 1 : 0;
      if (d.ok() && d->detector.find("(inverted image)") != std::string::npos) o.chessboard_inverted_first = true;
    }
  }
  state.counters["found"] = found;
}
BENCHMARK(BM_Activecal)->Arg(0)->Unit(benchmark::kMillisecond);
// The first framed or inverted image pays the classic search's failure.
BENCHMARK(BM_Activecal)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

// Runs `find` on every view per iteration; the counter is the views found.
template <typename Find>
void TimeOpenCv(benchmark::State& state, Find find) {
  const std::vector<cv::Mat> views = Views(static_cast<int>(state.range(0)));
  int found = 0;
  for (auto _ : state) {
    found = 0;
    for (const cv::Mat& v : views) {
      std::vector<cv::Point2f> corners;
      found += find(v, &corners) ? 1 : 0;
    }
  }
  state.counters["found"] = found;
}

void BM_OpenCvClassic(benchmark::State& state) {
  TimeOpenCv(state, [](const cv::Mat& v, std::vector<cv::Point2f>* corners) {
    if (!cv::findChessboardCorners(v, cv::Size(7, 5), *corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK))
      return false;
    cv::cornerSubPix(v, *corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
    return true;
  });
}
// The framed and inverted sets take OpenCV's classic detector minutes: once.
BENCHMARK(BM_OpenCvClassic)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvClassic)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_OpenCvSB(benchmark::State& state) {
  TimeOpenCv(state, [](const cv::Mat& v, std::vector<cv::Point2f>* corners) {
    return cv::findChessboardCornersSB(v, cv::Size(7, 5), *corners, cv::CALIB_CB_ACCURACY | cv::CALIB_CB_NORMALIZE_IMAGE);
  });
}
BENCHMARK(BM_OpenCvSB)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace activecal

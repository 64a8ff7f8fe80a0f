// The chessboard detectors side by side (reported, never asserted): corner
// error against the rendered truth, detection rate and time per image, and
// on the real sets (../shared/datasets/real, when present) each detector's
// corner agreement with findChessboardCornersSB + CALIB_CB_ACCURACY, the
// default until this comparison.
//
// Detectors (the `detector` argument):
//   0  findChessboardCornersSB, CALIB_CB_ACCURACY | CALIB_CB_NORMALIZE_IMAGE
//   1  findChessboardCornersSB, CALIB_CB_NORMALIZE_IMAGE
//   2  findChessboardCorners (adaptive threshold, normalize, fast check) +
//      cornerSubPix winSize 11, as OpenCV's samples/cpp/calibration.cpp
//   3  the same with cornerSubPix winSize 5
//   4  DetectTarget with the library's default options (what the programs run)
//
// Rendered scenes (the `scene` argument), blur and noise as the renderer
// gives them (estimation/simulation/render.h):
//   0  24 x 17 corners at 1920 x 1200, the first views of the hand-eye
//      chessboard scene (tests/estimation/refine/chessboard_scene.h): blur
//      0.8 px, noise 2 grey levels
//   1  the same views, blur 1.5 px, noise 5 grey levels
//   2  6 x 5 corners at 640 x 480 (f 700 px, k1 -0.05), 30 mm squares at
//      0.45-0.8 m, tilted up to 0.6 rad: blur 0.8 px, noise 2
//
// Counters: mean_px and max_px (corner error over every corner found),
// found (fraction of views), ms_per_image (wall time of the detection
// alone, images already decoded; the machine's load shows in it).
//
//   build/bench/chessboard_detector_benchmark
//   build/bench/chessboard_detector_benchmark --benchmark_filter=Real
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "estimation/detection/targets.h"
#include "estimation/simulation/render.h"
#include "tests/estimation/refine/chessboard_scene.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

constexpr int kLargeViews = 4;   // SB with ACCURACY takes about a second each
constexpr int kSmallViews = 12;

const char* const kDetectorNames[] = {"sb_accuracy", "sb", "classic_win11", "classic_win5", "library_default"};

// The corners a detector gives, in OpenCV's order; empty when not found.
std::vector<cv::Point2f> Detect(int detector, const cv::Mat& grey, int rows, int cols) {
  std::vector<cv::Point2f> corners;
  const cv::Size size(cols, rows);
  bool found = false;
  switch (detector) {
    case 0:
      found = cv::findChessboardCornersSB(grey, size, corners, cv::CALIB_CB_ACCURACY | cv::CALIB_CB_NORMALIZE_IMAGE);
      break;
    case 1:
      found = cv::findChessboardCornersSB(grey, size, corners, cv::CALIB_CB_NORMALIZE_IMAGE);
      break;
    case 2:
    case 3: {
      found = cv::findChessboardCorners(
          grey, size, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
      const int win = detector == 2 ? 11 : 5;
      if (found)
        cv::cornerSubPix(grey, corners, cv::Size(win, win), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
      break;
    }
    default: {
      TargetDescription t;
      t.type = TargetType::kChessboard;
      t.rows = rows;
      t.cols = cols;
      t.square = 0.03;
      const auto det = DetectTarget(grey, t);
      if (det.ok())
        for (const auto& p : det->points) corners.emplace_back(p.uv.x(), p.uv.y());
      found = det.ok();
    }
  }
  if (!found || static_cast<int>(corners.size()) != rows * cols) corners.clear();
  return corners;
}

// Per-corner distances between two orderings of the same board, taking
// whichever end the detector started from (OpenCV may start at either).
std::vector<double> CornerDistances(const std::vector<cv::Point2f>& a, const std::vector<Eigen::Vector2d>& b) {
  std::vector<double> fwd, rev;
  double sum_fwd = 0, sum_rev = 0;
  const size_t n = a.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p(a[i].x, a[i].y);
    fwd.push_back((p - b[i]).norm());
    rev.push_back((p - b[n - 1 - i]).norm());
    sum_fwd += fwd.back();
    sum_rev += rev.back();
  }
  return sum_fwd <= sum_rev ? fwd : rev;
}

struct View {
  cv::Mat image;
  std::vector<Eigen::Vector2d> truth;  // OpenCV's corner order: row by row
};

struct RenderedScene {
  int rows = 0, cols = 0;
  std::vector<View> views;
};

RenderedScene LargeScene(double blur, double noise) {
  testing::ChessboardSceneSpec spec;
  spec.views = kLargeViews;
  const testing::ChessboardScene scene = testing::MakeChessboardScene(spec);
  RenderedScene out;
  out.rows = spec.rows;
  out.cols = spec.cols;
  const Camera& cam = scene.truth.camera;
  const PlanarPattern pattern = ChessboardPattern(spec.rows, spec.cols, spec.square_m);
  RenderOptions o;
  o.blur_sigma_px = blur;
  o.noise_sigma = noise;
  for (size_t v = 0; v < scene.world_from_camera.size(); ++v) {
    const Rigid3d camera_from_landmark = scene.world_from_camera[v].Inverse() * scene.dataset.landmark.world_from_landmark;
    View view;
    view.image = RenderObservation(cam, camera_from_landmark, pattern, o, 100 + v);
    for (const Eigen::Vector3d& p : scene.dataset.landmark.points) {
      Eigen::Vector2d uv;
      cam.Project(camera_from_landmark * p, &uv);
      view.truth.push_back(uv);
    }
    out.views.push_back(std::move(view));
  }
  return out;
}

RenderedScene SmallScene() {
  RenderedScene out;
  out.rows = 5;
  out.cols = 6;
  const double square = 0.03;
  Camera cam;
  cam.focal_length = 700.0;
  cam.cx = 321.0;
  cam.cy = 241.0;
  cam.distortion = {-0.05, 0.0, 0.0, 0.0, 0.0};
  cam.width = 640;
  cam.height = 480;
  const PlanarPattern pattern = ChessboardPattern(out.rows, out.cols, square);
  std::vector<Eigen::Vector3d> corners;
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) corners.emplace_back(c * square, r * square, 0.0);
  const Eigen::Vector3d centre(0.5 * (out.cols - 1) * square, 0.5 * (out.rows - 1) * square, 0.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  RenderOptions o;  // blur 0.8 px, noise 2 grey levels
  for (int attempt = 0; attempt < 1000 && static_cast<int>(out.views.size()) < kSmallViews; ++attempt) {
    const double tilt = 0.6 * u01(rng), azimuth = 2 * M_PI * u01(rng), roll = 2 * M_PI * u01(rng);
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0)).toRotationMatrix() *
        Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double distance = 0.45 + 0.35 * u01(rng);
    const Eigen::Vector3d offset(0.06 * (u01(rng) - 0.5), 0.05 * (u01(rng) - 0.5), distance);
    const Rigid3d pose(r, offset - r * centre);
    View view;
    bool inside = true;
    for (const Eigen::Vector3d& p : corners) {
      Eigen::Vector2d uv;
      inside = inside && cam.Project(pose * p, &uv) && cam.InImage(uv, 20.0);
      view.truth.push_back(uv);
    }
    if (!inside) continue;
    view.image = RenderObservation(cam, pose, pattern, o, 200 + out.views.size());
    out.views.push_back(std::move(view));
  }
  return out;
}

const RenderedScene& Scene(int index) {
  static const RenderedScene scenes[] = {LargeScene(0.8, 2.0), LargeScene(1.5, 5.0), SmallScene()};
  return scenes[index];
}

void BM_Rendered(benchmark::State& state) {
  const RenderedScene& scene = Scene(static_cast<int>(state.range(0)));
  const int detector = static_cast<int>(state.range(1));
  state.SetLabel(kDetectorNames[detector]);
  double sum = 0, max = 0, seconds = 0;
  int corners = 0, found = 0;
  for (auto _ : state) {
    sum = max = seconds = 0;
    corners = found = 0;
    for (const View& v : scene.views) {
      const auto start = std::chrono::steady_clock::now();
      const std::vector<cv::Point2f> c = Detect(detector, v.image, scene.rows, scene.cols);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (c.empty()) continue;
      ++found;
      for (double d : CornerDistances(c, v.truth)) {
        sum += d;
        max = std::max(max, d);
        ++corners;
      }
    }
  }
  state.counters["mean_px"] = corners > 0 ? sum / corners : NAN;
  state.counters["max_px"] = corners > 0 ? max : NAN;
  state.counters["found"] = static_cast<double>(found) / scene.views.size();
  state.counters["ms_per_image"] = 1e3 * seconds / scene.views.size();
}
BENCHMARK(BM_Rendered)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2, 3, 4}})
    ->ArgNames({"scene", "detector"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// --- Real sets: agreement with SB + ACCURACY -------------------------------

struct RealSet {
  std::string name;
  int rows = 0, cols = 0;
  std::vector<cv::Mat> images;
};

RealSet LoadReal(int index) {
  RealSet set;
  const std::string root = ACTIVECAL_SOURCE_DIR "/../shared/datasets/real/";
  std::vector<std::string> files;
  if (index == 0) {  // OpenCV's left*.jpg (ViSP's copy): 9 x 6 inner corners
    set.name = "visp_chessboard";
    set.rows = 6;
    set.cols = 9;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(root + "visp_intrinsic/chessboard", ec))
      if (e.path().extension() == ".jpg") files.push_back(e.path().string());
  } else {  // Tabb's Dataset 1: 8 x 6 inner corners, the first 12 images
    set.name = "tabb";
    set.rows = 6;
    set.cols = 8;
    for (int i = 0; i < 12; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "image%02d.png", i);
      files.push_back(root + "tabb_rwhec_dataset1/" + name);
    }
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    cv::Mat m = cv::imread(f, cv::IMREAD_GRAYSCALE);
    if (!m.empty()) set.images.push_back(m);
  }
  return set;
}

const RealSet& Real(int index) {
  static const RealSet sets[] = {LoadReal(0), LoadReal(1)};
  return sets[index];
}

void BM_RealAgreement(benchmark::State& state) {
  const RealSet& set = Real(static_cast<int>(state.range(0)));
  const int detector = static_cast<int>(state.range(1));
  state.SetLabel(set.name + " " + kDetectorNames[detector]);
  if (set.images.empty()) {
    state.SkipWithError("no images (../shared/datasets/real not here)");
    return;
  }
  double sum = 0, max = 0, seconds = 0;
  int corners = 0, found = 0, both = 0;
  for (auto _ : state) {
    sum = max = seconds = 0;
    corners = found = both = 0;
    for (const cv::Mat& image : set.images) {
      const std::vector<cv::Point2f> ref = Detect(0, image, set.rows, set.cols);
      const auto start = std::chrono::steady_clock::now();
      const std::vector<cv::Point2f> c = Detect(detector, image, set.rows, set.cols);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!c.empty()) ++found;
      if (c.empty() || ref.empty()) continue;
      ++both;
      std::vector<Eigen::Vector2d> r;
      for (const cv::Point2f& p : ref) r.emplace_back(p.x, p.y);
      for (double d : CornerDistances(c, r)) {
        sum += d;
        max = std::max(max, d);
        ++corners;
      }
    }
  }
  state.counters["mean_px"] = corners > 0 ? sum / corners : NAN;
  state.counters["max_px"] = corners > 0 ? max : NAN;
  state.counters["found"] = static_cast<double>(found) / set.images.size();
  state.counters["compared"] = both;
  state.counters["ms_per_image"] = 1e3 * seconds / set.images.size();
}
BENCHMARK(BM_RealAgreement)
    ->ArgsProduct({{0, 1}, {1, 2, 3, 4}})
    ->ArgNames({"set", "detector"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace activecal

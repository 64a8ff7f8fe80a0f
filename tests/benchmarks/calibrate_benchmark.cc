// The whole calibration beside OpenCV's own pipeline, as a user runs them,
// on the same data, in the same run (reported, never asserted):
//
//  - corners given: the 28-view, 24 x 17-corner hand-eye chessboard scene
//    (tests/estimation/refine/chessboard_scene.h, 0.2 px noise) written as
//    a dataset; `activecal_calibrate --dataset=DIR --out=FILE --free=distortion`
//    (the whole program: read, closed form, seeds, refinement, covariance,
//    result files) against cv::calibrateCamera (5 coefficients) +
//    cv::calibrateHandEye (Tsai) on the same corners in memory;
//  - from images: the same scene rendered (1920 x 1200 PNG, blur 0.8 px,
//    noise 2 grey levels), `activecal_calibrate` with no detection cache
//    against OpenCV's cv::imread + findChessboardCorners + cornerSubPix
//    (winSize 11, as samples/cpp/calibration.cpp) + the same calibration.
//    OpenCV's pipeline runs in a fresh process, as a user's program would
//    and as ours does (this benchmark run again with --opencv_pipeline=DIR,
//    timed from its first imread, its start-up not counted): in this
//    process its time depends on what ran before it (after the corners-given
//    benchmark the allocator already holds image-sized blocks, and it is
//    30 % faster than alone). Its in-process time is reported too
//    (opencv_inprocess_s, ratio_inprocess).
//
// Counters: both wall times (s, means over the iterations), their ratio
// activecal / OpenCV, and each method's errors against the truth: hand-eye
// translation (mm) and rotation (deg), f (px). The program is ACTIVECAL_CALIBRATE (default build/bin/
// activecal_calibrate beside this benchmark's build/bench/), so an older
// build can be timed on the same scene. The scene is written once to
// $TMPDIR/activecal_bench_chessboard{,_images}.
//
//   build/bench/calibrate_benchmark
//   build/bench/calibrate_benchmark --opencv_pipeline=DIR   (the baseline alone)
//   ACTIVECAL_CALIBRATE=/path/to/old/activecal_calibrate build/bench/calibrate_benchmark
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/simulation/render_dataset.h"
#include "tests/estimation/refine/chessboard_scene.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

std::string Program() {
  if (const char* env = std::getenv("ACTIVECAL_CALIBRATE")) return env;
  return ACTIVECAL_BIN_DIR "/activecal_calibrate";
}

std::string TempDir() {
  const char* env = std::getenv("TMPDIR");
  return env != nullptr && *env != '\0' ? env : "/tmp";
}

const testing::ChessboardScene& Scene() {
  static const testing::ChessboardScene scene = testing::MakeChessboardScene({});
  return scene;
}

// The scene as a user's dataset folder (features given, or images only).
std::string SceneDir(bool images) {
  const std::string dir = TempDir() + (images ? "/activecal_bench_chessboard_images" : "/activecal_bench_chessboard");
  if (fs::exists(dir + "/dataset.yaml")) return dir;
  fs::create_directories(dir);
  Simulation sim;
  sim.dataset = Scene().dataset;
  sim.truth = Scene().truth;
  sim.world_from_camera = Scene().world_from_camera;
  if (images) {
    auto rendered = RenderDatasetImages(&sim, dir, DatasetRenderOptions(), 1);
    if (!rendered.ok()) {
      std::fprintf(stderr, "render: %s\n", rendered.message().c_str());
      std::abort();
    }
  }
  for (const Status& s : {WriteDataset(sim.dataset, dir), WriteGroundTruth(sim.truth, dir)}) {
    if (!s.ok()) {
      std::fprintf(stderr, "%s: %s\n", dir.c_str(), s.message().c_str());
      std::abort();
    }
  }
  return dir;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Errors {
  double hand_eye_mm = NAN, hand_eye_deg = NAN, focal_px = NAN;
};

Errors HandEyeErrors(const Rigid3d& hand_from_camera, double focal_px) {
  const GroundTruth& t = Scene().truth;
  Errors e;
  e.hand_eye_mm = 1e3 * (hand_from_camera.translation - t.hand_from_camera.translation).norm();
  e.hand_eye_deg = RotationAngleBetween(hand_from_camera.rotation, t.hand_from_camera.rotation) * 180.0 / M_PI;
  e.focal_px = focal_px - t.camera.focal_length;
  return e;
}

// Runs the program; its result's refined hand-eye and f against the truth.
StatusOr<Errors> RunActivecal(const std::string& dir, double* seconds) {
  const std::string out = TempDir() + "/activecal_bench_result.yaml";
  fs::remove(fs::path(dir) / "detections.json");
  fs::remove(TempDir() + "/detections.json");
  const std::string command = Program() + " --dataset=" + dir + " --out=" + out + " --free=distortion >/dev/null";
  const auto start = std::chrono::steady_clock::now();
  const int rc = std::system(command.c_str());
  *seconds = Seconds(start);
  if (rc != 0) return Status::Error(command + ": exit status " + std::to_string(rc));
  const YAML::Node refined = YAML::LoadFile(out)["refined"];
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = refined["hand_from_camera"]["rotation"][i][j].as<double>();
  Eigen::Vector3d t;
  for (int i = 0; i < 3; ++i) t(i) = refined["hand_from_camera"]["translation"][i].as<double>();
  return HandEyeErrors(Rigid3d(r, t), refined["camera"]["focal_length"].as<double>());
}

// cv::calibrateCamera then cv::calibrateHandEye on per-view corners.
StatusOr<Errors> OpenCvCalibration(const std::vector<std::vector<cv::Point2f>>& corners) {
  const Dataset& d = Scene().dataset;
  std::vector<std::vector<cv::Point3f>> object(corners.size());
  for (auto& o : object)
    for (const Eigen::Vector3d& p : d.landmark.points) o.emplace_back(p.x(), p.y(), p.z());
  cv::Mat k, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::calibrateCamera(object, corners, cv::Size(d.camera.width, d.camera.height), k, dist, rvecs, tvecs);
  std::vector<cv::Mat> r_gripper2base, t_gripper2base, r_target2cam, t_target2cam;
  for (size_t i = 0; i < corners.size(); ++i) {
    const Rigid3d& b = *d.observations[i].base_from_hand;
    cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F), rc;
    const Eigen::Matrix3d m = b.RotationMatrix();
    for (int a = 0; a < 3; ++a) {
      t.at<double>(a) = b.translation(a);
      for (int c = 0; c < 3; ++c) r.at<double>(a, c) = m(a, c);
    }
    r_gripper2base.push_back(r);
    t_gripper2base.push_back(t);
    cv::Rodrigues(rvecs[i], rc);
    r_target2cam.push_back(rc);
    t_target2cam.push_back(tvecs[i]);
  }
  cv::Mat r_cam2gripper, t_cam2gripper;
  cv::calibrateHandEye(r_gripper2base, t_gripper2base, r_target2cam, t_target2cam, r_cam2gripper, t_cam2gripper);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  for (int a = 0; a < 3; ++a) {
    t(a) = t_cam2gripper.at<double>(a);
    for (int c = 0; c < 3; ++c) r(a, c) = r_cam2gripper.at<double>(a, c);
  }
  return HandEyeErrors(Rigid3d(r, t), k.at<double>(1, 1));
}

void Report(benchmark::State& state, double ours_s, const Errors& ours, double opencv_s, const Errors& opencv) {
  state.counters["activecal_s"] = ours_s;
  state.counters["opencv_s"] = opencv_s;
  state.counters["ratio"] = ours_s / opencv_s;
  state.counters["ours_he_mm"] = ours.hand_eye_mm;
  state.counters["ours_he_deg"] = ours.hand_eye_deg;
  state.counters["ours_f_px"] = ours.focal_px;
  state.counters["cv_he_mm"] = opencv.hand_eye_mm;
  state.counters["cv_he_deg"] = opencv.hand_eye_deg;
  state.counters["cv_f_px"] = opencv.focal_px;
}

void BM_CornersGiven(benchmark::State& state) {
  const std::string dir = SceneDir(false);
  std::vector<std::vector<cv::Point2f>> corners;
  for (const Observation& o : Scene().dataset.observations) {
    corners.emplace_back();
    for (const PointObservation& p : o.points) corners.back().emplace_back(p.uv.x(), p.uv.y());
  }
  double ours_s = 0, opencv_s = 0;
  Errors ours, opencv;
  for (auto _ : state) {
    double seconds = 0.0;
    auto ran = RunActivecal(dir, &seconds);
    if (!ran.ok()) {
      state.SkipWithError(ran.message().c_str());
      return;
    }
    ours = *ran;
    ours_s += seconds / static_cast<double>(state.max_iterations);
    state.SetIterationTime(seconds);
    const auto start = std::chrono::steady_clock::now();
    opencv = *OpenCvCalibration(corners);
    opencv_s += Seconds(start) / static_cast<double>(state.max_iterations);
  }
  Report(state, ours_s, ours, opencv_s, opencv);
}
BENCHMARK(BM_CornersGiven)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

// OpenCV's detect + calibrate pipeline on the images of the dataset in
// `dir`, timed from the first imread to the hand-eye.
StatusOr<Errors> OpenCvPipeline(const std::string& dir, double* seconds) {
  auto dataset = ReadDataset(dir);
  if (!dataset.ok()) return dataset.status();
  const cv::Size pattern(Scene().dataset.landmark.target->cols, Scene().dataset.landmark.target->rows);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::vector<cv::Point2f>> corners;
  for (const Observation& o : dataset->observations) {
    const cv::Mat grey = cv::imread((fs::path(dir) / o.image).string(), cv::IMREAD_GRAYSCALE);
    std::vector<cv::Point2f> c;
    if (!cv::findChessboardCorners(grey, pattern, c, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      return Status::Error("OpenCV found no board in " + o.image);
    }
    cv::cornerSubPix(grey, c, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
    corners.push_back(std::move(c));
  }
  auto errors = OpenCvCalibration(corners);
  *seconds = Seconds(start);
  return errors;
}

// The same in a fresh process: this program with --opencv_pipeline=DIR,
// which prints "seconds he_mm he_deg f_px".
StatusOr<Errors> OpenCvPipelineProcess(const std::string& dir, double* seconds) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return Status::Error("/proc/self/exe: " + ec.message());
  const std::string command = self.string() + " --opencv_pipeline=" + dir;
  FILE* child = popen(command.c_str(), "r");
  if (child == nullptr) return Status::Error(command + ": cannot start");
  Errors e;
  const int read = std::fscanf(child, "%lf %lf %lf %lf", seconds, &e.hand_eye_mm, &e.hand_eye_deg, &e.focal_px);
  const int rc = pclose(child);
  if (read != 4 || rc != 0) return Status::Error(command + ": failed (exit status " + std::to_string(rc) + ")");
  return e;
}

void BM_FromImages(benchmark::State& state) {
  const std::string dir = SceneDir(true);
  double ours_s = 0, opencv_s = 0, inprocess_s = 0;
  Errors ours, opencv;
  const double n = static_cast<double>(state.max_iterations);
  for (auto _ : state) {
    double seconds = 0.0, baseline_s = 0.0, in_s = 0.0;
    auto ran = RunActivecal(dir, &seconds);
    if (!ran.ok()) {
      state.SkipWithError(ran.message().c_str());
      return;
    }
    ours = *ran;
    auto baseline = OpenCvPipelineProcess(dir, &baseline_s);
    auto inprocess = OpenCvPipeline(dir, &in_s);
    if (!baseline.ok() || !inprocess.ok()) {
      state.SkipWithError((baseline.ok() ? inprocess : baseline).message().c_str());
      return;
    }
    opencv = *baseline;
    ours_s += seconds / n;
    opencv_s += baseline_s / n;
    inprocess_s += in_s / n;
    state.SetIterationTime(seconds);
  }
  Report(state, ours_s, ours, opencv_s, opencv);
  state.counters["opencv_inprocess_s"] = inprocess_s;
  state.counters["ratio_inprocess"] = ours_s / inprocess_s;
}
BENCHMARK(BM_FromImages)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  const std::string flag = "--opencv_pipeline=";
  if (argc == 2 && std::string(argv[1]).rfind(flag, 0) == 0) {
    double seconds = 0.0;
    const auto e = activecal::OpenCvPipeline(std::string(argv[1]).substr(flag.size()), &seconds);
    if (!e.ok()) {
      std::fprintf(stderr, "%s\n", e.message().c_str());
      return 1;
    }
    std::printf("%.6f %.9g %.9g %.9g\n", seconds, e->hand_eye_mm, e->hand_eye_deg, e->focal_px);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

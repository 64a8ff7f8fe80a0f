// Reading a ROS 1 bag's image topic (estimation/recording/bag_import.h
// ExtractStillFrames): recordings of 15 and 60 s, a 640 x 480 mono8 camera at
// 30 Hz (9.2 MB/s of images) with /tf, camera_info and joint_states at
// 100 Hz, written by Debian's rosbag library, uncompressed and with LZ4
// chunks. The hand stops for 1 s every 4 s, so one frame in 120 is kept and
// written (PNG); the time offset is not estimated, so no other frame is
// decoded: the rate is the container's reading, the images' stamps and the
// /tf lookups. bytes_per_second counts the whole bag file; the file is in
// the page cache (just written), as when a bag is read a second time.
// Rates are of wall-clock time. peak_rss_growth_MiB: how far the resident memory of a child process that
// reads the bag grows (ru_maxrss against its size when it starts), which
// must not grow with the recording's length. What a user would run instead,
// a python3-rosbag loop over the same topics, is timed on the same files by
// tests/benchmarks/rosbag_python_reference.py. ROS 2 .db3 and MCAP files of
// the same camera and /tf (tests/benchmarks/make_ros2_benchmark_bags.py)
// are read by BM_ReadRecording when $ACTIVECAL_BENCH_RECORDINGS names them.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "estimation/recording/bag_import.h"
#include "tests/estimation/recording/ros1_bag_writer.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

// $ACTIVECAL_BAG_BENCH_DIR (kept, for tests/benchmarks/rosbag_python_reference.py)
// or a new temporary folder.
std::string Folder() {
  static const std::string dir = [] {
    if (const char* given = std::getenv("ACTIVECAL_BAG_BENCH_DIR")) {
      fs::create_directories(given);
      return std::string(given);
    }
    std::string templ = (fs::temp_directory_path() / "activecal_bag_bench_XXXXXX").string();
    return std::string(mkdtemp(templ.data()));
  }();
  return dir;
}

// The bag of `seconds` (written once per length and compression).
std::string Bag(int seconds, bool lz4) {
  static std::map<std::pair<int, bool>, std::string> bags;
  auto& path = bags[{seconds, lz4}];
  if (!path.empty()) return path;
  testing::RecordedRobot r;
  r.camera.focal_length = 500.0;
  r.camera.cx = 320.0;
  r.camera.cy = 240.0;
  r.still_s = 1.0;
  r.move_s = 3.0;
  r.camera_hz = 30.0;
  const int views = seconds / 4 + 1;
  for (int k = 0; k < views; ++k) {
    cv::Mat image(480, 640, CV_8UC1);
    cv::randu(image, 0, 255);
    r.views.push_back(image);
    r.png.push_back({});
    r.base_from_hand.push_back(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ())),
                                       Eigen::Vector3d(0.4, 0.02 * k, 0.3)));
  }
  path = Folder() + "/recording_" + std::to_string(seconds) + (lz4 ? "_lz4" : "") + ".bag";
  testing::WriteRos1Bag(r, path, lz4 ? rosbag::compression::LZ4 : rosbag::compression::Uncompressed);
  return path;
}

BagImportOptions Options(const std::string& bag) {
  BagImportOptions o;
  o.bag = bag;
  o.image_topic = "/camera/image_raw";
  o.camera_info_topic = "/camera/camera_info";
  o.base_frame = "base_link";
  o.hand_frame = "tool0";
  return o;
}

long ResidentKiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

// The peak growth of a child's resident memory while it reads the bag.
double PeakRssGrowthMiB(const BagImportOptions& options, const std::string& frames) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return -1.0;
  const pid_t pid = fork();
  if (pid == 0) {
    close(pipe_fds[0]);
    const long start = ResidentKiB();
    const auto extracted = ExtractStillFrames(options, frames);
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const long growth = extracted.ok() ? usage.ru_maxrss - start : -1;
    if (write(pipe_fds[1], &growth, sizeof(growth)) != sizeof(growth)) _exit(1);
    _exit(0);
  }
  close(pipe_fds[1]);
  long growth = -1;
  if (read(pipe_fds[0], &growth, sizeof(growth)) != sizeof(growth)) growth = -1;
  close(pipe_fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return growth / 1024.0;
}

void BM_ReadBag(benchmark::State& state) {
  const int seconds = static_cast<int>(state.range(0));
  const bool lz4 = state.range(1) != 0;
  const std::string bag = Bag(seconds, lz4);
  const std::string frames = Folder() + "/frames_" + std::to_string(seconds) + (lz4 ? "_lz4" : "");
  fs::create_directories(frames);
  int kept = 0, images = 0;
  for (auto _ : state) {
    const auto extracted = ExtractStillFrames(Options(bag), frames);
    if (!extracted.ok()) {
      state.SkipWithError(extracted.message().c_str());
      return;
    }
    kept = extracted->kept;
    images = static_cast<int>(extracted->frames.size());
  }
  const double size = static_cast<double>(fs::file_size(bag));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
  state.counters["bag_MB"] = size / 1e6;
  state.counters["images"] = images;
  state.counters["kept"] = kept;
  state.counters["peak_rss_growth_MiB"] = PeakRssGrowthMiB(Options(bag), frames);
}
BENCHMARK(BM_ReadBag)
    ->Args({15, 0})
    ->Args({60, 0})
    ->Args({15, 1})
    ->Args({60, 1})
    ->ArgNames({"seconds", "lz4"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

// ROS 2 recordings (.db3, MCAP) written by make_ros2_benchmark_bags.py,
// named by $ACTIVECAL_BENCH_RECORDINGS (paths separated by ':'): the same
// camera and /tf, one benchmark each; none when it is unset.
void BM_ReadRecording(benchmark::State& state, const std::string& path) {
  BagImportOptions o = Options(path);
  o.camera_info_topic.clear();
  const std::string frames = Folder() + "/frames_" + fs::path(path).filename().string();
  fs::create_directories(frames);
  int kept = 0, images = 0;
  for (auto _ : state) {
    const auto extracted = ExtractStillFrames(o, frames);
    if (!extracted.ok()) {
      state.SkipWithError(extracted.message().c_str());
      return;
    }
    kept = extracted->kept;
    images = static_cast<int>(extracted->frames.size());
  }
  const double size = static_cast<double>(fs::file_size(path));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
  state.counters["bag_MB"] = size / 1e6;
  state.counters["images"] = images;
  state.counters["kept"] = kept;
  state.counters["peak_rss_growth_MiB"] = PeakRssGrowthMiB(o, frames);
}

const int kRecordings = [] {
  const char* list = std::getenv("ACTIVECAL_BENCH_RECORDINGS");
  int n = 0;
  for (std::string rest = list ? list : ""; !rest.empty(); ++n) {
    const size_t colon = rest.find(':');
    const std::string path = rest.substr(0, colon);
    rest = colon == std::string::npos ? "" : rest.substr(colon + 1);
    benchmark::RegisterBenchmark(("BM_ReadRecording/" + fs::path(path).filename().string()).c_str(),
                                 [path](benchmark::State& state) { BM_ReadRecording(state, path); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->MinTime(2.0);
  }
  return n;
}();

}  // namespace
}  // namespace activecal

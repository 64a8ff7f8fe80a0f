// SIGTERM during each program's longest step: the program ends at once
// (exit 128 + SIGTERM, one line), writing nothing. Every program's long
// loops poll the stop predicate (apps/common/interrupt.h): the solver per
// iteration, the planner between draws and ranking batches, the experiments
// between trials and policy steps, the renderer every 16 rows, the importer
// and the detector per image. The latency (signal to exit) is printed for
// the record; the test fails only past kHangSeconds, a hang rather than a
// slow machine (timings are measured, not asserted).
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

const std::string kCorridor = ACTIVECAL_SOURCE_DIR "/datasets/scenarios/corridor.yaml";
constexpr auto kStartTimeout = std::chrono::milliseconds(60000);  // start-up under ASan is slow
constexpr double kHangSeconds = 30.0;

struct LatencyCase {
  std::string name, program;
  // The arguments given the shared fixtures' folder and the output folder.
  std::string (*args)(const std::string& fixtures, const std::string& out);
  // From the handler's installation to the longest step.
  std::chrono::milliseconds delay;
  bool catches = true;  // false: the default disposition ends it (writes nothing anyway)
};

// A 9 x 6 inner-corner chessboard of 40 px squares on a 640 x 480 image.
cv::Mat Board(int view) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(200));
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 10; ++c) {
      if ((r + c) % 2) continue;
      const cv::Point corner(120 + c * 40 + view % 5, 100 + r * 40 + view % 3);
      cv::rectangle(image, cv::Rect(corner, cv::Size(40, 40)), cv::Scalar(30), cv::FILLED);
    }
  }
  return image;
}

class SigtermLatency : public ::testing::TestWithParam<LatencyCase> {
 public:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("activecal_latency");
    // A feature dataset of 6 stations x 6 postures (the planner), one of 6 x
    // 48 (the calibration: about 1 s; the 6 x 6 one calibrates in 0.2 s,
    // before the signal, and 6 x 24 in 0.6 s, close to it), an image
    // dataset (the detector), a chessboard folder (the importer).
    Result a = RunProgram("activecal_simulate", "--scenario=" + Quote(kCorridor) + " --postures=6 --seed=5 --out=" +
                                                    Quote(tmp_->Sub("features")));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    Result l = RunProgram("activecal_simulate", "--scenario=" + Quote(kCorridor) + " --postures=48 --seed=5 --out=" +
                                                    Quote(tmp_->Sub("features_long")));
    ASSERT_EQ(l.exit_code, 0) << l.err;
    Result b = RunProgram("activecal_simulate", "--scenario=" + Quote(kCorridor) +
                                                    " --postures=8 --seed=6 --render --out=" + Quote(tmp_->Sub("images")));
    ASSERT_EQ(b.exit_code, 0) << b.err;
    fs::create_directories(tmp_->Sub("chessboard"));
    for (int i = 1; i <= 300; ++i) {
      cv::imwrite(tmp_->Sub("chessboard") + "/chessboard-" + std::to_string(i) + ".jpg", Board(i));
    }
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  static TempDir* tmp_;
};
TempDir* SigtermLatency::tmp_ = nullptr;

std::vector<LatencyCase> Cases() {
  using std::chrono::milliseconds;
  return {
      {"CalibrateSolving", "activecal_calibrate",
       [](const std::string& f, const std::string& out) {
         return "--dataset=" + Quote(f + "/features_long") + " --out=" + Quote(out + "/result.yaml");
       },
       milliseconds(300)},
      {"CalibrateDetecting", "activecal_calibrate",
       [](const std::string& f, const std::string& out) {
         return "--dataset=" + Quote(f + "/images") + " --out=" + Quote(out + "/result.yaml") +
                " --report=" + Quote(out + "/report");
       },
       milliseconds(300)},
      {"PlanRanking", "activecal_plan",
       [](const std::string& f, const std::string& out) {
         return "--dataset=" + Quote(f + "/features") + " --station=0 --candidates=100000 --out=" +
                Quote(out + "/plan.yaml");
       },
       milliseconds(3000)},
      {"ExperimentTrials", "activecal_experiment",
       [](const std::string&, const std::string& out) {
         return "--scenario=" + Quote(kCorridor) + " --trials=100000 --methods=closed_form,refined --crlb=false --quiet --out=" +
                Quote(out + "/exp");
       },
       milliseconds(1500)},
      {"ExperimentPosturePolicies", "activecal_experiment",
       [](const std::string&, const std::string& out) {
         return "--scenario=" + Quote(kCorridor) + " --trials=1000 --postures_policy=planned,random --quiet --out=" +
                Quote(out + "/exp");
       },
       milliseconds(1500)},
      {"SimulateRendering", "activecal_simulate",
       [](const std::string&, const std::string& out) {
         return "--scenario=" + Quote(kCorridor) + " --postures=100 --render --out=" + Quote(out + "/sim");
       },
       milliseconds(1500)},
      {"ImportDetecting", "activecal_import",
       [](const std::string& f, const std::string& out) {
         return "--source=visp_chessboard --input=" + Quote(f + "/chessboard") + " --out=" + Quote(out + "/imp");
       },
       // The 300 images' import took about 1 s under ctest -j2 and once
       // ended before a signal at 1 s.
       milliseconds(300)},
      {"CheckReading", "activecal_check",
       [](const std::string& f, const std::string&) { return "--dataset=" + Quote(f + "/images"); },
       milliseconds(0), false},
  };
}

void PrintTo(const LatencyCase& c, std::ostream* os) { *os << c.name; }

TEST_P(SigtermLatency, EndsAtOnceWritingNothing) {
  const LatencyCase& c = GetParam();
  TempDir out("activecal_latency_out");
  Background run(c.program, c.args(tmp_->path(), out.path()));
  if (c.catches) {
    ASSERT_TRUE(run.WaitUntilCatching(SIGTERM, kStartTimeout)) << "the program never installed its handler";
  }
  std::this_thread::sleep_for(c.delay);
  if (!run.Running()) {
    const Result r = run.Wait();
    std::printf("%-26s note: the run ended before the signal (exit %d)\n", c.name.c_str(), r.exit_code);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  run.Signal(SIGTERM);
  // Wait() blocks: a hang past ctest's timeout fails the suite.
  const Result r = run.Wait();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%-26s %-22s SIGTERM latency %.3f s (exit %d%s)\n", c.name.c_str(), c.program.c_str(), seconds,
              r.exit_code, r.signaled ? ", by the signal" : "");
  EXPECT_LT(seconds, kHangSeconds);
  if (c.catches) {
    EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal;
    EXPECT_EQ(r.exit_code, 128 + SIGTERM) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "expected one stderr line, got:\n" << r.err;
    EXPECT_NE(r.err.find(c.program + ": interrupted"), std::string::npos) << r.err;
  } else {
    EXPECT_TRUE((r.signaled && r.signal == SIGTERM) || r.exit_code == 128 + SIGTERM) << r.err;
  }
  EXPECT_TRUE(ListTree(out.path()).empty()) << ListTree(out.path()).front();
}

INSTANTIATE_TEST_SUITE_P(Programs, SigtermLatency, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<LatencyCase>& info) { return info.param.name; });

}  // namespace
}  // namespace activecal::apptest

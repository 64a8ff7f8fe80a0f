// A run interrupted by SIGINT or SIGTERM leaves the previous result
// or none, never half of one. activecal_calibrate (and activecal_experiment, activecal_plan)
// catch both signals (apps/common/interrupt.h), stop the solver at its next
// iteration, print one line and exit 128 + signal without writing.
#include <signal.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

const std::string kCorridor = ACTIVECAL_SOURCE_DIR "/datasets/scenarios/corridor.yaml";
// 6 stations x 48 postures: activecal_calibrate takes about 1 s (Release,
// 2 cores; 6 x 6 now calibrates in 0.2 s and sometimes ended as the signal
// came), so a signal kSignalDelay after its handler is installed finds it
// working.
constexpr int kPostures = 48;
constexpr auto kSignalDelay = std::chrono::milliseconds(200);
constexpr auto kStartTimeout = std::chrono::milliseconds(60000);  // start-up under ASan is slow
const std::string kPrevious = "format: activecal-result/1\nprevious: true\n";
const std::string kPreviousCamera = "%YAML:1.0\nprevious: 1\n";

class Interrupt : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("activecal_interrupt");
    const Result r = RunProgram("activecal_simulate", "--scenario=" + Quote(kCorridor) + " --postures=" +
                                                          std::to_string(kPostures) + " --seed=5 --out=" +
                                                          Quote(tmp_->Sub("corridor")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  static std::string Dataset() { return tmp_->Sub("corridor"); }

  // Runs activecal_calibrate writing OUT_DIR/result.yaml, signals it after
  // kSignalDelay, and checks what the interruption left.
  void CalibrateAndSignal(int signal, bool with_previous) {
    TempDir out("activecal_interrupt_out");
    const std::string result = out.Sub("result.yaml"), camera = out.Sub("result_camera.yml");
    if (with_previous) {
      WriteText(result, kPrevious);
      WriteText(camera, kPreviousCamera);
    }
    Background run("activecal_calibrate", "--dataset=" + Quote(Dataset()) + " --out=" + Quote(result));
    ASSERT_TRUE(run.WaitUntilCatching(signal, kStartTimeout)) << "the program never installed its handler";
    std::this_thread::sleep_for(kSignalDelay);
    const bool was_running = run.Running();
    run.Signal(signal);
    const Result r = run.Wait();
    EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal;
    if (r.exit_code == 0) {
      // Finished before the signal (a fast machine): then the result must
      // be whole. Acceptable, but the dataset is sized to avoid it.
      EXPECT_FALSE(was_running);
      const YAML::Node doc = YAML::LoadFile(result);
      EXPECT_EQ(doc["format"].as<std::string>(), "activecal-result/1");
      EXPECT_TRUE(doc["refined"]["stations"]);
      std::printf("note: the run ended before the signal\n");
      return;
    }
    EXPECT_EQ(r.exit_code, 128 + signal) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "expected one stderr line, got:\n" << r.err;
    EXPECT_NE(r.err.find("activecal_calibrate: interrupted"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no result written"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(result), std::string::npos) << r.err;
    if (with_previous) {
      EXPECT_EQ(ReadAll(result), kPrevious);
      EXPECT_EQ(ReadAll(camera), kPreviousCamera);
      EXPECT_EQ(ListTree(out.path()), (std::vector<std::string>{"result.yaml", "result_camera.yml"}));
    } else {
      EXPECT_TRUE(ListTree(out.path()).empty()) << ListTree(out.path()).front();
    }
  }

  static TempDir* tmp_;
};
TempDir* Interrupt::tmp_ = nullptr;

TEST_F(Interrupt, SigintKeepsThePreviousResult) { CalibrateAndSignal(SIGINT, true); }
TEST_F(Interrupt, SigtermKeepsThePreviousResult) { CalibrateAndSignal(SIGTERM, true); }
TEST_F(Interrupt, SigintWithoutPreviousResultLeavesNone) { CalibrateAndSignal(SIGINT, false); }

// Two signals once the outputs are being staged (a user pressing Ctrl-C
// twice): the program is not killed, it prints its one line (or, past the
// commit, has written the whole result), and no staging folder is left.
TEST_F(Interrupt, SecondSigintWhileWritingLeavesNoDebris) {
  TempDir out("activecal_interrupt_twice");
  const std::string result = out.Sub("result.yaml");
  Background run("activecal_calibrate", "--dataset=" + Quote(Dataset()) + " --report=" + Quote(out.Sub("report")) +
                                            " --out=" + Quote(result));
  ASSERT_TRUE(run.WaitUntilCatching(SIGINT, kStartTimeout)) << "the program never installed its handler";
  // The output phase begins with the staging folder (.activecal-XXXXXX).
  bool staging = false;
  const auto deadline = std::chrono::steady_clock::now() + kStartTimeout;
  while (!staging && run.Running() && std::chrono::steady_clock::now() < deadline) {
    for (const std::string& f : ListTree(out.path())) staging = staging || f.rfind(".activecal-", 0) == 0;
    if (!staging) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  if (staging) {
    run.Signal(SIGINT);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    run.Signal(SIGINT);
  }
  const Result r = run.Wait();
  EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal;
  for (const std::string& f : ListTree(out.path())) EXPECT_NE(f.rfind(".activecal-", 0), 0u) << "left " << f;
  if (!staging || r.exit_code == 0) {
    std::printf("note: the run %s\n", staging ? "committed before the signals" : "staged nothing we saw");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return;
  }
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.err;
  EXPECT_NE(r.err.find("activecal_calibrate: interrupted"), std::string::npos) << r.err;
  EXPECT_TRUE(ListTree(out.path()).empty()) << ListTree(out.path()).front();
}

// The Monte Carlo program: no CSV, no run.yaml, no temporary file.
TEST_F(Interrupt, ExperimentWritesNothing) {
  TempDir out("activecal_interrupt_exp");
  const std::string dir = out.Sub("exp");
  Background run("activecal_experiment", "--scenario=" + Quote(kCorridor) +
                                             " --trials=200 --methods=closed_form,refined --crlb=false "
                                             "--quiet --out=" + Quote(dir));
  ASSERT_TRUE(run.WaitUntilCatching(SIGINT, kStartTimeout)) << "the program never installed its handler";
  std::this_thread::sleep_for(kSignalDelay);
  run.Signal(SIGINT);
  const Result r = run.Wait();
  EXPECT_FALSE(r.signaled);
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.err;
  EXPECT_NE(r.err.find("activecal_experiment: interrupted"), std::string::npos) << r.err;
  EXPECT_TRUE(ListTree(dir).empty()) << ListTree(dir).front();
}

// The planner: its refinement and its candidate draws stop; the previous
// plan file keeps its bytes and nothing else is written.
TEST_F(Interrupt, PlanKeepsThePreviousPlan) {
  TempDir out("activecal_interrupt_plan");
  const std::string plan = out.Sub("plan.yaml");
  WriteText(plan, kPrevious);
  Background run("activecal_plan", "--dataset=" + Quote(Dataset()) +
                                       " --station=0 --candidates=5000 --out=" + Quote(plan));
  ASSERT_TRUE(run.WaitUntilCatching(SIGINT, kStartTimeout)) << "the program never installed its handler";
  std::this_thread::sleep_for(kSignalDelay);
  const bool was_running = run.Running();
  run.Signal(SIGINT);
  const Result r = run.Wait();
  EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal;
  if (r.exit_code == 0) {
    EXPECT_FALSE(was_running);
    std::printf("note: the run ended before the signal\n");
    return;
  }
  EXPECT_EQ(r.exit_code, 128 + SIGINT) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "expected one stderr line, got:\n" << r.err;
  EXPECT_NE(r.err.find("activecal_plan: interrupted"), std::string::npos) << r.err;
  EXPECT_EQ(ReadAll(plan), kPrevious);
  EXPECT_EQ(ListTree(out.path()), (std::vector<std::string>{"plan.yaml"}));
}

}  // namespace
}  // namespace activecal::apptest

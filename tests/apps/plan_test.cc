// End to end: activecal_plan on a simulated corridor dataset written to a
// temporary folder, and its clean refusals of bad flags.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset_io.h"
#include "estimation/simulate.h"

namespace {

namespace fs = std::filesystem;
using namespace activecal;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "activecal_plan_XXXXXX").string();
    EXPECT_NE(::mkdtemp(templ.data()), nullptr);
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Sub(const std::string& name) const { return (fs::path(path_) / name).string(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct Result {
  int exit_code = -1;
  bool signaled = false;
  std::string out, err;
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

Result RunPlan(const std::string& args) {
  const char* bin = std::getenv("ACTIVECAL_BIN");
  const std::string dir = bin != nullptr ? bin : ACTIVECAL_BINARY_DIR "/bin";
  TempDir tmp;
  const std::string out = tmp.Sub("stdout"), err = tmp.Sub("stderr");
  const std::string command =
      Quote(dir + "/activecal_plan") + " " + args + " >" + Quote(out) + " 2>" + Quote(err);
  const int status = std::system(command.c_str());
  Result r;
  r.signaled = WIFSIGNALED(status);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadAll(out);
  r.err = ReadAll(err);
  return r;
}

void ExpectCleanFailure(const Result& r, const std::vector<std::string>& expected) {
  EXPECT_FALSE(r.signaled);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "expected one stderr line, got:\n" << r.err;
  for (const char* bad : {"Check failed", "terminate", "*** ", "Aborted", "core dumped"}) {
    EXPECT_EQ(r.err.find(bad), std::string::npos) << r.err;
  }
  EXPECT_NE(r.err.find("activecal_plan: error: "), std::string::npos) << r.err;
  for (const std::string& e : expected) EXPECT_NE(r.err.find(e), std::string::npos) << r.err;
}

// A small corridor dataset (3 postures per station) in a temporary folder.
class PlanApp : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    auto scenario =
        ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/corridor.yaml");
    ASSERT_TRUE(scenario.ok()) << scenario.message();
    scenario->postures_per_station = 3;
    auto sim = Simulate(*scenario, 11);
    ASSERT_TRUE(sim.ok()) << sim.message();
    ASSERT_TRUE(WriteDataset(sim->dataset, dir_->Sub("corridor")).ok());
    ASSERT_TRUE(WriteGroundTruth(sim->truth, dir_->Sub("corridor")).ok());
    limits_ = sim->dataset.robot.model.arm;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string DatasetFlag() { return Quote(dir_->Sub("corridor")); }
  static TempDir* dir_;
  static DhArm limits_;
};
TempDir* PlanApp::dir_ = nullptr;
DhArm PlanApp::limits_;

TEST_F(PlanApp, WritesRankedPosturesAsYamlAndJson) {
  TempDir out;
  for (const std::string name : {"plan.yaml", "plan.json"}) {
    const std::string file = out.Sub(name);
    const Result r = RunPlan("--dataset=" + DatasetFlag() + " --station=2 --candidates=8 --top=3 --seed=4 "
                             "--sigma_px=0.3 --out=" + Quote(file));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("wrote " + file), std::string::npos) << r.out;
    const YAML::Node doc = YAML::LoadFile(file);
    EXPECT_EQ(doc["format"].as<std::string>(), "activecal-plan/1");
    EXPECT_EQ(doc["station"].as<int>(), 2);
    EXPECT_EQ(doc["criterion"].as<std::string>(), "trace_xy");
    EXPECT_EQ(doc["sampling"]["accepted"].as<int>(), 8);
    const YAML::Node ranked = doc["ranked"];
    ASSERT_EQ(ranked.size(), 3u);
    const double now = doc["current"]["criterion_value"].as<double>();
    double previous = 0.0;
    for (size_t i = 0; i < ranked.size(); ++i) {
      EXPECT_EQ(ranked[i]["rank"].as<int>(), static_cast<int>(i) + 1);
      const double value = ranked[i]["criterion_value"].as<double>();
      EXPECT_GE(value, previous);
      EXPECT_LE(value, now);
      previous = value;
      const double sx = ranked[i]["sigma_x_m"].as<double>(), sy = ranked[i]["sigma_y_m"].as<double>();
      EXPECT_NEAR(value, sx * sx + sy * sy, 1e-9 * value);
      const std::vector<double> q = ranked[i]["joints"].as<std::vector<double>>();
      ASSERT_EQ(static_cast<int>(q.size()), limits_.num_joints());
      EXPECT_TRUE(limits_.WithinLimits(Eigen::Map<const Eigen::VectorXd>(q.data(), q.size())));
    }
  }
  // JSON proper: the first character opens an object and keys are quoted.
  const std::string json = ReadAll(out.Sub("plan.json"));
  EXPECT_EQ(json.front(), '{');
  EXPECT_NE(json.find("\"ranked\""), std::string::npos) << json;
}

TEST_F(PlanApp, SameSeedSameBytes) {
  TempDir out;
  for (const char* name : {"a.yaml", "b.yaml"}) {
    const Result r = RunPlan("--dataset=" + DatasetFlag() + " --station=0 --candidates=5 --criterion=det "
                             "--out=" + Quote(out.Sub(name)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(ReadAll(out.Sub("a.yaml")), ReadAll(out.Sub("b.yaml")));
}

TEST_F(PlanApp, BadFlagsFailCleanlyAndWriteNothing) {
  TempDir out;
  const std::string file = Quote(out.Sub("plan.yaml"));
  const std::string base = "--dataset=" + DatasetFlag() + " --out=" + file;
  ExpectCleanFailure(RunPlan(base + " --station=6 --candidates=4"),
                     {"--station", "out of range", "6 stations"});
  ExpectCleanFailure(RunPlan(base + " --station=0 --candidates=0"), {"--candidates", "at least 1"});
  ExpectCleanFailure(RunPlan(base + " --station=0 --criterion=volume"),
                     {"--criterion", "unknown criterion 'volume'"});
  ExpectCleanFailure(RunPlan(base + " --station=0 --candidates=2 --min_extent_px=5000"),
                     {"no posture keeps the whole landmark in view"});
  ExpectCleanFailure(RunPlan(base + " --candidates=2"), {"--station"});
  ExpectCleanFailure(RunPlan("--dataset=" + DatasetFlag() + " --station=0 --out=" +
                             Quote(out.Sub("plan.txt"))),
                     {"--out", ".yaml or .json"});
  ExpectCleanFailure(RunPlan("--dataset=" + Quote(out.Sub("missing")) + " --station=0 --out=" + file),
                     {out.Sub("missing")});
  EXPECT_FALSE(fs::exists(out.Sub("plan.yaml")));
}

}  // namespace

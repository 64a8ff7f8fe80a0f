// End to end: activecal_plan on a simulated corridor dataset written to a
// temporary folder, and its clean refusals of bad flags.
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/simulation/simulate.h"
#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

Result RunPlan(const std::string& args) { return RunProgram("activecal_plan", args); }

void ExpectCleanFailure(const Result& r, const std::vector<std::string>& expected) {
  apptest::ExpectCleanFailure(r, "activecal_plan", expected);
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

// The corridor at 1 px (seed 5): station 2 and its mirror image about the
// landmark's normal plane are as likely (estimation/refine/global_search.h).
// The plan ranks by how far apart the images the two predict are, largest
// first; --separate=false keeps the criterion's ranking.
TEST(PlanAmbiguity, RanksByTheSeparationOfTheTwoMinima) {
  TempDir dir;
  auto scenario = ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/corridor.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.message();
  scenario->noise_px = 1.0;
  auto sim = Simulate(*scenario, 5);
  ASSERT_TRUE(sim.ok()) << sim.message();
  ASSERT_TRUE(WriteDataset(sim->dataset, dir.Sub("corridor")).ok());
  for (const bool separate : {true, false}) {
    const std::string file = dir.Sub(separate ? "a.yaml" : "b.yaml");
    const Result r = RunPlan("--dataset=" + Quote(dir.Sub("corridor")) + " --station=2 --candidates=12 --sigma_px=1 " +
                             (separate ? "" : "--separate=false ") + "--out=" + Quote(file));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const YAML::Node doc = YAML::LoadFile(file);
    const YAML::Node ranked = doc["ranked"];
    ASSERT_GT(ranked.size(), 1u);
    if (!separate) {
      EXPECT_EQ(doc["ranked_by"].as<std::string>(), "trace_xy");
      EXPECT_FALSE(doc["ambiguity"]);
      continue;
    }
    EXPECT_EQ(doc["ranked_by"].as<std::string>(), "separation");
    ASSERT_TRUE(doc["ambiguity"]);
    EXPECT_LE(doc["ambiguity"]["likelihood_ratio"].as<double>(), doc["ambiguity"]["threshold"].as<double>());
    EXPECT_NE(r.out.find("ranked by separation"), std::string::npos) << r.out;
    double previous = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < ranked.size(); ++i) {
      const double value = ranked[i]["separation"].as<double>();
      EXPECT_GT(value, 0.0);
      EXPECT_LE(value, previous);
      previous = value;
    }
  }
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
}  // namespace activecal::apptest

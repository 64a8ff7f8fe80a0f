// The bad-input suite over the programs (the library's reader has its
// own, tests/estimation/dataset/dataset_io_test.cc): activecal_calibrate and
// activecal_plan on broken copies of a small simulated dataset, and the
// file and flag cases of activecal_simulate, activecal_experiment and
// activecal_import. Every case must end in exit 1, no signal, exactly one
// stderr line naming the file (or flag) and the reason, no result and no
// temporary file in the output folder, and the input left as it was.
#include <cmath>
#include <functional>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/simulation/simulate.h"
#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

const std::string kCorridor = ACTIVECAL_SOURCE_DIR "/datasets/scenarios/corridor.yaml";
const std::string kVisp = ACTIVECAL_SOURCE_DIR "/../shared/datasets/real/visp_hand_eye/eye_in_hand";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A small valid corridor dataset (6 stations x 2 postures, 5-joint arm) in
// a folder shared by the suite, and its dataset.yaml as a node tree.
class Shared {
 public:
  static Shared& Get() {
    static Shared* shared = new Shared();
    return *shared;
  }
  const std::string& dir() const { return dir_; }
  YAML::Node Copy() const { return YAML::Clone(root_); }
  bool ok() const { return ok_; }

 private:
  Shared() : tmp_("activecal_bad_input") {
    dir_ = tmp_.Sub("valid");
    auto scenario = ReadScenario(kCorridor);
    if (!scenario.ok()) return;
    scenario->postures_per_station = 2;
    auto sim = Simulate(*scenario, 3);
    if (!sim.ok() || !WriteDataset(sim->dataset, dir_).ok()) return;
    root_ = YAML::LoadFile(dir_ + "/dataset.yaml");
    ok_ = true;
  }
  TempDir tmp_;
  std::string dir_;
  YAML::Node root_;
  bool ok_ = false;
};

// --- Editing a node tree by key path ("camera.image_size",
// "observations[0].points[1].uv") --------------------------------------------

struct PathPart {
  std::string key;  // map key, or empty for an index
  int index = -1;
};

std::vector<PathPart> ParsePath(const std::string& path) {
  std::vector<PathPart> parts;
  std::regex token(R"(([A-Za-z_]+)|\[(\d+)\])");
  for (auto it = std::sregex_iterator(path.begin(), path.end(), token); it != std::sregex_iterator(); ++it) {
    if ((*it)[1].matched) {
      parts.push_back({(*it)[1].str(), -1});
    } else {
      parts.push_back({"", std::stoi((*it)[2].str())});
    }
  }
  return parts;
}

// The node at `path` (yaml-cpp nodes are handles: assigning to the result
// edits the tree). The path must exist.
YAML::Node At(YAML::Node root, const std::string& path) {
  YAML::Node n = root;
  for (const PathPart& p : ParsePath(path)) {
    if (p.key.empty()) {
      n.reset(n[p.index]);
    } else {
      n.reset(n[p.key]);
    }
  }
  return n;
}

void Remove(YAML::Node root, const std::string& path) {
  std::vector<PathPart> parts = ParsePath(path);
  const PathPart last = parts.back();
  parts.pop_back();
  YAML::Node parent = root;
  for (const PathPart& p : parts) {
    if (p.key.empty()) {
      parent.reset(parent[p.index]);
    } else {
      parent.reset(parent[p.key]);
    }
  }
  if (last.key.empty()) {
    parent.remove(last.index);
  } else {
    parent.remove(last.key);
  }
}

YAML::Node Seq(const std::vector<double>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(x);
  return n;
}

std::string EmitYaml(const YAML::Node& root) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  return std::string(e.c_str()) + "\n";
}

// --- The dataset cases --------------------------------------------------------

struct DatasetCase {
  std::string name;
  // Builds the broken dataset folder `dir` (which does not exist yet) and
  // returns what --dataset should say (usually `dir`).
  std::function<std::string(const std::string& dir)> make;
  std::vector<std::string> expected;  // "@" is replaced by the dataset file's path
};

// A copy of the valid dataset with `edit` applied to its tree, written as
// dataset.yaml.
DatasetCase Edit(const std::string& name, std::function<void(YAML::Node)> edit,
                 std::vector<std::string> expected) {
  return {name,
          [edit](const std::string& dir) {
            fs::create_directories(dir);
            YAML::Node root = Shared::Get().Copy();
            edit(root);
            WriteText(dir + "/dataset.yaml", EmitYaml(root));
            return dir;
          },
          expected};
}

DatasetCase Set(const std::string& name, const std::string& path, YAML::Node value,
                std::vector<std::string> expected) {
  return Edit(name, [path, value](YAML::Node root) { At(root, path) = value; }, expected);
}

DatasetCase SetNumber(const std::string& name, const std::string& path, double value,
                      std::vector<std::string> expected) {
  return Edit(name, [path, value](YAML::Node root) { At(root, path) = value; }, expected);
}

// A dataset file with the given bytes.
DatasetCase Raw(const std::string& name, const std::string& file, const std::string& text,
                std::vector<std::string> expected) {
  return {name,
          [file, text](const std::string& dir) {
            fs::create_directories(dir);
            WriteText(dir + "/" + file, text);
            return dir;
          },
          expected};
}

// The required keys of dataset.yaml, read from the contract itself
// (datasets/FORMAT.md's "Every key" table, rows whose second column is
// "yes"), so that a key added to the contract is tested here too.
std::vector<std::string> RequiredKeys() {
  const std::string text = ReadAll(ACTIVECAL_SOURCE_DIR "/datasets/FORMAT.md");
  const size_t begin = text.find("## dataset.yaml"), end = text.find("## ground_truth.yaml");
  std::vector<std::string> keys;
  if (begin == std::string::npos || end == std::string::npos) return keys;
  const std::string section = text.substr(begin, end - begin);
  std::regex row(R"(\n\| `([^`]+)` \| yes \|)");
  for (auto it = std::sregex_iterator(section.begin(), section.end(), row); it != std::sregex_iterator(); ++it) {
    keys.push_back(std::regex_replace((*it)[1].str(), std::regex(R"(\[[a-z]\])"), "[0]"));
  }
  return keys;
}

std::string CaseName(const std::string& key) {
  std::string name = "Missing_";
  for (char c : key) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return name;
}

std::vector<DatasetCase> DatasetCases() {
  std::vector<DatasetCase> cases = {
      {"MissingFolder", [](const std::string& dir) { return dir; }, {"not found"}},
      {"EmptyFolder",
       [](const std::string& dir) {
         fs::create_directories(dir);
         return dir;
       },
       {"no dataset.yaml or dataset.json"}},
      {"DatasetIsAFile",
       [](const std::string& dir) {
         WriteText(dir, "format: activecal-dataset/1\n");
         return dir;
       },
       {"not a folder"}},
      Raw("EmptyYaml", "dataset.yaml", "", {"@: ", "file is empty"}),
      Raw("EmptyJson", "dataset.json", "", {"@: ", "file is empty"}),
      Raw("BlankYaml", "dataset.yaml", "\n  \n", {"@: "}),
      Raw("MalformedYaml", "dataset.yaml", "format: activecal-dataset/1\ncamera: [640, 480\n",
          {"@: ", "malformed YAML"}),
      Raw("MalformedJson", "dataset.json", "{\"format\": \"activecal-dataset/1\", \"camera\": {\"image_size\": [640,",
          {"@: ", "malformed JSON"}),
      Raw("YamlListNotMap", "dataset.yaml", "- 1\n- 2\n", {"@: "}),
      Raw("BinaryGarbage", "dataset.yaml", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), {"@: "}),
      {"TruncatedYaml",
       [](const std::string& dir) {
         fs::create_directories(dir);
         const std::string text = ReadAll(Shared::Get().dir() + "/dataset.yaml");
         WriteText(dir + "/dataset.yaml", text.substr(0, text.size() / 2));
         return dir;
       },
       {"@: "}},
      Set("WrongFormat", "format", YAML::Node("activecal-dataset/9"),
          {"@: ", "format: expected 'activecal-dataset/1', got 'activecal-dataset/9'"}),
      Set("FormatNotAString", "format", Seq({1}), {"@: ", "format"}),
      // Wrong lengths.
      Set("PrincipalPointLength", "camera.principal_point", Seq({320}),
          {"@: ", "camera.principal_point: expected 2 numbers"}),
      Set("ImageSizeLength", "camera.image_size", Seq({640, 480, 3}), {"@: ", "camera.image_size"}),
      Set("PixelPitchLength", "camera.pixel_pitch", Seq({1e-5}), {"@: ", "camera.pixel_pitch"}),
      Set("DistortionLength", "camera.distortion", Seq({0, 0, 0}), {"@: ", "camera.distortion"}),
      Set("LandmarkPointLength", "landmark.points[1]", Seq({0.1, 0}), {"@: ", "landmark.points[1]"}),
      Set("SegmentLength", "landmark.segments[2]", Seq({2}), {"@: ", "landmark.segments[2]"}),
      Set("RotationRows", "robot.base_from_arm.rotation", YAML::Load("[[1, 0, 0], [0, 1, 0]]"),
          {"@: ", "robot.base_from_arm.rotation"}),
      Set("TranslationLength", "robot.hand_from_camera.translation", Seq({0, 0}),
          {"@: ", "robot.hand_from_camera.translation"}),
      Set("OdometryLength", "stations[1].odometry", Seq({1, 2}), {"@: ", "stations[1].odometry"}),
      Set("PointUvLength", "observations[0].points[0].uv", Seq({100}), {"@: ", "observations[0].points[0].uv"}),
      Set("SegmentUvLength", "observations[0].segments[0].uv", YAML::Load("[[1, 2]]"),
          {"@: ", "observations[0].segments[0].uv"}),
      // NaN and Inf in numeric fields.
      SetNumber("NaNFocalLength", "camera.focal_length", kNaN, {"@: ", "camera.focal_length: NaN is not allowed"}),
      SetNumber("NaNPrincipalPoint", "camera.principal_point[1]", kNaN, {"@: ", "camera.principal_point"}),
      SetNumber("InfScaleX", "camera.scale_x", kInf, {"@: ", "camera.scale_x"}),
      SetNumber("NegInfDistortion", "camera.distortion[0]", -kInf, {"@: ", "camera.distortion"}),
      SetNumber("NaNPixelPitch", "camera.pixel_pitch[1]", kNaN, {"@: ", "camera.pixel_pitch"}),
      SetNumber("NaNLandmarkPoint", "landmark.points[2][1]", kNaN, {"@: ", "landmark.points[2][1]"}),
      SetNumber("InfLandmarkTranslation", "landmark.world_from_landmark.translation[2]", kInf,
                {"@: ", "landmark.world_from_landmark.translation"}),
      SetNumber("NaNRotation", "robot.hand_from_camera.rotation[0][0]", kNaN,
                {"@: ", "robot.hand_from_camera.rotation"}),
      SetNumber("InfDh", "robot.arm_dh[1].a", kInf, {"@: ", "robot.arm_dh[1].a"}),
      SetNumber("NaNDhLimit", "robot.arm_dh[0].limits[0]", kNaN, {"@: ", "robot.arm_dh[0].limits"}),
      SetNumber("NaNOdometry", "stations[2].odometry[2]", kNaN, {"@: ", "stations[2].odometry"}),
      SetNumber("NaNJoint", "observations[1].joints[3]", kNaN, {"@: ", "observations[1].joints"}),
      SetNumber("InfUv", "observations[0].points[2].uv[0]", kInf, {"@: ", "observations[0].points[2].uv"}),
      SetNumber("NaNSegmentUv", "observations[0].segments[1].uv[1][0]", kNaN,
                {"@: ", "observations[0].segments[1].uv"}),
      // Signs.
      SetNumber("NegativePixelPitch", "camera.pixel_pitch[0]", -9.9e-6, {"@: ", "camera.pixel_pitch"}),
      SetNumber("ZeroPixelPitch", "camera.pixel_pitch[1]", 0.0, {"@: ", "camera.pixel_pitch"}),
      SetNumber("NegativeFocalLength", "camera.focal_length", -0.016, {"@: ", "camera.focal_length: must be positive"}),
      SetNumber("ZeroFocalLength", "camera.focal_length", 0.0, {"@: ", "camera.focal_length: must be positive"}),
      SetNumber("NegativeScaleX", "camera.scale_x", -1.0, {"@: ", "camera.scale_x"}),
      SetNumber("NegativeImageWidth", "camera.image_size[0]", -640, {"@: ", "camera.image_size"}),
      // Ids.
      SetNumber("UnknownPointId", "observations[0].points[0].id", 8,
                {"@: ", "observations[0].points[0].id: unknown point id 8"}),
      SetNumber("NegativePointId", "observations[0].points[1].id", -1, {"@: ", "observations[0].points[1].id"}),
      SetNumber("UnknownSegmentId", "observations[1].segments[0].id", 8,
                {"@: ", "observations[1].segments[0].id", "unknown segment id 8"}),
      SetNumber("LandmarkSegmentUnknownPoint", "landmark.segments[7][1]", 8,
                {"@: ", "landmark.segments[7][1]: unknown point id 8"}),
      Edit("UnknownCircleId",
           [](YAML::Node root) {
             YAML::Node conic;
             conic["circle"] = 0;
             for (int i = 0; i < 6; ++i) conic["edge"].push_back(Seq({100.0 + i, 100.0 + i * i}));
             At(root, "observations[0]")["conics"].push_back(conic);
           },
           {"@: ", "observations[0].conics[0]", "unknown circle id 0"}),
      SetNumber("NonIntegerId", "observations[0].points[0].id", 1.5, {"@: ", "observations[0].points[0].id"}),
      // Station indices.
      SetNumber("StationOutOfRange", "observations[3].station", 6,
                {"@: ", "observations[3].station: station index 6 out of range (the dataset has 6 stations)"}),
      SetNumber("NegativeStation", "observations[0].station", -1, {"@: ", "observations[0].station"}),
      // Joint counts against the DH table.
      Set("TooFewJoints", "observations[2].joints", Seq({0.1, 0.2, 0.3, 0.4}),
          {"@: ", "observations[2].joints: expected 5 numbers (the DH table has 5 joints), got 4"}),
      Set("TooManyJoints", "observations[0].joints", Seq({0.1, 0.2, 0.3, 0.4, 0.5, 0.6}),
          {"@: ", "observations[0].joints: expected 5 numbers (the DH table has 5 joints), got 6"}),
      Edit("DhTableShorter", [](YAML::Node root) { Remove(root, "robot.arm_dh[4]"); },
           {"@: ", "observations[0].joints: expected 4 numbers (the DH table has 4 joints), got 5"}),
      // Keys the table's rows name inside a list entry or a pose.
      Edit("MissingDhAlpha", [](YAML::Node root) { Remove(root, "robot.arm_dh[2].alpha"); },
           {"@: ", "robot.arm_dh[2].alpha: missing required key"}),
      Edit("MissingDhThetaOffset", [](YAML::Node root) { Remove(root, "robot.arm_dh[0].theta_offset"); },
           {"@: ", "robot.arm_dh[0].theta_offset: missing required key"}),
      Edit("MissingRotation", [](YAML::Node root) { Remove(root, "landmark.world_from_landmark.rotation"); },
           {"@: ", "landmark.world_from_landmark.rotation: missing required key"}),
      Edit("MissingTranslation", [](YAML::Node root) { Remove(root, "robot.base_from_arm.translation"); },
           {"@: ", "robot.base_from_arm.translation: missing required key"}),
      Edit("MissingPointUv", [](YAML::Node root) { Remove(root, "observations[1].points[3].uv"); },
           {"@: ", "observations[1].points[3].uv: missing required key"}),
      Edit("NeitherJointsNorBaseFromHand", [](YAML::Node root) { Remove(root, "observations[0].joints"); },
           {"@: ", "observations[0]"}),
  };
  // Every required key missing in turn.
  for (const std::string& key : RequiredKeys()) {
    cases.push_back(Edit(CaseName(key), [key](YAML::Node root) { Remove(root, key); },
                         {"@: ", key + ": missing required key"}));
  }
  return cases;
}

const std::vector<DatasetCase>& AllDatasetCases() {
  static const std::vector<DatasetCase>* cases = new std::vector<DatasetCase>(DatasetCases());
  return *cases;
}

std::vector<int> CaseIndices() {
  std::vector<int> indices;
  for (size_t i = 0; i < AllDatasetCases().size(); ++i) indices.push_back(static_cast<int>(i));
  return indices;
}

TEST(BadInput, ContractHasRequiredKeys) {
  // The table parser must find the contract's required keys (else the
  // Missing_* cases silently vanish).
  const std::vector<std::string> keys = RequiredKeys();
  EXPECT_GE(keys.size(), 15u);
  EXPECT_NE(std::find(keys.begin(), keys.end(), "camera.focal_length"), keys.end());
  EXPECT_NE(std::find(keys.begin(), keys.end(), "observations[0].station"), keys.end());
}

// (program, case): one test each.
class ProgramOnBadDataset : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(ProgramOnBadDataset, RefusesCleanlyAndWritesNothing) {
  ASSERT_TRUE(Shared::Get().ok());
  const std::string program = std::get<0>(GetParam());
  const DatasetCase& c = AllDatasetCases()[std::get<1>(GetParam())];
  TempDir tmp("activecal_bad");
  const std::string dataset = c.make(tmp.Sub("dataset"));
  const std::string out_dir = tmp.Sub("out");
  fs::create_directories(out_dir);
  std::string args = "--dataset=" + Quote(dataset);
  if (program == "activecal_calibrate") {
    args += " --out=" + Quote(out_dir + "/result.yaml");
  } else {
    args += " --station=0 --candidates=2 --out=" + Quote(out_dir + "/plan.yaml");
  }
  // The input before the run, to check that it is never modified.
  const std::vector<std::string> before = ListTree(dataset);
  std::string dataset_file;
  for (const char* f : {"/dataset.yaml", "/dataset.json"}) {
    if (dataset_file.empty() && fs::is_regular_file(dataset + f)) dataset_file = dataset + f;
  }
  const std::string bytes = dataset_file.empty() ? "" : ReadAll(dataset_file);

  const Result r = RunProgram(program, args);
  if (std::getenv("ACTIVECAL_SHOW_ERRORS")) std::printf("%s: %s", c.name.c_str(), r.err.c_str());
  std::vector<std::string> expected;
  for (const std::string& e : c.expected) {
    expected.push_back(e == "@: " ? dataset_file + ": " : e);
  }
  if (dataset_file.empty()) expected.push_back(dataset);
  ExpectCleanFailure(r, program, expected);
  EXPECT_TRUE(ListTree(out_dir).empty()) << "left in the output folder: " << ListTree(out_dir).front();
  EXPECT_EQ(ListTree(dataset), before);
  if (!dataset_file.empty()) {
    EXPECT_EQ(ReadAll(dataset_file), bytes);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ProgramOnBadDataset,
    ::testing::Combine(::testing::Values("activecal_calibrate", "activecal_plan"),
                       ::testing::ValuesIn(CaseIndices())),
    [](const ::testing::TestParamInfo<std::tuple<std::string, int>>& info) {
      const std::string program = std::get<0>(info.param).substr(std::string("activecal_").size());
      return program + "_" + AllDatasetCases()[std::get<1>(info.param)].name;
    });

// --- Flags that no program may accept -------------------------------------------

struct FlagCase {
  std::string name, program, args;
  std::vector<std::string> expected;
};

// "{D}" is the valid dataset, "{O}" the (empty) output folder.
std::vector<FlagCase> FlagCases() {
  return {
      {"CalibrateNoDataset", "activecal_calibrate", "--out={O}/r.yaml", {"--dataset"}},
      {"CalibrateNoOut", "activecal_calibrate", "--dataset={D}", {"--out"}},
      {"CalibrateOutExtension", "activecal_calibrate", "--dataset={D} --out={O}/r.txt", {"--out", ".json or .yaml"}},
      {"CalibrateSigmaNaN", "activecal_calibrate", "--dataset={D} --out={O}/r.yaml --sigma_px=nan", {"sigma_px"}},
      {"CalibrateSigmaNegative", "activecal_calibrate", "--dataset={D} --out={O}/r.yaml --sigma_px=-1", {"sigma_px"}},
      {"CalibrateLossScaleInf", "activecal_calibrate", "--dataset={D} --out={O}/r.yaml --loss=huber --loss_scale_px=inf",
       {"loss_scale_px"}},
      {"CalibrateThreadsNegative", "activecal_calibrate", "--dataset={D} --out={O}/r.yaml --threads=-1", {"threads"}},
      {"CalibrateIterationsNegative", "activecal_calibrate", "--dataset={D} --out={O}/r.yaml --max_iterations=-1",
       {"max_iterations"}},
      {"CalibrateUnknownLoss", "activecal_calibrate", "--dataset={D} --out={O}/r.yaml --loss=l1", {"--loss"}},
      {"CalibrateUnknownFree", "activecal_calibrate", "--dataset={D} --out={O}/r.yaml --free=stations,bogus",
       {"--free", "bogus"}},
      {"PlanSigmaNaN", "activecal_plan", "--dataset={D} --station=0 --out={O}/p.yaml --sigma_px=nan", {"--sigma_px"}},
      {"PlanAimNaN", "activecal_plan", "--dataset={D} --station=0 --out={O}/p.yaml --aim_jitter_rad=nan",
       {"aim_jitter_rad"}},
      {"PlanBorderNaN", "activecal_plan", "--dataset={D} --station=0 --out={O}/p.yaml --border_px=nan", {"border_px"}},
      {"PlanStationOutOfRange", "activecal_plan", "--dataset={D} --station=6 --out={O}/p.yaml",
       {"--station", "out of range"}},
      {"PlanNoStation", "activecal_plan", "--dataset={D} --out={O}/p.yaml", {"--station"}},
      {"PlanTopNegative", "activecal_plan", "--dataset={D} --station=0 --top=-1 --out={O}/p.yaml", {"--top"}},
      {"SimulateNoScenario", "activecal_simulate", "--out={O}/sim", {"--scenario"}},
      {"SimulateNoOut", "activecal_simulate", "--scenario={S}", {"--out"}},
      {"SimulateNoiseNaN", "activecal_simulate", "--scenario={S} --out={O}/sim --noise_px=nan", {"--noise_px"}},
      {"SimulateOutlierRateNaN", "activecal_simulate", "--scenario={S} --out={O}/sim --outlier_rate=nan",
       {"--outlier_rate"}},
      {"SimulateOutlierRateAboveOne", "activecal_simulate", "--scenario={S} --out={O}/sim --outlier_rate=1.5",
       {"--outlier_rate"}},
      {"SimulatePosturesNegative", "activecal_simulate", "--scenario={S} --out={O}/sim --postures=-2", {"--postures"}},
      {"ExperimentTrialsZero", "activecal_experiment", "--scenario={S} --out={O}/exp --quiet --trials=0", {"--trials"}},
      {"ExperimentNoiseNaN", "activecal_experiment", "--scenario={S} --out={O}/exp --quiet --noise_px=nan",
       {"--noise_px"}},
      {"ExperimentNoiseNegative", "activecal_experiment", "--scenario={S} --out={O}/exp --quiet --noise_px=-1",
       {"--noise_px"}},
      {"ExperimentPosturesText", "activecal_experiment", "--scenario={S} --out={O}/exp --quiet --postures=three",
       {"--postures"}},
      {"ExperimentUnknownMethod", "activecal_experiment", "--scenario={S} --out={O}/exp --quiet --methods=magic",
       {"magic"}},
      {"ExperimentThreadsNegative", "activecal_experiment", "--scenario={S} --out={O}/exp --quiet --threads=-1",
       {"--threads"}},
      {"ExperimentUnknownSeed", "activecal_experiment", "--scenario={S} --out={O}/exp --quiet --refine_seeds=magic",
       {"--refine_seeds", "magic"}},
      {"ExperimentOdometryXyOnly", "activecal_experiment",
       "--scenario={S} --out={O}/exp --quiet --odometry_sigma_xy_m=0.1", {"both or neither"}},
      {"ExperimentOdometryNegative", "activecal_experiment",
       "--scenario={S} --out={O}/exp --quiet --odometry_sigma_xy_m=-0.1 --odometry_sigma_theta_rad=0.03",
       {"--odometry_sigma_xy_m", ">= 0"}},
      {"ImportNoSource", "activecal_import", "--input={O} --out={O}/imp", {"--source"}},
      {"ImportUnknownSource", "activecal_import", "--source=bogus --input={O} --out={O}/imp", {"unknown source 'bogus'"}},
      {"ImportInputMissing", "activecal_import", "--source=tabb --input={O}/missing --out={O}/imp", {"not a folder"}},
      {"ImportInputEmpty", "activecal_import", "--source=visp_eye_in_hand --input={O} --out={O}/imp", {"no images"}},
      {"ImportDetector", "activecal_import", "--source=tabb --input={O} --out={O}/imp --chessboard_detector=x",
       {"--chessboard_detector"}},
  };
}

std::string Substitute(std::string s, const std::string& key, const std::string& value) {
  for (size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size())) {
    s.replace(at, key.size(), value);
  }
  return s;
}

// Readable test parameters in gtest's failure messages.
void PrintTo(const FlagCase& c, std::ostream* os) { *os << c.name; }

class ProgramOnBadFlag : public ::testing::TestWithParam<FlagCase> {};

TEST_P(ProgramOnBadFlag, RefusesCleanlyAndWritesNothing) {
  ASSERT_TRUE(Shared::Get().ok());
  const FlagCase& c = GetParam();
  TempDir tmp("activecal_flag");
  const std::string out_dir = tmp.Sub("out");
  fs::create_directories(out_dir);
  std::string args = Substitute(c.args, "{D}", Quote(Shared::Get().dir()));
  args = Substitute(args, "{O}", out_dir);
  args = Substitute(args, "{S}", Quote(kCorridor));
  ExpectCleanFailure(RunProgram(c.program, args), c.program, c.expected);
  EXPECT_TRUE(ListTree(out_dir).empty()) << "left in the output folder: " << ListTree(out_dir).front();
}

INSTANTIATE_TEST_SUITE_P(Cases, ProgramOnBadFlag, ::testing::ValuesIn(FlagCases()),
                         [](const ::testing::TestParamInfo<FlagCase>& info) { return info.param.name; });

// --- Bad scenario files (activecal_simulate, activecal_experiment) ------------

struct ScenarioCase {
  std::string name;
  std::function<std::string(const std::string& text)> edit;  // the corridor scenario's text -> the bad file
  std::vector<std::string> expected;
};

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos) return "(edit target not found: " + from + ")";
  return text.replace(at, from.size(), to);
}

std::vector<ScenarioCase> ScenarioCases() {
  return {
      {"Missing", nullptr, {"cannot be read"}},
      {"Empty", [](const std::string&) { return std::string(); }, {"is empty"}},
      {"Malformed", [](const std::string&) { return std::string("format: [activecal\n"); }, {"malformed"}},
      {"WrongFormat",
       [](const std::string& t) { return Replace(t, "activecal-scenario/1", "activecal-scenario/7"); },
       {"format", "activecal-scenario/7"}},
      {"MissingCamera",
       [](const std::string& t) {
         YAML::Node root = YAML::Load(t);
         root.remove("camera");
         return EmitYaml(root);
       },
       {"camera"}},
      {"NaNFocalLength",
       [](const std::string& t) {
         YAML::Node root = YAML::Load(t);
         root["camera"]["focal_length"] = kNaN;
         return EmitYaml(root);
       },
       {"camera.focal_length"}},
      {"NegativePixelPitch",
       [](const std::string& t) {
         YAML::Node root = YAML::Load(t);
         root["camera"]["pixel_pitch"][0] = -1e-5;
         return EmitYaml(root);
       },
       {"camera.pixel_pitch"}},
      {"InfNoise",
       [](const std::string& t) {
         YAML::Node root = YAML::Load(t);
         root["simulation"]["noise_px"] = kInf;
         return EmitYaml(root);
       },
       {"noise_px"}},
  };
}

void PrintTo(const ScenarioCase& c, std::ostream* os) { *os << c.name; }

class ProgramOnBadScenario
    : public ::testing::TestWithParam<std::tuple<std::string, ScenarioCase>> {};

TEST_P(ProgramOnBadScenario, RefusesCleanlyAndWritesNothing) {
  const std::string program = std::get<0>(GetParam());
  const ScenarioCase& c = std::get<1>(GetParam());
  TempDir tmp("activecal_scenario");
  const std::string scenario = tmp.Sub("scenario.yaml");
  if (c.edit) WriteText(scenario, c.edit(ReadAll(kCorridor)));
  const std::string out_dir = tmp.Sub("out");
  fs::create_directories(out_dir);
  const std::string args = "--scenario=" + Quote(scenario) + " --out=" + Quote(out_dir + "/result") +
                           (program == "activecal_experiment" ? " --quiet --trials=1" : "");
  std::vector<std::string> expected = c.expected;
  expected.push_back(scenario);
  ExpectCleanFailure(RunProgram(program, args), program, expected);
  EXPECT_TRUE(ListTree(out_dir).empty()) << "left in the output folder: " << ListTree(out_dir).front();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ProgramOnBadScenario,
    ::testing::Combine(::testing::Values("activecal_simulate", "activecal_experiment"),
                       ::testing::ValuesIn(ScenarioCases())),
    [](const ::testing::TestParamInfo<std::tuple<std::string, ScenarioCase>>& info) {
      return std::get<0>(info.param).substr(std::string("activecal_").size()) + "_" + std::get<1>(info.param).name;
    });

// --- An output folder that cannot be written ------------------------------------
//
// The tests may run as root, for whom permission bits do not stop a write:
// the output paths lie under a regular file (ENOTDIR) or in /proc (which
// refuses new files whoever asks).

struct UnwritableCase {
  std::string name, program, args;  // "{OUT}" is the output path
  std::string out_name;             // the output's name under the unusable folder
};

std::vector<UnwritableCase> UnwritableCases() {
  return {
      {"Calibrate", "activecal_calibrate", "--dataset={D} --out={OUT}", "result.yaml"},
      {"CalibrateJson", "activecal_calibrate", "--dataset={D} --out={OUT}", "result.json"},
      // The report folder: no report, and then no result either.
      {"CalibrateReport", "activecal_calibrate", "--dataset={D} --out={T}/result.yaml --report={OUT}", "report"},
      {"Plan", "activecal_plan", "--dataset={D} --station=0 --candidates=2 --out={OUT}", "plan.yaml"},
      {"Simulate", "activecal_simulate", "--scenario={S} --postures=2 --out={OUT}", "sim"},
      {"Experiment", "activecal_experiment",
       "--scenario={S} --trials=1 --postures=2 --methods=closed_form --crlb=false --quiet --out={OUT}", "exp"},
      {"Import", "activecal_import", "--source=visp_eye_in_hand --input={V} --out={OUT}", "imp"},
  };
}

void PrintTo(const UnwritableCase& c, std::ostream* os) { *os << c.name; }

class ProgramOnUnwritableOutput
    : public ::testing::TestWithParam<std::tuple<UnwritableCase, std::string>> {};

TEST_P(ProgramOnUnwritableOutput, RefusesCleanly) {
  ASSERT_TRUE(Shared::Get().ok());
  const UnwritableCase& c = std::get<0>(GetParam());
  const std::string where = std::get<1>(GetParam());
  if (c.program == "activecal_import" && !fs::is_directory(kVisp)) GTEST_SKIP() << "no " << kVisp;
  TempDir tmp("activecal_unwritable");
  std::string out;
  if (where == "UnderAFile") {
    WriteText(tmp.Sub("plain.txt"), "a file, not a folder\n");
    out = tmp.Sub("plain.txt") + "/" + c.out_name;
  } else {
    out = "/proc/activecal_no_such_folder/" + c.out_name;
  }
  std::string args = Substitute(c.args, "{D}", Quote(Shared::Get().dir()));
  args = Substitute(args, "{S}", Quote(kCorridor));
  args = Substitute(args, "{V}", Quote(kVisp));
  args = Substitute(args, "{OUT}", Quote(out));
  args = Substitute(args, "{T}", tmp.path());
  const Result r = RunProgram(c.program, args);
  // The import also prints one warning line per image it leaves out; the
  // refusal is its last line.
  ExpectCleanFailure(r, c.program, {fs::path(out).parent_path().string()});
  if (where == "UnderAFile") {
    EXPECT_EQ(ListTree(tmp.path()), std::vector<std::string>{"plain.txt"});
    EXPECT_EQ(ReadAll(tmp.Sub("plain.txt")), "a file, not a folder\n");
  } else {
    EXPECT_TRUE(ListTree(tmp.path()).empty()) << ListTree(tmp.path()).front();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ProgramOnUnwritableOutput,
    ::testing::Combine(::testing::ValuesIn(UnwritableCases()), ::testing::Values("UnderAFile", "InProc")),
    [](const ::testing::TestParamInfo<std::tuple<UnwritableCase, std::string>>& info) {
      return std::get<0>(info.param).name + "_" + std::get<1>(info.param);
    });

// --- Bad images in an image dataset (activecal_simulate --render) ---------------
//
// A bad image is left out with a warning naming it (the rest calibrates),
// or, when the reader refuses it (a missing file), one clean error line.
// Never a crash, and never a result when refused.

struct ImageCase {
  std::string name;
  std::function<void(const std::string& png)> spoil;  // spoils this image file
  std::string reason;
};

// A grey PNG of the given size, written by OpenCV.
void WriteGreyPng(const std::string& path, int width, int height) {
  cv::imwrite(path, cv::Mat(height, width, CV_8UC1, cv::Scalar(128)));
}

std::vector<ImageCase> ImageCases() {
  return {
      {"Missing", [](const std::string& f) { fs::remove(f); }, "image file not found"},
      {"Empty", [](const std::string& f) { WriteText(f, ""); }, "empty file"},
      {"Truncated",
       [](const std::string& f) {
         const std::string bytes = ReadAll(f);
         WriteText(f, bytes.substr(0, bytes.size() / 2));
       },
       "cannot be decoded"},
      {"NotAnImage", [](const std::string& f) { WriteText(f, "not a png\n"); }, "cannot be decoded"},
      {"OneByOne", [](const std::string& f) { WriteGreyPng(f, 1, 1); }, "is 1x1"},
      {"WrongSize", [](const std::string& f) { WriteGreyPng(f, 1280, 960); }, "is 1280x960"},
  };
}

void PrintTo(const ImageCase& c, std::ostream* os) { *os << c.name; }

class CalibrateOnBadImage : public ::testing::TestWithParam<ImageCase> {
 protected:
  // 6 stations x 2 postures rendered once for the suite.
  static void SetUpTestSuite() {
    tmp_ = new TempDir("activecal_bad_image");
    const Result r = RunProgram("activecal_simulate", "--scenario=" + Quote(kCorridor) +
                                                          " --postures=2 --render --out=" + Quote(tmp_->Sub("images")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  static TempDir* tmp_;
};
TempDir* CalibrateOnBadImage::tmp_ = nullptr;

TEST_P(CalibrateOnBadImage, LeavesItOutWithAWarningOrRefuses) {
  const ImageCase& c = GetParam();
  TempDir tmp("activecal_bad_image_case");
  const std::string dataset = tmp.Sub("dataset");
  fs::copy(tmp_->Sub("images"), dataset, fs::copy_options::recursive);
  const std::string image = dataset + "/images/003.png";
  ASSERT_TRUE(fs::exists(image));
  c.spoil(image);
  const std::string out_dir = tmp.Sub("out");
  const Result r = RunProgram("activecal_calibrate", "--dataset=" + Quote(dataset) + " --out=" + Quote(out_dir + "/result.yaml"));
  EXPECT_FALSE(r.signaled) << r.err;
  if (r.exit_code == 0) {
    EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(image), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << r.err;
    EXPECT_FALSE(HasNonFinite(ReadAll(out_dir + "/result.yaml")));
  } else {
    ExpectCleanFailure(r, "activecal_calibrate", {image, c.reason});
    EXPECT_TRUE(ListTree(out_dir).empty()) << ListTree(out_dir).front();
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, CalibrateOnBadImage, ::testing::ValuesIn(ImageCases()),
                         [](const ::testing::TestParamInfo<ImageCase>& info) { return info.param.name; });

// The number of bad inputs above, printed so that a run shows how many
// cases the suite covers.
TEST(BadInput, Count) {
  const size_t dataset_cases = AllDatasetCases().size() * 2;  // calibrate and plan
  const size_t flag_cases = FlagCases().size();
  const size_t scenario_cases = ScenarioCases().size() * 2;   // simulate and experiment
  const size_t unwritable_cases = UnwritableCases().size() * 2;
  const size_t image_cases = ImageCases().size();
  const size_t total = dataset_cases + flag_cases + scenario_cases + unwritable_cases + image_cases;
  std::printf("bad inputs: %zu dataset runs (%zu cases x 2 programs), %zu flag runs, %zu scenario runs, "
              "%zu unwritable-output runs, %zu bad images: %zu in all\n",
              dataset_cases, AllDatasetCases().size(), flag_cases, scenario_cases, unwritable_cases, image_cases,
              total);
  EXPECT_GT(total, 100u);
}

}  // namespace
}  // namespace activecal::apptest

// End to end: activecal_check accepts the hand-written JSON dataset from "a
// tool outside the project" and every shipped dataset, and rejects bad copies
// with exit 1 and one stderr line naming the file, the key and the reason.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

const std::string kExternal = ACTIVECAL_SOURCE_DIR "/tests/data/external_json";

Result RunCheck(const std::string& args) { return RunProgram("activecal_check", args); }

Result CheckDataset(const std::string& dir) { return RunCheck("--dataset=" + Quote(dir)); }

// One line, naming everything expected, and no sign of a crash.
void ExpectCleanFailure(const Result& r, const std::vector<std::string>& expected) {
  apptest::ExpectCleanFailure(r, "activecal_check", expected);
}

TEST(CheckApp, AcceptsExternalJsonDataset) {
  const Result r = CheckDataset(kExternal);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("external-tool-example"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("base planar, 5-joint arm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stations:     2\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("observations: 2 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("8 points, 8 segments, 1 circles, 0 spheres"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("16 points, 8 segments, 2 conics"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ground_truth.json (valid)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("unknown keys"), std::string::npos) << r.out;
}

TEST(CheckApp, MissingFlag) {
  ExpectCleanFailure(RunCheck(""), {"--dataset is required"});
}

TEST(CheckApp, MissingFolder) {
  TempDir tmp;
  ExpectCleanFailure(CheckDataset(tmp.Sub("nothing")), {tmp.Sub("nothing"), "not found"});
}

TEST(CheckApp, FolderWithoutDataset) {
  TempDir tmp;
  ExpectCleanFailure(CheckDataset(tmp.path()), {tmp.path(), "no dataset.yaml or dataset.json"});
}

// A copy of the external dataset with one textual edit of dataset.json (or
// ground_truth.json).
struct Edit {
  std::string name;
  std::string file;  // dataset.json or ground_truth.json
  std::string from, to;
  std::vector<std::string> expected;  // key path and reason
};

class CheckAppBadCopy : public ::testing::TestWithParam<Edit> {};

TEST_P(CheckAppBadCopy, RejectsWithOneClearLine) {
  const Edit& edit = GetParam();
  TempDir tmp;
  for (const char* f : {"dataset.json", "ground_truth.json"}) {
    fs::copy_file(kExternal + "/" + f, tmp.Sub(f));
  }
  const std::string file = tmp.Sub(edit.file);
  std::string text = ReadAll(file);
  if (edit.from.empty()) {
    text = edit.to;  // replace the whole file
  } else {
    const size_t at = text.find(edit.from);
    ASSERT_NE(at, std::string::npos) << "edit target not found: " << edit.from;
    ASSERT_EQ(text.find(edit.from, at + 1), std::string::npos) << "edit target not unique";
    text.replace(at, edit.from.size(), edit.to);
  }
  WriteText(file, text);
  std::vector<std::string> expected = edit.expected;
  expected.push_back(file + ": ");
  ExpectCleanFailure(CheckDataset(tmp.path()), expected);
}

const std::vector<Edit> kEdits = {
    {"Empty", "dataset.json", "", "", {"file is empty"}},
    {"Truncated", "dataset.json", "", "{\"format\": \"activecal-dataset/1\", \"camera\": {\"image_size\": [640,",
     {"malformed JSON at line 1"}},
    {"WrongFormat", "dataset.json", "activecal-dataset/1", "activecal-dataset/9",
     {"format: expected 'activecal-dataset/1', got 'activecal-dataset/9'"}},
    {"MissingKey", "dataset.json", "\"scale_x\": 1.0,", "", {"camera.scale_x: missing required key"}},
    {"WrongLength", "dataset.json", "\"principal_point\": [320.0, 240.0]", "\"principal_point\": [320.0]",
     {"camera.principal_point: expected 2 numbers (cx, cy), got 1"}},
    {"NaN", "dataset.json", "\"focal_length\": 800.0", "\"focal_length\": NaN",
     {"camera.focal_length: NaN is not allowed"}},
    {"Infinity", "dataset.json", "[0.1, 0.1, 0]", "[0.1, Infinity, 0]",
     {"landmark.points[2][1]: Inf is not allowed"}},
    {"StringForNumber", "dataset.json", "\"radius\": 0.02", "\"radius\": \"0.02\"",
     {"landmark.circles[0].radius: expected a number, got the string '0.02'"}},
    {"NegativeFocalLength", "dataset.json", "\"focal_length\": 800.0", "\"focal_length\": -800.0",
     {"camera.focal_length: must be positive, got -800"}},
    {"NegativeRadius", "dataset.json", "\"radius\": 0.02", "\"radius\": -0.02",
     {"landmark.circles[0].radius: must be positive"}},
    {"UnknownPointId", "dataset.json", "{\"id\": 7, \"uv\": [283.959, 166.151]}",
     "{\"id\": 9, \"uv\": [283.959, 166.151]}",
     {"observations[0].points[7].id: unknown point id 9 (landmark.points has 8 points)"}},
    {"SegmentEndpointOutOfRange", "dataset.json", "[7, 4]]", "[7, 8]]",
     {"landmark.segments[7][1]: unknown point id 8"}},
    {"StationOutOfRange", "dataset.json", "\"station\": 1,", "\"station\": 2,",
     {"observations[1].station: station index 2 out of range (the dataset has 2 stations)"}},
    {"JointCount", "dataset.json", "[-0.02, 0.1, -0.1, 0.0, 0.01]", "[-0.02, 0.1, -0.1, 0.0]",
     {"observations[0].joints: expected 5 numbers (the DH table has 5 joints), got 4"}},
    {"RotationNotOrthonormal", "dataset.json", "[[0, 0, 1], [1, 0, 0], [0, 1, 0]]",
     "[[0, 0, 1.01], [1, 0, 0], [0, 1, 0]]",
     {"robot.hand_from_camera.rotation: rotation not orthonormal to 1e-3"}},
    {"BothJointsAndBaseFromHand", "dataset.json", "\"station\": 1,",
     "\"station\": 1, \"base_from_hand\": {\"rotation\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "
     "\"translation\": [0, 0, 1]},",
     {"observations[1]: give exactly one of joints and base_from_hand, got both"}},
    {"ImageMissing", "dataset.json", "\"station\": 0,", "\"station\": 0, \"image\": \"images/000.png\",",
     {"observations[0].image: image file not found: "}},
    {"GroundTruthStationCount", "ground_truth.json", "[[0.0, 0.0, 0.0], [0.4, -0.6, 0.12]]",
     "[[0.0, 0.0, 0.0]]", {"stations: expected 2 stations (as in the dataset), got 1"}},
    {"GroundTruthMalformed", "ground_truth.json", "\"format\"", "\"format\" \"", {"malformed JSON"}},
};

INSTANTIATE_TEST_SUITE_P(Edits, CheckAppBadCopy, ::testing::ValuesIn(kEdits),
                         [](const ::testing::TestParamInfo<Edit>& info) { return info.param.name; });

TEST(CheckApp, ListsUnknownKeysButAccepts) {
  TempDir tmp;
  for (const char* f : {"dataset.json", "ground_truth.json"}) {
    fs::copy_file(kExternal + "/" + f, tmp.Sub(f));
  }
  std::string text = ReadAll(tmp.Sub("dataset.json"));
  const std::string from = "\"scale_x\": 1.0,";
  text.replace(text.find(from), from.size(), from + " \"pixel_pich\": [1e-5, 1e-5],");
  WriteText(tmp.Sub("dataset.json"), text);
  const Result r = CheckDataset(tmp.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("unknown keys: 1, ignored (misspelt?): camera.pixel_pich\n"), std::string::npos)
      << r.out;
}

// Every dataset the project ships must pass.
TEST(CheckApp, AcceptsEveryShippedDataset) {
  const fs::path root = ACTIVECAL_SOURCE_DIR "/datasets";
  std::vector<std::string> dirs;
  std::error_code ec;
  if (fs::is_directory(root, ec)) {
    for (auto it = fs::recursive_directory_iterator(root, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      const std::string name = it->path().filename().string();
      if (name == "dataset.yaml" || name == "dataset.json") {
        dirs.push_back(it->path().parent_path().string());
      }
    }
  }
  if (dirs.empty()) GTEST_SKIP() << "no dataset.yaml or dataset.json under " << root;
  for (const std::string& dir : dirs) {
    SCOPED_TRACE(dir);
    const Result r = CheckDataset(dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("valid\n"), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace activecal::apptest

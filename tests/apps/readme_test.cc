// The README's "Calibrate your own robot in five commands", run as written:
// the shell block is read from README.md and run by bash in a fresh folder
// beside the shared real sets (../shared/datasets/real/, as from the
// repository's root), with build/ pointing at this build. Each command must
// succeed and leave what the README says it does: the dataset, the result
// and its report, and the exports it greps.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

namespace fs = std::filesystem;

// The lines of the first ```sh block after the heading.
std::vector<std::string> ReadmeBlock(const std::string& heading) {
  std::istringstream in(ReadAll(std::string(ACTIVECAL_SOURCE_DIR) + "/README.md"));
  std::vector<std::string> lines;
  bool after_heading = false, inside = false;
  for (std::string line; std::getline(in, line);) {
    if (!after_heading) {
      after_heading = line == heading;
    } else if (!inside) {
      inside = line == "```sh";
    } else if (line == "```") {
      break;
    } else {
      lines.push_back(line);
    }
  }
  return lines;
}

TEST(ReadmeRealData, FiveCommandsRunAsWritten) {
  const fs::path shared = fs::path(ACTIVECAL_SOURCE_DIR).parent_path() / "shared";
  if (!fs::is_directory(shared / "datasets/real/visp_hand_eye/eye_in_hand"))
    GTEST_SKIP() << "no shared real sets at " << shared;
  const std::vector<std::string> block = ReadmeBlock("## Calibrate your own robot in five commands");
  ASSERT_EQ(block.size(), 6u) << "R=... and the five commands";
  ASSERT_EQ(block[0].rfind("R=../shared/", 0), 0u) << block[0];
  // A root of our own: shared/ beside it, build/ this build's.
  TempDir tmp("activecal_readme");
  const fs::path root = fs::path(tmp.path()) / "repo";
  fs::create_directories(root);
  fs::create_directory_symlink(shared, fs::path(tmp.path()) / "shared");
  fs::create_directory_symlink(fs::path(BinDir()).parent_path(), root / "build");
  std::string script = "set -e\ncd " + Quote(root.string()) + "\n";
  for (size_t i = 0; i < block.size(); ++i) {
    script += block[i] + "\n";
    if (i > 0) script += "echo '== command " + std::to_string(i) + " done'\n";
  }
  const std::string script_path = tmp.Sub("readme.sh"), out = tmp.Sub("out"), err = tmp.Sub("err");
  std::ofstream(script_path) << script;
  const Result r = FromWaitStatus(std::system(("bash " + Quote(script_path) + " >" + Quote(out) + " 2>" + Quote(err)).c_str()),
                                  out, err);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (int i = 1; i <= 5; ++i) EXPECT_NE(r.out.find("== command " + std::to_string(i) + " done"), std::string::npos);
  for (const char* f : {"my_robot/dataset.yaml", "my_robot/result.yaml", "my_robot/report/report.html",
                        "my_robot/result_exports.yaml", "my_robot/result_exports.urdf"})
    EXPECT_TRUE(fs::is_regular_file(root / f)) << f;
  // 4. and 5.: the hand-eye in every form, and the tf lines.
  EXPECT_NE(r.out.find("name: \"hand_eye\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ros2 run tf2_ros static_transform_publisher"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace activecal::apptest

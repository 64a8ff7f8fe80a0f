// No output is written through a symbolic link under an output folder: a
// link planted at report/overlays (pointing anywhere) makes the run refuse
// with one message naming it, and nothing lands where it points
// (apps/common/output_transaction.cc).
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

namespace fs = std::filesystem;

TEST(OutputLinks, ALinkPlantedUnderTheReportFolderIsRefused) {
  TempDir tmp("activecal_output_links");
  const std::string report = tmp.Sub("report"), target = tmp.Sub("elsewhere");
  fs::create_directories(report);
  fs::create_directories(target);
  fs::create_directory_symlink(target, report + "/overlays");
  const Result r = RunProgram("activecal_calibrate", "--dataset=" + Quote(ACTIVECAL_SOURCE_DIR "/datasets/corridor_images") +
                                                         " --out=" + Quote(tmp.Sub("result.yaml")) +
                                                         " --report=" + Quote(report) + " --sigma_px=0.05");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.err.find("overlays: is a symbolic link"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(target));
  EXPECT_FALSE(fs::exists(tmp.Sub("result.yaml")));
}

}  // namespace
}  // namespace activecal::apptest

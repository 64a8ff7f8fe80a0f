// End-to-end: activecal_calibrate on a shipped dataset writes the result
// (YAML and JSON) and the OpenCV camera file; bad flags give one line and
// exit 1 with nothing written.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

namespace {

namespace fs = std::filesystem;

// The shipped corridor dataset has 0.3 px noise: refined stations within
// this of the truth.
constexpr double kCorridorStationRmsM = 0.3;

std::string Bin() {
  const char* b = std::getenv("ACTIVECAL_BIN");
  return b ? b : ACTIVECAL_BINARY_DIR "/bin";
}

int RunCalibrate(const std::string& args, const std::string& log) {
  const std::string cmd = Bin() + "/activecal_calibrate " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WEXITSTATUS(status);
}

fs::path TempDir() {
  std::string templ = (fs::temp_directory_path() / "activecal_calibrate_XXXXXX").string();
  return fs::path(mkdtemp(templ.data()));
}

TEST(CalibrateApp, WritesResultCameraFileAndErrors) {
  const fs::path dir = TempDir();
  const std::string out = (dir / "result.yaml").string();
  ASSERT_EQ(RunCalibrate("--dataset=" ACTIVECAL_SOURCE_DIR "/datasets/corridor --sigma_px=0.3 --out=" +
                             out,
                         (dir / "log").string()),
            0);
  const YAML::Node doc = YAML::LoadFile(out);
  EXPECT_EQ(doc["format"].as<std::string>(), "activecal-result/1");
  for (const char* section : {"closed_form", "refined"}) {
    ASSERT_TRUE(doc[section]) << section;
    EXPECT_EQ(doc[section]["stations"].size(), 6u);
    EXPECT_TRUE(doc[section]["camera"]["focal_length"]);
    EXPECT_TRUE(doc[section]["hand_from_camera"]["rotation"]);
    EXPECT_TRUE(doc[section]["reprojection_rms_px"]);
  }
  for (const char* key : {"iterations", "solve_seconds", "termination", "outliers"}) {
    EXPECT_TRUE(doc["refined"][key]) << key;
  }
  EXPECT_EQ(doc["refined"]["stations"][0]["covariance"].size(), 3u);
  EXPECT_LT(doc["errors"]["refined"]["station_position_rms_m"].as<double>(), kCorridorStationRmsM);
  cv::FileStorage fs((dir / "result_camera.yml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  EXPECT_EQ(k.rows, 3);
  EXPECT_EQ(d.total(), 5u);
  fs::remove_all(dir);
}

TEST(CalibrateApp, JsonOutputParses) {
  const fs::path dir = TempDir();
  const std::string out = (dir / "result.json").string();
  ASSERT_EQ(RunCalibrate("--dataset=" ACTIVECAL_SOURCE_DIR "/datasets/box --out=" + out,
                         (dir / "log").string()),
            0);
  const YAML::Node doc = YAML::LoadFile(out);  // yaml-cpp reads JSON
  EXPECT_EQ(doc["format"].as<std::string>(), "activecal-result/1");
  fs::remove_all(dir);
}

TEST(CalibrateApp, BadFlagsOneLineExitOneNothingWritten) {
  const fs::path dir = TempDir();
  const std::string out = (dir / "result.yaml").string();
  for (const std::string& flags :
       {std::string("--free=focal_lenght"), std::string("--loss=l1"), std::string("--sigma_px=0")}) {
    const std::string log = (dir / "log").string();
    EXPECT_EQ(RunCalibrate("--dataset=" ACTIVECAL_SOURCE_DIR "/datasets/corridor --out=" + out +
                               " " + flags,
                           log),
              1)
        << flags;
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    const std::string message = text.str();
    EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
    EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_EQ(RunCalibrate("--dataset=/nonexistent --out=" + out, (dir / "log").string()), 1);
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

}  // namespace

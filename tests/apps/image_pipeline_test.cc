// End to end on images: activecal_simulate --render writes an image
// dataset, activecal_calibrate detects the landmark in it (writing and then
// reusing detections.json), calibrates, and writes the report of --report.
#include <algorithm>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "tests/apps/app_runner.h"

namespace {

namespace fs = std::filesystem;
using activecal::apptest::ReadAll;
using activecal::apptest::Result;

// 12 rendered images (2 postures at each of the 6 corridor stations): the
// detector's ~0.05 px corners give stations to centimetres.
constexpr double kStationRmsM = 0.1;

Result Program(const std::string& name, const std::string& args) {
  return activecal::apptest::RunProgram(name, args);
}

class ImagePipeline : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string templ = (fs::temp_directory_path() / "activecal_pipeline_XXXXXX").string();
    ASSERT_NE(::mkdtemp(templ.data()), nullptr);
    dir_ = templ;
    const Result sim = Program("activecal_simulate", "--scenario=" ACTIVECAL_SOURCE_DIR
                                                  "/datasets/scenarios/corridor.yaml --postures=2 --render --out=" +
                                                      Dataset());
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
    ASSERT_NE(sim.out.find("12 images rendered"), std::string::npos) << sim.out;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Dataset() const { return (dir_ / "data").string(); }
  std::string Out(const std::string& name) const { return (dir_ / "out" / name).string(); }

  fs::path dir_;
};

TEST_F(ImagePipeline, DetectsCalibratesReportsAndReuses) {
  const std::string args = "--dataset=" + Dataset() + " --sigma_px=0.1 --out=" + Out("result.yaml") +
                           " --report=" + Out("report");
  const Result first = Program("activecal_calibrate", args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("images: 12 of 12 with the target found (0 detections reused"), std::string::npos)
      << first.out;
  const YAML::Node result = YAML::LoadFile(Out("result.yaml"));
  EXPECT_EQ(result["images"]["total"].as<int>(), 12);
  EXPECT_EQ(result["images"]["detected"].as<int>(), 12);
  EXPECT_EQ(result["images"]["left_out"].as<int>(), 0);
  EXPECT_LT(result["errors"]["refined"]["station_position_rms_m"].as<double>(), kStationRmsM);
  EXPECT_LT(result["refined"]["reprojection_rms_px"].as<double>(), 0.2);

  const YAML::Node detections = YAML::LoadFile(Out("detections.json"));
  EXPECT_EQ(detections["format"].as<std::string>(), "activecal-detections/1");
  EXPECT_EQ(detections["images"].size(), 12u);

  // The report: every part of it.
  const std::string md = ReadAll(Out("report/report.md"));
  for (const char* part : {"## Stations", "## Camera and hand-eye", "closed form", "refined sigma",
                           "cameras.ply", "## Images", "overlays/obs_011.png"})
    EXPECT_NE(md.find(part), std::string::npos) << part;
  for (const char* png : {"scene_oblique.png", "scene_top.png", "residuals_point.png", "residuals_segment.png"}) {
    const cv::Mat img = cv::imread(Out(std::string("report/") + png));
    EXPECT_FALSE(img.empty()) << png;
    EXPECT_NE(md.find(png), std::string::npos) << png;
  }
  const cv::Mat overlay = cv::imread(Out("report/overlays/obs_000.png"));
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.cols, 640);
  EXPECT_EQ(overlay.channels(), 3);
  // cameras.ply: a consistent header and as many edge lines as it says.
  std::istringstream ply(ReadAll(Out("report/cameras.ply")));
  std::string line;
  int vertices = -1, edges = -1, body = 0;
  bool header = true;
  while (std::getline(ply, line)) {
    if (header) {
      std::sscanf(line.c_str(), "element vertex %d", &vertices);
      std::sscanf(line.c_str(), "element edge %d", &edges);
      if (line == "end_header") header = false;
    } else {
      ++body;
    }
  }
  // Refined: 12 camera pyramids x 9 edges, 6 stations x 4, 6 ellipses x 48;
  // 8 landmark segments, 3 axes; closed form and truth: 6 stations x 4 and
  // 12 camera centres as 3-edge crosses each.
  EXPECT_EQ(edges, 12 * 9 + 6 * 4 + 6 * 48 + 8 + 3 + 2 * (6 * 4 + 12 * 3));
  EXPECT_EQ(vertices, 2 * edges);
  EXPECT_EQ(body, vertices + edges);

  // Second run: the detections are reused, the result is the same.
  const std::string before = ReadAll(Out("result.yaml"));
  const Result second = Program("activecal_calibrate", args);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.out.find("(12 detections reused, 0 left out)"), std::string::npos) << second.out;
  const YAML::Node again = YAML::LoadFile(Out("result.yaml"));
  EXPECT_EQ(again["refined"]["stations"][3]["x"].as<double>(), result["refined"]["stations"][3]["x"].as<double>());
}

TEST_F(ImagePipeline, BadImagesAreWarningsAndCounted) {
  // Two images spoiled: one truncated, one blank.
  const std::string a = Dataset() + "/images/000.png", b = Dataset() + "/images/005.png";
  const std::string bytes = ReadAll(a);
  std::ofstream(a, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ASSERT_TRUE(cv::imwrite(b, cv::Mat(480, 640, CV_8UC1, cv::Scalar(110))));
  const Result r = Program("activecal_calibrate", "--dataset=" + Dataset() + " --out=" + Out("result.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: observations[0]: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning: observations[5]: "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("libpng"), std::string::npos) << r.err;  // the library's own noise is silenced
  const YAML::Node result = YAML::LoadFile(Out("result.json"));
  EXPECT_EQ(result["images"]["left_out"].as<int>(), 2);
  EXPECT_EQ(result["images"]["detected"].as<int>(), 10);
}

TEST_F(ImagePipeline, NoUsableImageOneLineNothingWritten) {
  for (int i = 0; i < 12; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "/images/%03d.png", i);
    ASSERT_TRUE(cv::imwrite(Dataset() + name, cv::Mat(1, 1, CV_8UC1, cv::Scalar(0))));
  }
  const Result r = Program("activecal_calibrate", "--dataset=" + Dataset() + " --out=" + Out("result.yaml") +
                                                   " --report=" + Out("report"));
  EXPECT_FALSE(r.signaled);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("no usable image"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is 1x1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out("result.yaml")));
  EXPECT_FALSE(fs::exists(Out("report/report.md")));
}

TEST_F(ImagePipeline, ReportWithoutGnuplotStillWritten) {
  ::setenv("ACTIVECAL_GNUPLOT", "/nonexistent/gnuplot", 1);  // inherited by the program
  const Result r =
      Program("activecal_calibrate", "--dataset=" + Dataset() + " --out=" + Out("r.yaml") + " --report=" + Out("report"));
  ::unsetenv("ACTIVECAL_GNUPLOT");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("gnuplot not found"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(Out("report/report.md")));
  EXPECT_TRUE(fs::exists(Out("report/cameras.ply")));
  EXPECT_TRUE(fs::exists(Out("report/overlays/obs_000.png")));
  EXPECT_FALSE(fs::exists(Out("report/scene_top.png")));
}

TEST(SimulateRender, UndrawableLandmarkIsOneLine) {
  std::string templ = (fs::temp_directory_path() / "activecal_render_XXXXXX").string();
  ASSERT_NE(::mkdtemp(templ.data()), nullptr);
  const Result r = Program("activecal_simulate", "--scenario=" ACTIVECAL_SOURCE_DIR
                                              "/datasets/scenarios/round.yaml --render --out=" +
                                                  templ + "/data");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--render"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(templ + "/data/dataset.yaml"));
  fs::remove_all(templ);
}

}  // namespace

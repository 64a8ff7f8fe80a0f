// The camera files tools write (estimation/dataset/camera_formats.h), each
// shaped as its tool writes it, read to the same camera: RealSense JSON with
// its inverse model converted, FileStorage under other key names, a nested
// fx/fy/cx/cy mapping, a Kalibr camchain of two cameras chosen by resolution
// or key, a CameraInfo message as echoed; and what cannot be a camera named
// (a transposed matrix, a fisheye model, a file without a camera, with its
// keys).
#include "estimation/dataset/camera_formats.h"

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace activecal {
namespace {

namespace fs = std::filesystem;

// Read exactly: the numbers are the file's.
constexpr double kExact = 1e-12;
// The linear fit of OpenCV's model to RealSense's inverse one at a lens of
// k1 = -0.05 over 640 x 480, f = 600 px: the models differ at third order.
constexpr double kInverseFitPx = 0.05;

class CameraFormats : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("activecal_camera_formats_" + std::to_string(::getpid()))).string();
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
    return path;
  }
  StatusOr<CameraFile> Read(const std::string& name, const std::string& text, const CameraFileOptions& o = {}) {
    return ReadCameraFile(Write(name, text), o);
  }
  std::string dir_;
};

void ExpectCamera(const Camera& c, double fx, double fy, double cx, double cy) {
  EXPECT_NEAR(c.fx(), fx, kExact);
  EXPECT_NEAR(c.fy(), fy, kExact);
  EXPECT_NEAR(c.cx, cx, kExact);
  EXPECT_NEAR(c.cy, cy, kExact);
}

TEST_F(CameraFormats, RealSenseJsonWithBrownConradyIsReadAsOpenCvs) {
  auto c = Read("rs.json",
                "{\"width\": 1280, \"height\": 720, \"ppx\": 641.5, \"ppy\": 362.25, \"fx\": 910.5, \"fy\": 909.75,"
                " \"model\": \"brown_conrady\", \"coeffs\": [0.1, -0.2, 0.001, 0.002, 0.05]}");
  ASSERT_TRUE(c.ok()) << c.message();
  ExpectCamera(c->camera, 910.5, 909.75, 641.5, 362.25);
  EXPECT_EQ(c->camera.width, 1280);
  EXPECT_NEAR(c->camera.distortion[4], 0.05, kExact);
  EXPECT_NE(c->format.find("RealSense"), std::string::npos) << c->format;
  EXPECT_TRUE(c->notes.empty());
}

TEST_F(CameraFormats, RealSenseInverseModelIsConvertedAndSaysSo) {
  auto c = Read("rs.json",
                "{\"fx\": 600, \"fy\": 600, \"ppx\": 320, \"ppy\": 240, \"width\": 640, \"height\": 480,"
                " \"model\": \"inverse_brown_conrady\", \"coeffs\": [-0.05, 0, 0, 0, 0]}");
  ASSERT_TRUE(c.ok()) << c.message();
  ASSERT_EQ(c->notes.size(), 1u);
  EXPECT_NE(c->notes[0].find("inverse_brown_conrady' converted"), std::string::npos) << c->notes[0];
  // An undistorting k1 < 0 is a distorting k1 > 0 of about the same size.
  EXPECT_NEAR(c->camera.distortion[0], 0.05, 0.01);
  double worst = 1e9;
  FitOpenCvDistortion(BrownConradyVariant::kInverse, {-0.05, 0, 0, 0, 0}, 600, 600, 320, 240, 640, 480, &worst);
  EXPECT_LT(worst, kInverseFitPx);
  // All zero (what most colour streams report): nothing to convert.
  auto zero = Read("rs0.json",
                   "{\"fx\": 600, \"fy\": 600, \"ppx\": 320, \"ppy\": 240, \"model\": \"Inverse Brown Conrady\","
                   " \"coeffs\": [0, 0, 0, 0, 0]}");
  ASSERT_TRUE(zero.ok()) << zero.message();
  EXPECT_TRUE(zero->notes.empty());
}

// Modified Brown-Conrady without tangential terms is the plain model: the
// fit gives the coefficients back.
TEST_F(CameraFormats, TheFitIsExactWhereTheModelsAgree) {
  double worst = 1e9;
  const auto k = FitOpenCvDistortion(BrownConradyVariant::kModified, {-0.2, 0.05, 0, 0, 0.01}, 800, 790, 400, 300,
                                     800, 600, &worst);
  EXPECT_NEAR(k[0], -0.2, 1e-9);
  EXPECT_NEAR(k[1], 0.05, 1e-9);
  EXPECT_NEAR(k[2], 0.0, 1e-9);
  EXPECT_NEAR(k[4], 0.01, 1e-9);
  EXPECT_LT(worst, 1e-6);
}

TEST_F(CameraFormats, FileStorageUnderOtherKeyNamesInEverySyntax) {
  for (const char* ext : {".yml", ".xml", ".json"}) {
    SCOPED_TRACE(ext);
    const std::string path = dir_ + "/calib" + ext;
    {
      cv::FileStorage fs(path, cv::FileStorage::WRITE);
      fs << "Intrinsic" << (cv::Mat_<double>(3, 3) << 600, 0, 320, 0, 602, 240, 0, 0, 1);
      fs << "Distortion" << (cv::Mat_<double>(1, 5) << -0.1, 0.01, 0.001, -0.002, 0);
    }
    auto c = ReadCameraFile(path);
    ASSERT_TRUE(c.ok()) << c.message();
    ExpectCamera(c->camera, 600, 602, 320, 240);
    EXPECT_NEAR(c->camera.distortion[3], -0.002, kExact);
  }
  for (const char* names : {"K D", "cameraMatrix distCoeffs", "camera_matrix dist_coeffs", "mtx dist"}) {
    SCOPED_TRACE(names);
    const std::string n = names, k = n.substr(0, n.find(' ')), d = n.substr(n.find(' ') + 1);
    const std::string path = dir_ + "/c.yml";
    {
      cv::FileStorage fs(path, cv::FileStorage::WRITE);
      fs << k << (cv::Mat_<double>(3, 3) << 500, 0, 300, 0, 501, 200, 0, 0, 1);
      fs << d << (cv::Mat_<double>(1, 4) << 0.1, 0.2, 0.003, 0.004);
    }
    auto c = ReadCameraFile(path);
    ASSERT_TRUE(c.ok()) << c.message();
    ExpectCamera(c->camera, 500, 501, 300, 200);
    EXPECT_NEAR(c->camera.distortion[1], 0.2, kExact);
  }
}

TEST_F(CameraFormats, PlainFxFyUnderOneKey) {
  auto c = Read("params.yaml",
                "camera_params:\n  fx: 1200.5\n  fy: 1201\n  cx: 960.25\n  cy: 540\n  k1: -0.11\n  k2: 0.02\n"
                "  p1: 0.0005\n  p2: -0.0003\n  k3: 0.001\n");
  ASSERT_TRUE(c.ok()) << c.message();
  ExpectCamera(c->camera, 1200.5, 1201, 960.25, 540);
  EXPECT_NEAR(c->camera.distortion[0], -0.11, kExact);
  EXPECT_NEAR(c->camera.distortion[3], -0.0003, kExact);
  EXPECT_NEAR(c->camera.distortion[4], 0.001, kExact);
}

const char* kCamchain =
    "cam0:\n  camera_model: pinhole\n  intrinsics: [458.6, 457.3, 367.2, 248.4]\n  distortion_model: radtan\n"
    "  distortion_coeffs: [-0.28, 0.07, 0.0002, 1.8e-05]\n  resolution: [752, 480]\n  rostopic: /cam0/image_raw\n"
    "cam1:\n  camera_model: pinhole\n  intrinsics: [1457.4, 1456.1, 967.2, 548.1]\n  distortion_model: radtan\n"
    "  distortion_coeffs: [-0.1, 0.02, 0.0, 0.0]\n  resolution: [1920, 1080]\n  rostopic: /cam1/image_raw\n";

TEST_F(CameraFormats, KalibrCamchainChosenByResolutionOrKey) {
  CameraFileOptions by_size;
  by_size.image_width = 1920;
  by_size.image_height = 1080;
  auto c = Read("camchain.yaml", kCamchain, by_size);
  ASSERT_TRUE(c.ok()) << c.message();
  ExpectCamera(c->camera, 1457.4, 1456.1, 967.2, 548.1);
  EXPECT_NE(c->format.find("Kalibr camchain (cam1)"), std::string::npos) << c->format;
  ASSERT_EQ(c->notes.size(), 1u);
  CameraFileOptions by_key;
  by_key.key = "cam0";
  auto c0 = Read("camchain.yaml", kCamchain, by_key);
  ASSERT_TRUE(c0.ok()) << c0.message();
  ExpectCamera(c0->camera, 458.6, 457.3, 367.2, 248.4);
  EXPECT_NEAR(c0->camera.distortion[3], 1.8e-05, kExact);
  auto neither = Read("camchain.yaml", kCamchain);
  ASSERT_FALSE(neither.ok());
  EXPECT_NE(neither.message().find("2 cameras in one file"), std::string::npos) << neither.message();
  EXPECT_NE(neither.message().find("--intrinsics_key"), std::string::npos) << neither.message();
  std::string omni = kCamchain;
  omni.replace(omni.find("pinhole"), 7, "omni");
  auto refused = Read("omni.yaml", omni, by_key);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("cam0.camera_model: 'omni' is not supported"), std::string::npos)
      << refused.message();
}

TEST_F(CameraFormats, CameraInfoMessageAsEchoed) {
  for (const char* k : {"k", "K"}) {
    SCOPED_TRACE(k);
    const std::string d = std::string(k) == "k" ? "d" : "D";
    auto c = Read("echo.yaml", std::string("header:\n  frame_id: camera_color_optical_frame\nheight: 480\nwidth: 640\n"
                                           "distortion_model: plumb_bob\n") +
                                   d + ": [0.01, -0.02, 0.0, 0.0, 0.0]\n" + k +
                                   ": [615.1, 0.0, 322.3, 0.0, 615.4, 241.7, 0.0, 0.0, 1.0]\n"
                                   "r: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n");
    ASSERT_TRUE(c.ok()) << c.message();
    ExpectCamera(c->camera, 615.1, 615.4, 322.3, 241.7);
    EXPECT_EQ(c->camera.height, 480);
    EXPECT_NEAR(c->camera.distortion[1], -0.02, kExact);
  }
}

TEST_F(CameraFormats, WhatCannotBeACameraIsNamed) {
  auto transposed = Read("t.yaml", "K: [600, 0, 0, 0, 600, 0, 320, 240, 1]\n");
  ASSERT_FALSE(transposed.ok());
  EXPECT_NE(transposed.message().find("column by column"), std::string::npos) << transposed.message();
  auto fisheye = Read("f.json", "{\"fx\": 600, \"fy\": 600, \"cx\": 320, \"cy\": 240, \"model\": \"kannala_brandt4\","
                                " \"coeffs\": [0.1, 0, 0, 0]}");
  ASSERT_FALSE(fisheye.ok());
  EXPECT_NE(fisheye.message().find("model: 'kannala_brandt4' is not supported"), std::string::npos)
      << fisheye.message();
  auto none = Read("none.yaml", "focal: 600\nimage: {w: 640}\n");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("no camera found"), std::string::npos) << none.message();
  EXPECT_NE(none.message().find("its keys: focal, image"), std::string::npos) << none.message();
  auto no_centre = Read("nc.yaml", "fx: 600\nfy: 600\n");
  ASSERT_FALSE(no_centre.ok());
  EXPECT_NE(no_centre.message().find("principal point"), std::string::npos) << no_centre.message();
  auto long_list = Read("d.yaml", "fx: 600\nfy: 600\ncx: 320\ncy: 240\nD: [0.1, 0.2, 0.3]\n");
  ASSERT_FALSE(long_list.ok());
  EXPECT_NE(long_list.message().find("D: expected 4 or 5 coefficients"), std::string::npos) << long_list.message();
  auto twice = Read("two.yaml", "K: [600, 0, 320, 0, 600, 240, 0, 0, 1]\ncamera_matrix: [600, 0, 320, 0, 600, 240, 0, 0, 1]\n");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.message().find("second camera matrix"), std::string::npos) << twice.message();
}

}  // namespace
}  // namespace activecal

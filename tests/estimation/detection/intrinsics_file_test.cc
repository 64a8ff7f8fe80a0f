// The importers' camera files (estimation/detection/folder_import.h
// ReadIntrinsicsFile, real_import.h VispCameraXml): what each format says
// read as it says it, and what they could not read named (datasets/FORMAT.md): a
// fisheye camera_info refused by its model, a duplicate key refused, XML
// comments ignored, two camera models and malformed numbers refused, a FIFO
// never opened.
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "estimation/detection/folder_import.h"
#include "estimation/detection/real_import.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

class IntrinsicsFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("activecal_intrinsics_" + std::to_string(::getpid()))).string();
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
  std::string dir_;
};

const char* kCameraInfo =
    "image_width: 640\nimage_height: 480\ncamera_name: cam\n"
    "camera_matrix: {rows: 3, cols: 3, data: [600, 0, 320, 0, 602, 240, 0, 0, 1]}\n"
    "distortion_model: MODEL\n"
    "distortion_coefficients: {rows: 1, cols: 5, data: [-0.1, 0.01, 0.001, -0.002, 0]}\n";

std::string WithModel(const std::string& model) {
  std::string s = kCameraInfo;
  s.replace(s.find("MODEL"), 5, model);
  return s;
}

// OpenCV's own camera file, as calibrateCamera's users write it, in each of
// FileStorage's three syntaxes; and one whose matrix declares 10^5 x 10^5
// (`>>` would allocate it: pose_file_fuzzer) is not read as a matrix.
TEST_F(IntrinsicsFile, OpenCvFileStorageInEverySyntax) {
  for (const char* ext : {".yml", ".xml", ".json"}) {
    SCOPED_TRACE(ext);
    const std::string path = dir_ + "/camera" + ext;
    {
      cv::FileStorage fs(path, cv::FileStorage::WRITE);
      fs << "image_width" << 640 << "image_height" << 480;
      fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 600, 0, 320, 0, 602, 240, 0, 0, 1);
      fs << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << -0.1, 0.01, 0.001, -0.002, 0);
    }
    auto c = ReadIntrinsicsFile(path);
    ASSERT_TRUE(c.ok()) << c.message();
    EXPECT_DOUBLE_EQ(c->fx(), 600.0);
    EXPECT_DOUBLE_EQ(c->fy(), 602.0);
    EXPECT_DOUBLE_EQ(c->cx, 320.0);
    EXPECT_DOUBLE_EQ(c->distortion[0], -0.1);
  }
  const std::string huge = Write("huge.yml",
                                 "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 100000\n  cols: 100000\n  dt: d\n"
                                 "  data: [600., 0., 320., 0., 600., 240., 0., 0., 1.]\n");
  EXPECT_FALSE(ReadIntrinsicsFile(huge).ok());
  // A truncated XML declaration: OpenCV's XML parser dereferenced null on it.
  EXPECT_FALSE(ReadIntrinsicsFile(Write("truncated.xml", "<?xml vern=")).ok());
  EXPECT_FALSE(ReadIntrinsicsFile(Write("other.xml", "<?xml version=\"1.0\"?>\n<camera><fx>600</fx></camera>\n")).ok());
}

TEST_F(IntrinsicsFile, CameraInfoPlumbBobIsReadWithItsResolution) {
  auto c = ReadIntrinsicsFile(Write("info.yaml", WithModel("plumb_bob")));
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_DOUBLE_EQ(c->fy(), 602.0);
  EXPECT_DOUBLE_EQ(c->cx, 320.0);
  EXPECT_DOUBLE_EQ(c->distortion[2], 0.001);
  EXPECT_EQ(c->width, 640);
  EXPECT_EQ(c->height, 480);
}

TEST_F(IntrinsicsFile, AFisheyeModelIsRefusedByName) {
  auto c = ReadIntrinsicsFile(Write("info.yaml", WithModel("equidistant")));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.message().find("distortion_model: 'equidistant' is not supported"), std::string::npos) << c.message();
}

TEST_F(IntrinsicsFile, ADuplicateKeyIsRefused) {
  auto c = ReadIntrinsicsFile(Write("info.yaml", WithModel("plumb_bob") + "image_width: 1280\n"));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.message().find("image_width"), std::string::npos) << c.message();
  EXPECT_NE(c.message().find("duplicate"), std::string::npos) << c.message();
}

TEST_F(IntrinsicsFile, VispXmlIsReadAsXml) {
  const std::string model =
      "<camera><name>Camera</name><image_width>640</image_width><model><type>perspectiveProjWithDistortion</type>"
      "<px>601.5</px><py>602.25</py><u0>321</u0><v0>236.5</v0><kud>-0.05</kud></model></camera>";
  auto c = ReadIntrinsicsFile(
      Write("cam.xml", "<?xml version=\"1.0\"?>\n<root><!-- <px>1</px> an old value -->" + model + "</root>\n"));
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_DOUBLE_EQ(c->fy(), 602.25);
  EXPECT_DOUBLE_EQ(c->distortion[0], -0.05);
  auto two = ReadIntrinsicsFile(Write("two.xml", "<?xml version=\"1.0\"?>\n<root>" + model + model + "</root>\n"));
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.message().find("2 camera models"), std::string::npos) << two.message();
  std::string bad = model;
  bad.replace(bad.find("601.5"), 5, "607.5.3");
  auto number = ReadIntrinsicsFile(Write("bad.xml", "<?xml version=\"1.0\"?>\n<root>" + bad + "</root>\n"));
  ASSERT_FALSE(number.ok());
  EXPECT_NE(number.message().find("<px>"), std::string::npos) << number.message();
  // A long number is no stack overflow (std::regex recursed on it).
  std::string long_number = model;
  long_number.replace(long_number.find("601.5"), 5, std::string(200000, '1'));
  auto huge = ReadIntrinsicsFile(Write("long.xml", "<?xml version=\"1.0\"?>\n<root>" + long_number + "</root>\n"));
  EXPECT_TRUE(huge.ok() || !huge.message().empty());
}

TEST_F(IntrinsicsFile, AFifoIsNeverOpened) {
  const std::string path = dir_ + "/fifo.yaml";
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  auto c = ReadIntrinsicsFile(path);  // would block forever if opened
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.message().find("FIFO"), std::string::npos) << c.message();
}

}  // namespace
}  // namespace activecal

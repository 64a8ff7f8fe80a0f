// The image codecs reached through the lazily loaded module (image_codec.h):
// round trips, the errors a user's bad image gets, and that this test binary,
// which links only activecal::dataset, has OpenCV's imgcodecs loaded only
// once an image is decoded.
#include "estimation/io/image_codec.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace activecal {
namespace {

namespace fs = std::filesystem;

bool Mapped(const std::string& library) {
  std::ifstream maps("/proc/self/maps");
  std::stringstream s;
  s << maps.rdbuf();
  return s.str().find(library) != std::string::npos;
}

cv::Mat Gradient(int type) {
  cv::Mat image(30, 40, type);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) {
      if (type == CV_8UC1) image.at<uchar>(r, c) = static_cast<uchar>(3 * r + 2 * c);
      else image.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(r), static_cast<uchar>(c), 200);
    }
  return image;
}

std::string AsString(const std::vector<unsigned char>& bytes) { return std::string(bytes.begin(), bytes.end()); }

// Runs first in this binary (gtest's order within the file): nothing has
// decoded an image yet.
TEST(ImageCodec, LoadedOnTheFirstImageOnly) {
  if (!Mapped("libactivecal_image_codec")) {
    EXPECT_FALSE(Mapped("libopencv_imgcodecs")) << "linked at start: every program start pays for GDAL and GDCM";
  }
  ASSERT_TRUE(EncodeImage(".png", Gradient(CV_8UC1)).ok());
  EXPECT_TRUE(Mapped("libactivecal_image_codec"));
  EXPECT_TRUE(Mapped("libopencv_imgcodecs"));
}

TEST(ImageCodec, PngRoundTripIsExact) {
  for (int type : {CV_8UC1, CV_8UC3}) {
    const cv::Mat image = Gradient(type);
    const auto png = EncodeImage(".png", image);
    ASSERT_TRUE(png.ok()) << png.message();
    const auto back = DecodeImage(AsString(*png), type == CV_8UC1 ? DecodeAs::kGrey : DecodeAs::kColour);
    ASSERT_TRUE(back.ok()) << back.message();
    ASSERT_EQ(back->type(), type);
    EXPECT_EQ(cv::norm(*back, image, cv::NORM_INF), 0.0);
  }
  // A colour file decoded as grey is one channel.
  const auto colour = EncodeImage(".png", Gradient(CV_8UC3));
  ASSERT_TRUE(colour.ok());
  const auto grey = DecodeImage(AsString(*colour), DecodeAs::kGrey);
  ASSERT_TRUE(grey.ok());
  EXPECT_EQ(grey->channels(), 1);
}

TEST(ImageCodec, BadBytesGetAReasonNotAnException) {
  const auto garbage = DecodeImage(std::string(100, 'x'), DecodeAs::kGrey);
  ASSERT_FALSE(garbage.ok());
  EXPECT_EQ(garbage.message(), "cannot be decoded (not an image, or truncated)");
  EXPECT_FALSE(DecodeImage("", DecodeAs::kGrey).ok());
  // A PNG cut in half (libpng's own message, printed to stderr, is the
  // caller's to silence: image_file.cc's DecodeGreyImage does).
  const auto png = EncodeImage(".png", Gradient(CV_8UC1));
  ASSERT_TRUE(png.ok());
  const std::string half = AsString(*png).substr(0, png->size() / 2);
  const auto cut = DecodeImage(half, DecodeAs::kGrey);
  EXPECT_FALSE(cut.ok());
  EXPECT_EQ(cut.message().rfind("cannot be decoded (", 0), 0u) << cut.message();
}

TEST(ImageCodec, WriteErrorsNameThePath) {
  const fs::path dir = fs::temp_directory_path() / ("activecal_codec_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const cv::Mat image = Gradient(CV_8UC1);
  const std::string good = (dir / "a.png").string();
  ASSERT_TRUE(WriteImageFile(good, image).ok());
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto back = DecodeImage(bytes, DecodeAs::kGrey);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(cv::norm(*back, image, cv::NORM_INF), 0.0);

  const std::string missing = (dir / "no" / "such" / "b.png").string();
  const Status m = WriteImageFile(missing, image);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.message().find(missing + ": cannot write the image"), std::string::npos) << m.message();
  const std::string unnamed = (dir / "c").string();
  const Status u = WriteImageFile(unnamed, image);
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.message().find(unnamed), std::string::npos);
  const std::string odd = (dir / "d.nosuchformat").string();
  const Status o = WriteImageFile(odd, image);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.message().find(odd + ": cannot write the image ("), std::string::npos) << o.message();
  EXPECT_FALSE(fs::exists(odd));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace activecal

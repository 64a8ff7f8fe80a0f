// Image files read for the detectors (estimation/detection/image_file.h):
// the header of every format OpenCV writes gives the size that the decoder
// then finds, and a header that declares too large an image, or another size
// than the camera's, is refused before a pixel is decoded.
#include "estimation/detection/image_file.h"

#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "estimation/io/input_guard.h"

namespace activecal {
namespace {

std::string Encode(const cv::Mat& image, const std::string& extension) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(extension, image, bytes)) return "";
  return std::string(bytes.begin(), bytes.end());
}

// A test image with some structure (so that every codec has work to do).
cv::Mat Pattern(int width, int height, int type = CV_8UC1) {
  cv::Mat image(height, width, type, cv::Scalar::all(40));
  cv::rectangle(image, cv::Rect(width / 4, height / 4, width / 2, height / 2), cv::Scalar::all(200), cv::FILLED);
  return image;
}

TEST(ImageFile, HeadersGiveTheDecodedSizeForEveryFormat) {
  for (const std::string ext : {".png", ".jpg", ".bmp", ".tiff", ".pgm", ".ppm", ".pbm", ".pam", ".webp", ".ras"}) {
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{37, 23}, {640, 480}}) {
      const cv::Mat image = Pattern(w, h, ext == ".ppm" ? CV_8UC3 : CV_8UC1);
      const std::string bytes = Encode(image, ext);
      if (bytes.empty()) continue;  // a codec this OpenCV build lacks
      const StatusOr<ImageHeader> header = ReadImageHeader(bytes);
      ASSERT_TRUE(header.ok()) << ext << ": " << header.message();
      EXPECT_EQ(header->width, w) << ext;
      EXPECT_EQ(header->height, h) << ext;
      const StatusOr<cv::Mat> decoded = DecodeGreyImage(bytes);
      ASSERT_TRUE(decoded.ok()) << ext << ": " << decoded.message();
      EXPECT_EQ(decoded->cols, w) << ext;
      EXPECT_EQ(decoded->rows, h) << ext;
      EXPECT_TRUE(CheckImageHeader(bytes, w, h).ok()) << ext;
      EXPECT_FALSE(CheckImageHeader(bytes, w + 1, h).ok()) << ext;
    }
  }
}

// A PNG that declares width x height and holds no pixel data: its header
// is all the reader may look at.
std::string PngHeaderOnly(uint32_t width, uint32_t height) {
  std::string s = "\x89PNG\r\n\x1a\n";
  s += std::string("\0\0\0\x0dIHDR", 8);
  for (uint32_t v : {width, height}) {
    for (int shift = 24; shift >= 0; shift -= 8) s += static_cast<char>((v >> shift) & 0xff);
  }
  s += std::string("\x08\x00\x00\x00\x00", 5);  // 8-bit grey
  s += std::string(4, '\0');                    // CRC (not checked by the header reader)
  return s;
}

TEST(ImageFile, OversizedImagesAreRefusedFromTheirHeader) {
  constexpr double kMaxSeconds = 0.1;  // no decoding happens
  for (const auto& [w, h] : std::vector<std::pair<uint32_t, uint32_t>>{{30000, 30000}, {70000, 10}, {1, 0x7fffffff}}) {
    const auto start = std::chrono::steady_clock::now();
    const StatusOr<ImageHeader> checked = CheckImageHeader(PngHeaderOnly(w, h));
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), kMaxSeconds);
    ASSERT_FALSE(checked.ok());
    EXPECT_NE(checked.message().find("above the limit"), std::string::npos) << checked.message();
  }
  // Within the limits but not the camera's size: refused before decoding
  // too, with the sizes named.
  const StatusOr<ImageHeader> other = CheckImageHeader(PngHeaderOnly(1280, 960), 640, 480);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.message().find("is 1280x960, camera.image_size says 640x480"), std::string::npos)
      << other.message();
}

TEST(ImageFile, TruncatedAndUnknownHeadersAreRefusedByName) {
  const std::string png = Encode(Pattern(64, 48), ".png");
  const std::string jpeg = Encode(Pattern(64, 48), ".jpg");
  EXPECT_FALSE(ReadImageHeader(png.substr(0, 20)).ok());
  EXPECT_FALSE(ReadImageHeader(jpeg.substr(0, 6)).ok());
  const StatusOr<ImageHeader> text = ReadImageHeader("not an image\n");
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.message().find("not an image"), std::string::npos);
  EXPECT_FALSE(ReadImageHeader("").ok());
  // JPEG 2000: refused by name, since its size is not read here.
  const StatusOr<ImageHeader> j2k = ReadImageHeader(std::string("\xff\x4f\xff\x51\x00\x29", 6));
  ASSERT_FALSE(j2k.ok());
  EXPECT_NE(j2k.message().find("JPEG 2000"), std::string::npos);
  // A truncated image whose header is whole: the decoder refuses it.
  const StatusOr<cv::Mat> cut = DecodeGreyImage(png.substr(0, png.size() / 2));
  EXPECT_FALSE(cut.ok());
}

}  // namespace
}  // namespace activecal

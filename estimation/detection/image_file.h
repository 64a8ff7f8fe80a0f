// Reading an image file for a detector, bounded before it is decoded: the
// file goes through the input guard (estimation/io/input_guard.h: a
// regular file within the image size limit), then its header gives the
// format and the dimensions, which must be within limits::kMaxImageSide and
// limits::kMaxImagePixels (and, when the caller knows it, the dataset's
// camera.image_size) before a pixel is decoded: a 30000 x 30000 PNG of a
// few kilobytes would otherwise take 900 MB to decode before its size could
// be checked. OpenCV 4.6 has no header-only reader, so the headers of the
// formats it decodes for us are read here: PNG, JPEG, BMP, TIFF (and
// BigTIFF), PNM/PAM/PFM, WebP and Sun raster. Others (JPEG 2000, OpenEXR,
// Radiance HDR) are refused by name: their sizes cannot be checked first.
#ifndef ACTIVECAL_ESTIMATION_DETECTION_IMAGE_FILE_H_
#define ACTIVECAL_ESTIMATION_DETECTION_IMAGE_FILE_H_

#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

#include "geometry/status.h"

namespace activecal {

struct ImageHeader {
  std::string format;  // "PNG", "JPEG", ...
  int64_t width = 0, height = 0;
  // JPEG: the decoder may turn the image by its EXIF orientation, so the
  // decoded width and height may be swapped.
  bool may_rotate = false;
};

// The header of an encoded image. The message is the reason alone ("not an
// image (no known signature)", "truncated PNG header", ...).
StatusOr<ImageHeader> ReadImageHeader(const std::string& bytes);

// The header, checked against the limits and, when expected_width > 0,
// against the expected size (either orientation for a JPEG): "is 1280x960,
// camera.image_size says 640x480".
StatusOr<ImageHeader> CheckImageHeader(const std::string& bytes, int expected_width = 0,
                                       int expected_height = 0);

// Decodes checked bytes to 8-bit grey; the codec libraries' own messages
// (libpng, libjpeg) are kept off stderr. An empty image is "cannot be
// decoded (not an image, or truncated)".
StatusOr<cv::Mat> DecodeGreyImage(const std::string& bytes);

// ReadInputFile + CheckImageHeader + DecodeGreyImage.
StatusOr<cv::Mat> ReadGreyImageFile(const std::string& path, int expected_width = 0, int expected_height = 0);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DETECTION_IMAGE_FILE_H_

// Image decoding and encoding through OpenCV's codecs (libopencv_imgcodecs),
// loaded the first time a program decodes or encodes an image.
//
// Why loaded and not linked: Debian's libopencv_imgcodecs links GDAL and
// GDCM and, through them, about 120 more shared libraries. Loading those and
// running their static initialisers costs about 0.14 s at every program start
// (an empty program linked to it starts in 0.15 s, without it in 0.01 s):
// a quarter of the bundled corridor's whole calibration, paid by every run,
// most of which decode no image at all. The codecs therefore live in a small
// module, libactivecal_image_codec.so (image_codec_module.cc), loaded once
// and kept.
//
// The module is looked for where $ACTIVECAL_IMAGE_CODEC_MODULE says, next
// to the running program (a program copied with its module keeps working),
// in the installed layout seen from the program (PREFIX/bin/../lib/
// activecal/), under the install prefix, then where this build wrote it.
#ifndef ACTIVECAL_ESTIMATION_IO_IMAGE_CODEC_H_
#define ACTIVECAL_ESTIMATION_IO_IMAGE_CODEC_H_

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geometry/status.h"

namespace activecal {

enum class DecodeAs {
  kGrey,    // 8-bit, one channel (cv::IMREAD_GRAYSCALE)
  kColour,  // 8-bit BGR (cv::IMREAD_COLOR)
};

// A place to look for the module before the others (the Python package
// names its own install's; $ACTIVECAL_IMAGE_CODEC_MODULE still comes
// first). Effective only before the first image is decoded or encoded.
void AddImageCodecModuleCandidate(const std::string& path);

// The module's path, loading it (programs' --version prints it); the error
// says where it was looked for.
StatusOr<std::string> ImageCodecModulePath();

// cv::imdecode of an image file's bytes. Errors: "cannot be decoded
// (<OpenCV's reason>)", "cannot be decoded (not an image, or truncated)",
// or, where the module cannot be loaded, a message naming its path.
StatusOr<cv::Mat> DecodeImage(const std::string& bytes, DecodeAs as);

// cv::imencode with OpenCV's default parameters; extension as ".png".
StatusOr<std::vector<unsigned char>> EncodeImage(const std::string& extension, const cv::Mat& image);

// Encodes the image by its file name's extension and writes it. Error
// messages name the path.
Status WriteImageFile(const std::string& path, const cv::Mat& image);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_IO_IMAGE_CODEC_H_

// The interface between activecal and its image codec module
// (libactivecal_image_codec.so, built from image_codec_module.cc): the one
// table of functions the module exports, read by image_codec.cc.
//
// Both sides are built together by the same compiler against the same
// OpenCV, so C++ types cross it; the table carries a version so that a
// module left behind by another build is refused instead of misread.
#ifndef ACTIVECAL_ESTIMATION_IO_IMAGE_CODEC_MODULE_H_
#define ACTIVECAL_ESTIMATION_IO_IMAGE_CODEC_MODULE_H_

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

extern "C" {

struct ActivecalImageCodecApi {
  int version;  // kActivecalImageCodecVersion of the module's build
  // cv::imdecode of size bytes, as 8-bit grey (grey != 0) or 8-bit BGR.
  // True with *out decoded; false with *error the reason.
  bool (*decode)(const unsigned char* data, std::size_t size, int grey, cv::Mat* out, std::string* error);
  // cv::imencode with OpenCV's default parameters; extension as ".png".
  bool (*encode)(const char* extension, const cv::Mat* image, std::vector<unsigned char>* out, std::string* error);
};

// The module's one exported symbol.
const ActivecalImageCodecApi* activecal_image_codec_api();

}  // extern "C"

constexpr int kActivecalImageCodecVersion = 1;
constexpr const char* kActivecalImageCodecSymbol = "activecal_image_codec_api";

#endif  // ACTIVECAL_ESTIMATION_IO_IMAGE_CODEC_MODULE_H_

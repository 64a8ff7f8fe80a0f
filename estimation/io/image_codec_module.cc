// libactivecal_image_codec.so: OpenCV's image codecs behind the table of
// image_codec_module.h. The only code of the project that links
// libopencv_imgcodecs; image_codec.cc loads it on the first image (why: see
// image_codec.h).
#include <exception>
#include <new>

#include <opencv2/imgcodecs.hpp>

#include "estimation/io/image_codec_module.h"

namespace {

// No exception crosses the table: OpenCV's reason becomes *error.
bool Decode(const unsigned char* data, std::size_t size, int grey, cv::Mat* out, std::string* error) {
  try {
    // imdecode only reads the buffer.
    const cv::Mat buffer(1, static_cast<int>(size), CV_8UC1, const_cast<unsigned char*>(data));
    *out = cv::imdecode(buffer, grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    *error = e.err;
    return false;
  } catch (const std::bad_alloc&) {
    *error = "out of memory";
    return false;
  } catch (const std::exception& e) {
    *error = e.what();
    return false;
  }
  if (out->empty()) {
    *error = "not an image, or truncated";
    return false;
  }
  return true;
}

bool Encode(const char* extension, const cv::Mat* image, std::vector<unsigned char>* out, std::string* error) {
  try {
    if (cv::imencode(extension, *image, *out)) return true;
    *error = std::string("OpenCV has no ") + extension + " writer for this image";
  } catch (const cv::Exception& e) {
    *error = e.err;
  } catch (const std::bad_alloc&) {
    *error = "out of memory";
  } catch (const std::exception& e) {
    *error = e.what();
  }
  return false;
}

const ActivecalImageCodecApi kApi = {kActivecalImageCodecVersion, &Decode, &Encode};

}  // namespace

extern "C" __attribute__((visibility("default"))) const ActivecalImageCodecApi* activecal_image_codec_api() {
  return &kApi;
}

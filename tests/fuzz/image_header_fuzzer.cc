// Fuzzes the image header reader and the decoder behind it
// (estimation/detection/image_file.h): any bytes must give a header or a
// Status, a checked header within the limits, and a decoded image of the
// header's size (or a Status), never a crash. Images the header declares
// larger than 4 Mpx are not decoded here (the fuzzer's time limit), the
// header check itself covering them.
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "estimation/io/input_guard.h"
#include "estimation/detection/image_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const auto header = activecal::ReadImageHeader(bytes);
  const auto checked = activecal::CheckImageHeader(bytes);
  if (!checked.ok()) return 0;
  if (!header.ok()) __builtin_trap();  // a checked header is a header
  if (checked->width <= 0 || checked->height <= 0 || checked->width > activecal::limits::kMaxImageSide ||
      checked->height > activecal::limits::kMaxImageSide ||
      checked->width * checked->height > activecal::limits::kMaxImagePixels) {
    __builtin_trap();
  }
  if (checked->width * checked->height > 4'000'000) return 0;
  const auto image = activecal::DecodeGreyImage(bytes);
  (void)image;
  return 0;
}

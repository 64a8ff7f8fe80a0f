#include "estimation/detection/grey_image.h"

#include <opencv2/imgproc.hpp>

namespace activecal {

StatusOr<cv::Mat> GreyImage(const cv::Mat& image) {
  if (image.empty()) return Status::Error("empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    return Status::Error("unsupported image type (need 8-bit grey or colour)");
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  return grey;
}

}  // namespace activecal

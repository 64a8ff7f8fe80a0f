// The one check and conversion every detector applies to its input image.
#ifndef ACTIVECAL_ESTIMATION_DETECTION_GREY_IMAGE_H_
#define ACTIVECAL_ESTIMATION_DETECTION_GREY_IMAGE_H_

#include <opencv2/core/mat.hpp>

#include "geometry/status.h"

namespace activecal {

// An 8-bit grey image from an 8-bit grey, BGR or BGRA one (the same data
// when already grey); an error for an empty image or any other type.
StatusOr<cv::Mat> GreyImage(const cv::Mat& image);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DETECTION_GREY_IMAGE_H_

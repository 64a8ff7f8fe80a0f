// Sub-pixel location of a step edge along a line across it, shared by the
// IRL-2001 detector (square sides) and the circle-grid detector (ellipse
// edge points).
//
// The profile I(s), s in [-h, h] along the unit vector n from p, is sampled
// by bilinear interpolation every 0.1 px. With I_in, I_out its plateaus (the
// means of its first and last samples), the ideal step at offset e with the
// same integral satisfies
//   int_{-h}^{h} I ds = I_in (e + h) + I_out (h - e),
// the first-moment estimate, exact for any symmetric blur whose support lies
// inside [-h, h].
#ifndef ACTIVECAL_ESTIMATION_DETECTION_SUBPIXEL_EDGES_H_
#define ACTIVECAL_ESTIMATION_DETECTION_SUBPIXEL_EDGES_H_

#include <optional>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace activecal {

// Bilinear interpolation of a CV_32FC1 image at pixel (u, v) (pixel centres
// on integers); NaN outside the interpolable area.
float BilinearAt(const cv::Mat& image_f32, double u, double v);

// The offset e (px, along n) of the step edge crossing the segment
// p + s n, s in [-h, h], or nullopt when the segment leaves the image, the
// contrast |I_out - I_in| is below min_contrast, or the step lies within
// 0.5 px of an end. `dark_to_light` demands I_out > I_in (else either sign).
std::optional<double> StepEdgeOffset(const cv::Mat& image_f32, const Eigen::Vector2d& p,
                                     const Eigen::Vector2d& n, double h, double min_contrast = 20.0,
                                     bool dark_to_light = true);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DETECTION_SUBPIXEL_EDGES_H_

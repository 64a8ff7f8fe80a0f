#include "estimation/detection/subpixel_edges.h"

#include <cmath>
#include <vector>

namespace activecal {
namespace {
constexpr double kStepPx = 0.1;
constexpr int kPlateauSamples = 4;  // samples averaged for each plateau
}  // namespace

float BilinearAt(const cv::Mat& img, double u, double v) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows) return NAN;
  const double a = u - x0, b = v - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  return static_cast<float>((1 - b) * ((1 - a) * r0[x0] + a * r0[x0 + 1]) +
                            b * ((1 - a) * r1[x0] + a * r1[x0 + 1]));
}

std::optional<double> StepEdgeOffset(const cv::Mat& img, const Eigen::Vector2d& p, const Eigen::Vector2d& n,
                                     double h, double min_contrast, bool dark_to_light) {
  const int steps = static_cast<int>(std::round(2.0 * h / kStepPx));
  if (steps < 2 * kPlateauSamples) return std::nullopt;
  const double ds = 2.0 * h / steps;
  std::vector<float> prof(steps + 1);
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d x = p + (-h + i * ds) * n;
    prof[i] = BilinearAt(img, x.x(), x.y());
    if (std::isnan(prof[i])) return std::nullopt;
  }
  double integral = 0.0;
  for (int i = 0; i < steps; ++i) integral += 0.5 * (prof[i] + prof[i + 1]) * ds;
  double in = 0.0, out = 0.0;
  for (int i = 0; i < kPlateauSamples; ++i) {
    in += prof[i] / kPlateauSamples;
    out += prof[steps - i] / kPlateauSamples;
  }
  if (dark_to_light ? (out - in < min_contrast) : (std::abs(out - in) < min_contrast)) return std::nullopt;
  const double e = (integral - h * (in + out)) / (in - out);
  if (!(std::abs(e) <= h - 0.5)) return std::nullopt;
  return e;
}

}  // namespace activecal

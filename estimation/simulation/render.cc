#include "estimation/simulation/render.h"

#include <algorithm>
#include <cmath>

#include <glog/logging.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace activecal {

namespace {

enum Region : uint8_t { kBackground = 0, kWhite = 1, kBlack = 2 };

// A convex polygon as half-planes n . x <= c, oriented whatever the input's
// vertex order.
struct ConvexPolygon {
  std::vector<Eigen::Vector3d> half_planes;  // (nx, ny, c)
  Eigen::Vector2d min, max;                  // bounding box for a quick reject
  bool Contains(const Eigen::Vector2d& x) const {
    if (x.x() < min.x() || x.y() < min.y() || x.x() > max.x() || x.y() > max.y()) return false;
    for (const auto& h : half_planes)
      if (h.x() * x.x() + h.y() * x.y() > h.z()) return false;
    return true;
  }
};

ConvexPolygon MakeConvex(const std::vector<Eigen::Vector2d>& v) {
  CHECK_GE(v.size(), 3u) << "a polygon needs three vertices";
  double area2 = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % v.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  const double sign = area2 > 0 ? 1.0 : -1.0;
  ConvexPolygon poly;
  poly.min = poly.max = v[0];
  for (size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d& b = v[(i + 1) % v.size()];
    // Outward normal of edge a->b for a counter-clockwise (area2 > 0) polygon.
    const Eigen::Vector2d n = sign * Eigen::Vector2d(b.y() - a.y(), a.x() - b.x());
    poly.half_planes.emplace_back(n.x(), n.y(), n.dot(a));
    poly.min = poly.min.cwiseMin(a);
    poly.max = poly.max.cwiseMax(a);
  }
  return poly;
}

class Scene {
 public:
  Scene(const Camera& camera, const Rigid3d& camera_from_landmark, const PlanarPattern& pattern)
      : camera_(camera), pattern_(pattern) {
    const Rigid3d landmark_from_camera = camera_from_landmark.Inverse();
    rotation_ = landmark_from_camera.RotationMatrix();
    center_ = landmark_from_camera.translation;
    for (const auto& p : pattern.black_polygons) polygons_.push_back(MakeConvex(p));
  }

  // The region that the ray through pixel uv hits first.
  Region At(double u, double v) const {
    const auto ray = Unproject(camera_, Eigen::Vector2d(u, v));
    if (!ray) return kBackground;
    const Eigen::Vector3d d = rotation_ * *ray;
    if (std::abs(d.z()) < 1e-15) return kBackground;
    const double s = -center_.z() / d.z();
    if (!(s > 0.0)) return kBackground;  // plane behind the camera
    const Eigen::Vector2d x = center_.head<2>() + s * d.head<2>();
    if (x.x() < pattern_.board_min.x() || x.y() < pattern_.board_min.y() ||
        x.x() > pattern_.board_max.x() || x.y() > pattern_.board_max.y())
      return kBackground;
    for (const auto& poly : polygons_)
      if (poly.Contains(x)) return kBlack;
    return kWhite;
  }

 private:
  const Camera& camera_;
  const PlanarPattern& pattern_;
  Eigen::Matrix3d rotation_;  // landmark_from_camera
  Eigen::Vector3d center_;    // camera centre in the landmark frame
  std::vector<ConvexPolygon> polygons_;
};

}  // namespace

cv::Mat RenderObservation(const Camera& camera, const Rigid3d& camera_from_landmark,
                          const PlanarPattern& pattern, const RenderOptions& options,
                          uint64_t seed) {
  CHECK_GT(camera.width, 0) << "RenderObservation needs the image size";
  CHECK_GT(camera.height, 0) << "RenderObservation needs the image size";
  CHECK_GE(options.supersampling, 1);
  const int w = camera.width, h = camera.height;
  const Scene scene(camera, camera_from_landmark, pattern);
  const double level[3] = {options.background_level, options.white_level, options.black_level};

  // Regions at the pixel corners (u - 1/2, v - 1/2): (w + 1) x (h + 1).
  const auto stopped = [&](int y) { return y % 16 == 0 && options.should_stop && options.should_stop(); };
  cv::Mat corners(h + 1, w + 1, CV_8UC1);
  for (int y = 0; y <= h; ++y) {
    if (stopped(y)) return cv::Mat();
    for (int x = 0; x <= w; ++x) corners.at<uint8_t>(y, x) = scene.At(x - 0.5, y - 0.5);
  }

  // A pixel is mixed when its corners disagree; mixed pixels and their
  // neighbours (two pixels around, so that a polygon's vertex poking into a
  // pixel between corners is not missed) are supersampled.
  cv::Mat mixed(h, w, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const uint8_t a = corners.at<uint8_t>(y, x);
      if (corners.at<uint8_t>(y, x + 1) != a || corners.at<uint8_t>(y + 1, x) != a ||
          corners.at<uint8_t>(y + 1, x + 1) != a)
        mixed.at<uint8_t>(y, x) = 255;
    }
  }
  cv::dilate(mixed, mixed, cv::Mat::ones(5, 5, CV_8UC1));

  const int n = options.supersampling;
  cv::Mat image(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y) {
    if (stopped(y)) return cv::Mat();
    for (int x = 0; x < w; ++x) {
      if (!mixed.at<uint8_t>(y, x)) {
        image.at<float>(y, x) = static_cast<float>(level[corners.at<uint8_t>(y, x)]);
        continue;
      }
      double sum = 0.0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          sum += level[scene.At(x - 0.5 + (i + 0.5) / n, y - 0.5 + (j + 0.5) / n)];
      image.at<float>(y, x) = static_cast<float>(sum / (n * n));
    }
  }

  if (options.blur_sigma_px > 0.0) {
    // The kernel reaches 4 sigma; reflected borders keep the image edges flat.
    const int radius = std::max(1, static_cast<int>(std::ceil(4.0 * options.blur_sigma_px)));
    cv::GaussianBlur(image, image, cv::Size(2 * radius + 1, 2 * radius + 1), options.blur_sigma_px,
                     options.blur_sigma_px, cv::BORDER_REFLECT);
  }

  if (options.vignetting > 0.0) {
    double r_max2 = 0.0;
    for (double u : {-0.5, w - 0.5})
      for (double v : {-0.5, h - 0.5})
        r_max2 = std::max(r_max2, (u - camera.cx) * (u - camera.cx) + (v - camera.cy) * (v - camera.cy));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double r2 = (x - camera.cx) * (x - camera.cx) + (y - camera.cy) * (y - camera.cy);
        image.at<float>(y, x) *= static_cast<float>(1.0 - options.vignetting * r2 / r_max2);
      }
  }

  if (options.noise_sigma > 0.0) {
    cv::RNG rng(seed);
    cv::Mat noise(h, w, CV_32FC1);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_sigma);
    image += noise;
  }

  cv::Mat out;
  image.convertTo(out, CV_8UC1);  // rounds and saturates
  return out;
}

}  // namespace activecal

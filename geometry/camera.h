// The paper's camera model (Jin, Park and Lee, eqs. 1-5), the project's one
// camera type.
//
// A point p = (x, y, z) in the camera frame (x right, y down, z forward) is
// imaged at the normalised coordinates (x/z, y/z), distorted, then scaled:
//
//   u = cx + (S f / dx) x_d,    v = cy + (f / dy) y_d               (eqs. 1-5)
//
// with f the focal length (m), S the horizontal scale factor, dx, dy the
// sensor pitch (m / px, a sensor specification, never estimated) and (cx, cy)
// the image centre in pixels. Pixel (0, 0) is the centre of the top-left
// pixel, u right, v down. Distortion is OpenCV's model,
//
//   x_d = x_n (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x_n y_n + p2 (r^2 + 2 x_n^2)
//   y_d = y_n (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y_n^2) + 2 p2 x_n y_n
//
// of which the paper's radial model (k1, k2) is the special case p1 = p2 =
// k3 = 0. So fx = S f / dx and fy = f / dy are OpenCV's focal lengths.
//
// The class is templated on the scalar so that ceres::Jet passes through; the
// parameter block layout used by the Ceres costs is kIntrinsicsSize numbers:
//   [f, S, cx, cy, k1, k2, p1, p2, k3].
#ifndef ACTIVECAL_GEOMETRY_CAMERA_H_
#define ACTIVECAL_GEOMETRY_CAMERA_H_

#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/matx.hpp>

namespace activecal {

constexpr int kIntrinsicsSize = 9;
enum IntrinsicIndex {
  kFocalLength = 0,
  kScaleX = 1,
  kCx = 2,
  kCy = 3,
  kK1 = 4,
  kK2 = 5,
  kP1 = 6,
  kP2 = 7,
  kK3 = 8,
};

template <typename T>
class CameraT {
 public:
  T focal_length = T(1.0);                 // f, metres (pixels when pitch is 1)
  T scale_x = T(1.0);                      // S
  T cx = T(0.0), cy = T(0.0);              // image centre, pixels
  double pixel_pitch_x = 1.0;              // dx, m / px
  double pixel_pitch_y = 1.0;              // dy, m / px
  std::array<T, 5> distortion{};           // k1, k2, p1, p2, k3
  int width = 0, height = 0;               // image size, pixels (0: unknown)

  // From the Ceres parameter block layout above.
  static CameraT FromParameters(const T* intrinsics, double dx, double dy) {
    CameraT c;
    c.focal_length = intrinsics[kFocalLength];
    c.scale_x = intrinsics[kScaleX];
    c.cx = intrinsics[kCx];
    c.cy = intrinsics[kCy];
    for (int i = 0; i < 5; ++i) c.distortion[i] = intrinsics[kK1 + i];
    c.pixel_pitch_x = dx;
    c.pixel_pitch_y = dy;
    return c;
  }
  void ToParameters(T* intrinsics) const {
    intrinsics[kFocalLength] = focal_length;
    intrinsics[kScaleX] = scale_x;
    intrinsics[kCx] = cx;
    intrinsics[kCy] = cy;
    for (int i = 0; i < 5; ++i) intrinsics[kK1 + i] = distortion[i];
  }
  template <typename U>
  CameraT<U> Cast() const {
    CameraT<U> c;
    c.focal_length = U(focal_length);
    c.scale_x = U(scale_x);
    c.cx = U(cx);
    c.cy = U(cy);
    for (int i = 0; i < 5; ++i) c.distortion[i] = U(distortion[i]);
    c.pixel_pitch_x = pixel_pitch_x;
    c.pixel_pitch_y = pixel_pitch_y;
    c.width = width;
    c.height = height;
    return c;
  }

  // OpenCV's focal lengths in pixels.
  T fx() const { return scale_x * focal_length / T(pixel_pitch_x); }
  T fy() const { return focal_length / T(pixel_pitch_y); }

  // Distorts normalised coordinates (x/z, y/z).
  void Distort(const T& xn, const T& yn, T* xd, T* yd) const {
    const T& k1 = distortion[0];
    const T& k2 = distortion[1];
    const T& p1 = distortion[2];
    const T& p2 = distortion[3];
    const T& k3 = distortion[4];
    const T r2 = xn * xn + yn * yn;
    const T radial = T(1.0) + r2 * (k1 + r2 * (k2 + r2 * k3));
    *xd = xn * radial + T(2.0) * p1 * xn * yn + p2 * (r2 + T(2.0) * xn * xn);
    *yd = yn * radial + p1 * (r2 + T(2.0) * yn * yn) + T(2.0) * p2 * xn * yn;
  }

  // Normalised (undistorted) coordinates to pixels.
  Eigen::Matrix<T, 2, 1> NormalizedToPixel(const T& xn, const T& yn) const {
    T xd, yd;
    Distort(xn, yn, &xd, &yd);
    return Eigen::Matrix<T, 2, 1>(cx + fx() * xd, cy + fy() * yd);
  }

  // Projects a camera-frame point. Returns false (and leaves uv untouched)
  // for points on or behind the camera plane z <= min_depth.
  bool Project(const Eigen::Matrix<T, 3, 1>& p_camera, Eigen::Matrix<T, 2, 1>* uv,
               double min_depth = 1e-12) const {
    if (!(p_camera.z() > T(min_depth))) return false;
    *uv = NormalizedToPixel(p_camera.x() / p_camera.z(), p_camera.y() / p_camera.z());
    return true;
  }

  bool InImage(const Eigen::Matrix<T, 2, 1>& uv, double border = 0.0) const {
    if (width <= 0 || height <= 0) return true;
    return uv.x() >= T(-0.5 + border) && uv.y() >= T(-0.5 + border) &&
           uv.x() <= T(width - 0.5 - border) && uv.y() <= T(height - 0.5 - border);
  }
};

using Camera = CameraT<double>;

// Inverts the projection: the normalised coordinates (x/z, y/z) of the ray
// through pixel uv, undistorted by Gauss-Newton iteration. Returns nullopt if
// the iteration does not converge (far outside the distortion's valid range).
std::optional<Eigen::Vector2d> PixelToNormalized(const Camera& camera, const Eigen::Vector2d& uv);
// The unit-z ray (x/z, y/z, 1) through pixel uv; see PixelToNormalized.
std::optional<Eigen::Vector3d> Unproject(const Camera& camera, const Eigen::Vector2d& uv);

// The 3x3 calibration matrix K = [fx 0 cx; 0 fy cy; 0 0 1] (no distortion).
Eigen::Matrix3d CalibrationMatrix(const Camera& camera);

// OpenCV conversion: camera matrix and the 5-vector (k1, k2, p1, p2, k3).
cv::Matx<double, 3, 3> ToOpenCvCameraMatrix(const Camera& camera);
std::vector<double> ToOpenCvDistortion(const Camera& camera);
// Inverse conversion for a known sensor pitch; OpenCV vectors of 4, 5 or more
// coefficients are accepted (beyond k3 they must be zero). Returns nullopt for
// a matrix with skew or non-positive focal lengths, or extra coefficients.
std::optional<Camera> FromOpenCv(const cv::Matx<double, 3, 3>& camera_matrix,
                                 const std::vector<double>& distortion, double pixel_pitch_x,
                                 double pixel_pitch_y, int width = 0, int height = 0);

}  // namespace activecal

#endif  // ACTIVECAL_GEOMETRY_CAMERA_H_

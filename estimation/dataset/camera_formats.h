// Nominal intrinsics from the camera files calibration tools and camera
// drivers write (datasets/FORMAT.md, "Camera files"), read into the project's
// Camera (f = fy in pixels, S = fx / fy, unit pixel pitch, OpenCV's k1, k2,
// p1, p2, k3):
//
//   OpenCV FileStorage  YAML, JSON or XML, the camera matrix under any of the
//                       usual keys (camera_matrix, cameraMatrix, K, M, mtx,
//                       Intrinsic, intrinsic_matrix; case and '_' ignored),
//                       the distortion under distortion_coefficients,
//                       dist_coeffs, distCoeffs, Distortion, D, dist
//   ROS camera_info     camera_matrix: {rows, cols, data}, distortion_model,
//                       distortion_coefficients: {data}; a CameraInfo
//                       message as echoed (K / k, D / d, width, height)
//   Kalibr camchain     cam0: {camera_model: pinhole, intrinsics: [fu, fv, pu,
//                       pv], distortion_model: radtan, distortion_coeffs,
//                       resolution: [w, h]}
//   RealSense JSON      fx, fy, ppx, ppy, width, height, model, coeffs [5]
//   plain YAML / JSON   fx, fy, cx, cy (or u0, v0) with k1, k2, p1, p2, k3 or a
//                       coefficient list, at the top or under one key
//                       (camera_params: {...})
//   ViSP XML            vpXmlParserCamera's px, py, u0, v0 (kud as k1)
//
// A file holding several cameras (a stereo camchain, a RealSense file with
// color and depth streams) gives the one whose resolution is the images'
// (CameraFileOptions) or the one named by its key; otherwise the candidates
// are named in the error. Distortion models whose coefficients are not
// OpenCV's forward k1, k2, p1, p2, k3 but are the same polynomial family
// (RealSense's inverse_brown_conrady, which undistorts, and
// modified_brown_conrady) are converted by a linear least-squares fit of
// OpenCV's model over the image, the fit's worst pixel error stated in the
// notes; a fisheye or omnidirectional model is refused by name. The camera
// is a starting guess: the refinement estimates the intrinsics.
//
// Hand-written: OpenCV's cv::FileStorage reads only its own key names and
// syntax and cannot walk a ROS, Kalibr or RealSense file's structure, and no
// Debian package reads these tools' camera files; FileStorage still reads
// the XML syntax, the rest goes through the project's YAML reader
// (estimation/io/yaml_reader.h) for its limits and messages.
#ifndef ACTIVECAL_ESTIMATION_DATASET_CAMERA_FORMATS_H_
#define ACTIVECAL_ESTIMATION_DATASET_CAMERA_FORMATS_H_

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/status.h"

namespace activecal {

struct CameraFileOptions {
  // The images' size (0: unknown). It picks one camera of a file with
  // several; a file that states another size for its only camera is not
  // refused here (the importer compares sizes and says so).
  int image_width = 0;
  int image_height = 0;
  // The key of the camera to read in a file with several ("cam1", "color");
  // empty: the only one, or the only one of the images' size.
  std::string key;
};

struct CameraFile {
  Camera camera;
  std::string format;              // "ROS camera_info", "Kalibr camchain (cam0)", ...
  std::vector<std::string> notes;  // a distortion model converted, a camera chosen among several
};

StatusOr<CameraFile> ReadCameraFile(const std::string& path, const CameraFileOptions& options = {});

// ReadCameraFile(path).camera.
StatusOr<Camera> ReadIntrinsicsFile(const std::string& path);

// ViSP's camera XML (vpXmlParserCamera) read as XML, not by pattern: the
// comments dropped, at most one <camera> element, px, py, u0, v0 (and kud,
// its distorted model's k1, else 0) each once with a strict decimal number.
// nullopt when the text has no <px>; an error naming `path` and the tag
// otherwise.
StatusOr<std::optional<std::array<double, 5>>> VispCameraXml(const std::string& path, std::string xml);

// OpenCV's k1, k2, p1, p2, k3 fitted by linear least squares to another
// member of the Brown-Conrady family over a width x height image (sampled on
// a grid): `inverse` coefficients map distorted to undistorted normalised
// points (RealSense's inverse_brown_conrady), `modified` applies the
// tangential terms after the radial scale (modified_brown_conrady). The
// worst error of the fit in pixels is written to `worst_px`.
enum class BrownConradyVariant { kInverse, kModified };
std::array<double, 5> FitOpenCvDistortion(BrownConradyVariant variant, const std::array<double, 5>& coefficients,
                                          double fx, double fy, double cx, double cy, int width, int height,
                                          double* worst_px);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DATASET_CAMERA_FORMATS_H_

// Detectors of the standard calibration targets through OpenCV, in the
// project's feature format: an image to the detections with the point,
// segment and circle ids of the target's layout (estimation/dataset/
// target_layout.h, which also says what rows, cols, square ... count).
//
//   chessboard   cv::findChessboardCorners + cornerSubPix (falling back to
//                findChessboardCornersSB; ChessboardDetector). The ids follow
//                OpenCV's corner order; a board whose pattern is symmetric
//                under a half turn (both counts even or both odd) is
//                ambiguous by nature, as in every OpenCV-based tool.
//   charuco      aruco::detectMarkers + interpolateCornersCharuco.
//   apriltag     aruco::detectMarkers with DICT_APRILTAG_36h11.
//   circle_grid  cv::findCirclesGrid (SYMMETRIC_GRID), then sub-pixel ellipse
//                edge points per circle (conic observations). The imaged
//                centre of a circle is not the image of its centre
//                (perspective); the conics carry the exact information.
//   irl2001      estimation/detection/irl_detector.h.
#ifndef ACTIVECAL_ESTIMATION_DETECTION_TARGETS_H_
#define ACTIVECAL_ESTIMATION_DETECTION_TARGETS_H_

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/target_layout.h"
#include "geometry/status.h"

namespace activecal {

// The two differ little in corner accuracy and much in time; figures from
// tests/benchmarks/chessboard_detector_benchmark.cc (renders with blur 0.8
// px and noise 2 grey levels: mean / max corner error against the truth,
// and time per image on a loaded 2-core machine).
enum class ChessboardDetector {
  // cv::findChessboardCornersSB (CALIB_CB_ACCURACY). Renders: 0.074 / 0.38
  // px on the 24 x 17 board at 1920 x 1200, 0.069 / 0.39 px on a 6 x 5 board
  // at 640 x 480; about 2.8 s and 0.15 s per image. On the real sets the
  // lower reprojection error (0.26 px against 0.41 px on OpenCV's left*.jpg).
  kSectorBased,
  // cv::findChessboardCorners + cornerSubPix (winSize 11): the pipeline
  // of OpenCV's own samples, which reproduces their published calibrations.
  // Renders: 0.035 / 0.21 px and 0.027 / 0.11 px on the same boards; about
  // 20 ms and 2 ms per image.
  kClassic,
};

struct TargetDetectOptions {
  // The default is the faster detector: it is as accurate on the renders
  // (more, at 0.8 px blur), and with the fallback it still finds every
  // board the other finds.
  ChessboardDetector chessboard_detector = ChessboardDetector::kClassic;
  bool chessboard_fallback = true;   // try the other detector when the chosen one finds no board
  // Chessboards: try the inverse image's classic pass first (a set whose
  // boards were found only so: a black frame around the board, or inverted
  // contrast). The importers set it once an image of the set needed it,
  // which spares each later image the classic search's slow failure.
  bool chessboard_inverted_first = false;
  // The classic detector's quick pass only (one global threshold, on the
  // image and its inverse): fails in milliseconds where the adaptive search
  // takes seconds; for trying many descriptions of one board.
  bool chessboard_quick_only = false;
  int min_charuco_corners = 4;       // fewer is "not found"
  int conic_edge_points = 48;        // circle_grid: edge points per circle
  bool segments = true;              // emit line observations (chessboard, charuco, apriltag)
  bool conics = true;                // emit ellipse edge points (circle_grid)
  // irl2001: the camera, when known, lets the detector undistort edge points
  // before fitting its lines (IrlDetectorOptions::camera).
  std::optional<Camera> camera;
};

struct TargetDetection {
  std::vector<PointObservation> points;
  std::vector<SegmentObservation> segments;
  std::vector<ConicObservation> conics;
  std::string detector;  // which OpenCV function found it
};

// Detects the target in an 8-bit grey or colour image. "not found" (and
// other per-image failures) come back as a Status, never a partial board
// with guessed ids: chessboards and circle grids are all or nothing, ChArUco
// and AprilTag corners carry the ids decoded from the markers.
StatusOr<TargetDetection> DetectTarget(const cv::Mat& image, const TargetDescription& target,
                                       const TargetDetectOptions& options = {});

// The same chessboard detection with the corner order reversed (point id i
// becomes rows * cols - 1 - i, segments rebuilt). Chessboards only (checked).
TargetDetection ReverseChessboardOrder(const TargetDescription& target, const TargetDetection& detection);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DETECTION_TARGETS_H_

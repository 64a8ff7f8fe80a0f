// Standard calibration targets through OpenCV, in the project's feature
// format: a target description expands to landmark points, segments and
// circles (the dataset's `landmark: target: {...}`), and an image to the
// detections with those ids.
//
//   chessboard   rows x cols inner corners, `square` side (m). Corner (r, c)
//                is point r * cols + c at (c * square, r * square, 0).
//                Segments: rows first (segment r joins corners (r, 0) and
//                (r, cols - 1)), then columns (segment rows + c joins (0, c)
//                and (rows - 1, c)): the board's lines give line
//                correspondences for free. Detector: cv::findChessboardCornersSB
//                (falling back to findChessboardCorners + cornerSubPix).
//                The ids follow OpenCV's corner order; a board whose pattern is
//                symmetric under a half turn (both counts even or both odd) is
//                ambiguous by nature, as in every OpenCV-based tool.
//   charuco      rows x cols squares, `square` side, `marker` side, dictionary
//                `dictionary` (an OpenCV aruco::PREDEFINED_DICTIONARY_NAME
//                value; default DICT_4X4_50). Points: the (rows-1)(cols-1)
//                inner corners with OpenCV's ChArUco ids and positions;
//                segments as for a chessboard of those inner corners.
//                Detector: aruco::detectMarkers + interpolateCornersCharuco.
//   apriltag     rows x cols AprilTag 36h11 tags, ids first_id, first_id + 1,
//                ... row by row, `marker` side, centres `square` apart; tag k
//                (index in the grid) is centred at (c * square, r * square, 0).
//                Points: 4 k + i, i = the tag's top-left, top-right,
//                bottom-right, bottom-left corner (OpenCV's order, as seen with
//                x right and y down); segments 4 k + i join corners i, i + 1.
//                Detector: aruco::detectMarkers with DICT_APRILTAG_36h11.
//   circle_grid  rows x cols symmetric grid of black circles of `radius`,
//                centres `square` apart. Points: centre (r, c) is point
//                r * cols + c; circles: the same ids (centre, normal +z,
//                radius). Detector: cv::findCirclesGrid (SYMMETRIC_GRID), then
//                sub-pixel ellipse edge points per circle (conic observations).
//                The imaged centre of a circle is not the image of its centre
//                (perspective); the conics carry the exact information.
//   irl2001      the paper's landmark (a 0.10 m and a 0.05 m black square;
//                layout and ids in estimation/render.h, Irl2001Landmark); no
//                other keys. Detector: estimation/irl_detector.h.
#ifndef ACTIVECAL_ESTIMATION_TARGETS_H_
#define ACTIVECAL_ESTIMATION_TARGETS_H_

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "estimation/dataset.h"
#include "estimation/target_description.h"
#include "geometry/status.h"

namespace YAML {
class Node;
}

namespace activecal {


// The dataset's `target: {type: chessboard|charuco|apriltag|circle_grid|irl2001,
// rows:, cols:, square:, marker:, radius:, dictionary:, first_id:}`.
// Errors name key_path (e.g. "landmark.target.rows") and the reason.
StatusOr<TargetDescription> ParseTarget(const YAML::Node& node, const std::string& key_path);
// Checks the numbers (positive counts and sizes, marker < square, ...).
Status ValidateTarget(const TargetDescription& target);
const char* TargetTypeName(TargetType type);

// The landmark points, segments and circles of a target (world_from_landmark
// identity). The target must be valid (checked).
LandmarkSection TargetLandmark(const TargetDescription& target);

enum class ChessboardDetector {
  // cv::findChessboardCornersSB (CALIB_CB_ACCURACY): the lower reprojection
  // error on the real sets (0.26 px against 0.41 px on OpenCV's left*.jpg).
  kSectorBased,
  // cv::findChessboardCorners + cornerSubPix (winSize 11): the pipeline
  // of OpenCV's own samples, which reproduces their published calibrations.
  kClassic,
};

struct TargetDetectOptions {
  ChessboardDetector chessboard_detector = ChessboardDetector::kSectorBased;
  bool chessboard_fallback = true;   // kSectorBased: try kClassic when SB fails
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

// A chessboard whose pattern is symmetric under a half turn (rows + cols
// even) looks the same with its corner order reversed. True for such boards.
bool IsHalfTurnSymmetric(const TargetDescription& target);
// The same chessboard detection with the corner order reversed (point id i
// becomes rows * cols - 1 - i, segments rebuilt). Chessboards only (checked).
TargetDetection ReverseChessboardOrder(const TargetDescription& target, const TargetDetection& detection);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_TARGETS_H_

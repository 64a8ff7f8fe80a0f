// The layouts of the calibration targets a dataset's `landmark: target:
// {...}` names (datasets/FORMAT.md, "Extensions"): a target description
// expands to landmark points, segments and circles with fixed ids, which the
// detectors (estimation/detection/targets.h) report and the renderer
// (estimation/simulation/render.h) draws. No OpenCV here: ChArUco corner
// positions are OpenCV's by construction (detection tests compare them with
// cv::aruco::CharucoBoard).
//
//   chessboard   rows x cols inner corners, `square` side (m). Corner (r, c)
//                is point r * cols + c at (c * square, r * square, 0).
//                Segments: rows first (segment r joins corners (r, 0) and
//                (r, cols - 1)), then columns (segment rows + c joins (0, c)
//                and (rows - 1, c)): the board's lines give line
//                correspondences for free.
//                The ids follow OpenCV's corner order; a board whose pattern is
//                symmetric under a half turn (both counts even or both odd) is
//                ambiguous by nature, as in every OpenCV-based tool.
//   charuco      rows x cols squares, `square` side, `marker` side, dictionary
//                `dictionary` (an OpenCV aruco::PREDEFINED_DICTIONARY_NAME
//                value; default DICT_4X4_50). Points: the (rows-1)(cols-1)
//                inner corners with OpenCV's ChArUco ids and positions;
//                segments as for a chessboard of those inner corners.
//               
//   apriltag     rows x cols AprilTag 36h11 tags, ids first_id, first_id + 1,
//                ... row by row, `marker` side, centres `square` apart; tag k
//                (index in the grid) is centred at (c * square, r * square, 0).
//                Points: 4 k + i, i = the tag's top-left, top-right,
//                bottom-right, bottom-left corner (OpenCV's order, as seen with
//                x right and y down); segments 4 k + i join corners i, i + 1.
//               
//   circle_grid  rows x cols symmetric grid of black circles of `radius`,
//                centres `square` apart. Points: centre (r, c) is point
//                r * cols + c; circles: the same ids (centre, normal +z,
//                radius).
//                The imaged centre of a circle is not the image of its centre
//                (perspective); the conics carry the exact information.
//   irl2001      the paper's landmark (a 0.10 m and a 0.05 m black square;
//                layout and ids below, Irl2001Landmark); no
//                other keys.h.
#ifndef ACTIVECAL_ESTIMATION_DATASET_TARGET_LAYOUT_H_
#define ACTIVECAL_ESTIMATION_DATASET_TARGET_LAYOUT_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/target_description.h"
#include "geometry/status.h"

namespace YAML {
class Node;
}

namespace activecal {

// The largest OpenCV aruco::PREDEFINED_DICTIONARY_NAME value
// (DICT_APRILTAG_36h11 in OpenCV 4.6; checked where the detectors use it).
inline constexpr int kMaxArucoDictionaryId = 20;

// OpenCV's name of a predefined dictionary id ("DICT_5X5_100"), and the id of
// a name (any case, "DICT_" optional) or of a decimal id: what users have
// from their board's generator. The names are checked against OpenCV's enum
// where the detectors use it (estimation/detection/targets.cc).
const char* ArucoDictionaryName(int id);
StatusOr<int> ParseArucoDictionary(const std::string& text);

// The dataset's `target: {type: chessboard|charuco|apriltag|circle_grid|irl2001,
// rows:, cols:, square:, marker:, radius:, dictionary:, first_id:}`.
// Errors name key_path (e.g. "landmark.target.rows") and the reason: the
// dataset reader's ParseTargetDescription (estimation/dataset/section_readers.h)
// as a Status.
StatusOr<TargetDescription> ParseTarget(const YAML::Node& node, const std::string& key_path);
// Checks the numbers (positive counts and sizes, marker < square, ...).
Status ValidateTarget(const TargetDescription& target);
const char* TargetTypeName(TargetType type);

// The landmark points, segments and circles of a target (world_from_landmark
// identity). The target must be valid (checked).
LandmarkSection TargetLandmark(const TargetDescription& target);


// A chessboard whose pattern is symmetric under a half turn (rows + cols
// even) looks the same with its corner order reversed. True for such boards.
bool IsHalfTurnSymmetric(const TargetDescription& target);

// A planar landmark in the plane z = 0 of the landmark frame: black convex
// polygons (vertices in order, either orientation) on a white rectangle.
struct PlanarPattern {
  std::vector<std::vector<Eigen::Vector2d>> black_polygons;
  Eigen::Vector2d board_min = Eigen::Vector2d::Zero();  // white board, metres
  Eigen::Vector2d board_max = Eigen::Vector2d::Zero();
};

// The paper's IRL-2001 landmark (the layout this project fixes; the paper
// gives the two squares' sizes only). Landmark frame: origin at the big
// square's top-left corner, x right, y down, z into the board (the camera
// looks at it from z < 0), so that a camera with camera_from_landmark
// rotation identity sees x right and y down.
//   big square   (side kIrlBigSide):   [0, 0.10] x [0, 0.10]
//   small square (side kIrlSmallSide): [0.15, 0.20] x [0.025, 0.075]
//   white board: [-0.05, 0.25] x [-0.05, 0.15]
// Point ids: 0-3 big square corners, 4-7 small square corners, each square in
// the order top-left, top-right, bottom-right, bottom-left (clockwise as
// seen from the front, x right and y down). Segment ids: 0-3 the big
// square's sides (0-1, 1-2, 2-3, 3-0), 4-7 the small square's (4-5, 5-6,
// 6-7, 7-4). So side 1 of the big square faces the small square, side 7 of
// the small square faces the big one.
inline constexpr double kIrlBigSide = 0.10;
inline constexpr double kIrlSmallSide = 0.05;
inline constexpr int kIrlNumPoints = 8;
inline constexpr int kIrlNumSegments = 8;
PlanarPattern Irl2001Pattern();
// The landmark section (points, segments; world_from_landmark identity).
LandmarkSection Irl2001Landmark();

// A chessboard of (rows x cols) inner corners and the given square side, with
// a white margin of `margin` squares around the outer squares. Inner corner
// (r, c) is at (c * square, r * square); the square whose top-left corner
// is inner corner (-1, -1) is black. `frame` > 0 draws a black frame of
// that many squares' width around the outer squares (touching them), the
// margin outside it: boards printed so defeat OpenCV's classic detector.
PlanarPattern ChessboardPattern(int rows, int cols, double square, double margin = 1.0, double frame = 0.0);


}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DATASET_TARGET_LAYOUT_H_

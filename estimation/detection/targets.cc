#include "estimation/detection/targets.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <glog/logging.h>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "estimation/detection/irl_detector.h"
#include "estimation/detection/grey_image.h"
#include "estimation/detection/subpixel_edges.h"

namespace activecal {

static_assert(kMaxArucoDictionaryId == cv::aruco::DICT_APRILTAG_36h11,
              "dataset/target_layout.h names the last OpenCV aruco dictionary id");
static_assert(cv::aruco::DICT_5X5_100 == 5 && cv::aruco::DICT_6X6_250 == 10 && cv::aruco::DICT_ARUCO_ORIGINAL == 16 &&
                  cv::aruco::DICT_APRILTAG_16h5 == 17,
              "dataset/target_layout.cc's ArucoDictionaryName follows OpenCV's enum order");

namespace {

cv::Ptr<cv::aruco::CharucoBoard> MakeCharucoBoard(const TargetDescription& t) {
  return cv::aruco::CharucoBoard::create(
      t.cols, t.rows, static_cast<float>(t.square), static_cast<float>(t.marker),
      cv::aruco::getPredefinedDictionary(static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(t.dictionary)));
}

// Segment observations of the grid's rows and columns from whichever of its
// points were seen: the extreme detected points of each row and column.
void GridSegmentObservations(int rows, int cols, const std::vector<PointObservation>& points,
                             std::vector<SegmentObservation>* out) {
  std::map<int, Eigen::Vector2d> by_id;
  for (const auto& p : points) by_id[p.id] = p.uv;
  for (int line = 0; line < rows + cols; ++line) {
    const bool is_row = line < rows;
    const int n = is_row ? cols : rows;
    int first = -1, last = -1;
    for (int i = 0; i < n; ++i) {
      const int id = is_row ? line * cols + i : i * cols + (line - rows);
      if (!by_id.count(id)) continue;
      if (first < 0) first = id;
      last = id;
    }
    if (first >= 0 && last != first) out->push_back({line, by_id[first], by_id[last]});
  }
}

// One detector's corners, in OpenCV's order; false when it finds no board.
// The classic detector `quick`: one global threshold (of the normalised
// image) instead of the adaptive ones. On a rendered 5 x 7 board at 960 x 600
// it fails on a board it cannot assemble (a black frame around it) in 7 ms
// where the adaptive search takes 5.7 s.
bool FindChessboard(ChessboardDetector detector, const cv::Mat& grey, const cv::Size& size, bool quick,
                    std::vector<cv::Point2f>* corners) {
  if (detector == ChessboardDetector::kSectorBased) {
    return cv::findChessboardCornersSB(grey, size, *corners, cv::CALIB_CB_ACCURACY | cv::CALIB_CB_NORMALIZE_IMAGE);
  }
  // CALIB_CB_FAST_CHECK: an image without the board is rejected in
  // milliseconds instead of minutes (the full search's worst case).
  const int flags = cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK | (quick ? 0 : cv::CALIB_CB_ADAPTIVE_THRESH);
  if (!cv::findChessboardCorners(grey, size, *corners, flags)) return false;
  // As OpenCV's samples/cpp/calibration.cpp: winSize 11 (a 23 x 23 window).
  // On renders winSize 5 is less accurate (0.05 against 0.035 px mean on
  // the 24 x 17 board, tests/benchmarks/chessboard_detector_benchmark.cc).
  cv::cornerSubPix(grey, *corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
  return true;
}

const char* ChessboardDetectorFunction(ChessboardDetector detector) {
  return detector == ChessboardDetector::kSectorBased ? "findChessboardCornersSB"
                                                      : "findChessboardCorners+cornerSubPix";
}

StatusOr<TargetDetection> DetectChessboard(const cv::Mat& grey, const TargetDescription& t,
                                           const TargetDetectOptions& options) {
  TargetDetection det;
  std::vector<cv::Point2f> corners;
  const cv::Size size(t.cols, t.rows);
  const ChessboardDetector first = options.chessboard_detector;
  const ChessboardDetector other =
      first == ChessboardDetector::kClassic ? ChessboardDetector::kSectorBased : ChessboardDetector::kClassic;
  // A board printed with a black frame around it (the outer black squares
  // merge with the frame), or shown in inverted contrast, is missed by the
  // classic detector, which needs a light quiet zone around the board: the
  // inverted image has one. OpenCV orders a board that is not symmetric
  // under a half turn from its black outer corner square, and inverting
  // swaps the colours: the order found starts at the other end, turned back
  // here so that it starts at the black square the image shows (measured on
  // rendered 6 x 9 and 5 x 6 boards at four rotations; a symmetric board's
  // order is the robot's to decide, DisambiguateSymmetricBoards). The quick
  // pass (one global threshold) is enough on the inverse, and fails in
  // milliseconds where the adaptive search on the image takes seconds.
  const bool inverted_pass = first == ChessboardDetector::kClassic && options.chessboard_fallback;
  bool inverted_tried = false;
  const auto inverted = [&]() {
    inverted_tried = true;
    if (!FindChessboard(ChessboardDetector::kClassic, cv::Mat(255 - grey), size, true, &corners)) return false;
    if (!IsHalfTurnSymmetric(t)) std::reverse(corners.begin(), corners.end());
    det.detector = "findChessboardCorners+cornerSubPix (inverted image)";
    return true;
  };
  if (options.chessboard_quick_only) {
    if (FindChessboard(ChessboardDetector::kClassic, grey, size, true, &corners)) {
      det.detector = ChessboardDetectorFunction(ChessboardDetector::kClassic);
    } else if (!inverted()) {
      return Status::Error("chessboard not found");
    }
  } else if (inverted_pass && options.chessboard_inverted_first && inverted()) {
  } else if (FindChessboard(first, grey, size, false, &corners)) {
    det.detector = ChessboardDetectorFunction(first);
  } else if (inverted_pass && !inverted_tried && inverted()) {
  } else if (options.chessboard_fallback && FindChessboard(other, grey, size, false, &corners)) {
    det.detector = ChessboardDetectorFunction(other);
  } else {
    return Status::Error("chessboard not found");
  }
  if (static_cast<int>(corners.size()) != t.rows * t.cols) return Status::Error("chessboard not found (corner count)");
  for (int i = 0; i < static_cast<int>(corners.size()); ++i)
    det.points.push_back({i, Eigen::Vector2d(corners[i].x, corners[i].y)});
  if (options.segments) GridSegmentObservations(t.rows, t.cols, det.points, &det.segments);
  return det;
}

StatusOr<TargetDetection> DetectCharuco(const cv::Mat& grey, const TargetDescription& t,
                                        const TargetDetectOptions& options) {
  const auto board = MakeCharucoBoard(t);
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(grey, board->dictionary, marker_corners, marker_ids);
  if (marker_ids.empty()) return Status::Error("charuco board not found (no markers)");
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, board, corners, ids);
  if (static_cast<int>(ids.size()) < options.min_charuco_corners) {
    std::ostringstream s;
    s << "charuco board not found (" << ids.size() << " corners, need " << options.min_charuco_corners << ")";
    return Status::Error(s.str());
  }
  TargetDetection det;
  det.detector = "aruco::interpolateCornersCharuco";
  for (size_t i = 0; i < ids.size(); ++i) det.points.push_back({ids[i], Eigen::Vector2d(corners[i].x, corners[i].y)});
  std::sort(det.points.begin(), det.points.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  if (options.segments) GridSegmentObservations(t.rows - 1, t.cols - 1, det.points, &det.segments);
  return det;
}

StatusOr<TargetDetection> DetectAprilTags(const cv::Mat& grey, const TargetDescription& t,
                                          const TargetDetectOptions& options) {
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, dict, corners, ids, params);
  std::map<int, int> count;
  for (int id : ids) ++count[id];
  TargetDetection det;
  det.detector = "aruco::detectMarkers(DICT_APRILTAG_36h11)";
  for (size_t m = 0; m < ids.size(); ++m) {
    const int k = ids[m] - t.first_id;
    if (k < 0 || k >= t.rows * t.cols) continue;  // not this target's tag
    if (count[ids[m]] > 1) continue;              // seen twice: ambiguous, drop both
    for (int i = 0; i < 4; ++i) det.points.push_back({4 * k + i, Eigen::Vector2d(corners[m][i].x, corners[m][i].y)});
    if (options.segments)
      for (int i = 0; i < 4; ++i)
        det.segments.push_back({4 * k + i, Eigen::Vector2d(corners[m][i].x, corners[m][i].y),
                                Eigen::Vector2d(corners[m][(i + 1) % 4].x, corners[m][(i + 1) % 4].y)});
  }
  if (det.points.empty()) return Status::Error("apriltag target not found (no tag of its ids)");
  std::sort(det.points.begin(), det.points.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  std::sort(det.segments.begin(), det.segments.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return det;
}

StatusOr<TargetDetection> DetectCircleGrid(const cv::Mat& grey, const TargetDescription& t,
                                           const TargetDetectOptions& options) {
  std::vector<cv::Point2f> centers;
  if (!cv::findCirclesGrid(grey, cv::Size(t.cols, t.rows), centers, cv::CALIB_CB_SYMMETRIC_GRID) ||
      static_cast<int>(centers.size()) != t.rows * t.cols)
    return Status::Error("circle grid not found");
  TargetDetection det;
  det.detector = "findCirclesGrid(SYMMETRIC_GRID)";
  for (int i = 0; i < static_cast<int>(centers.size()); ++i)
    det.points.push_back({i, Eigen::Vector2d(centers[i].x, centers[i].y)});
  if (!options.conics) return det;
  cv::Mat img;
  grey.convertTo(img, CV_32F);
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      const int id = r * t.cols + c;
      const Eigen::Vector2d center = det.points[id].uv;
      // The circle's radius in px from the distance to its grid neighbours.
      double spacing = 0.0;
      int n = 0;
      for (const auto& [dr, dc] : std::vector<std::pair<int, int>>{{0, 1}, {0, -1}, {1, 0}, {-1, 0}}) {
        const int rr = r + dr, cc = c + dc;
        if (rr < 0 || cc < 0 || rr >= t.rows || cc >= t.cols) continue;
        spacing += (det.points[rr * t.cols + cc].uv - center).norm();
        ++n;
      }
      const double radius_px = spacing / n * t.radius / t.square;
      const double h = std::clamp(0.4 * radius_px, 1.5, 4.0);
      ConicObservation conic;
      conic.kind = ConicObservation::Kind::kCircle;
      conic.id = id;
      for (int k = 0; k < options.conic_edge_points; ++k) {
        const double a = 2.0 * M_PI * k / options.conic_edge_points;
        const Eigen::Vector2d dir(std::cos(a), std::sin(a));
        // Two passes: the second starts from the first's edge, so an ellipse
        // far from the radius estimate is still bracketed.
        Eigen::Vector2d p = center + radius_px * dir;
        bool ok = true;
        for (int pass = 0; pass < 2 && ok; ++pass) {
          const auto e = StepEdgeOffset(img, p, dir, h);
          if (e) {
            p += *e * dir;
          } else {
            ok = false;
          }
        }
        if (ok) conic.edge.push_back(p);
      }
      if (static_cast<int>(conic.edge.size()) >= std::max(5, options.conic_edge_points / 2))
        det.conics.push_back(std::move(conic));
    }
  }
  return det;
}

}  // namespace

TargetDetection ReverseChessboardOrder(const TargetDescription& t, const TargetDetection& d) {
  CHECK(t.type == TargetType::kChessboard);
  TargetDetection r;
  r.detector = d.detector;
  const int n = t.rows * t.cols;
  for (auto it = d.points.rbegin(); it != d.points.rend(); ++it) r.points.push_back({n - 1 - it->id, it->uv});
  if (!d.segments.empty()) GridSegmentObservations(t.rows, t.cols, r.points, &r.segments);
  return r;
}

StatusOr<TargetDetection> DetectTarget(const cv::Mat& image, const TargetDescription& target,
                                       const TargetDetectOptions& options) {
  const Status valid = ValidateTarget(target);
  if (!valid.ok()) return valid;
  auto converted = GreyImage(image);
  if (!converted.ok()) return converted.status();
  const cv::Mat grey = std::move(converted).value();
  switch (target.type) {
    case TargetType::kChessboard:
      return DetectChessboard(grey, target, options);
    case TargetType::kCharuco:
      return DetectCharuco(grey, target, options);
    case TargetType::kAprilTag:
      return DetectAprilTags(grey, target, options);
    case TargetType::kCircleGrid:
      return DetectCircleGrid(grey, target, options);
    case TargetType::kIrl2001: {
      IrlDetectorOptions irl;
      irl.camera = options.camera;
      auto found = DetectIrlLandmark(grey, irl);
      if (!found.ok()) return found.status();
      TargetDetection det;
      det.points = std::move(found->points);
      if (options.segments) det.segments = std::move(found->segments);
      det.detector = "DetectIrlLandmark";
      return det;
    }
  }
  return Status::Error("unknown target type");
}

}  // namespace activecal

// The detector of the paper's IRL-2001 landmark (a 0.10 m and a 0.05 m black
// square on white; layout and ids in estimation/dataset/target_layout.h, Irl2001Landmark):
//
//   1. segment the dark regions (global Otsu, then adaptive thresholds of a
//      few block sizes when Otsu finds nothing);
//   2. keep the outer contours that approxPolyDP reduces to convex
//      quadrilaterals away from the image border;
//   3. pair a big and a small quadrilateral whose areas are in a ratio of
//      about 4 (the squares' sides are 2:1) and whose centres are about
//      1.25 big sides apart; the big/small distinction fixes the orientation:
//      the big square's side nearest the small square is segment 1, the small
//      square's side nearest the big one is segment 7;
//   4. check the 8 corners against the landmark by a homography fit (a wrong
//      pairing or ordering fails it), and report "not found" otherwise;
//   5. refine each corner to sub-pixel, by one of
//      - kEdgeLines: sub-pixel edge points along each side (the step edge's
//        position by the first moment of its profile across the side, exact for
//        a symmetric blur), a straight line fitted to them (in undistorted
//        normalised coordinates when the camera is given, so lens distortion
//        does not bend the fit), adjacent lines intersected;
//      - kCornerSubPix: cv::cornerSubPix on the initial corners.
//      kEdgeLines is the default: on the renders of tests/estimation/
//      irl_detector_test.cc it is the more accurate (see the printed table).
//
// Output ids: points 0-3 big square corners, 4-7 small square corners (each
// top-left, top-right, bottom-right, bottom-left as seen from the front);
// segments 0-3 the big square's sides (0-1, 1-2, 2-3, 3-0), 4-7 the small
// square's (4-5, 5-6, 6-7, 7-4). A segment observation's two image points
// are the refined corners at its ends. The landmark must be seen from its
// front (the printed side): a mirrored view would be mislabelled, and cannot
// occur for an opaque board.
#ifndef ACTIVECAL_ESTIMATION_DETECTION_IRL_DETECTOR_H_
#define ACTIVECAL_ESTIMATION_DETECTION_IRL_DETECTOR_H_

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "estimation/dataset/dataset.h"
#include "geometry/camera.h"
#include "geometry/status.h"

namespace activecal {

enum class CornerRefinement { kEdgeLines, kCornerSubPix, kNone };

struct IrlDetectorOptions {
  CornerRefinement refinement = CornerRefinement::kEdgeLines;
  // When given, edge points are undistorted before the line fit (kEdgeLines),
  // which removes the bias of fitting straight lines to curved edges.
  std::optional<Camera> camera;
  double min_small_area_px = 12.0;   // smallest small square accepted, px^2
  double min_area_ratio = 2.0;       // big / small area (4 fronto-parallel)
  double max_area_ratio = 8.0;
  double min_center_distance = 0.6;  // centre distance / sqrt(big area) (1.25 fronto-parallel)
  double max_center_distance = 2.5;
  int border_px = 2;                 // a quadrilateral this close to the border is cut off
  // Homography check of the 8 corners: the largest residual must be below
  // max(tolerance_px, tolerance_rel * big side in px), first for the polygon
  // corners (integer pixels, so loose), then for the refined ones (undistorted
  // when the camera is given). A wrong pairing or ordering misses by a side.
  double homography_tolerance_px = 3.0;
  double homography_tolerance_rel = 0.15;
  double refined_tolerance_px = 1.5;
  double refined_tolerance_rel = 0.03;
  int refinement_iterations = 2;     // kEdgeLines: resample edges around refined corners
  // A refined corner may move at most max(px, rel * side) from the polygon's.
  double max_refinement_shift_px = 3.0;
  double max_refinement_shift_rel = 0.08;
};

struct IrlDetection {
  std::vector<PointObservation> points;      // ids 0-7 in order
  std::vector<SegmentObservation> segments;  // ids 0-7 in order
  double homography_max_residual_px = 0.0;   // of the refined corners
  int edge_points = 0;                        // used by kEdgeLines
};

// Detects the landmark in an 8-bit grey or BGR image. Errors (one line):
// empty or unsupported image, landmark not found (with the reason: no dark
// quadrilaterals, no pair in the right ratio, cut off by the border, failed
// the homography check) or ambiguous (several landmarks fit).
StatusOr<IrlDetection> DetectIrlLandmark(const cv::Mat& image, const IrlDetectorOptions& options = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DETECTION_IRL_DETECTOR_H_

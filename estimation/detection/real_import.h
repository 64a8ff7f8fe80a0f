// Importers for the real image sets in ../shared/datasets/real/ (each has a
// SOURCE.md): every image is read, its target detected, and the robot pose
// converted to base_from_hand, giving a dataset in our format
// (estimation/dataset/dataset.h) whose observations carry the detected features and
// the image's path.
//
//   tabb             Tabb & Ahmad Yousef "Dataset 1": 88 images, 8 x 6 inner
//                    corners, 28.5 mm squares. robot_cali.txt holds Tabb's B_i
//                    = base -> gripper, i.e. the base's pose in the hand frame
//                    (hand_from_base, translation in mm), so base_from_hand =
//                    inverse(B_i), in metres. One station (a fixed arm, base:
//                    spatial).
//   visp_eye_in_hand ViSP's Franka eye-in-hand set: 8 images, 9 x 6 inner
//                    corners, 23.6 mm squares; franka_pose_rPe_N.yaml is rMe =
//                    base_from_hand already ([t (m), theta-u (rad)]). Nominal
//                    intrinsics from franka_camera.xml (RealSense factory values).
//                    One station, base: spatial.
//   visp_chessboard  ViSP's copy of OpenCV's left*.jpg: 13 images, 9 x 6
//                    inner corners, 25 mm squares, no robot: every image is its
//                    own station (unknown world_from_base) with base_from_hand
//                    identity, so only the intrinsics and the per-view poses
//                    are observable.
//   visp_eye_to_hand ViSP's Franka eye-to-hand set: 8 images of one AprilTag
//                    36h11 (0.048 m; its id found in the first image) on the
//                    hand, seen by a fixed camera. The chain
//                      camera_from_tag = camera_from_base * rMe_i * hand_from_tag
//                    is our eye-in-hand chain read backwards, so the dataset
//                    gives base_from_hand := inverse(rMe_i) = hand_from_base,
//                    and then our hand_from_camera is ViSP's rMc (the camera
//                    in the robot base) and our world_from_base the tag's
//                    tag_from_hand = inverse(eMo). One station, base: spatial.
//   visp_circles     ViSP's circle-grid set: 5 images (320 x 240), 6 x 6
//                    circles 0.034 m apart, radius a third of that (the
//                    printed pattern grid2d.fig); the circles' edge points
//                    are conic observations, beside their imaged centres.
//                    As visp_chessboard, every image is its own station.
//
// Nominal intrinsics where the source gives none: f = image width in pixels
// (a 53 degree field of view), principal point at the image centre, no
// distortion; the OpenCV 5-coefficient model (num_distortion 5). They are
// starting guesses, never the published results.
//
// Bad images (unreadable, empty, a size other than the first image's, target
// not found) give one warning each and are left out; the count is reported.
#ifndef ACTIVECAL_ESTIMATION_DETECTION_REAL_IMPORT_H_
#define ACTIVECAL_ESTIMATION_DETECTION_REAL_IMPORT_H_

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "estimation/dataset/camera_formats.h"
#include "estimation/dataset/dataset.h"
#include "estimation/detection/targets.h"
#include "geometry/status.h"

namespace activecal {

enum class RealSource { kTabb, kVispEyeInHand, kVispChessboard, kVispCircles, kVispEyeToHand };

// "tabb", "visp_eye_in_hand", "visp_eye_to_hand", "visp_chessboard", "visp_circles".
StatusOr<RealSource> ParseRealSource(const std::string& name);
// The target each source uses (from its SOURCE.md and config files).
TargetDescription RealSourceTarget(RealSource source);

struct RealImportOptions {
  // Image paths in the dataset: relative to `dataset_dir` (so they resolve
  // from the dataset folder wherever the images lie) or absolute.
  std::string dataset_dir;
  bool absolute_image_paths = false;
  // Chessboards: the classic detector by default. On these sets it
  // reproduces the published calibrations (Tabb fx 1082.1 vs 1081.6; OpenCV's
  // left*.jpg fx 536.1 vs 535.9), while findChessboardCornersSB's corners,
  // though of lower RMS, pull calibrateCamera to distortions that are not
  // physical (Tabb: k3 = -5.5, cx 12 px off). See tests/estimation/refine/real_data_test.cc.
  // Classic finds every board of these sets, so its fallback to SB
  // (TargetDetectOptions::chessboard_fallback) changes none of them.
  TargetDetectOptions detect = ClassicChessboard();
  static TargetDetectOptions ClassicChessboard() {
    TargetDetectOptions o;
    o.chessboard_detector = ChessboardDetector::kClassic;
    return o;
  }
  // Half-turn-symmetric chessboards (Tabb's 9 x 7 squares) let the detector
  // start its corner order at either end. With robot poses, each view's order
  // is chosen so that its rotation relative to the first view agrees with
  // the robot's (rotation angles are invariant to the unknown hand-eye).
  bool disambiguate_symmetric_boards = true;
  // Polled before each image; true stops the import with the error
  // "interrupted".
  std::function<bool()> should_stop;
  // Told (images done, images in all) as each image is detected.
  std::function<void(int, int)> progress;
};

struct RealImportResult {
  Dataset dataset;
  TargetDescription target;
  int images_total = 0;
  int images_used = 0;
  int boards_flipped = 0;  // views whose corner order was reversed (see above)
  std::vector<std::string> warnings;  // one per image left out, and others
  std::vector<std::string> image_files;  // absolute paths, in observation order
};


// RealImportOptions::disambiguate_symmetric_boards for any import: reverses
// the corner order of the views whose rotation relative to the first view
// disagrees with the robot's (base_from_hand or hand_from_base: the
// relative rotation angles are the same), then keeps the board frame most
// views were detected in, so that the images' order does not choose it.
// Returns the views flipped.
int DisambiguateSymmetricBoards(const TargetDescription& target, const std::vector<Rigid3d>& base_from_hand,
                                const cv::Size& image_size, std::vector<TargetDetection>* detections);

// Imports the set in `input_dir`. Fails (one line) when the folder or its
// pose file is missing or malformed, or when no image is usable.
StatusOr<RealImportResult> ImportRealSet(RealSource source, const std::string& input_dir,
                                         const RealImportOptions& options);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DETECTION_REAL_IMPORT_H_

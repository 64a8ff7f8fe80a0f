// A user's own hand-eye data as a dataset (datasets/FORMAT.md): a folder of
// images and the robot's poses in the formats robots and calibration tools
// write (estimation/dataset/pose_formats.h), or the sample files of the
// tools users come from.
//
//   ImportFolder                 images in a folder, paired in natural sort
//                                order (2 before 10) with the poses of one
//                                file (one pose each, in the same order), or
//                                with one pose file per image matched by
//                                stem (image_07.png with pose_07.yaml or
//                                07.txt: the same stem, else the same last
//                                number in it).
//   ImportIndustrialCalibration  ros-industrial industrial_calibration's
//                                cal_data.yaml (image/pose pairs, the ChArUco
//                                target, intrinsics, static_camera) with its
//                                poses/N.yaml (x, y, z, qx, qy, qz, qw: the
//                                tool mount's pose in the base frame).
//
// The poses file may be easy_handeye2's saved samples: its robot transforms
// are the poses, and its calibration type fixes their direction and the
// setup (eye_on_base: effector_from_base, the camera fixed).
//
// The dataset: the landmark is the target, and the world its frame
// (world_from_landmark identity); one spatial station, a fixed arm. For
// eye_in_hand, observations give base_from_hand and the station is
// landmark_from_base; for eye_to_hand the chain is read backwards (as the
// ViSP eye-to-hand import, estimation/detection/real_import.h):
// observations give hand_from_base, `hand_from_camera` is base_from_camera
// and the station landmark_from_hand. `robot.setup` records which, so that
// results are exported under the right names.
//
// Images are detected here (estimation/detection/targets.h); an image that
// cannot be used is one warning and is left out, as its pose.
#ifndef ACTIVECAL_ESTIMATION_DETECTION_FOLDER_IMPORT_H_
#define ACTIVECAL_ESTIMATION_DETECTION_FOLDER_IMPORT_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/camera_formats.h"
#include "estimation/dataset/dataset.h"
#include "estimation/dataset/pose_formats.h"
#include "estimation/detection/targets.h"
#include "kinematics/dh_arm.h"
#include "kinematics/urdf_chain.h"
#include "geometry/status.h"

namespace activecal {

struct FolderImportOptions {
  std::string images;  // folder of images (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm; any case)
  std::string poses;   // one file of poses, or a folder of one pose file per image
  // How the poses' numbers read (format, units, angle order and unit);
  // its direction is `poses_are`'s.
  PoseConvention convention;
  // Absent: taken from the poses file when it says (easy_handeye2 samples),
  // otherwise base_from_hand (poses_are) or an error (setup, which has no
  // safe default).
  std::optional<PoseDirection> poses_are;
  std::optional<HandEyeSetup> setup;
  TargetDescription target;
  // Nominal intrinsics (a starting guess); absent: f = image width in
  // pixels, principal point at the image centre, no distortion.
  std::optional<Camera> intrinsics;
  // Or a camera file to read them from (estimation/dataset/camera_formats.h)
  // once the images' size is known, which picks one camera of a file with
  // several unless `intrinsics_key` names it.
  std::string intrinsics_file;
  std::string intrinsics_key;
  std::optional<FrameNames> frames;  // names for exports (else the poses file's, else defaults)
  std::string name = "folder";       // the dataset's name
  // Image paths in the dataset: relative to dataset_dir, or absolute.
  std::string dataset_dir;
  bool absolute_image_paths = false;
  TargetDetectOptions detect;
  // Chessboards symmetric under a half turn: each view's corner order made
  // to agree with the robot's rotation (DisambiguateSymmetricBoards).
  bool disambiguate_symmetric_boards = true;
  // When the target is found poorly (in no image, or a ChArUco board with
  // under half its corners), try the usual description mistakes on the
  // first images (rows and cols swapped, squares counted for a
  // chessboard's inner corners, another ChArUco dictionary) and, when one
  // reads the board clearly better, stop with FolderImportResult::
  // target_advice instead of building the dataset.
  bool check_target = true;
  // Told (images done, images in all) as each image is detected.
  std::function<void(int, int)> progress;
  // The poses are joint angles of this arm (radians, degrees when
  // convention.degrees; the rows as estimation/dataset/pose_formats.h
  // ReadJointList and ReadJointFile read them, convention.key naming a
  // per-image file's key): a URDF with its base and tip links, or a DH
  // table, a YAML file {convention: standard | modified, arm_dh: [{a, alpha,
  // d, theta_offset[, limits]}, ...]} (standard: the dataset's robot.arm_dh,
  // the paper's eq. 7; modified: Craig's a_{i-1}, alpha_{i-1}, d_i, theta_i,
  // turned into an equivalent URDF chain). Eye-in-hand, the dataset then
  // holds the joints and the arm (the URDF copied beside it as robot.urdf).
  // Eye-to-hand, where the chain reads the robot's pose backwards
  // (hand_from_base, estimation/dataset/dataset.h HandEyeSetup), the joints
  // become the hand's poses by the arm's forward kinematics: the dataset
  // holds the poses (the import warns so), and joint offsets are not refined.
  std::string urdf, base_link, tip_link;
  std::string dh_table;

  Status Validate() const;
};

// One image and the pose that goes with it.
struct PosedImage {
  std::string image;       // path
  std::string pose_where;  // "poses.txt:3", "poses/3.yaml"
  Rigid3d written_pose;    // as read, metres, before the direction (joints: the arm's base_from_hand)
  std::optional<Eigen::VectorXd> joints;  // the joint angles, when the poses are joints (rad)
};

struct FolderImportResult {
  Dataset dataset;
  TargetDescription target;
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  PoseDirection poses_are = PoseDirection::kBaseFromHand;
  std::string pose_layout;             // how the poses were read
  std::string intrinsics_layout;       // how the camera file was read ("" none)
  std::vector<PosedImage> pairs;       // every image with its pose, in order
  std::vector<size_t> observation_pairs;  // dataset.observations[i] is pairs[observation_pairs[i]]
  bool poses_from_list = false;        // one poses file (else a file per image)
  int images_total = 0;
  int images_used = 0;
  int boards_flipped = 0;
  std::vector<std::string> warnings;   // images left out, repairs, pairing notes
  // Set when the target description looks wrong (check_target): the flags
  // that read the board ("--target_dictionary=DICT_5X5_100") and what was
  // found; the dataset is then not built.
  std::string target_advice_flags;
  std::string target_advice;
};

StatusOr<FolderImportResult> ImportFolder(const FolderImportOptions& options);

// cal_data.yaml (or the folder holding it). The pose fields are named, the
// target and the setup come from the file; `options` gives the rest
// (dataset_dir, image paths, detector). Unsupported target finders are
// named in the error.
StatusOr<FolderImportResult> ImportIndustrialCalibration(const std::string& cal_data,
                                                         const FolderImportOptions& options);

// The poses of an ImportFolder result read as the usual reading mistakes
// would read them, where the convention makes such a mistake possible:
// xyz_rpy in another angle order, in the other angle unit, as a rotation
// vector; xyz_rotvec in the other unit or as angles in each order; a
// quaternion in the other component order; eye-to-hand joint angles (in the
// dataset as poses) in the other angle unit. Empty for named fields,
// matrices and eye-in-hand joints (their readings are the convention
// check's own). A file that no longer reads another way is skipped.
std::vector<PoseReread> RereadPoses(const FolderImportOptions& options, const FolderImportResult& result);

// A DH table file as FolderImportOptions::dh_table reads it: the arm; for
// modified (Craig) DH the URDF generated for it, with its base and tip
// links (empty for standard DH, which the dataset holds as robot.arm_dh).
struct DhTableArm {
  DhArm arm;
  std::string urdf_xml, base_link, tip_link;
};
StatusOr<DhTableArm> ReadDhTable(const std::string& path);

// A URDF file's chain from `base_link` to `tip_link`, read as
// FolderImportOptions::urdf is (through the input guard); errors begin
// "--urdf: ". The bag importer reads joint_states through the same chain.
struct UrdfArm {
  std::string xml;
  std::shared_ptr<const UrdfChain> chain;
};
StatusOr<UrdfArm> ReadUrdfArm(const std::string& urdf, const std::string& base_link, const std::string& tip_link);

// Natural order: digit runs compare as numbers ("img2" < "img10").
bool NaturalLess(const std::string& a, const std::string& b);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DETECTION_FOLDER_IMPORT_H_

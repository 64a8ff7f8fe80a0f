// Robot poses as controllers and calibration tools write them, read into the
// project's Rigid3d (datasets/FORMAT.md, "Pose files"):
//
//   matrix4x4      16 numbers, a 4x4 homogeneous matrix row by row (12: the
//                  3x4 [R | t]); last row 0 0 0 1
//   xyz_quat_xyzw  x y z qx qy qz qw   (ROS, Eigen's coefficient order)
//   xyz_quat_wxyz  x y z qw qx qy qz   (ABB, this project's order)
//   xyz_rotvec     x y z rx ry rz      rotation vector (axis * angle; UR, OpenCV)
//   xyz_rpy        x y z a b c          three angles, whose order is named by
//                  RpyOrder: rpy (roll pitch yaw, R = Rz(yaw) Ry(pitch)
//                  Rx(roll): ROS, URDF, Fanuc W P R), ypr (the same R, yaw
//                  first: KUKA A B C) or xyz_intrinsic (R = Rx(a) Ry(b) Rz(c):
//                  Staubli)
//
// in metres or millimetres (angles in radians or degrees), each pose either
// base_from_hand (the hand's pose in the base frame, what most controllers
// report) or hand_from_base.
//
// Files: one pose per line (numbers separated by spaces, tabs, commas or
// semicolons; '#', '//' and '%' lines are comments; a first line of names is
// a header; a leading column that only increases is an index or time stamp,
// dropped with a warning), or all the numbers one after another (optionally
// after their count, as Tabb's robot_cali.txt), or an OpenCV FileStorage list
// of 4x4 matrices, or easy_handeye2's saved samples; one pose per file: the
// numbers alone, a YAML/JSON mapping with x, y, z and qx, qy, qz, qw
// (ros-industrial's poses/N.yaml), geometry_msgs Pose (position,
// orientation) or Transform (translation, rotation) fields, ViSP's `data:`
// list, the dataset contract's {rotation, translation}, or one OpenCV
// FileStorage matrix. Named fields fix their own meaning; plain numbers are
// read as the format says.
//
// Rotations (datasets/FORMAT.md, "Conventions"): orthonormal to 1e-6 as
// given; to 1e-3 (a controller's pose rounded to 4 decimals) projected onto
// the nearest rotation with a warning; beyond, refused. Quaternions likewise
// by their norm.
#ifndef ACTIVECAL_ESTIMATION_DATASET_POSE_FORMATS_H_
#define ACTIVECAL_ESTIMATION_DATASET_POSE_FORMATS_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/persistence.hpp>

#include "estimation/dataset/dataset.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

// |R^T R - I| and |det R - 1| (or |‖q‖ - 1|) up to which a rotation is taken
// as given, and up to which it is re-orthonormalised with a warning.
inline constexpr double kRotationExactTolerance = 1e-6;
inline constexpr double kRotationNearTolerance = 1e-3;

enum class PoseFormat { kMatrix4x4, kXyzQuatXyzw, kXyzQuatWxyz, kXyzRotvec, kXyzRpy };
inline constexpr const char* kPoseFormatNames = "matrix4x4, xyz_quat_xyzw, xyz_quat_wxyz, xyz_rotvec, xyz_rpy";
const char* PoseFormatName(PoseFormat format);
StatusOr<PoseFormat> ParsePoseFormat(const std::string& name);
// Numbers per pose: 16, 7, 7, 6, 6.
int PoseFormatSize(PoseFormat format);
// What the numbers are, for messages: "x y z qx qy qz qw".
std::string PoseFormatFields(PoseFormat format);

enum class RpyOrder { kRollPitchYaw, kYawPitchRoll, kXyzIntrinsic };
const char* RpyOrderName(RpyOrder order);  // "rpy", "ypr", "xyz_intrinsic"
StatusOr<RpyOrder> ParseRpyOrder(const std::string& name);

enum class PoseDirection { kBaseFromHand, kHandFromBase };
const char* PoseDirectionName(PoseDirection direction);  // "base_from_hand", "hand_from_base"
StatusOr<PoseDirection> ParsePoseDirection(const std::string& name);
StatusOr<HandEyeSetup> ParseHandEyeSetup(const std::string& name);

// How a pose file's numbers are to be read.
struct PoseConvention {
  // Absent: only files whose fields are named (or matrices) can be read.
  std::optional<PoseFormat> format;
  RpyOrder rpy_order = RpyOrder::kRollPitchYaw;  // xyz_rpy only
  bool degrees = false;          // angles of xyz_rotvec and xyz_rpy in degrees
  double metres_per_unit = 1.0;  // translations: 1 (m) or 1e-3 (mm)
  // The rotations are written transposed (column by column): R^T is used,
  // the translation as written. Applied by the file readers.
  bool transpose_rotations = false;
  // matrix4x4's numbers written column by column (libfranka's O_T_EE,
  // Eigen's and OpenGL's storage order): the whole matrix transposed, its
  // translation the last four numbers' first three.
  bool column_major = false;
  // One pose per file: the key holding the pose ("T_ee2base", "O_T_EE"; a
  // dotted path for a nested one). Empty: the named layouts below, else the
  // only key holding a 4 x 4 matrix.
  std::string key;
  // The units and angle units were given by the user, not defaults: a file
  // that states others (a FileStorage list's distance_unit) contradicts them.
  bool units_stated = false;
  bool angles_stated = false;
  PoseDirection direction = PoseDirection::kBaseFromHand;

  Status Validate() const;
};

// A rotation matrix as written: kept within kRotationExactTolerance, the
// nearest rotation within kRotationNearTolerance (`*warning` says so), else
// an error naming the deviation.
StatusOr<Eigen::Matrix3d> CheckedRotation(const Eigen::Matrix3d& r, std::string* warning);
// A quaternion (w, x, y, z) as written: its norm within the same tolerances
// of 1 (normalised with a warning beyond 1e-6), else an error.
StatusOr<Eigen::Quaterniond> CheckedQuaternion(const Eigen::Vector4d& wxyz, std::string* warning);

// The pose `numbers` describe in `convention`'s format and units, as written
// (the direction is not applied). `warning` receives a re-orthonormalisation
// notice.
StatusOr<Rigid3d> PoseFromNumbers(const std::vector<double>& numbers, const PoseConvention& convention,
                                  std::string* warning);
// The pose's rotation as three angles in `order` (radians): the inverse of
// xyz_rpy's reading.
Eigen::Vector3d RotationToAngles(const Eigen::Matrix3d& r, RpyOrder order);
Eigen::Matrix3d RotationFromAngles(const Eigen::Vector3d& angles, RpyOrder order);

// base_from_hand from a pose as written.
inline Rigid3d ToBaseFromHand(const Rigid3d& written, PoseDirection direction) {
  return direction == PoseDirection::kBaseFromHand ? written : written.Inverse();
}

// The poses read another way, as a reading mistake would have them (the
// angles in another order or unit, a rotation vector for angles, the
// quaternion's other order): what the reading is, the flags that select it,
// and every observation's base_from_hand so read. The importer makes them
// (estimation/detection/folder_import.h RereadPoses); the convention check
// tries them (estimation/refine/convention_check.h).
struct PoseReread {
  std::string what;   // "with the angles in degrees"
  std::string flags;  // "--pose_angle_units=deg"
  std::vector<Rigid3d> base_from_hand;
};

// One pose read from a file (as written, in metres) and where it came from
// ("poses.txt:12", "poses/3.yaml").
struct WrittenPose {
  Rigid3d pose;
  std::string where;
};

// What a tool's file says about its poses, overriding the flags: the
// direction and the setup (easy_handeye2's calibration type) and the frames'
// names.
struct PoseFileFacts {
  std::optional<PoseDirection> direction;
  std::optional<HandEyeSetup> setup;
  std::optional<FrameNames> frames;
};

struct PoseList {
  std::vector<WrittenPose> poses;
  std::string layout;  // how the file was read: "one pose per line", "OpenCV FileStorage matrices", ...
  PoseFileFacts facts;
  std::vector<std::string> warnings;  // re-orthonormalised poses, dropped columns
};

// A file of poses (see the header comment), in file order. Errors name the
// file and line (or entry) and say what was expected.
StatusOr<PoseList> ReadPoseList(const std::string& path, const PoseConvention& convention);

// Joint angles as a robot's controller writes them, in radians (read in
// degrees when `degrees`), `count` per pose (the arm's joints).
struct WrittenJoints {
  Eigen::VectorXd q;
  std::string where;  // "joints.txt:3", "pose_07/data.json: joint_pose"
};
// One row per pose: lines of numbers (separated as pose lines; '#', '//'
// and '%' lines are comments; a first line of names is a header; a row of
// count + 1 numbers whose first column only increases is an index or time
// stamp, dropped), or a YAML/JSON list of lists (at the top or under
// joints:).
StatusOr<std::vector<WrittenJoints>> ReadJointList(const std::string& path, int count, bool degrees);
// One pose's joints: the numbers alone, or a YAML/JSON mapping's list
// under `key` (else the first of joints, joint_pose, joint_positions, q,
// position: a sensor_msgs/JointState's).
StatusOr<WrittenJoints> ReadJointFile(const std::string& path, int count, bool degrees, const std::string& key);

// Whether an OpenCV FileStorage matrix node declares integer rows and cols
// of at most `max_elements` elements together, with as many data values:
// checked before `node >> mat`, which allocates what rows x cols says (a
// 200-byte file asked for 64 GiB: pose_file_fuzzer).
bool SmallFileStorageMatrix(const cv::FileNode& node, int max_elements);

// What OpenCV's FileStorage parser may be given: nesting within 256
// levels, no NUL byte, and XML only as a whole OpenCV document (a complete
// `<?xml version=...?>` declaration where there is one, then
// <opencv_storage> ... </opencv_storage>): its XML parser dereferences null
// on a truncated declaration (`<?xml vern=`) or a NUL byte (pose_file_fuzzer).
// The message is the reason alone.
Status CheckFileStorageText(const std::string& text);

// The YAML (or JSON) of a FileStorage text: from its first non-blank
// character, OpenCV's "%YAML:1.0" directive line (not YAML's own) set
// aside, so that the project's YAML reader takes the rest, !!opencv-matrix
// tags and all.
std::string FileStorageYamlBody(const std::string& text);

// A file holding one pose. `warning` (may be null) receives a
// re-orthonormalisation notice.
StatusOr<WrittenPose> ReadPoseFile(const std::string& path, const PoseConvention& convention,
                                   std::string* warning);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DATASET_POSE_FORMATS_H_

// activecal's public API: a hand-eye calibration from arrays or folders in
// a few calls, the same job activecal_calibrate runs (activecal/
// calibrate_job.h), with every sigma and the verdict.
//
//   #include <activecal/activecal.h>
//
//   activecal::api::DatasetInput input;          // 1. the data: per view the
//   input.image_width = 1280;                    //    target's points in its
//   input.image_height = 1024;                   //    own frame (m) and in the
//   for (...) input.views.push_back(view);       //    image (px), and the
//                                                //    robot's base_from_hand
//   activecal::api::Dataset dataset;
//   activecal::api::Status s = activecal::api::MakeDataset(input, &dataset);
//   activecal::api::Result result;               // 2. the calibration
//   if (s.ok()) s = activecal::api::Calibrate(dataset, {}, &result);
//   if (!s.ok()) { std::cerr << s.message << "\n"; return s.code_number(); }
//   result.hand_eye.a_from_b;                    // 3. the answer, its sigmas
//   result.hand_eye.translation_sigma_mm;        //    and the verdict
//   result.verdict;
//
// Conventions (as everywhere in activecal, datasets/FORMAT.md):
//   - every transform is named a_from_b and maps frame-b coordinates into
//     frame a: p_a = R p_b + t; as a 4 x 4 homogeneous matrix, row by row;
//   - SI units: metres and radians, except where a name says mm, deg or px;
//   - the camera frame is the optical frame: x right, y down, z forward;
//   - the hand-eye is hand_from_camera (eye_in_hand: the camera in the
//     flange frame) or, for eye_to_hand, base_from_camera; each station is
//     world_from_base (for a fixed arm the world is the target's frame:
//     target_from_base; eye_to_hand: target_from_hand).
//
// Errors are Status values, never exceptions: no function of this header
// throws. A Status names the field and the reason; its code is the one the
// programs exit with (1 bad input, 3 unusable result, 4 the poses fit only
// read another way). This header needs only the C++17 standard library;
// link activecal::activecal (CMake: find_package(activecal CONFIG)) or
// `pkg-config --libs activecal`.
//
// Reference: Jin, Park and Lee, "Pose Determination of a Mobile-Task Robot
// Using an Active Calibration of the Landmark" (the closed form); the
// refinement, the uncertainty and the checks are activecal's
// (docs/design.md).
#ifndef ACTIVECAL_ACTIVECAL_H_
#define ACTIVECAL_ACTIVECAL_H_

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace activecal::api {

// The library's version, "MAJOR.MINOR.PATCH".
const char* Version();

// ---------------------------------------------------------------- status --

enum class StatusCode {
  kOk = 0,
  kInvalidInput = 1,    // bad input or options; a file that cannot be read
  kPoorFit = 3,         // the calibration ran, but its fit says the result
                        // is unusable (CalibrateOptions::allow_poor_fit)
  kPoseConvention = 4,  // the robot's poses (or the target description) fit
                        // the images only read another way: the message
                        // names the reading that fits
  kCancelled = 130,     // stopped by CalibrateOptions::should_stop
};

struct Status {
  StatusCode code = StatusCode::kOk;
  std::string message;  // empty when ok

  bool ok() const { return code == StatusCode::kOk; }
  int code_number() const { return static_cast<int>(code); }
  static Status Ok() { return {}; }
  static Status Error(StatusCode code, std::string message) { return {code, std::move(message)}; }
};

// ------------------------------------------------------------------ data --

// A rigid transform a_from_b as a 4 x 4 homogeneous matrix, row by row
// (translation in m at indices 3, 7, 11).
using Matrix4 = std::array<double, 16>;
Matrix4 Identity4();

// A pinhole camera with OpenCV's distortion model (k1, k2, p1, p2, k3).
struct Intrinsics {
  int width = 0, height = 0;  // the image size, px
  double fx = 0.0, fy = 0.0;  // focal lengths, px
  double cx = 0.0, cy = 0.0;  // principal point, px (OpenCV's: pixel centres at integers)
  std::array<double, 5> distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
};

enum class Setup {
  kEyeInHand,  // the camera on the hand, the target fixed
  kEyeToHand,  // the camera fixed, the target on the hand
};

// One image: the target's points it shows, and where the robot was.
struct View {
  // The robot's pose as its controller reports it: the hand (flange) in
  // the base frame, in both setups (the library reads the chain backwards
  // for eye_to_hand). Exactly one of base_from_hand and joints.
  std::optional<Matrix4> base_from_hand;
  std::vector<double> joints;  // rad (m for prismatic), DatasetInput::urdf's order
  // The same points in the target's frame (m) and in the image (px), one to
  // one, in any order. Points at the same target coordinates in two views
  // are the same landmark point.
  std::vector<std::array<double, 3>> object_points;
  std::vector<std::array<double, 2>> image_points;
  std::string image;  // optional: the image file, for the report's overlays
};

struct DatasetInput {
  std::string name = "dataset";
  Setup setup = Setup::kEyeInHand;
  int image_width = 0, image_height = 0;  // required, px
  // A starting guess (an OpenCV calibration, a datasheet); absent: the
  // closed form finds the intrinsics from the views (f = width to start).
  std::optional<Intrinsics> initial_intrinsics;
  // A starting guess of the hand-eye; absent: the closed form's.
  std::optional<Matrix4> initial_hand_from_camera;
  std::vector<View> views;
  // Joint angles in the views: the arm as a URDF's text, from base_link to
  // tip_link (the flange).
  std::string urdf_xml, base_link, tip_link;
  // The frames' names in the exports (URDF joints, tf commands).
  std::string base_frame = "base_link";
  std::string hand_frame = "tool0";
  std::string camera_frame = "camera_optical_frame";
  std::string target_frame = "calibration_target";
};

// A dataset ready to calibrate (datasets/FORMAT.md, activecal-dataset/1).
// Cheap to copy: copies share the same immutable data.
class Dataset {
 public:
  Dataset();
  int num_views() const;
  int num_points() const;  // landmark points
  std::string name() const;
  bool empty() const;
  // What was repaired or left out on the way in, one line each: rotations
  // re-orthonormalised, images left out by the importer (and why).
  std::vector<std::string> warnings() const;

  struct Impl;
  explicit Dataset(std::shared_ptr<const Impl> impl);
  const Impl* impl() const { return impl_.get(); }

 private:
  std::shared_ptr<const Impl> impl_;
};

// From arrays. Errors name the view and the field ("views[3].image_points:
// 20 points for 24 object points"). A pose's rotation is kept when it is
// orthonormal to 1e-6, replaced by the nearest rotation within 1e-3 (a
// warning), refused beyond, as the dataset reader does.
Status MakeDataset(const DatasetInput& input, Dataset* out);
// A dataset folder (dataset.yaml or dataset.json), as activecal_check reads it.
Status ReadDataset(const std::string& folder, Dataset* out);
// Writes dataset.yaml (and robot.urdf for an arm from a URDF) into `folder`,
// which is created; activecal_calibrate --dataset=folder then calibrates it.
Status WriteDataset(const Dataset& dataset, const std::string& folder);

// A folder of images and the robot's poses, as `activecal_import
// --source=folder` reads them (datasets/FORMAT.md, "Users' files"); the
// dataset holds absolute image paths. The fields are the program's flags.
struct ImportOptions {
  std::string images;           // the images' folder
  std::string poses;            // a poses file, or a folder of one per image
  std::string pose_format;      // matrix4x4, xyz_quat_xyzw, xyz_quat_wxyz, xyz_rotvec, xyz_rpy; "" from the file
  std::string pose_units = "m";          // m or mm
  std::string pose_angle_units = "rad";  // rad or deg
  // Whether the two above were stated: a file that states its own units
  // (a FileStorage list's distance_unit) is read by them unless they were.
  bool pose_units_stated = false, pose_angle_units_stated = false;
  std::string rpy_order = "rpy";         // rpy, ypr, xyz_intrinsic
  bool pose_rotations_transposed = false;  // the rotations written column by column
  std::string matrix_order = "row_major";  // or column_major
  std::string pose_key;                  // a per-image file's key holding the pose
  std::string poses_are;                 // "" (base_from_hand) or hand_from_base
  std::string setup;                     // eye_in_hand or eye_to_hand ("" when the file says)
  // Joint angles instead of poses: a URDF from base_link to tip_link, or a
  // DH table file (datasets/FORMAT.md).
  std::string urdf, base_link, tip_link, dh;
  // The target: these fields, or a target YAML file (target_file).
  std::string target = "chessboard";     // chessboard, charuco, apriltag, circle_grid
  int target_rows = 0, target_cols = 0;  // chessboard: inner corners; charuco: squares
  double target_square_m = 0.0;
  double target_marker_m = 0.0;          // charuco, apriltag
  std::string target_dictionary = "0";   // charuco: DICT_5X5_100 or an id
  double target_radius_m = 0.0;          // circle_grid
  int target_first_id = 0;               // apriltag
  std::string target_file;
  std::string chessboard_detector = "classic";  // or sb (OpenCV's sector-based)
  std::string intrinsics;                // a camera file: a starting guess
  std::string intrinsics_key;            // which camera of a file with several
  // The frames' names in the exports; empty: the defaults (or the poses file's).
  std::string base_frame, hand_frame, camera_frame, target_frame;
  std::string name;                      // default: the images' folder name
  // The usual reading mistakes (pose conventions, target description) tried
  // when the data fit badly: a named one fails with kPoseConvention.
  bool check_conventions = true;
};
Status ImportFolder(const ImportOptions& options, Dataset* out);

// --------------------------------------------------------- calibration --

// activecal_calibrate's flags, with its defaults: a calibration with these
// options and the program on the same dataset give the same numbers.
struct CalibrateOptions {
  // The features' pixel noise the sigmas hold at; 0: measured from the
  // residuals (the weights then assume 1 px). --sigma_px.
  double sigma_px = 0.0;
  // Parameters to free or fix, comma-separated (focal_length, scale_x,
  // principal_point, distortion, hand_from_camera, stations, landmark,
  // joint_offsets, or one coefficient k1 ... k3). --free, --fix.
  std::string free, fix;
  std::string loss = "none";   // none, huber, cauchy, tukey
  double loss_scale_px = 2.0;
  // The robot's pose error in the sigmas: estimated beside the pixel noise
  // unless given (mm, deg per view and axis; < 0: estimate).
  bool robot_noise = true;
  double robot_sigma_mm = -1.0, robot_sigma_deg = -1.0;
  bool robot_weights = false;  // that noise in the weights too
  bool jackknife = true;       // sigmas checked by leaving one view out
  bool search = true;          // other minima along the weakest axes
  bool distortion_trial = true;   // p1, p2, k3 kept when the data call for them
  bool check_conventions = true;  // refuse poses that fit only read another way
  bool fix_unobservable = false;  // hold what the data cannot determine instead of failing
  // A result whose fit says it is unusable fails with kPoorFit unless
  // allow_poor_fit (then it is returned, with the reasons in its warnings).
  bool allow_poor_fit = false;
  double max_rms_px = 10.0;
  double max_outlier_fraction = 0.5;
  int max_iterations = 200;
  int threads = 0;  // 0: every core; results do not depend on it
  // Priors (0: off): odometry on planar stations, a floor for spatial bases.
  double odometry_sigma_xy_m = 0.0, odometry_sigma_theta_rad = 0.0;
  double floor_sigma_m = 0.0, floor_sigma_rad = 0.0, floor_height_m = 0.0;
  // The hand-eye also to the camera driver's link frame (empty: not).
  std::string camera_link;
  std::string camera_link_from_optical = "rep103";  // or "x y z qx qy qz qw"
  // Polled during the work: true stops it (kCancelled). May be empty.
  std::function<bool()> should_stop;

  Status Validate() const;
};

// A transform with its sigmas (NaN where there is none: a held parameter,
// no covariance, no jackknife).
struct PoseEstimate {
  std::string name;  // "hand_from_camera", "base_from_camera", "stations[0]"
  Matrix4 a_from_b = Identity4();
  std::array<double, 3> translation_sigma_mm{};  // along frame a's x, y, z
  std::array<double, 3> rotation_sigma_deg{};    // about frame a's x, y, z
  std::array<double, 3> jackknife_translation_sigma_mm{};
  std::array<double, 3> jackknife_rotation_sigma_deg{};
};

// One intrinsic parameter with its sigma.
struct ParameterEstimate {
  std::string name;  // "fx", "fy", "principal_point.cx", "distortion.k1", ...
  std::string unit;  // "px" or ""
  double value = 0.0;
  double sigma = 0.0;  // 0 when held
  double jackknife_sigma = 0.0;  // NaN: none
  bool free = false;
};

struct Result {
  Intrinsics intrinsics;
  std::vector<ParameterEstimate> intrinsics_sigmas;
  PoseEstimate hand_eye;               // hand_from_camera (eye_to_hand: base_from_camera)
  std::vector<PoseEstimate> stations;  // world_from_base per station
  double reprojection_rms_px = 0.0;
  // The noise every sigma holds at: pixels (measured or given) and the
  // robot's pose error per view (when modelled).
  double noise_sigma_px = 0.0;
  bool noise_measured = true;
  double robot_sigma_mm = 0.0, robot_sigma_deg = 0.0;
  // The closed form's answer the refinement started from.
  std::string closed_form_method;
  double closed_form_rms_px = 0.0;
  Intrinsics closed_form_intrinsics;
  Matrix4 closed_form_hand_eye = Identity4();
  // The report's verdict: "good", "check" or "unusable", a headline and
  // the reasons (one line each).
  std::string verdict;
  std::string verdict_headline;
  std::vector<std::string> verdict_reasons;
  // The result's warnings, then what the program prints beside them: images
  // left out at detection, the convention check's finding (or why it did
  // not run), why there are no sigmas (when there are none).
  std::vector<std::string> warnings;
  // The files activecal_calibrate writes, as text: the result
  // (activecal-result/1, YAML and JSON), the OpenCV camera file, the
  // exports (YAML, URDF), ROS camera_info and easy_handeye.
  std::string result_yaml, result_json, camera_yaml, exports_yaml, exports_urdf, camera_info_yaml,
      easy_handeye_yaml;

  struct Impl;  // what WriteReport needs
  std::shared_ptr<const Impl> impl;
};

// The closed form of the whole chain, then one refinement from it, the
// uncertainty and the checks. `dataset` images (when it has any and no
// features) are detected first.
Status Calibrate(const Dataset& dataset, const CalibrateOptions& options, Result* out);

// Writes the result as activecal_calibrate does: `path` (.yaml or .json)
// and beside it <stem>_camera.yml, _exports.yaml, _exports.urdf,
// _caminfo.yaml, _handeye.yaml; refused when one of them is a file of the
// calibrated dataset (its dataset file or an image).
Status WriteResult(const Result& result, const std::string& path);

// The report (report.html and its figures; gnuplot draws the figures when
// it is installed) into `folder`.
Status WriteReport(const Result& result, const std::string& folder);

}  // namespace activecal::api

#endif  // ACTIVECAL_ACTIVECAL_H_

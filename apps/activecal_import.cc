// activecal_import --source=tabb|visp_eye_in_hand|visp_eye_to_hand|visp_chessboard|visp_circles --input=DIR
// --out=DIR: turns one of the real image sets (../shared/datasets/real/*, see
// each SOURCE.md and estimation/detection/real_import.h) into a dataset in our format:
// the target's landmark points and segments, one spatial station (a fixed
// arm) or one per image (no robot), and per image its base_from_hand, its
// path and the detected features. Images that cannot be used are reported
// one line each on stderr and left out; the summary counts them.
//
// activecal_import --source=folder --images=DIR --poses=FILE_OR_DIR --out=DIR
// --pose_format=... --setup=... --target=...: a user's own images and robot
// poses (estimation/detection/folder_import.h, the pose formats of
// estimation/dataset/pose_formats.h); --source=industrial_calibration
// --input=cal_data.yaml (or its folder): ros-industrial's sample files.
// Before writing, the convention check (estimation/refine/convention_check.h)
// tries the usual pose mistakes when the poses fit the images badly and,
// when one fits, names the flag and exits 4 (apps/common/exit_codes.h)
// without writing.
#include <unistd.h>

#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <gflags/gflags.h>

#include "activecal/import_settings.h"
#include "apps/common/app.h"
#include "apps/common/interrupt.h"
#include "apps/common/output_transaction.h"
#include "apps/common/progress.h"
#include "apps/common/user_stderr.h"
#include "apps/common/convention_advice.h"
#include "apps/common/exit_codes.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/dataset/target_layout.h"
#include "estimation/detection/folder_import.h"
#include "estimation/detection/real_import.h"
#include "estimation/io/yaml_writer.h"
#include "estimation/recording/bag_import.h"
#include "estimation/refine/convention_check.h"

DEFINE_string(source, "",
              "tabb, visp_eye_in_hand, visp_eye_to_hand, visp_chessboard, visp_circles (the public real sets), "
              "folder (your images and robot poses), industrial_calibration (ros-industrial's cal_data.yaml) or "
              "rosbag (a recording: ROS 1 .bag, ROS 2 .db3 or its folder, MCAP; images and /tf) (required)");
DEFINE_string(input, "", "the source's folder, e.g. ../shared/datasets/real/tabb_rwhec_dataset1, or cal_data.yaml "
                         "for --source=industrial_calibration");
DEFINE_string(out, "", "output dataset folder (created; required)");
DEFINE_string(chessboard_detector, "classic",
              "classic: findChessboardCorners + cornerSubPix (reproduces the published calibrations); sb: "
              "cv::findChessboardCornersSB (lower reprojection RMS, but see estimation/detection/real_import.h)");
DEFINE_bool(absolute_image_paths, false,
            "write absolute image paths (default: relative to --out, so the images may stay where they are)");
// --source=folder
DEFINE_string(images, "", "--source=folder: the folder of images (png, jpg, bmp, tif, pgm, ppm), paired with the "
                          "poses in natural sort order (2 before 10)");
DEFINE_string(poses, "", "--source=folder: a file of poses (one per image, in the images' order: one per line, "
                         "numbers in a row, an OpenCV FileStorage list of 4x4 matrices or easy_handeye2 samples) or a "
                         "folder of one pose file per image, matched by stem or by the number in it");
DEFINE_string(pose_format, "", "how a pose's numbers read: matrix4x4 (row by row), xyz_quat_xyzw, xyz_quat_wxyz, "
                               "xyz_rotvec (axis times angle) or xyz_rpy (see --rpy_order); not needed when the "
                               "pose files name their fields (x, y, z, qx, ...) or hold matrices");
DEFINE_string(pose_units, "m", "the poses' translations: m or mm");
DEFINE_string(pose_angle_units, "rad", "xyz_rotvec and xyz_rpy angles: rad or deg");
DEFINE_string(rpy_order, "rpy", "xyz_rpy's angles: rpy (roll pitch yaw, R = Rz(yaw) Ry(pitch) Rx(roll): ROS, "
                                "URDF, Fanuc W P R), ypr (the same R, yaw first: KUKA A B C) or xyz_intrinsic "
                                "(R = Rx(a) Ry(b) Rz(c): Staubli)");
DEFINE_bool(pose_rotations_transposed, false, "the poses' rotations are written column by column: use R^T");
DEFINE_string(matrix_order, "row_major", "matrix4x4's 16 numbers: row_major (row by row) or column_major (column by "
                                         "column: libfranka's O_T_EE, Eigen's storage)");
DEFINE_string(urdf, "", "--source=folder: the poses are joint angles of this URDF's chain from --base_link to "
                        "--tip_link (one row per image, or a per-image file's joints / joint_pose / q / position; "
                        "radians, --pose_angle_units=deg for degrees); the URDF goes beside the dataset");
DEFINE_string(base_link, "", "--urdf: the arm's first link");
DEFINE_string(tip_link, "", "--urdf: the link the camera (eye-in-hand) or the target (eye-to-hand) is mounted on");
DEFINE_string(dh, "", "--source=folder: the poses are joint angles of this DH table, a YAML file {convention: "
                      "standard|modified, arm_dh: [{a, alpha, d, theta_offset}, ...]} (m, rad; modified: Craig's)");
DEFINE_string(pose_key, "", "one pose file per image: the key holding the pose (T_ee2base, O_T_EE; a.b for a nested "
                            "one); default: the named layouts, else the only key holding a 4x4 matrix");
DEFINE_string(poses_are, "", "base_from_hand (the hand's pose in the base frame, what most controllers report; the "
                             "default) or hand_from_base");
DEFINE_string(setup, "", "eye_in_hand (the camera on the hand, the target fixed) or eye_to_hand (the camera fixed, "
                         "the target on the hand); required for --source=folder unless the poses file says");
DEFINE_string(target, "", "--source=folder: chessboard, charuco, apriltag or circle_grid (or --target_file)");
DEFINE_int32(target_rows, 0, "chessboard: inner corners down; charuco: squares down; apriltag, circle_grid: rows");
DEFINE_int32(target_cols, 0, "chessboard: inner corners across; charuco: squares across; apriltag, circle_grid: "
                             "columns");
DEFINE_double(target_square_m, 0.0, "square side (chessboard, charuco) or centre spacing (apriltag, circle_grid), m");
DEFINE_double(target_marker_m, 0.0, "charuco marker side, apriltag tag side, m");
DEFINE_string(target_dictionary, "0", "charuco: OpenCV's aruco dictionary, by name (DICT_5X5_100) or id (0 "
                                      "DICT_4X4_50, 10 DICT_6X6_250, ...)");
DEFINE_double(target_radius_m, 0.0, "circle_grid: circle radius, m");
DEFINE_int32(target_first_id, 0, "apriltag: the first tag's id");
DEFINE_string(target_file, "", "a target YAML instead of the --target flags: {type, rows, cols, square, marker, "
                               "radius, dictionary, first_id} (the dataset's landmark.target), top level or under "
                               "target:");
DEFINE_string(intrinsics, "", "nominal intrinsics (a starting guess), from the camera files tools write: OpenCV "
                              "FileStorage (camera_matrix, K, cameraMatrix, Intrinsic, ...), ROS camera_info, Kalibr "
                              "camchain, RealSense JSON, fx/fy/cx/cy YAML or JSON, ViSP XML (datasets/FORMAT.md, "
                              "\"Camera files\"); default: f = image width, centre");
DEFINE_string(intrinsics_key, "", "the camera to read of an --intrinsics file with several (cam1, color); default: "
                                  "the only one, or the one of the images' resolution");
DEFINE_string(base_frame, "", "frame names for the exports (default base_link, or the poses file's)");
DEFINE_string(hand_frame, "", "(default tool0)");
DEFINE_string(camera_frame, "", "(default camera_optical_frame: x right, y down, z forward)");
DEFINE_string(target_frame, "", "(default calibration_target)");
DEFINE_string(name, "", "the dataset's name (default: the images' folder name)");
// --source=rosbag
DEFINE_string(bag, "", "--source=rosbag: the recording: a ROS 1 .bag, a ROS 2 bag (its folder with metadata.yaml, "
                       "or a .db3 file) or an MCAP file (images, camera_info, /tf and /tf_static)");
DEFINE_string(image_topic, "", "--source=rosbag: the sensor_msgs/Image or CompressedImage topic");
DEFINE_string(camera_info_topic, "", "--source=rosbag: a sensor_msgs/CameraInfo topic for nominal intrinsics "
                                     "(optional; --intrinsics wins)");
DEFINE_string(joint_states_topic, "/joint_states", "--source=rosbag with --urdf: the sensor_msgs/JointState topic "
                                                  "(the hand's pose through --base_link .. --tip_link)");
DEFINE_double(time_offset_s, 0.0, "--source=rosbag: seconds added to each image's stamp to give the robot's time of "
                                  "the exposure (stamps 30 ms late: -0.030)");
DEFINE_bool(estimate_time_offset, true, "--source=rosbag: estimate the camera-to-robot offset from how fast the camera "
                                       "and the hand turn, and choose the still frames with it unless "
                                       "--time_offset_s is given");
DEFINE_double(time_offset_search_s, 0.2, "--source=rosbag: the estimate's candidates, +- this around --time_offset_s");
DEFINE_double(still_window_s, 0.2, "--source=rosbag: a frame is kept only if the hand stays still over this window "
                                   "around its stamp, s");
DEFINE_double(max_tf_gap_s, 0.1, "--source=rosbag: a frame is left out where the hand's /tf samples around its "
                                 "window are further apart than this, s (it may have moved unseen)");
DEFINE_double(min_sharpness, 0.0, "--source=rosbag: a kept frame's least sharpness, the variance of its Laplacian "
                                  "(grey levels squared; 0: not checked); a blurred frame is passed over for the next "
                                  "still one of the same stop");
DEFINE_double(still_mm, 0.5, "--source=rosbag: the largest move of the hand over the window, mm");
DEFINE_double(still_deg, 0.05, "--source=rosbag: the largest turn of the hand over the window, deg");
DEFINE_bool(check_conventions, true,
            "before writing, try the usual pose mistakes (inverted, transposed, mm/m, the other setup) when the poses "
            "fit badly, and refuse (exit 4) naming the flag when one fits");

namespace activecal {
namespace {

constexpr const char* kNamedSources = "tabb, visp_eye_in_hand, visp_eye_to_hand, visp_chessboard, visp_circles";

// The flags as the public API's import options (activecal/import_settings.h
// reads them for both).
api::ImportOptions ImportFlags() {
  const auto given = [](const char* flag) { return !gflags::GetCommandLineFlagInfoOrDie(flag).is_default; };
  api::ImportOptions o;
  o.images = FLAGS_images;
  o.poses = FLAGS_poses;
  o.pose_format = FLAGS_pose_format;
  o.pose_units = FLAGS_pose_units;
  o.pose_angle_units = FLAGS_pose_angle_units;
  o.pose_units_stated = given("pose_units");
  o.pose_angle_units_stated = given("pose_angle_units");
  o.rpy_order = FLAGS_rpy_order;
  o.pose_rotations_transposed = FLAGS_pose_rotations_transposed;
  o.matrix_order = FLAGS_matrix_order;
  o.pose_key = FLAGS_pose_key;
  o.poses_are = FLAGS_poses_are;
  o.setup = FLAGS_setup;
  o.urdf = FLAGS_urdf;
  o.base_link = FLAGS_base_link;
  o.tip_link = FLAGS_tip_link;
  o.dh = FLAGS_dh;
  o.target = FLAGS_target;
  o.target_rows = FLAGS_target_rows;
  o.target_cols = FLAGS_target_cols;
  o.target_square_m = FLAGS_target_square_m;
  o.target_marker_m = FLAGS_target_marker_m;
  o.target_dictionary = FLAGS_target_dictionary;
  o.target_radius_m = FLAGS_target_radius_m;
  o.target_first_id = FLAGS_target_first_id;
  o.target_file = FLAGS_target_file;
  o.chessboard_detector = FLAGS_chessboard_detector;
  o.intrinsics = FLAGS_intrinsics;
  o.intrinsics_key = FLAGS_intrinsics_key;
  o.base_frame = FLAGS_base_frame;
  o.hand_frame = FLAGS_hand_frame;
  o.camera_frame = FLAGS_camera_frame;
  o.target_frame = FLAGS_target_frame;
  o.name = FLAGS_name;
  o.check_conventions = FLAGS_check_conventions;
  return o;
}

StatusOr<TargetDescription> TargetFromFlags() {
  if (FLAGS_target_file.empty() && FLAGS_target.empty())
    return Status::Error("--target: missing (chessboard, charuco, apriltag, circle_grid; or --target_file)");
  return TargetFrom(ImportFlags(), "--");
}

// The flags of --source=folder and industrial_calibration; errors name the flag.
StatusOr<FolderImportOptions> FolderOptions() {
  auto o = FolderOptionsFrom(ImportFlags(), "--");
  if (!o.ok()) return o.status();
  o->dataset_dir = FLAGS_out;
  o->absolute_image_paths = FLAGS_absolute_image_paths;
  return o;
}

// Writes `dataset` as dataset_path into the transaction's staging folder and
// reads it back (images not opened) as every tool will; the read-back
// dataset, or the message to fail with. Both importers' last step before the
// commit.
StatusOr<Dataset> StageDataset(const Dataset& dataset, const std::string& dataset_path,
                               app::OutputTransaction* outputs) {
  const auto staged = outputs->StageFile(dataset_path);
  if (!staged.ok()) return staged.status();
  const std::string staged_dir = std::filesystem::path(*staged).parent_path().string();
  // A URDF arm named relative to the dataset goes with it: an output too,
  // staged beside the dataset, where WriteDataset writes its text.
  if (dataset.robot.model.arm.is_urdf() && !std::filesystem::path(dataset.robot.urdf).is_absolute()) {
    const std::string urdf = (std::filesystem::path(dataset_path).parent_path() / dataset.robot.urdf).string();
    if (Status s = outputs->Declare(urdf, "the arm's URDF"); !s.ok()) return s;
    const auto staged_urdf = outputs->StageFile(urdf);
    if (!staged_urdf.ok()) return staged_urdf.status();
    if (std::filesystem::path(*staged_urdf).parent_path() != std::filesystem::path(staged_dir))
      return Status::Error(urdf + ": not staged beside the dataset");
  }
  if (Status s = WriteDataset(dataset, staged_dir); !s.ok()) return Status::Error(outputs->Describe(s.message()));
  DatasetReadOptions no_images;
  no_images.check_images = false;
  auto check = ReadDataset(staged_dir, no_images);
  if (!check.ok()) {
    return Status::Error("the written dataset does not read back: " + outputs->Describe(check.message()));
  }
  return check;
}

// The check before writing: a named mistake refuses (exit 4), a bad fit with
// none named is a warning.
int CheckConventionsOrRefuse(const FolderImportResult& r, const FolderImportOptions& o) {
  if (!FLAGS_check_conventions) return 0;
  // The usual mistakes, and the numbers read the other ways the convention
  // allows (angle order and unit, rotation kind, quaternion order).
  auto check = CheckConventions(r.dataset, ConventionCheckOptions(), RereadPoses(o, r));
  if (!check.ok()) {
    std::cerr << "warning: convention check not run: " << check.message() << std::endl;
    return 0;
  }
  if (check->mistake_found()) {
    app::ImportReading reading;
    reading.poses_are = r.poses_are;
    reading.setup = r.setup;
    reading.millimetres = o.convention.metres_per_unit != 1.0;
    reading.transposed = o.convention.transpose_rotations;
    reading.from_joints = !r.pairs.empty() && r.pairs.front().joints.has_value();
    std::cerr << app::ProgramName() << ": error: " << app::ImportAdvice(*check, reading) << ": " << check->finding
              << "; nothing written (--check_conventions=false writes the dataset as read)" << std::endl;
    return app::kExitPoseConvention;
  }
  if (!check->finding.empty()) std::cerr << "warning: " << check->finding << std::endl;
  if (check->applicable) std::printf("poses:        fit the images (closed-form RMS %.3g px)\n", check->as_given_rms_px());
  return 0;
}

// The last lines of an import's summary (either importer's result: images
// used and left out, corner order, features, the dataset written).
template <typename ImportResult>
void PrintImportTail(const ImportResult& result) {
  size_t points = 0, segments = 0;
  for (const auto& o : result.dataset.observations) {
    points += o.points.size();
    segments += o.segments.size();
  }
  std::printf("images:       %d used, %d left out (of %d)\n", result.images_used,
              result.images_total - result.images_used, result.images_total);
  if (result.boards_flipped > 0)
    std::printf("corner order: reversed in %d views to agree with the robot poses\n", result.boards_flipped);
  std::printf("features:     %zu points, %zu segments\n", points, segments);
  std::printf("dataset:      %s/dataset.yaml\n", FLAGS_out.c_str());
}

int RunFolder() {
  if (FLAGS_out.empty()) return app::Fail("--out is required: the dataset folder to write");
  auto options = FolderOptions();
  if (!options.ok()) return app::Fail(options.message());
  StatusOr<FolderImportResult> result = Status::Error("unset");
  if (FLAGS_source == "folder") {
    auto target = TargetFromFlags();
    if (!target.ok()) return app::Fail(target.message());
    options->target = *target;
    options->name = FLAGS_name.empty() ? std::filesystem::path(FLAGS_images).filename().string() : FLAGS_name;
    if (options->name.empty()) options->name = "folder";
    // Images n / N and the time, on a terminal only.
    app::Progress progress("activecal_import", isatty(app::UserStderrFd()) != 1, "images");
    options->progress = [&progress](int done, int total) { progress.Update(done, total); };
    result = ImportFolder(*options);
    options->progress = nullptr;
    if (result.ok()) progress.Finish(result->images_total, result->images_total);
  } else {
    if (FLAGS_input.empty()) return app::Fail("--input is required: cal_data.yaml or the folder holding it");
    if (!FLAGS_name.empty()) options->name = FLAGS_name;
    result = ImportIndustrialCalibration(FLAGS_input, *options);
  }
  if (!result.ok()) return app::Fail(result.message());
  if (!result->target_advice.empty()) {
    std::cerr << app::ProgramName() << ": error: the target description looks wrong: pass "
              << result->target_advice_flags << ": " << result->target_advice
              << "; nothing written (--check_conventions=false imports as described)" << std::endl;
    return app::kExitPoseConvention;
  }
  for (const std::string& w : result->warnings) std::cerr << "warning: " << w << std::endl;
  if (const int code = CheckConventionsOrRefuse(*result, *options); code != 0) return code;
  // As for the public sets: dataset.yaml staged, read back, then renamed
  // into place (apps/common/output_transaction.h), never over an input.
  const std::string dataset_path = FLAGS_out + "/dataset.yaml";
  app::SetInterruptedOutputs(dataset_path);
  app::OutputTransaction outputs;
  if (Status s = outputs.Declare(dataset_path, "the dataset"); !s.ok()) return app::Fail("--out: " + s.message());
  for (const PosedImage& pair : result->pairs) outputs.AddInput(pair.image);
  if (const auto check = StageDataset(result->dataset, dataset_path, &outputs); !check.ok()) {
    return app::Fail(check.message());
  }
  if (Status s = outputs.Commit(); !s.ok()) {
    if (app::Interrupted()) return app::FailInterrupted(dataset_path);
    return app::Fail(outputs.Describe(s.message()));
  }
  const TargetDescription& t = result->target;
  std::printf("source:       %s (%s %d x %d, square %g m)\n", FLAGS_source.c_str(), TargetTypeName(t.type), t.rows,
              t.cols, t.square);
  std::printf("setup:        %s, poses read as %s (%s)\n", HandEyeSetupName(result->setup),
              PoseDirectionName(result->poses_are), result->pose_layout.c_str());
  if (!result->intrinsics_layout.empty())
    std::printf("intrinsics:   %s, from %s (a starting guess)\n", result->intrinsics_layout.c_str(), FLAGS_intrinsics.c_str());
  if (!result->pairs.empty()) {
    const PosedImage& first = result->pairs.front();
    const PosedImage& last = result->pairs.back();
    std::printf("pairing:      %s with %s ... %s with %s\n", std::filesystem::path(first.image).filename().c_str(),
                first.pose_where.c_str(), std::filesystem::path(last.image).filename().c_str(), last.pose_where.c_str());
  }
  PrintImportTail(*result);
  return 0;
}

// The bag import's report: every image message, kept or left out and why.
std::string BagReport(const BagExtraction& e, double used_offset_s) {
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "bag" << YAML::Value << FLAGS_bag;
  y << YAML::Key << "format" << YAML::Value << e.format;
  y << YAML::Key << "image_topic" << YAML::Value << FLAGS_image_topic;
  if (FLAGS_urdf.empty()) {
    y << YAML::Key << "pose" << YAML::Value << (FLAGS_base_frame + "_from_" + FLAGS_hand_frame);
  } else {
    y << YAML::Key << "pose" << YAML::Value << (FLAGS_base_link + "_from_" + FLAGS_tip_link);
    y << YAML::Key << "joint_states_topic" << YAML::Value << FLAGS_joint_states_topic;
    y << YAML::Key << "urdf" << YAML::Value << FLAGS_urdf;
  }
  yaml::EmitNumber(y, "time_offset_s", used_offset_s);
  yaml::EmitNumber(y, "still_window_s", FLAGS_still_window_s);
  yaml::EmitNumber(y, "still_mm", FLAGS_still_mm);
  yaml::EmitNumber(y, "still_deg", FLAGS_still_deg);
  yaml::EmitNumber(y, "max_tf_gap_s", FLAGS_max_tf_gap_s);
  yaml::EmitNumber(y, "min_sharpness", FLAGS_min_sharpness);
  if (e.time_offset.has_value()) {
    const TimeOffsetEstimate& t = *e.time_offset;
    y << YAML::Key << "time_offset_estimate" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "observable" << YAML::Value << t.observable;
    if (t.observable) {
      yaml::EmitNumber(y, "offset_s", t.offset_s);
      yaml::EmitNumber(y, "sigma_s", t.sigma_s);
      yaml::EmitNumber(y, "scale", t.scale, yaml::NumberForm::kEmitter);
    } else {
      y << YAML::Key << "reason" << YAML::Value << t.reason;
    }
    y << YAML::Key << "pairs" << YAML::Value << t.pairs;
    y << YAML::Key << "frames_decoded" << YAML::Value << e.offset_frames_decoded;
    y << YAML::EndMap;
  }
  y << YAML::Key << "images" << YAML::Value << static_cast<int>(e.frames.size());
  y << YAML::Key << "kept" << YAML::Value << e.kept;
  yaml::BeginList(y, "frames", e.frames.empty());
  for (const BagFrame& f : e.frames) {
    y << YAML::BeginMap;
    yaml::EmitNumber(y, "stamp_s", f.stamp_s);
    y << YAML::Key << "kept" << YAML::Value << f.kept;
    if (f.kept) y << YAML::Key << "file" << YAML::Value << ("frames/" + f.file);
    yaml::EmitNumber(y, "moved_mm", f.moved_m * 1e3, yaml::NumberForm::kEmitter);
    yaml::EmitNumber(y, "turned_deg", f.turned_rad * 180.0 / M_PI, yaml::NumberForm::kEmitter);
    if (std::isfinite(f.tf_gap_s)) yaml::EmitNumber(y, "tf_gap_s", f.tf_gap_s, yaml::NumberForm::kEmitter);
    if (f.sharpness >= 0.0) yaml::EmitNumber(y, "sharpness", f.sharpness, yaml::NumberForm::kEmitter);
    if (!f.kept) y << YAML::Key << "reason" << YAML::Value << f.reason;
    y << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

// --source=rosbag: the still frames of the recording (ROS 1 .bag, ROS 2
// .db3, MCAP; estimation/recording/bag_sources.h) written into --out/frames
// with their poses (--out/frame_poses.txt, base_from_hand) and the bag's
// camera_info, then imported as a folder; bag_import.yaml lists every frame.
int RunRosbag() {
  if (FLAGS_out.empty()) return app::Fail("--out is required: the dataset folder to write");
  if (FLAGS_bag.empty()) return app::Fail("--bag is required: the recording (.bag, .db3 or its folder, .mcap)");
  if (FLAGS_image_topic.empty()) return app::Fail("--image_topic is required: the bag's image topic");
  const bool joints = !FLAGS_urdf.empty();
  if (!joints && (FLAGS_base_frame.empty() || FLAGS_hand_frame.empty()))
    return app::Fail("--base_frame and --hand_frame are required: the /tf frames of the hand's pose (or --urdf "
                     "with --base_link and --tip_link: the pose from --joint_states_topic)");
  for (const char* flag : {"images", "poses", "pose_format", "poses_are", "dh", "pose_key", "pose_units",
                           "pose_angle_units", "pose_rotations_transposed", "rpy_order", "matrix_order"}) {
    if (!gflags::GetCommandLineFlagInfoOrDie(flag).is_default)
      return app::Fail(std::string("--") + flag + ": not used with --source=rosbag (the poses come from " +
                       (joints ? FLAGS_joint_states_topic + " through --urdf)" : std::string("/tf)")));
  }
  BagImportOptions bag;
  bag.bag = FLAGS_bag;
  bag.image_topic = FLAGS_image_topic;
  bag.camera_info_topic = FLAGS_camera_info_topic;
  bag.base_frame = FLAGS_base_frame;
  bag.hand_frame = FLAGS_hand_frame;
  bag.time_offset_s = FLAGS_time_offset_s;
  bag.still.window_s = FLAGS_still_window_s;
  bag.still.max_translation_m = FLAGS_still_mm * 1e-3;
  bag.still.max_rotation_rad = FLAGS_still_deg * M_PI / 180.0;
  bag.max_tf_gap_s = FLAGS_max_tf_gap_s;
  bag.min_sharpness = FLAGS_min_sharpness;
  if (joints) {
    const auto urdf = ReadUrdfArm(FLAGS_urdf, FLAGS_base_link, FLAGS_tip_link);
    if (!urdf.ok()) return app::Fail(urdf.message());
    bag.arm = urdf->chain;
    bag.joint_states_topic = FLAGS_joint_states_topic;
  }
  if (Status s = bag.Validate(); !s.ok()) {
    return app::Fail("--time_offset_s, --still_window_s, --still_mm, --still_deg, --max_tf_gap_s, --min_sharpness: " +
                     s.message());
  }
  auto options = FolderOptions();
  if (!options.ok()) return app::Fail(options.message());
  auto target = TargetFromFlags();
  if (!target.ok()) return app::Fail(target.message());
  options->target = *target;
  options->name = FLAGS_name.empty() ? std::filesystem::path(FLAGS_bag).stem().string() : FLAGS_name;
  const bool offset_given = !gflags::GetCommandLineFlagInfoOrDie("time_offset_s").is_default;
  bag.estimate_time_offset = FLAGS_estimate_time_offset;
  bag.offset.search_s = FLAGS_time_offset_search_s;
  bag.target = *target;
  if (Status s = bag.Validate(); !s.ok()) return app::Fail("--time_offset_search_s: " + s.message());
  if (!joints) {
    options->convention.format = PoseFormat::kMatrix4x4;
    options->poses_are = PoseDirection::kBaseFromHand;
  }

  const std::string dataset_path = FLAGS_out + "/dataset.yaml";
  const std::string frames = FLAGS_out + "/frames";
  const std::string poses = FLAGS_out + "/frame_poses.txt";
  const std::string joint_rows = FLAGS_out + "/frame_joints.txt";
  const std::string camera = FLAGS_out + "/camera_info.yaml";
  const std::string report = FLAGS_out + "/bag_import.yaml";
  app::SetInterruptedOutputs(dataset_path);
  app::OutputTransaction outputs;
  outputs.AddInput(FLAGS_bag);
  for (const auto& [path, role] : {std::pair<std::string, const char*>{dataset_path, "the dataset"},
                                   {poses, "the frames' poses"}, {joint_rows, "the frames' joint angles"},
                                   {camera, "the bag's camera_info"},
                                   {report, "the bag import's report"}}) {
    if (Status s = outputs.Declare(path, role); !s.ok()) return app::Fail("--out: " + s.message());
  }
  if (Status s = outputs.DeclareFolder(frames, "the still frames"); !s.ok()) return app::Fail("--out: " + s.message());
  const auto staged_frames = outputs.StageFolder(frames);
  if (!staged_frames.ok()) return app::Fail(staged_frames.message());
  auto extraction = ExtractStillFrames(bag, *staged_frames);
  if (app::Interrupted()) return app::FailInterrupted(dataset_path);
  if (!extraction.ok()) return app::Fail(outputs.Describe(extraction.message()));
  // The still frames chosen again with the offset found, when none was
  // given and it differs from zero by more than a millisecond (the first
  // pass's frames are removed from the staged folder).
  double extraction_offset_s = bag.time_offset_s;
  const std::optional<TimeOffsetEstimate> estimate = extraction->time_offset;
  const int decoded = extraction->offset_frames_decoded;
  if (estimate.has_value() && estimate->observable) {
    const double apart = std::abs(estimate->offset_s - bag.time_offset_s);
    if (!offset_given && apart > 1e-3) {
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(*staged_frames, ec)) {
        std::filesystem::remove(entry.path(), ec);
      }
      BagImportOptions again = bag;
      again.time_offset_s = estimate->offset_s;
      again.estimate_time_offset = false;
      extraction = ExtractStillFrames(again, *staged_frames);
      if (app::Interrupted()) return app::FailInterrupted(dataset_path);
      if (!extraction.ok()) return app::Fail(outputs.Describe(extraction.message()));
      extraction->time_offset = estimate;
      extraction->offset_frames_decoded = decoded;
      extraction_offset_s = again.time_offset_s;
    } else if (offset_given && apart > std::max(3.0 * estimate->sigma_s, 5e-3)) {
      char text[256];
      std::snprintf(text, sizeof(text),
                    "the images' stamps fit /tf best with --time_offset_s=%.4f (+- %.2g ms), not the %.4f given",
                    estimate->offset_s, estimate->sigma_s * 1e3, bag.time_offset_s);
      std::cerr << "warning: " << text << std::endl;
    }
  }
  // The poses and the camera beside the frames, where the folder importer
  // reads them.
  auto stage_text = [&outputs](const std::string& path, const std::string& text) -> StatusOr<std::string> {
    const auto staged = outputs.StageFile(path);
    if (!staged.ok()) return staged.status();
    std::ofstream file(*staged, std::ios::binary);
    file << text;
    file.close();
    if (!file) return Status::Error(path + ": cannot be written");
    return staged;
  };
  const auto staged_poses = stage_text(poses, extraction->poses_text);
  if (!staged_poses.ok()) return app::Fail(staged_poses.message());
  options->images = *staged_frames;
  options->poses = *staged_poses;
  if (joints) {
    const auto staged_joints = stage_text(joint_rows, extraction->joints_text);
    if (!staged_joints.ok()) return app::Fail(staged_joints.message());
    options->poses = *staged_joints;
  }
  options->dataset_dir = std::filesystem::path(*staged_frames).parent_path().string();
  if (!extraction->camera_info_text.empty()) {
    const auto staged_camera = stage_text(camera, extraction->camera_info_text);
    if (!staged_camera.ok()) return app::Fail(staged_camera.message());
    if (FLAGS_intrinsics.empty()) options->intrinsics_file = *staged_camera;
  }
  auto result = ImportFolder(*options);
  if (!result.ok()) return app::Fail(outputs.Describe(result.message()));
  if (!result->target_advice.empty()) {
    std::cerr << app::ProgramName() << ": error: the target description looks wrong: pass "
              << result->target_advice_flags << ": " << result->target_advice
              << "; nothing written (--check_conventions=false imports as described)" << std::endl;
    return app::kExitPoseConvention;
  }
  for (const std::string& w : result->warnings) std::cerr << "warning: " << outputs.Describe(w) << std::endl;
  if (const int code = CheckConventionsOrRefuse(*result, *options); code != 0) return code;
  if (Status s = outputs.WriteFile(report, BagReport(*extraction, extraction_offset_s)); !s.ok()) return app::Fail(s.message());
  if (const auto check = StageDataset(result->dataset, dataset_path, &outputs); !check.ok()) {
    return app::Fail(check.message());
  }
  if (Status s = outputs.Commit(); !s.ok()) {
    if (app::Interrupted()) return app::FailInterrupted(dataset_path);
    return app::Fail(outputs.Describe(s.message()));
  }
  int moving = 0, same_period = 0, blurred = 0, other = 0;
  for (const BagFrame& f : extraction->frames) {
    if (f.kept) continue;
    if (f.reason.rfind("moving", 0) == 0) {
      ++moving;
    } else if (f.reason.rfind("still", 0) == 0) {
      ++same_period;
    } else if (f.reason.rfind("blurred", 0) == 0) {
      ++blurred;
    } else {
      ++other;
    }
  }
  const TargetDescription& t = result->target;
  std::printf("source:       rosbag %s (%s, %s, %zu images over %.3g s)\n", FLAGS_bag.c_str(),
              extraction->format.c_str(), extraction->image_encoding.c_str(), extraction->frames.size(),
              extraction->bag_seconds);
  std::printf("still frames: %d kept, %d while moving, %d more of a still period, %d blurred, %d without a pose "
              "(%s)\n",
              extraction->kept, moving, same_period, blurred, other, report.c_str());
  if (estimate.has_value() && estimate->observable) {
    std::printf("time offset:  %+.4f s (+- %.2g ms, from %d frame pairs turning) estimated; %+.4f s used%s\n",
                estimate->offset_s, estimate->sigma_s * 1e3, estimate->pairs, extraction_offset_s,
                offset_given ? " (given)" : "");
  } else if (estimate.has_value()) {
    std::printf("time offset:  %+.4f s used%s; not estimated: %s\n", extraction_offset_s,
                offset_given ? " (given)" : "", estimate->reason.c_str());
  } else {
    std::printf("time offset:  %+.4f s used%s\n", extraction_offset_s, offset_given ? " (given)" : "");
  }
  std::printf("target:       %s %d x %d, square %g m\n", TargetTypeName(t.type), t.rows, t.cols, t.square);
  if (joints) {
    std::printf("setup:        %s, joint angles from %s through %s (%s to %s)\n", HandEyeSetupName(result->setup),
                FLAGS_joint_states_topic.c_str(), FLAGS_urdf.c_str(), FLAGS_base_link.c_str(), FLAGS_tip_link.c_str());
  } else {
    std::printf("setup:        %s, poses %s_from_%s from /tf\n", HandEyeSetupName(result->setup),
                FLAGS_base_frame.c_str(), FLAGS_hand_frame.c_str());
  }
  PrintImportTail(*result);
  return 0;
}

int Run() {
  if (FLAGS_source.empty()) {
    return app::Fail(std::string("--source is required (") + kNamedSources + ", folder, industrial_calibration, rosbag)");
  }
  if (FLAGS_source == "folder" || FLAGS_source == "industrial_calibration") return RunFolder();
  if (FLAGS_source == "rosbag") return RunRosbag();
  if (FLAGS_input.empty()) return app::Fail("--input is required: the source's folder");
  if (FLAGS_out.empty()) return app::Fail("--out is required: the dataset folder to write");
  const auto source = ParseRealSource(FLAGS_source);
  if (!source.ok()) return app::Fail("--source: " + source.message() + " (or folder, industrial_calibration, rosbag)");
  RealImportOptions options;
  if (FLAGS_chessboard_detector == "sb") {
    options.detect.chessboard_detector = ChessboardDetector::kSectorBased;
  } else if (FLAGS_chessboard_detector != "classic") {
    return app::Fail("--chessboard_detector: expected sb or classic, got '" + FLAGS_chessboard_detector + "'");
  }
  options.dataset_dir = FLAGS_out;
  options.absolute_image_paths = FLAGS_absolute_image_paths;
  options.should_stop = app::StopRequested();
  app::Progress progress("activecal_import", isatty(app::UserStderrFd()) != 1, "images");
  options.progress = [&progress](int done, int total) { progress.Update(done, total); };
  const std::string dataset_path = FLAGS_out + "/dataset.yaml";
  app::SetInterruptedOutputs(dataset_path);
  // dataset.yaml is written at the end (apps/common/output_transaction.h),
  // never over a file of the source folder.
  app::OutputTransaction outputs;
  if (Status s = outputs.Declare(dataset_path, "the dataset"); !s.ok()) return app::Fail("--out: " + s.message());
  const auto result = ImportRealSet(*source, FLAGS_input, options);
  if (app::Interrupted()) return app::FailInterrupted(dataset_path);
  if (!result.ok()) return app::Fail(result.message());
  progress.Finish(result->images_total, result->images_total);
  for (const std::string& w : result->warnings) std::cerr << "warning: " << w << std::endl;
  for (const std::string& f : result->image_files) outputs.AddInput(f);
  // Read back as every tool will: the written dataset must be valid, and
  // its image paths must lead from --out to the images.
  const auto check = StageDataset(result->dataset, dataset_path, &outputs);
  if (!check.ok()) return app::Fail(check.message());
  for (const Observation& o : check->observations) {
    // Lexically: --out may not exist yet (it is made at the commit).
    const std::filesystem::path image =
        (std::filesystem::path(o.image).is_absolute() ? std::filesystem::path(o.image)
                                                      : std::filesystem::absolute(FLAGS_out) / o.image)
            .lexically_normal();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(image, ec)) {
      return app::Fail("the written dataset does not read back: image " + image.string() + " not found from --out");
    }
  }
  if (Status s = outputs.Commit(); !s.ok()) {
    if (app::Interrupted()) return app::FailInterrupted(dataset_path);
    return app::Fail(outputs.Describe(s.message()));
  }
  std::printf("source:       %s (%s %dx%d, square %g m)\n", FLAGS_source.c_str(),
              TargetTypeName(result->target.type), result->target.cols, result->target.rows,
              result->target.square);
  PrintImportTail(*result);
  return 0;
}

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  activecal::app::Help help;
  help.usage =
      "Imports a folder of images and robot poses, or a public set, into a dataset.\n"
      "activecal_import --source=tabb|visp_eye_in_hand|visp_eye_to_hand|visp_chessboard|visp_circles "
      "--input=DIR --out=DIR\n"
      "activecal_import --source=folder --images=DIR --poses=FILE_OR_DIR --out=DIR "
      "--pose_format=... --setup=eye_in_hand|eye_to_hand --target=... --target_rows=N "
      "--target_cols=N --target_square_m=S\n"
      "activecal_import --source=industrial_calibration --input=cal_data.yaml --out=DIR\n"
      "activecal_import --source=rosbag --bag=FILE.bag --image_topic=T --base_frame=F --hand_frame=F "
      "--setup=... --target=... --out=DIR";
  help.groups = {
      {"source and output", {"source", "input", "images", "out", "name", "absolute_image_paths"}},
      {"the robot's poses",
       {"poses", "pose_format", "pose_units", "pose_angle_units", "rpy_order", "pose_rotations_transposed",
        "matrix_order", "pose_key", "poses_are", "setup"}},
      {"joint angles instead of poses", {"urdf", "base_link", "tip_link", "dh"}},
      {"the target",
       {"target", "target_rows", "target_cols", "target_square_m", "target_marker_m", "target_dictionary",
        "target_radius_m", "target_first_id", "target_file", "chessboard_detector"}},
      {"camera and frames", {"intrinsics", "intrinsics_key", "base_frame", "hand_frame", "camera_frame",
                             "target_frame"}},
      {"a recording (--source=rosbag: ROS 1 .bag, ROS 2 .db3, MCAP)",
       {"bag", "image_topic", "camera_info_topic", "joint_states_topic", "time_offset_s", "estimate_time_offset", "time_offset_search_s",
        "still_window_s", "still_mm", "still_deg", "max_tf_gap_s", "min_sharpness"}},
      {"checks", {"check_conventions"}},
  };
  help.examples = {
      "# a robot's own folder: images, one pose per line (x y z and a rotation vector), a 9 x 6 chessboard",
      "activecal_import --source=folder --images=imgs --poses=poses.txt --pose_format=xyz_rotvec "
      "--setup=eye_in_hand --target=chessboard --target_rows=6 --target_cols=9 --target_square_m=0.025 --out=my_robot",
      "# the public ViSP eye-in-hand set",
      "activecal_import --source=visp_eye_in_hand --input=../shared/datasets/real/visp_hand_eye/eye_in_hand "
      "--out=visp",
  };
  help.exit_codes = {
      "4  the poses (inverted, transposed, mm, Euler order, degrees) or the target (dictionary, rows and cols) "
      "read clearly better another way: the message names the flag",
  };
  activecal::app::Init(&argc, &argv, help);
  return activecal::Run();
}

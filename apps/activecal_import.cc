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
#include <filesystem>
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
#include "estimation/refine/convention_check.h"

DEFINE_string(source, "",
              "tabb, visp_eye_in_hand, visp_eye_to_hand, visp_chessboard, visp_circles (the public real sets), "
              "folder (your images and robot poses) or industrial_calibration (ros-industrial's cal_data.yaml) "
              "(required)");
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

int Run() {
  if (FLAGS_source.empty()) {
    return app::Fail(std::string("--source is required (") + kNamedSources + ", folder, industrial_calibration)");
  }
  if (FLAGS_source == "folder" || FLAGS_source == "industrial_calibration") return RunFolder();
  if (FLAGS_input.empty()) return app::Fail("--input is required: the source's folder");
  if (FLAGS_out.empty()) return app::Fail("--out is required: the dataset folder to write");
  const auto source = ParseRealSource(FLAGS_source);
  if (!source.ok()) return app::Fail("--source: " + source.message() + " (or folder, industrial_calibration)");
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
      "activecal_import --source=industrial_calibration --input=cal_data.yaml --out=DIR";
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

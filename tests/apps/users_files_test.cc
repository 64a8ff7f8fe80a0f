// A user's files as their tools write them, imported in one command each
// with no conversion script (datasets/FORMAT.md, "Pose files" and "Camera
// files") and calibrated to the simulated truth: rendered chessboard images
// of 12 views, with
//  - one folder per pose (pose_00/image.png) and a JSON beside each image
//    holding the pose as a row-major 4 x 4 under its own key (T_ee2base),
//    found without a flag;
//  - libfranka's data.json, O_T_EE column by column beside the joints:
//    refused naming --matrix_order=column_major, then read with it;
//  - an OpenCV FileStorage list that states its rotation kind and units
//    (num_of_poses, rot_type: rotation vector, distance_unit: mm);
//  - poses as CSV, with a header line and without;
//  - intrinsics as RealSense JSON, a FileStorage file under Intrinsic /
//    Distortion, a camera_params YAML, a Kalibr camchain of two cameras
//    (the one of the images' resolution taken), ROS camera_info (ost.yaml
//    and a CameraInfo message as echoed), plain JSON and FileStorage XML
//    under cameraMatrix / distCoeffs, each read as written.
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/dataset/pose_formats.h"
#include "tests/apps/app_runner.h"
#include "tests/apps/rendered_chessboard_set.h"

namespace activecal::apptest {
namespace {

// The refined hand-eye against the truth, from the 12 rendered views
// (tests/apps/rendered_chessboard_set.h; as tests/apps/folder_import_test.cc).
constexpr double kHandEyeTolM = 2e-3;
constexpr double kHandEyeTolDeg = 0.2;
// A camera file's numbers as the dataset keeps them (written with 17 digits).
constexpr double kNominalExact = 1e-9;

std::string G(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

class UsersFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("activecal_users_files");
    scene_ = new testing::ChessboardScene(RenderChessboardSet(tmp_->path(), &images_));
    ASSERT_EQ(images_.size(), scene_->dataset.observations.size());
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete tmp_;
    scene_ = nullptr;
    tmp_ = nullptr;
    images_.clear();
  }
  static const Rigid3d& Pose(size_t k) { return *scene_->dataset.observations[k].base_from_hand; }
  static std::string ImagePath(size_t k) {
    const fs::path p = images_[k];
    return p.is_absolute() ? p.string() : (fs::path(tmp_->path()) / p).string();
  }

  // One folder per pose under `root`, the image copied in and `pose_file`
  // (name, text) beside it.
  static std::string PerPoseFolders(const std::string& root,
                                    const std::function<std::pair<std::string, std::string>(size_t)>& pose_file) {
    const std::string dir = tmp_->Sub(root);
    for (size_t k = 0; k < images_.size(); ++k) {
      char name[32];
      std::snprintf(name, sizeof(name), "pose_%02zu", k);
      const fs::path folder = fs::path(dir) / name;
      fs::create_directories(folder);
      fs::copy_file(ImagePath(k), folder / "image.png", fs::copy_options::overwrite_existing);
      const auto [file, text] = pose_file(k);
      WriteText((folder / file).string(), text);
    }
    return dir;
  }

  static Result Import(const std::string& images, const std::string& poses, const std::string& out,
                       const std::string& extra) {
    return RunProgram("activecal_import", "--source=folder --images=" + Quote(images) + " --poses=" + Quote(poses) +
                                              " --setup=eye_in_hand --target=chessboard --target_rows=6"
                                              " --target_cols=9 --target_square_m=0.04 --out=" +
                                              Quote(out) + " " + extra);
  }

  // Calibrates `dataset` and expects the hand-eye at the truth.
  static void CalibratesToTheTruth(const std::string& dataset, const std::string& what) {
    const std::string result = dataset + "/result.yaml";
    const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(dataset) + " --out=" + Quote(result));
    ASSERT_EQ(cal.exit_code, 0) << cal.err;
    const Rigid3d he = ResultHandFromCamera(result);
    const Rigid3d& truth = scene_->truth.hand_from_camera;
    const double dt = (he.translation - truth.translation).norm();
    const double dr = RotationAngleBetween(he.rotation, truth.rotation) * 180.0 / M_PI;
    std::printf("%s -> calibrate: hand-eye %.3f mm, %.4f deg from the truth\n", what.c_str(), 1e3 * dt, dr);
    EXPECT_LT(dt, kHandEyeTolM) << what;
    EXPECT_LT(dr, kHandEyeTolDeg) << what;
  }

  static TempDir* tmp_;
  static testing::ChessboardScene* scene_;
  static std::vector<std::string> images_;
};
TempDir* UsersFiles::tmp_ = nullptr;
testing::ChessboardScene* UsersFiles::scene_ = nullptr;
std::vector<std::string> UsersFiles::images_;

TEST_F(UsersFiles, PerPoseFoldersWithTheMatrixUnderItsOwnKey) {
  const std::string dir = PerPoseFolders("per_pose", [](size_t k) {
    const Eigen::Matrix4d m = Pose(k).Matrix();
    const Eigen::Quaterniond q = Pose(k).rotation;
    std::string rows;
    for (int r = 0; r < 4; ++r) {
      rows += std::string(r ? ", " : "") + "[";
      for (int c = 0; c < 4; ++c) rows += (c ? ", " : "") + G(m(r, c));
      rows += "]";
    }
    const Eigen::Vector3d t = Pose(k).translation;
    return std::make_pair(std::string("image.json"),
                          "{\"T_ee2base\": [" + rows + "], \"ee_position\": [" + G(t.x()) + ", " + G(t.y()) + ", " +
                              G(t.z()) + "], \"ee_orientation\": [" + G(q.x()) + ", " + G(q.y()) + ", " + G(q.z()) +
                              ", " + G(q.w()) + "]}");
  });
  TempDir out("activecal_users_out");
  const Result imported = Import(dir, dir, out.Sub("dataset"), "");
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_NE(imported.out.find("one folder per image"), std::string::npos) << imported.out;
  CalibratesToTheTruth(out.Sub("dataset"), "per-pose folders, T_ee2base");
}

TEST_F(UsersFiles, FrankaDataJsonColumnMajorWithItsFlag) {
  const std::string dir = PerPoseFolders("franka", [](size_t k) {
    const Eigen::Matrix4d m = Pose(k).Matrix();
    std::string by_column;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) by_column += std::string(by_column.empty() ? "" : ", ") + G(m(r, c));
    return std::make_pair(std::string("data.json"), "{\"O_T_EE\": [" + by_column +
                                                        "], \"joint_pose\": [0.1, -0.7, 0.0, -2.3, 0.0, 1.6, 0.8]}");
  });
  TempDir out("activecal_users_out");
  const Result refused = Import(dir, dir, out.Sub("dataset"), "");
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("--matrix_order=column_major"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(out.Sub("dataset")));
  const Result imported = Import(dir, dir, out.Sub("dataset"), "--matrix_order=column_major");
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  CalibratesToTheTruth(out.Sub("dataset"), "libfranka data.json, column-major O_T_EE");
}

TEST_F(UsersFiles, FileStorageListStatingItsUnits) {
  std::string text = "%YAML:1.0\n---\nnum_of_poses: " + std::to_string(images_.size()) +
                     "\nrot_type: \"rotation vector\"\ndistance_unit: mm\nangle_unit: radian\n";
  for (size_t k = 0; k < images_.size(); ++k) {
    const Eigen::Vector3d t = 1000.0 * Pose(k).translation, w = Pose(k).AngleAxis();
    text += "pose" + std::to_string(k + 1) + ": [ " + G(t.x()) + ", " + G(t.y()) + ", " + G(t.z()) + ", " +
            G(w.x()) + ", " + G(w.y()) + ", " + G(w.z()) + " ]\n";
  }
  const std::string poses = tmp_->Sub("robot_poses.yml");
  WriteText(poses, text);
  TempDir out("activecal_users_out");
  const Result imported = Import(tmp_->Sub("images"), poses, out.Sub("dataset"), "");
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_NE(imported.out.find("as the file states (rot_type: rotation vector, distance_unit: mm"), std::string::npos)
      << imported.out;
  CalibratesToTheTruth(out.Sub("dataset"), "FileStorage list with its own units");
}

TEST_F(UsersFiles, IntrinsicsFilesAsToolsWriteThem) {
  // Every pose line "x y z qx qy qz qw".
  std::string lines;
  for (size_t k = 0; k < images_.size(); ++k) {
    const Rigid3d& p = Pose(k);
    lines += G(p.translation.x()) + " " + G(p.translation.y()) + " " + G(p.translation.z()) + " " +
             G(p.rotation.x()) + " " + G(p.rotation.y()) + " " + G(p.rotation.z()) + " " + G(p.rotation.w()) + "\n";
  }
  const std::string poses = tmp_->Sub("poses.txt");
  WriteText(poses, lines);
  // Nominal values a little off the truth (a starting guess), each file's own.
  struct Case {
    const char* name;
    const char* file;
    std::string text;
    double fx, fy, cx, cy;
  };
  const std::vector<Case> cases = {
      {"RealSense JSON", "rs.json",
       "{\"width\": 960, \"height\": 600, \"ppx\": 481.25, \"ppy\": 298.5, \"fx\": 830.5, \"fy\": 829.75, "
       "\"model\": \"inverse_brown_conrady\", \"coeffs\": [0, 0, 0, 0, 0]}",
       830.5, 829.75, 481.25, 298.5},
      {"FileStorage Intrinsic / Distortion", "calib.yml",
       "%YAML:1.0\n---\nIntrinsic: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 820., 0., 478., "
       "0., 821., 301., 0., 0., 1. ]\nDistortion: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., "
       "0., 0., 0., 0. ]\n",
       820, 821, 478, 301},
      {"camera_params YAML", "params.yaml",
       "camera_params: {fx: 826, fy: 827, cx: 480, cy: 300, k1: 0, k2: 0, p1: 0, p2: 0, k3: 0}\n", 826, 827, 480,
       300},
      {"Kalibr camchain", "camchain.yaml",
       "cam0:\n  camera_model: pinhole\n  intrinsics: [458.6, 457.3, 367.2, 248.4]\n  distortion_model: radtan\n"
       "  distortion_coeffs: [-0.28, 0.07, 0.0002, 1.8e-05]\n  resolution: [752, 480]\n"
       "cam1:\n  camera_model: pinhole\n  intrinsics: [824.5, 825.5, 479.0, 299.0]\n  distortion_model: radtan\n"
       "  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]\n  resolution: [960, 600]\n",
       824.5, 825.5, 479.0, 299.0},
      // As camera_calibration (ROS) writes ost.yaml.
      {"ROS camera_info YAML", "ost.yaml",
       "image_width: 960\nimage_height: 600\ncamera_name: wrist_camera\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
       "  data: [828.0, 0.0, 479.5, 0.0, 828.5, 299.0, 0.0, 0.0, 1.0]\ndistortion_model: plumb_bob\n"
       "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0.0, 0.0, 0.0, 0.0, 0.0]\n"
       "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]\n"
       "projection_matrix:\n  rows: 3\n  cols: 4\n"
       "  data: [828.0, 0.0, 479.5, 0.0, 0.0, 828.5, 299.0, 0.0, 0.0, 0.0, 1.0, 0.0]\n",
       828.0, 828.5, 479.5, 299.0},
      // A CameraInfo message as `ros2 topic echo --once` prints it.
      {"CameraInfo message as echoed", "camera_info.yaml",
       "header:\n  stamp:\n    sec: 1700000000\n    nanosec: 0\n  frame_id: camera_color_optical_frame\n"
       "height: 600\nwidth: 960\ndistortion_model: plumb_bob\nd:\n- 0.0\n- 0.0\n- 0.0\n- 0.0\n- 0.0\n"
       "k:\n- 823.0\n- 0.0\n- 480.5\n- 0.0\n- 823.5\n- 300.5\n- 0.0\n- 0.0\n- 1.0\n"
       "r:\n- 1.0\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n"
       "p:\n- 823.0\n- 0.0\n- 480.5\n- 0.0\n- 0.0\n- 823.5\n- 300.5\n- 0.0\n- 0.0\n- 0.0\n- 1.0\n- 0.0\n"
       "binning_x: 0\nbinning_y: 0\n",
       823.0, 823.5, 480.5, 300.5},
      {"plain JSON", "intrinsics.json",
       "{\"fx\": 827.25, \"fy\": 826.75, \"cx\": 478.5, \"cy\": 301.5, \"distortion\": [0, 0, 0, 0, 0]}", 827.25,
       826.75, 478.5, 301.5},
      // cv::FileStorage's XML, as OpenCV's calibration sample writes it.
      {"FileStorage XML cameraMatrix / distCoeffs", "camera.xml",
       "<?xml version=\"1.0\"?>\n<opencv_storage>\n<image_width>960</image_width>\n"
       "<image_height>600</image_height>\n<cameraMatrix type_id=\"opencv-matrix\">\n  <rows>3</rows>\n"
       "  <cols>3</cols>\n  <dt>d</dt>\n  <data>\n    822. 0. 481. 0. 822.5 297. 0. 0. 1.</data></cameraMatrix>\n"
       "<distCoeffs type_id=\"opencv-matrix\">\n  <rows>5</rows>\n  <cols>1</cols>\n  <dt>d</dt>\n  <data>\n"
       "    0. 0. 0. 0. 0.</data></distCoeffs>\n</opencv_storage>\n",
       822.0, 822.5, 481.0, 297.0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string camera = tmp_->Sub(c.file);
    WriteText(camera, c.text);
    TempDir out("activecal_users_out");
    const Result imported =
        Import(tmp_->Sub("images"), poses, out.Sub("dataset"), "--pose_format=xyz_quat_xyzw --intrinsics=" + Quote(camera));
    ASSERT_EQ(imported.exit_code, 0) << imported.err;
    EXPECT_NE(imported.out.find("intrinsics:"), std::string::npos) << imported.out;
    DatasetReadOptions no_images;
    no_images.check_images = false;
    const auto d = ReadDataset(out.Sub("dataset"), no_images);
    ASSERT_TRUE(d.ok()) << d.message();
    EXPECT_NEAR(d->camera.camera.fx(), c.fx, kNominalExact);
    EXPECT_NEAR(d->camera.camera.fy(), c.fy, kNominalExact);
    EXPECT_NEAR(d->camera.camera.cx, c.cx, kNominalExact);
    EXPECT_NEAR(d->camera.camera.cy, c.cy, kNominalExact);
    CalibratesToTheTruth(out.Sub("dataset"), c.name);
  }
}

// Poses as CSV, as a spreadsheet or a logging script writes them: with a
// header line of names and commas, and without one.
TEST_F(UsersFiles, PosesAsCsvWithAndWithoutAHeader) {
  for (const bool header : {true, false}) {
    SCOPED_TRACE(header ? "with a header" : "without a header");
    std::string text = header ? "x,y,z,qx,qy,qz,qw\n" : "";
    for (size_t k = 0; k < images_.size(); ++k) {
      const Rigid3d& p = Pose(k);
      text += G(p.translation.x()) + "," + G(p.translation.y()) + "," + G(p.translation.z()) + "," +
              G(p.rotation.x()) + "," + G(p.rotation.y()) + "," + G(p.rotation.z()) + "," + G(p.rotation.w()) + "\n";
    }
    const std::string poses = tmp_->Sub(header ? "poses_header.csv" : "poses.csv");
    WriteText(poses, text);
    TempDir out("activecal_users_out");
    const Result imported = Import(tmp_->Sub("images"), poses, out.Sub("dataset"), "--pose_format=xyz_quat_xyzw");
    ASSERT_EQ(imported.exit_code, 0) << imported.err;
    CalibratesToTheTruth(out.Sub("dataset"), header ? "CSV with a header" : "CSV without a header");
  }
}

// The reading mistakes the numbers alone cannot show, each refused with
// exit 4 and the flag that fixes it, then imported with that flag: ROS
// roll-pitch-yaw read as Staubli's xyz_intrinsic, degrees read as radians,
// a rotation vector read as angles, a quaternion's order swapped.
TEST_F(UsersFiles, ReadingMistakesAreNamedWithTheirFlag) {
  struct Mistake {
    const char* name;
    PoseFormat written;
    bool degrees;
    const char* given;  // the flags the user gave
    const char* fix;    // the flag the message must name
  };
  const std::vector<Mistake> mistakes = {
      {"rpy read as xyz_intrinsic", PoseFormat::kXyzRpy, false, "--pose_format=xyz_rpy --rpy_order=xyz_intrinsic",
       "--rpy_order=rpy"},
      {"degrees read as radians", PoseFormat::kXyzRpy, true, "--pose_format=xyz_rpy", "--pose_angle_units=deg"},
      {"rotation vector read as rpy", PoseFormat::kXyzRotvec, false, "--pose_format=xyz_rpy",
       "--pose_format=xyz_rotvec"},
      {"wxyz read as xyzw", PoseFormat::kXyzQuatWxyz, false, "--pose_format=xyz_quat_xyzw",
       "--pose_format=xyz_quat_wxyz"},
  };
  for (const Mistake& m : mistakes) {
    SCOPED_TRACE(m.name);
    std::string lines;
    for (size_t k = 0; k < images_.size(); ++k) {
      const Rigid3d& p = Pose(k);
      const Eigen::Vector3d t = p.translation;
      std::vector<double> v = {t.x(), t.y(), t.z()};
      const double a = m.degrees ? 180.0 / M_PI : 1.0;
      const Eigen::Quaterniond q = p.rotation;
      if (m.written == PoseFormat::kXyzRpy) {
        const Eigen::Vector3d e = RotationToAngles(p.RotationMatrix(), RpyOrder::kRollPitchYaw) * a;
        v.insert(v.end(), {e.x(), e.y(), e.z()});
      } else if (m.written == PoseFormat::kXyzRotvec) {
        const Eigen::Vector3d w = p.AngleAxis() * a;
        v.insert(v.end(), {w.x(), w.y(), w.z()});
      } else {
        v.insert(v.end(), {q.w(), q.x(), q.y(), q.z()});
      }
      for (size_t i = 0; i < v.size(); ++i) lines += (i ? " " : "") + G(v[i]);
      lines += "\n";
    }
    const std::string poses = tmp_->Sub("mistake.txt");
    WriteText(poses, lines);
    TempDir out("activecal_users_out");
    const Result refused = Import(tmp_->Sub("images"), poses, out.Sub("dataset"), m.given);
    std::printf("%s: %s", m.name, refused.err.c_str());
    EXPECT_EQ(refused.exit_code, 4) << refused.err;
    EXPECT_NE(refused.err.find(m.fix), std::string::npos) << refused.err;
    EXPECT_FALSE(fs::exists(out.Sub("dataset")));
    const Result fixed = Import(tmp_->Sub("images"), poses, out.Sub("dataset"), std::string(m.given) + " " + m.fix);
    EXPECT_EQ(fixed.exit_code, 0) << fixed.err;
  }
}

// A target described wrongly, refused with exit 4 and the flags that read
// the board: a ChArUco board's dictionary (blamed on rows and cols before),
// its rows and cols swapped, and a chessboard's squares counted instead of
// its inner corners.
TEST_F(UsersFiles, TargetDescriptionMistakesAreNamedWithTheirFlags) {
  // ChArUco 5 x 7 squares of DICT_5X5_100, drawn and slightly warped.
  const std::string charuco = tmp_->Sub("charuco");
  fs::create_directories(charuco);
  const auto board = cv::aruco::CharucoBoard::create(7, 5, 0.04f, 0.03f,
                                                     cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100));
  cv::Mat flat;
  board->draw(cv::Size(700, 500), flat, 30, 1);
  std::string poses;
  for (int k = 0; k < 4; ++k) {
    const std::vector<cv::Point2f> from = {{0, 0}, {759, 0}, {759, 559}, {0, 559}};
    const std::vector<cv::Point2f> to = {{40.0f + 10 * k, 30}, {900.0f - 5 * k, 50.0f + 8 * k},
                                         {880, 570.0f - 6 * k}, {60, 550}};
    cv::Mat image(600, 960, CV_8U, cv::Scalar(255));
    cv::warpPerspective(flat, image, cv::getPerspectiveTransform(from, to), image.size(), cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(255));
    cv::GaussianBlur(image, image, cv::Size(5, 5), 0.8);
    cv::imwrite(charuco + "/view_" + std::to_string(k) + ".png", image);
    poses += "0.1 0.0 0.5 0 0 " + G(std::sin(0.05 * k)) + " " + G(std::cos(0.05 * k)) + "\n";
  }
  const std::string pose_file = tmp_->Sub("charuco_poses.txt");
  WriteText(pose_file, poses);
  struct Mistake {
    const char* name;
    std::string images, poses, target, fix;
  };
  const std::string charuco_target = "--target=charuco --target_square_m=0.04 --target_marker_m=0.03 ";
  const std::vector<Mistake> mistakes = {
      {"another dictionary", charuco, pose_file,
       charuco_target + "--target_rows=5 --target_cols=7 --target_dictionary=DICT_4X4_50",
       // DICT_5X5_50 is DICT_5X5_100's start: either reads the board, both named.
       "--target_dictionary=DICT_5X5_"},
      {"rows and cols swapped", charuco, pose_file,
       charuco_target + "--target_rows=7 --target_cols=5 --target_dictionary=DICT_5X5_100",
       "--target_rows=5 --target_cols=7"},
      {"squares counted", tmp_->Sub("small"), tmp_->Sub("charuco_poses3.txt"),
       "--target=chessboard --target_rows=7 --target_cols=10 --target_square_m=0.04", "--target_rows=6 --target_cols=9"},
  };
  // Three of the chessboard views at half size: the detector's search for a
  // board of the wrong size fails slowly, in proportion to the pixels.
  fs::create_directories(tmp_->Sub("small"));
  for (size_t k = 0; k < 3; ++k) {
    cv::Mat half;
    cv::resize(cv::imread(ImagePath(k), cv::IMREAD_GRAYSCALE), half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    cv::imwrite(tmp_->Sub("small/view_" + std::to_string(k) + ".png"), half);
  }
  WriteText(tmp_->Sub("charuco_poses3.txt"), "0.1 0.0 0.5 0 0 0 1\n0.1 0.0 0.5 0 0 0 1\n0.1 0.0 0.5 0 0 0 1\n");
  for (const Mistake& m : mistakes) {
    SCOPED_TRACE(m.name);
    TempDir out("activecal_users_out");
    const Result r = RunProgram("activecal_import", "--source=folder --images=" + Quote(m.images) + " --poses=" +
                                                        Quote(m.poses) + " --pose_format=xyz_quat_xyzw "
                                                        "--setup=eye_in_hand " + m.target + " --out=" +
                                                        Quote(out.Sub("dataset")));
    std::printf("%s: %s", m.name, r.err.c_str());
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_NE(r.err.find("pass " + m.fix), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out.Sub("dataset")));
    if (std::string(m.name) == "another dictionary") {
      EXPECT_NE(r.err.find("DICT_5X5_100"), std::string::npos) << r.err;
    }
  }
}

// Joint angles with a URDF, end to end: an arm of three prismatic joints
// (x, y, z) and three revolute ones (z, y, x) reaches each view's hand pose
// exactly with q = (x, y, z, yaw, pitch, roll); the joints file is one row
// per image with a header, the URDF goes beside the dataset, and the
// calibration reaches the truth.
TEST_F(UsersFiles, JointAnglesWithAUrdfCalibrateToTheTruth) {
  std::string urdf = "<?xml version=\"1.0\"?>\n<robot name=\"cartesian\">\n  <link name=\"base\"/>\n";
  const char* names[6] = {"px", "py", "pz", "rz", "ry", "rx"};
  const char* axes[6] = {"1 0 0", "0 1 0", "0 0 1", "0 0 1", "0 1 0", "1 0 0"};
  for (int i = 0; i < 6; ++i) {
    const std::string parent = i == 0 ? "base" : "l" + std::to_string(i), child = i == 5 ? "tool" : "l" + std::to_string(i + 1);
    urdf += "  <link name=\"" + child + "\"/>\n  <joint name=\"" + names[i] + "\" type=\"" +
            (i < 3 ? "prismatic" : "continuous") + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
            "\"/><axis xyz=\"" + axes[i] + "\"/>" +
            (i < 3 ? "<limit lower=\"-5\" upper=\"5\" effort=\"0\" velocity=\"0\"/>" : "") + "</joint>\n";
  }
  urdf += "</robot>\n";
  const std::string urdf_path = tmp_->Sub("cartesian.urdf");
  WriteText(urdf_path, urdf);
  std::string rows = "# px py pz rz ry rx\n";
  for (size_t k = 0; k < images_.size(); ++k) {
    const Rigid3d& p = Pose(k);
    const Eigen::Vector3d rpy = RotationToAngles(p.RotationMatrix(), RpyOrder::kRollPitchYaw);
    rows += G(p.translation.x()) + " " + G(p.translation.y()) + " " + G(p.translation.z()) + " " + G(rpy.z()) + " " +
            G(rpy.y()) + " " + G(rpy.x()) + "\n";
  }
  const std::string joints = tmp_->Sub("joints.txt");
  WriteText(joints, rows);
  TempDir out("activecal_users_out");
  const Result imported = Import(tmp_->Sub("images"), joints, out.Sub("dataset"),
                                 "--urdf=" + Quote(urdf_path) + " --base_link=base --tip_link=tool");
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_NE(imported.out.find("joint angles, one row per image (6 joints)"), std::string::npos) << imported.out;
  EXPECT_TRUE(fs::exists(out.Sub("dataset/robot.urdf")));
  const Result check = RunProgram("activecal_check", "--dataset=" + Quote(out.Sub("dataset")));
  EXPECT_EQ(check.exit_code, 0) << check.err;
  CalibratesToTheTruth(out.Sub("dataset"), "joint angles with a URDF");
  // Too few numbers in a row: refused naming the line and the count.
  WriteText(joints, "0.1 0.2 0.3\n");
  const Result short_row = Import(tmp_->Sub("images"), joints, out.Sub("short"),
                                  "--urdf=" + Quote(urdf_path) + " --base_link=base --tip_link=tool");
  EXPECT_EQ(short_row.exit_code, 1);
  EXPECT_NE(short_row.err.find("joints.txt:1: expected 6 joint angles"), std::string::npos) << short_row.err;
}

}  // namespace
}  // namespace activecal::apptest

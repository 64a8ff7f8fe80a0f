// A recorded calibration, end to end: the rendered chessboard set of
// tests/apps/rendered_chessboard_set.h as a robot's recording (ROS 1 bags
// written by Debian's rosbag library, tests/estimation/recording/ros1_bag_writer.h: the hand
// stopping at each view and moving between them, /tf at 100 Hz, the camera
// at 5 Hz, camera_info, joint_states), through `activecal_import
// --source=rosbag` and `activecal_calibrate`. The still frames give the
// same calibration as the folder import of the same images and poses, and
// no frame exposed while the hand moved is kept; broken bags and flags each
// get one message, exit 1 and nothing written.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/target_layout.h"
#include "estimation/simulation/render.h"
#include "tests/apps/app_runner.h"
#include "tests/apps/rendered_chessboard_set.h"
#include "tests/estimation/recording/ros1_bag_writer.h"

namespace activecal::apptest {
namespace {

using testing::ExposureTimes;
using testing::HandAt;
using testing::RecordedRobot;
using testing::Stamped;
using testing::WriteRos1Bag;

// The same images and poses: what is left is the poses' round trip through
// /tf's quaternions and the interpolation between equal samples.
constexpr double kSameAnswerM = 1e-9;
constexpr double kSameAnswerRad = 1e-9;
constexpr const char* kTargetFlags =
    " --setup=eye_in_hand --target=chessboard --target_rows=6 --target_cols=9 --target_square_m=0.04";

std::string PoseLine(const Rigid3d& p) {
  const Eigen::Matrix3d r = p.RotationMatrix();
  std::string line;
  char v[40];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      std::snprintf(v, sizeof(v), "%.17g ", j < 3 ? r(i, j) : p.translation(i));
      line += v;
    }
  }
  return line + "0 0 0 1\n";
}

std::vector<uint8_t> FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class RosbagImport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("activecal_rosbag");
    std::vector<std::string> images;
    scene_ = new testing::ChessboardScene(RenderChessboardSet(tmp_->path(), &images));
    robot_ = new RecordedRobot;
    robot_->camera = scene_->dataset.camera.camera;
    std::string poses;
    for (size_t k = 0; k < images.size(); ++k) {
      const std::string file = tmp_->Sub(images[k]);
      cv::Mat image = cv::imread(file, cv::IMREAD_UNCHANGED);
      ASSERT_EQ(image.type(), CV_8UC1) << file;
      robot_->views.push_back(image);
      robot_->png.push_back(FileBytes(file));
      robot_->base_from_hand.push_back(*scene_->dataset.observations[k].base_from_hand);
      poses += PoseLine(robot_->base_from_hand.back());
    }
    // The folder import of the same images and poses, with the same
    // nominal camera: the reference.
    WriteText(tmp_->Sub("poses.txt"), poses);
    const cv::Matx33d k = ToOpenCvCameraMatrix(robot_->camera);
    char camera[512];
    std::snprintf(camera, sizeof(camera),
                  "width: %d\nheight: %d\ndistortion_model: plumb_bob\nD: [0, 0, 0, 0, 0]\n"
                  "K: [%.17g, 0, %.17g, 0, %.17g, %.17g, 0, 0, 1]\n",
                  robot_->views[0].cols, robot_->views[0].rows, k(0, 0), k(0, 2), k(1, 1), k(1, 2));
    WriteText(tmp_->Sub("camera_info.yaml"), camera);
    const Result imported = RunProgram(
        "activecal_import", "--source=folder --images=" + Quote(tmp_->Sub("images")) +
                                " --poses=" + Quote(tmp_->Sub("poses.txt")) + " --pose_format=matrix4x4" +
                                " --intrinsics=" + Quote(tmp_->Sub("camera_info.yaml")) + kTargetFlags +
                                " --out=" + Quote(tmp_->Sub("folder")));
    ASSERT_EQ(imported.exit_code, 0) << imported.err;
    const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(tmp_->Sub("folder")) +
                                                             " --out=" + Quote(tmp_->Sub("folder.yaml")));
    ASSERT_EQ(cal.exit_code, 0) << cal.err;
  }
  static void TearDownTestSuite() {
    delete robot_;
    delete scene_;
    delete tmp_;
    robot_ = nullptr;
    scene_ = nullptr;
    tmp_ = nullptr;
  }

  // Imports `bag` into `name`/ and calibrates it; the import's result.
  static Result ImportBag(const std::string& bag, const std::string& name, const std::string& flags = "") {
    return RunProgram("activecal_import", "--source=rosbag --bag=" + Quote(bag) +
                                              " --image_topic=/camera/image_raw"
                                              " --camera_info_topic=/camera/camera_info"
                                              " --base_frame=base_link --hand_frame=tool0" +
                                              std::string(kTargetFlags) + " " + flags + " --out=" +
                                              Quote(tmp_->Sub(name)));
  }

  // The bag's frames: every kept one exposed at rest, every one exposed
  // while the hand moved left out; one kept per view, the calibration the
  // folder import's.
  static void ExpectStillFramesAndTheFolderAnswer(const RecordedRobot& robot, const std::string& name,
                                                  const std::string& reference = "folder.yaml") {
    const YAML::Node report = YAML::LoadFile(tmp_->Sub(name + "/bag_import.yaml"));
    const std::vector<double> exposures = ExposureTimes(robot);
    ASSERT_EQ(report["frames"].size(), exposures.size());
    int kept = 0, moving = 0;
    for (size_t j = 0; j < exposures.size(); ++j) {
      const YAML::Node f = report["frames"][j];
      EXPECT_NEAR(f["stamp_s"].as<double>(), exposures[j] + robot.stamp_late_s, 1e-6);
      bool still = false;
      int view = 0;
      HandAt(robot, exposures[j], &still, &view);
      moving += still ? 0 : 1;
      if (!f["kept"].as<bool>()) {
        EXPECT_TRUE(f["reason"] && !f["reason"].as<std::string>().empty()) << j;
        continue;
      }
      ++kept;
      EXPECT_TRUE(still) << "frame " << j << " at " << exposures[j] << " s was exposed while the hand moved";
    }
    EXPECT_GT(moving, 0) << "the recording has no moving frames to leave out";
    EXPECT_EQ(kept, static_cast<int>(robot.base_from_hand.size()));
    EXPECT_EQ(report["kept"].as<int>(), kept);
    const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(tmp_->Sub(name)) + " --out=" +
                                                             Quote(tmp_->Sub(name + ".yaml")));
    ASSERT_EQ(cal.exit_code, 0) << cal.err;
    const std::string ref = tmp_->Sub(reference), got = tmp_->Sub(name + ".yaml");
    const ResultsApart apart = CompareResults(got, ref);
    const double dt = apart.hand_eye_m, dr = apart.hand_eye_rad;
    std::printf("%s: %d of %zu frames kept (%d exposed while moving, none kept); hand-eye %.2e m, %.2e rad from "
                "the folder import's\n",
                name.c_str(), kept, exposures.size(), moving, dt, dr);
    EXPECT_LT(dt, kSameAnswerM);
    EXPECT_LT(dr, kSameAnswerRad);
    EXPECT_LT(apart.station_m, kSameAnswerM);
    EXPECT_LT(apart.station_rad, kSameAnswerRad);
  }

  static TempDir* tmp_;
  static testing::ChessboardScene* scene_;
  static RecordedRobot* robot_;
};
TempDir* RosbagImport::tmp_ = nullptr;
testing::ChessboardScene* RosbagImport::scene_ = nullptr;
RecordedRobot* RosbagImport::robot_ = nullptr;

TEST_F(RosbagImport, RawImagesInAnLz4BagGiveTheFolderImportsCalibration) {
  ASSERT_FALSE(robot_->views.empty()) << "the set was not rendered";
  const std::string bag = tmp_->Sub("raw.bag");
  WriteRos1Bag(*robot_, bag, rosbag::compression::LZ4);
  const Result r = ImportBag(bag, "raw");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  EXPECT_NE(r.out.find("still frames: 12 kept"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("images:       12 used, 0 left out (of 12)"), std::string::npos) << r.out;
  ExpectStillFramesAndTheFolderAnswer(*robot_, "raw");
}

TEST_F(RosbagImport, CompressedPngWithLateStampsAndTheOffsetGiven) {
  ASSERT_FALSE(robot_->views.empty()) << "the set was not rendered";
  RecordedRobot late = *robot_;
  late.compressed = true;
  late.stamp_late_s = 0.030;
  const std::string bag = tmp_->Sub("late.bag");
  WriteRos1Bag(late, bag);
  const Result r = ImportBag(bag, "late", "--time_offset_s=-0.030");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The PNG files' own bytes are written, not re-encoded.
  EXPECT_EQ(FileBytes(tmp_->Sub("late/frames/000000.png")), robot_->png[0]);
  ExpectStillFramesAndTheFolderAnswer(late, "late");
}

// Every other frame blurred: with --min_sharpness between the blurred and
// the sharp frames' Laplacian variance, each stop's blurred first still
// frame is passed over for a sharp one; the calibration is the folder
// import's of the sharp images.
TEST_F(RosbagImport, BlurredFramesArePassedOverForASharpOneOfTheSameStop) {
  ASSERT_FALSE(robot_->views.empty()) << "the set was not rendered";
  RecordedRobot blurry = *robot_;
  blurry.filter = [](const cv::Mat& image, int exposure) {
    if (exposure % 2 == 1) return image;
    cv::Mat blurred;
    cv::GaussianBlur(image, blurred, cv::Size(0, 0), 2.5);
    return blurred;
  };
  auto sharpness = [](const cv::Mat& image) {
    cv::Mat laplacian;
    cv::Laplacian(image, laplacian, CV_64F);
    cv::Scalar mean, deviation;
    cv::meanStdDev(laplacian, mean, deviation);
    return deviation[0] * deviation[0];
  };
  const double sharp = sharpness(robot_->views[0]), blurred = sharpness(blurry.filter(robot_->views[0], 0));
  ASSERT_GT(sharp, 4.0 * blurred);
  const std::string bag = tmp_->Sub("blurry.bag");
  WriteRos1Bag(blurry, bag);
  char flag[64];
  std::snprintf(flag, sizeof(flag), "--min_sharpness=%.6g", std::sqrt(sharp * blurred));
  const Result r = ImportBag(bag, "blurry", flag);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node report = YAML::LoadFile(tmp_->Sub("blurry/bag_import.yaml"));
  int passed_over = 0;
  for (size_t j = 0; j < report["frames"].size(); ++j) {
    const YAML::Node f = report["frames"][j];
    if (f["kept"].as<bool>()) {
      EXPECT_EQ(j % 2, 1u) << "a blurred frame was kept: " << j;
    }
    if (!f["kept"].as<bool>() && f["reason"].as<std::string>().rfind("blurred", 0) == 0) ++passed_over;
  }
  EXPECT_GT(passed_over, 0);
  ExpectStillFramesAndTheFolderAnswer(blurry, "blurry");
}

// A URDF arm of three prismatic and three revolute joints (x, y, z, then
// yaw, pitch, roll), which reaches every pose: the hand's pose from
// /joint_states through it, the same set's calibration as the folder import
// of the same images and joint rows with the same URDF.
constexpr const char* kCartesianUrdf = R"(<robot name="cartesian">
  <link name="base_link"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/>
  <link name="tool0"/>
  <joint name="x" type="prismatic"><parent link="base_link"/><child link="l1"/><axis xyz="1 0 0"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="y" type="prismatic"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="z" type="prismatic"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="yaw" type="continuous"><parent link="l3"/><child link="l4"/><axis xyz="0 0 1"/></joint>
  <joint name="pitch" type="continuous"><parent link="l4"/><child link="l5"/><axis xyz="0 1 0"/></joint>
  <joint name="roll" type="continuous"><parent link="l5"/><child link="tool0"/><axis xyz="1 0 0"/></joint>
</robot>
)";

std::vector<double> CartesianJoints(const Rigid3d& p) {
  const Eigen::Vector3d ypr = p.RotationMatrix().eulerAngles(2, 1, 0);
  return {p.translation.x(), p.translation.y(), p.translation.z(), ypr(0), ypr(1), ypr(2)};
}

TEST_F(RosbagImport, JointStatesThroughAUrdfGiveTheFolderImportsCalibration) {
  ASSERT_FALSE(robot_->views.empty()) << "the set was not rendered";
  WriteText(tmp_->Sub("cartesian.urdf"), kCartesianUrdf);
  RecordedRobot arm = *robot_;
  std::vector<std::vector<double>> q;
  std::string rows;
  for (const Rigid3d& p : arm.base_from_hand) {
    q.push_back(CartesianJoints(p));
    for (size_t i = 0; i < q.back().size(); ++i) {
      char v[40];
      std::snprintf(v, sizeof(v), i == 0 ? "%.17g" : " %.17g", q.back()[i]);
      rows += v;
    }
    rows += "\n";
  }
  // The joints stop at each view's angles and move linearly between them.
  arm.joint_names = {"x", "y", "z", "yaw", "pitch", "roll"};
  arm.joints_at = [&arm, &q](double t) {
    const double period = arm.still_s + arm.move_s;
    const int n = static_cast<int>(q.size());
    int k = std::clamp(static_cast<int>(std::floor((t - arm.start_s) / period)), 0, n - 1);
    const double in = t - arm.start_s - k * period;
    if (k == n - 1 || in <= arm.still_s) return q[k];
    const double w = (in - arm.still_s) / arm.move_s;
    std::vector<double> out(q[k].size());
    for (size_t i = 0; i < out.size(); ++i) out[i] = (1.0 - w) * q[k][i] + w * q[k + 1][i];
    return out;
  };
  const std::string bag = tmp_->Sub("joints.bag");
  WriteRos1Bag(arm, bag);
  const std::string urdf = " --urdf=" + Quote(tmp_->Sub("cartesian.urdf")) + " --base_link=base_link --tip_link=tool0";
  const Result r = RunProgram("activecal_import", "--source=rosbag --bag=" + Quote(bag) +
                                                      " --image_topic=/camera/image_raw"
                                                      " --camera_info_topic=/camera/camera_info" +
                                                      urdf + kTargetFlags + " --out=" + Quote(tmp_->Sub("joints")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("joint angles from /joint_states through"), std::string::npos) << r.out;
  // The folder import of the same images and joint rows, the same URDF.
  WriteText(tmp_->Sub("joints.txt"), rows);
  const Result folder = RunProgram(
      "activecal_import", "--source=folder --images=" + Quote(tmp_->Sub("images")) + " --poses=" +
                              Quote(tmp_->Sub("joints.txt")) + urdf + " --intrinsics=" +
                              Quote(tmp_->Sub("camera_info.yaml")) + kTargetFlags + " --out=" +
                              Quote(tmp_->Sub("joints_folder")));
  ASSERT_EQ(folder.exit_code, 0) << folder.err;
  const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(tmp_->Sub("joints_folder")) +
                                                           " --out=" + Quote(tmp_->Sub("joints_folder.yaml")));
  ASSERT_EQ(cal.exit_code, 0) << cal.err;
  ExpectStillFramesAndTheFolderAnswer(arm, "joints", "joints_folder.yaml");
}

// Stamps 30 ms late against /tf, every frame rendered at the hand's pose at
// its exposure (the moving ones too): the offset is found from how fast the
// camera and the hand turn, the still frames chosen with it; the hand-eye
// against the truth with the estimate and without it (offset 0).
TEST(RosbagTimeOffset, ThirtyMillisecondsLateFoundWithinThreeMilliseconds) {
  constexpr double kLateS = 0.030;
  constexpr double kOffsetTolS = 0.003;
  constexpr double kHandEyeTolM = 2e-3;
  constexpr double kHandEyeTolDeg = 0.2;
  testing::ChessboardSceneSpec spec;
  spec.views = 8;
  spec.rows = 6;
  spec.cols = 9;
  spec.square_m = 0.04;
  spec.width = 640;  // small frames: about a hundred are rendered
  spec.height = 400;
  spec.focal_px = 550.0;
  spec.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  spec.distance_min_m = 0.6;
  spec.distance_max_m = 0.9;
  spec.noise_px = 0.0;
  spec.border_px = 40.0;
  spec.seed = 31;
  const testing::ChessboardScene scene = testing::MakeChessboardScene(spec);
  TempDir tmp("activecal_rosbag_offset");
  RecordedRobot robot;
  robot.camera = scene.dataset.camera.camera;
  for (const Observation& o : scene.dataset.observations) robot.base_from_hand.push_back(*o.base_from_hand);
  robot.still_s = 0.6;
  robot.move_s = 0.8;
  robot.camera_hz = 10.0;
  robot.stamp_late_s = kLateS;
  const PlanarPattern board = ChessboardPattern(spec.rows, spec.cols, spec.square_m);
  const Rigid3d world_from_base = scene.truth.spatial_stations[0];
  const Rigid3d& hand_from_camera = scene.truth.hand_from_camera;
  const Rigid3d world_from_board = scene.dataset.landmark.world_from_landmark;
  int seed = 0;
  robot.render = [&](const Rigid3d& base_from_hand) {
    const Rigid3d world_from_camera = world_from_base * base_from_hand * hand_from_camera;
    return RenderObservation(scene.truth.camera, world_from_camera.Inverse() * world_from_board, board,
                             RenderOptions(), 500 + seed++);
  };
  const std::string bag = tmp.Sub("late.bag");
  WriteRos1Bag(robot, bag, rosbag::compression::LZ4);
  const std::string common = "--source=rosbag --bag=" + Quote(bag) +
                             " --image_topic=/camera/image_raw --camera_info_topic=/camera/camera_info"
                             " --base_frame=base_link --hand_frame=tool0" + std::string(kTargetFlags);
  const Result estimated = RunProgram("activecal_import", common + " --out=" + Quote(tmp.Sub("estimated")));
  ASSERT_EQ(estimated.exit_code, 0) << estimated.err;
  const Result plain = RunProgram("activecal_import", common + " --estimate_time_offset=false --out=" +
                                                          Quote(tmp.Sub("plain")));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const YAML::Node report = YAML::LoadFile(tmp.Sub("estimated/bag_import.yaml"));
  ASSERT_TRUE(report["time_offset_estimate"]["observable"].as<bool>()) << estimated.out;
  const double offset = report["time_offset_estimate"]["offset_s"].as<double>();
  const double sigma = report["time_offset_estimate"]["sigma_s"].as<double>();
  EXPECT_NEAR(offset, -kLateS, kOffsetTolS) << estimated.out;
  EXPECT_NEAR(report["time_offset_s"].as<double>(), offset, 1e-12) << "the still frames were not chosen with it";
  double error_m[2], error_deg[2];
  const char* names[2] = {"estimated", "plain"};
  for (int i = 0; i < 2; ++i) {
    const std::string result = tmp.Sub(std::string(names[i]) + ".yaml");
    const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(tmp.Sub(names[i])) + " --out=" +
                                                             Quote(result));
    ASSERT_EQ(cal.exit_code, 0) << cal.err;
    const Rigid3d he = ResultHandFromCamera(result);
    error_m[i] = (he.translation - hand_from_camera.translation).norm();
    error_deg[i] = RotationAngleBetween(he.rotation, hand_from_camera.rotation) * 180.0 / M_PI;
    EXPECT_LT(error_m[i], kHandEyeTolM) << names[i];
    EXPECT_LT(error_deg[i], kHandEyeTolDeg) << names[i];
  }
  std::printf("image stamps %.0f ms late: offset estimated %+.2f ms (+- %.2f ms, %d pairs); hand-eye from the truth "
              "%.3f mm, %.4f deg with it and %.3f mm, %.4f deg with offset 0 (%d and %d still frames)\n",
              kLateS * 1e3, offset * 1e3, sigma * 1e3, report["time_offset_estimate"]["pairs"].as<int>(),
              error_m[0] * 1e3, error_deg[0], error_m[1] * 1e3, error_deg[1], report["kept"].as<int>(),
              YAML::LoadFile(tmp.Sub("plain/bag_import.yaml"))["kept"].as<int>());
}

}  // namespace
}  // namespace activecal::apptest

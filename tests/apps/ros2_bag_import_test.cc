// ROS 2 recordings, end to end: tests/data/ros2_bags/recording.mcap
// (written by @mcap/core, CDR by @foxglove/rosmsg2-serialization, LZ4
// chunks) and recording_db3/ (the same CDR bytes in a rosbag2 SQLite bag),
// through `activecal_import --source=rosbag` and `activecal_calibrate`:
// 8 postures of a camera on the hand, /tf and /joint_states at 100 Hz, PNG CompressedImages
// at 5 Hz rendered at the hand's pose at each exposure (generate.mjs). Each
// bag keeps one frame per posture, none exposed while the hand moved, and
// calibrates as the folder import of the postures' still images
// (views/*.png) with their poses (poses.txt) does; with the pose from
// /joint_states through cartesian.urdf, as the folder import of the same
// images with the postures' joint rows (joints.txt) and that URDF does.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "tests/apps/app_runner.h"
#include "tests/apps/rendered_chessboard_set.h"

namespace activecal::apptest {
namespace {

constexpr double kSameAnswerM = 1e-9;
constexpr double kSameAnswerRad = 1e-9;
// generate.mjs's timeline: the hand still 0.8 s at each of 8 postures from
// 100 s, moving 0.6 s between them; exposures at 100.033 s + k / 5 Hz.
constexpr double kStart = 100.0, kStill = 0.8, kMove = 0.6, kPhase = 0.033, kCameraHz = 5.0;
constexpr int kPostures = 8;
constexpr const char* kFlags =
    " --image_topic=/camera/image_raw/compressed --camera_info_topic=/camera/camera_info"
    " --base_frame=base_link --hand_frame=tool0 --setup=eye_in_hand --target=chessboard --target_rows=6"
    " --target_cols=9 --target_square_m=0.02";

std::string Fixtures() { return std::string(ACTIVECAL_SOURCE_DIR) + "/tests/data/ros2_bags"; }

bool AtRest(double t) {
  const double in = std::fmod(t - kStart, kStill + kMove);
  return t - kStart >= (kPostures - 1) * (kStill + kMove) || in <= kStill;
}

class Ros2BagImport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("activecal_ros2_bags");
    WriteText(tmp_->Sub("camera_info.yaml"),
              "width: 320\nheight: 240\ndistortion_model: plumb_bob\nD: [0, 0, 0, 0, 0]\n"
              "K: [330, 0, 159.5, 0, 330, 119.5, 0, 0, 1]\n");
    const Result imported = RunProgram(
        "activecal_import", "--source=folder --images=" + Quote(Fixtures() + "/views") + " --poses=" +
                                Quote(Fixtures() + "/poses.txt") + " --pose_format=matrix4x4 --intrinsics=" +
                                Quote(tmp_->Sub("camera_info.yaml")) +
                                " --setup=eye_in_hand --target=chessboard --target_rows=6 --target_cols=9"
                                " --target_square_m=0.02 --out=" + Quote(tmp_->Sub("folder")));
    ASSERT_EQ(imported.exit_code, 0) << imported.err;
    const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(tmp_->Sub("folder")) + " --out=" +
                                                             Quote(tmp_->Sub("folder.yaml")));
    ASSERT_EQ(cal.exit_code, 0) << cal.err;
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }

  static void ExpectTheFolderAnswer(const std::string& bag, const std::string& name, const std::string& format,
                                    const std::string& flags = "", const std::string& reference = "folder.yaml") {
    const Result r = RunProgram("activecal_import", "--source=rosbag --bag=" + Quote(bag) + kFlags + flags +
                                                        " --out=" + Quote(tmp_->Sub(name)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(format), std::string::npos) << r.out;
    const YAML::Node report = YAML::LoadFile(tmp_->Sub(name + "/bag_import.yaml"));
    int kept = 0, moving = 0;
    for (size_t j = 0; j < report["frames"].size(); ++j) {
      const double exposure = kStart + kPhase + j / kCameraHz;
      EXPECT_NEAR(report["frames"][j]["stamp_s"].as<double>(), exposure, 1e-6);
      const bool at_rest = AtRest(exposure);
      moving += at_rest ? 0 : 1;
      if (!report["frames"][j]["kept"].as<bool>()) continue;
      ++kept;
      EXPECT_TRUE(at_rest) << name << ": frame " << j << " was exposed while the hand moved";
    }
    EXPECT_EQ(kept, kPostures);
    EXPECT_GT(moving, 0);
    const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(tmp_->Sub(name)) + " --out=" +
                                                             Quote(tmp_->Sub(name + ".yaml")));
    ASSERT_EQ(cal.exit_code, 0) << cal.err;
    const std::string ref = tmp_->Sub(reference), got = tmp_->Sub(name + ".yaml");
    const ResultsApart apart = CompareResults(got, ref);
    const double dt = apart.hand_eye_m, dr = apart.hand_eye_rad;
    std::printf("%s: %d of %zu frames kept (%d exposed while moving, none kept); hand-eye %.2e m, %.2e rad from the "
                "folder import's\n",
                name.c_str(), kept, report["frames"].size(), moving, dt, dr);
    EXPECT_LT(dt, kSameAnswerM);
    EXPECT_LT(dr, kSameAnswerRad);
    EXPECT_LT(apart.station_m, kSameAnswerM);
    EXPECT_LT(apart.station_rad, kSameAnswerRad);
  }

  static TempDir* tmp_;
};
TempDir* Ros2BagImport::tmp_ = nullptr;

TEST_F(Ros2BagImport, McapGivesTheFolderImportsCalibration) {
  ExpectTheFolderAnswer(Fixtures() + "/recording.mcap", "mcap", "(MCAP, png, 53 images");
}

TEST_F(Ros2BagImport, Db3FolderAndFileGiveTheFolderImportsCalibration) {
  ExpectTheFolderAnswer(Fixtures() + "/recording_db3", "db3_folder", "(ROS 2 bag (SQLite .db3), png, 53 images");
  ExpectTheFolderAnswer(Fixtures() + "/recording_db3/recording_db3_0.db3", "db3_file", "(ROS 2 bag (SQLite .db3)");
}

TEST_F(Ros2BagImport, McapJointStatesThroughAUrdfGiveTheFolderImportsCalibration) {
  const std::string urdf =
      " --urdf=" + Quote(Fixtures() + "/cartesian.urdf") + " --base_link=base_link --tip_link=tool0";
  const Result imported = RunProgram(
      "activecal_import", "--source=folder --images=" + Quote(Fixtures() + "/views") + " --poses=" +
                              Quote(Fixtures() + "/joints.txt") + urdf + " --intrinsics=" +
                              Quote(tmp_->Sub("camera_info.yaml")) +
                              " --setup=eye_in_hand --target=chessboard --target_rows=6 --target_cols=9"
                              " --target_square_m=0.02 --out=" + Quote(tmp_->Sub("joints_folder")));
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(tmp_->Sub("joints_folder")) + " --out=" +
                                                           Quote(tmp_->Sub("joints_folder.yaml")));
  ASSERT_EQ(cal.exit_code, 0) << cal.err;
  ExpectTheFolderAnswer(Fixtures() + "/recording.mcap", "mcap_joints", "(MCAP, png, 53 images", urdf,
                        "joints_folder.yaml");
}

}  // namespace
}  // namespace activecal::apptest

// A user's own robot, end to end: rendered chessboard images and a poses
// file (one line a pose), as a user's controller would write them, through
// `activecal_import --source=folder` and `activecal_calibrate`, and the two
// refusals with their own exit codes (apps/common/exit_codes.h):
//  - 4: the poses fit the images only when read another way (written as
//    hand_from_base, read as base_from_hand); the message names the flag;
//  - 3: the refinement ran but its fit is unusable (every pose paired with
//    the next image); nothing written unless --allow_poor_fit.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "tests/apps/app_runner.h"
#include "tests/apps/rendered_chessboard_set.h"

namespace activecal::apptest {
namespace {

// The refined hand-eye against the truth, from rendered images of 12 views.
constexpr double kHandEyeTolM = 2e-3;
constexpr double kHandEyeTolDeg = 0.2;

class FolderImport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("activecal_folder_import");
    scene_ = new testing::ChessboardScene(RenderChessboardSet(tmp_->path(), nullptr));
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete tmp_;
    scene_ = nullptr;
    tmp_ = nullptr;
  }

  // The poses file: "x y z qx qy qz qw" a line, base_from_hand (or its
  // inverse), image k paired with pose k + shift.
  static std::string PosesFile(const std::string& name, bool inverted, int shift) {
    const auto& obs = scene_->dataset.observations;
    std::string text = "# x y z qx qy qz qw (m), one line per image\n";
    for (size_t k = 0; k < obs.size(); ++k) {
      Rigid3d p = *obs[(k + shift) % obs.size()].base_from_hand;
      if (inverted) p = p.Inverse();
      char line[256];
      std::snprintf(line, sizeof(line), "%.9f %.9f %.9f %.12f %.12f %.12f %.12f\n", p.translation.x(),
                    p.translation.y(), p.translation.z(), p.rotation.x(), p.rotation.y(), p.rotation.z(),
                    p.rotation.w());
      text += line;
    }
    const std::string path = tmp_->Sub(name);
    WriteText(path, text);
    return path;
  }

  static Result Import(const std::string& poses, const std::string& out, const std::string& extra = "") {
    return RunProgram("activecal_import",
                      "--source=folder --images=" + Quote(tmp_->Sub("images")) + " --poses=" + Quote(poses) +
                          " --pose_format=xyz_quat_xyzw --setup=eye_in_hand --target=chessboard --target_rows=6"
                          " --target_cols=9 --target_square_m=0.04 --out=" +
                          Quote(out) + " " + extra);
  }

  static TempDir* tmp_;
  static testing::ChessboardScene* scene_;
};
TempDir* FolderImport::tmp_ = nullptr;
testing::ChessboardScene* FolderImport::scene_ = nullptr;

TEST_F(FolderImport, ImagesAndPosesCalibrateToTheTruth) {
  TempDir out("activecal_folder_out");
  const Result imported = Import(PosesFile("poses.txt", false, 0), out.Sub("dataset"));
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  const Result check = RunProgram("activecal_check", "--dataset=" + Quote(out.Sub("dataset")));
  EXPECT_EQ(check.exit_code, 0) << check.err;
  const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(out.Sub("dataset")) +
                                                           " --out=" + Quote(out.Sub("result.yaml")));
  ASSERT_EQ(cal.exit_code, 0) << cal.err;
  const Rigid3d he = ResultHandFromCamera(out.Sub("result.yaml"));
  const Rigid3d& truth = scene_->truth.hand_from_camera;
  const double dt = (he.translation - truth.translation).norm();
  const double dr = RotationAngleBetween(he.rotation, truth.rotation) * 180.0 / M_PI;
  std::printf("folder import -> calibrate: hand-eye %.3f mm, %.4f deg from the truth\n", 1e3 * dt, dr);
  EXPECT_LT(dt, kHandEyeTolM);
  EXPECT_LT(dr, kHandEyeTolDeg);
}

TEST_F(FolderImport, InvertedPosesAreRefusedWithExitFourNamingTheFlag) {
  TempDir out("activecal_folder_out");
  const std::string poses = PosesFile("poses_inverted.txt", true, 0);
  const Result r = Import(poses, out.Sub("dataset"));
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "expected one stderr line:\n" << r.err;
  EXPECT_NE(r.err.find("--poses_are=hand_from_base"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out.Sub("dataset"))) << "nothing may be written";
  // The flag the message names fixes it.
  const Result fixed = Import(poses, out.Sub("dataset"), "--poses_are=hand_from_base");
  EXPECT_EQ(fixed.exit_code, 0) << fixed.err;
}

TEST_F(FolderImport, PosesPairedWithTheWrongImagesAreAPoorFitExitThree) {
  TempDir out("activecal_folder_out");
  // Off by one: the check finds no reading that fits, warns and writes.
  const Result imported =
      Import(PosesFile("poses_shifted.txt", false, 1), out.Sub("dataset"), "--check_conventions=false");
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  const std::string args = "--dataset=" + Quote(out.Sub("dataset")) + " --check_conventions=false --out=" +
                           Quote(out.Sub("result.yaml"));
  const Result r = RunProgram("activecal_calibrate", args);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("--allow_poor_fit"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out.Sub("result.yaml"))) << "nothing may be written";
  const Result allowed = RunProgram("activecal_calibrate", args + " --allow_poor_fit");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
  ASSERT_TRUE(fs::exists(out.Sub("result.yaml")));
  EXPECT_NE(ReadAll(out.Sub("result.yaml")).find("unusable result"), std::string::npos);
}

}  // namespace
}  // namespace activecal::apptest

// A rendered set of the chessboards OpenCV's classic detector alone misses,
// end to end through `activecal_import --source=folder` and
// `activecal_calibrate`: a 5 x 7-corner board (symmetric under a half
// turn, so a detector may give its corners from either end) printed with a
// black frame touching its outer squares, every third image in inverted
// contrast, seen by a camera on the hand in 10 views. Every image is
// detected; the corner order is made consistent from the robot's motion
// (estimation/detection/real_import.h DisambiguateSymmetricBoards), so the
// board's frame, the station and the hand-eye are the same whatever order
// the images come in (here: as rendered, and shuffled under other names),
// and at the truth.
#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/target_layout.h"
#include "estimation/simulation/render.h"
#include "tests/apps/app_runner.h"
#include "tests/apps/rendered_chessboard_set.h"
#include "tests/estimation/refine/chessboard_scene.h"

namespace activecal::apptest {
namespace {

constexpr int kViews = 10;
// Against the truth, from 10 rendered views (as tests/apps/folder_import_test.cc).
constexpr double kHandEyeTolM = 2e-3;
constexpr double kHandEyeTolDeg = 0.2;
// The board's frame: where the base stands in it, about 1.5 m from the
// board, so its position carries the rotations' error over that lever arm
// (twice the hand-eye's translation tolerance).
constexpr double kBoardFrameTolM = 4e-3;
constexpr double kBoardFrameTolDeg = 0.2;
// The two orders' answers: the same data and the same minimum; what is left
// is the solver's arithmetic in another order.
constexpr double kSameAnswerM = 1e-6;
constexpr double kSameAnswerRad = 1e-6;

class FramedBoardSet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing::ChessboardSceneSpec spec;
    spec.views = kViews;
    spec.rows = 5;
    spec.cols = 7;
    spec.square_m = 0.04;
    spec.width = 640;  // small images: the framed boards' fallback search scales with the pixels
    spec.height = 400;
    spec.focal_px = 550.0;
    spec.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
    spec.distance_min_m = 0.55;
    spec.distance_max_m = 0.8;
    spec.noise_px = 0.0;      // the renderer's own noise and blur only
    spec.border_px = 60.0;    // the frame and the margin inside the image too
    spec.seed = 23;
    tmp_ = new TempDir("activecal_framed_set");
    scene_ = new testing::ChessboardScene(testing::MakeChessboardScene(spec));
    ASSERT_EQ(static_cast<int>(scene_->dataset.observations.size()), kViews);
    const PlanarPattern framed = ChessboardPattern(spec.rows, spec.cols, spec.square_m, 1.0, 0.5);
    for (int k = 0; k < kViews; ++k) {
      const Rigid3d camera_from_board =
          scene_->world_from_camera[k].Inverse() * scene_->dataset.landmark.world_from_landmark;
      cv::Mat image = RenderObservation(scene_->truth.camera, camera_from_board, framed, RenderOptions(), 100 + k);
      if (k % 3 == 1) image = 255 - image;
      images_.push_back(image);
    }
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete tmp_;
    scene_ = nullptr;
    tmp_ = nullptr;
    images_.clear();
  }

  // The views in `order` under the names view_00.png, view_01.png, ... in
  // `folder`, and the poses file ("x y z qx qy qz qw" a line) in that order.
  static std::string WriteSet(const std::string& folder, const std::vector<int>& order) {
    const std::string dir = tmp_->Sub(folder);
    fs::create_directories(dir + "/images");
    std::string poses = "# x y z qx qy qz qw (m), one line per image\n";
    for (size_t j = 0; j < order.size(); ++j) {
      char name[32];
      std::snprintf(name, sizeof(name), "view_%02zu.png", j);
      EXPECT_TRUE(cv::imwrite(dir + "/images/" + name, images_[order[j]]));
      const Rigid3d& p = *scene_->dataset.observations[order[j]].base_from_hand;
      char line[256];
      std::snprintf(line, sizeof(line), "%.12f %.12f %.12f %.15f %.15f %.15f %.15f\n", p.translation.x(),
                    p.translation.y(), p.translation.z(), p.rotation.x(), p.rotation.y(), p.rotation.z(),
                    p.rotation.w());
      poses += line;
    }
    WriteText(dir + "/poses.txt", poses);
    return dir;
  }

  // Imports and calibrates the set in `dir`; the result's path, the
  // import's stdout in `import_out`.
  static std::string ImportAndCalibrate(const std::string& dir, std::string* import_out) {
    const Result imported = RunProgram(
        "activecal_import", "--source=folder --images=" + Quote(dir + "/images") + " --poses=" +
                                Quote(dir + "/poses.txt") +
                                " --pose_format=xyz_quat_xyzw --setup=eye_in_hand --target=chessboard"
                                " --target_rows=5 --target_cols=7 --target_square_m=0.04 --out=" +
                                Quote(dir + "/dataset"));
    EXPECT_EQ(imported.exit_code, 0) << imported.err;
    *import_out = imported.out;
    const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(dir + "/dataset") + " --out=" +
                                                             Quote(dir + "/result.yaml"));
    EXPECT_EQ(cal.exit_code, 0) << cal.err;
    return dir + "/result.yaml";
  }

  static TempDir* tmp_;
  static testing::ChessboardScene* scene_;
  static std::vector<cv::Mat> images_;
};
TempDir* FramedBoardSet::tmp_ = nullptr;
testing::ChessboardScene* FramedBoardSet::scene_ = nullptr;
std::vector<cv::Mat> FramedBoardSet::images_;

TEST_F(FramedBoardSet, EveryImageFoundAndTheBoardFrameTheSameInTwoOrders) {
  ASSERT_EQ(images_.size(), static_cast<size_t>(kViews)) << "the set was not rendered";
  std::vector<int> rendered(kViews), shuffled(kViews);
  std::iota(rendered.begin(), rendered.end(), 0);
  shuffled = rendered;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(4));
  ASSERT_NE(shuffled, rendered);
  std::string out_a, out_b;
  const std::string a = ImportAndCalibrate(WriteSet("in_order", rendered), &out_a);
  const std::string b = ImportAndCalibrate(WriteSet("shuffled", shuffled), &out_b);
  ASSERT_TRUE(fs::exists(a) && fs::exists(b));
  for (const std::string* out : {&out_a, &out_b}) {
    EXPECT_NE(out->find("images:       10 used, 0 left out (of 10)"), std::string::npos) << *out;
    // The detector's order differed between views and was made consistent.
    EXPECT_NE(out->find("corner order: reversed in "), std::string::npos) << *out;
  }
  // Detected in every image: each dataset keeps all 10 views, none left out.
  for (const std::string& dir : {tmp_->Sub("in_order"), tmp_->Sub("shuffled")}) {
    const YAML::Node d = YAML::LoadFile(dir + "/dataset/dataset.yaml");
    EXPECT_EQ(static_cast<int>(d["observations"].size()), kViews) << dir;
    EXPECT_FALSE(d["left_out"] && d["left_out"].size() > 0) << dir;
  }
  const Rigid3d he_a = ResultHandFromCamera(a), he_b = ResultHandFromCamera(b);
  const Rigid3d st_a = ResultStation(a), st_b = ResultStation(b);
  EXPECT_LT((he_a.translation - he_b.translation).norm(), kSameAnswerM);
  EXPECT_LT(RotationAngleBetween(he_a.rotation, he_b.rotation), kSameAnswerRad);
  // The board's frame: where the base stands in it, in both orders.
  EXPECT_LT((st_a.translation - st_b.translation).norm(), kSameAnswerM);
  EXPECT_LT(RotationAngleBetween(st_a.rotation, st_b.rotation), kSameAnswerRad);
  const Rigid3d& truth = scene_->truth.hand_from_camera;
  const Rigid3d& station = scene_->truth.spatial_stations[0];
  const double dt = (he_a.translation - truth.translation).norm();
  const double dr = RotationAngleBetween(he_a.rotation, truth.rotation) * 180.0 / M_PI;
  const double st = (st_a.translation - station.translation).norm();
  const double sr = RotationAngleBetween(st_a.rotation, station.rotation) * 180.0 / M_PI;
  std::printf("framed symmetric board, %d views (every third inverted): hand-eye %.3f mm, %.4f deg and the board "
              "frame %.3f mm, %.4f deg from the truth; the two orders %.2e m, %.2e rad apart\n",
              kViews, 1e3 * dt, dr, 1e3 * st, sr, (he_a.translation - he_b.translation).norm(),
              RotationAngleBetween(he_a.rotation, he_b.rotation));
  EXPECT_LT(dt, kHandEyeTolM);
  EXPECT_LT(dr, kHandEyeTolDeg);
  EXPECT_LT(st, kBoardFrameTolM);
  EXPECT_LT(sr, kBoardFrameTolDeg);
}

}  // namespace
}  // namespace activecal::apptest

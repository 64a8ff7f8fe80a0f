// Joint angles of an arm described by a modified (Craig) DH table, end to
// end: a 7-joint arm with the Franka Emika Panda's published Craig
// parameters, 12 postures near its ready pose rendered, and the joints file
// (one row of 7 angles per image), the DH table and the images through
// `activecal_import --source=folder --dh=...` and `activecal_calibrate`
// with no conversion:
//  - eye-in-hand: a camera on the flange over a 6 x 9 chessboard on the
//    table;
//  - eye-to-hand: the board on the flange, a fixed camera looking at it (the
//    joints become the hand's poses); its joint angles written in degrees
//    are refused with exit 4 naming --pose_angle_units=deg.
// The truth's forward kinematics is Craig's product written out here, T_i =
// RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i), not the
// project's code; the calibration reaches it.
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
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

namespace activecal::apptest {
namespace {

constexpr int kViews = 12;
// Against the truth, from 12 rendered views (as tests/apps/users_files_test.cc);
// the station (the board's frame) alike.
constexpr double kHandEyeTolM = 2e-3;
constexpr double kHandEyeTolDeg = 0.2;
constexpr double kStationTolM = 2e-3;
constexpr double kStationTolDeg = 0.2;

// The Panda's Craig parameters (Franka's documentation): a_{i-1} (m),
// alpha_{i-1} (rad), d_i (m); theta_i the joint angle.
struct CraigRow {
  double a, alpha, d;
};
const std::array<CraigRow, 7> kPanda = {{{0.0, 0.0, 0.333},
                                         {0.0, -M_PI / 2, 0.0},
                                         {0.0, M_PI / 2, 0.316},
                                         {0.0825, M_PI / 2, 0.0},
                                         {-0.0825, -M_PI / 2, 0.384},
                                         {0.0, M_PI / 2, 0.0},
                                         {0.088, M_PI / 2, 0.0}}};

Eigen::Matrix4d RotX(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d RotZ(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d Trans(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 3) = Eigen::Vector3d(x, y, z);
  return m;
}

Rigid3d CraigBaseFromHand(const std::array<double, 7>& q) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 7; ++i)
    t = t * RotX(kPanda[i].alpha) * Trans(kPanda[i].a, 0, 0) * RotZ(q[i]) * Trans(0, 0, kPanda[i].d);
  return Rigid3d(Eigen::Matrix3d(t.block<3, 3>(0, 0)), Eigen::Vector3d(t.block<3, 1>(0, 3)));
}

std::string G(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// The test camera: 640 x 480, f = 600 px, its centre a little off the middle.
Camera TestCamera() {
  Camera camera;
  camera.focal_length = 600.0;
  camera.cx = 322.5;
  camera.cy = 237.5;
  camera.width = 640;
  camera.height = 480;
  return camera;
}

TargetDescription Board() {
  TargetDescription target;
  target.type = TargetType::kChessboard;
  target.rows = 6;
  target.cols = 9;
  target.square = 0.03;
  return target;
}

// kViews postures near the Panda's ready pose whose camera sees the whole
// board 40 px inside the image, at least 0.25 m away.
std::vector<std::array<double, 7>> Postures(
    const std::function<Rigid3d(const std::array<double, 7>&)>& camera_from_board) {
  const Camera camera = TestCamera();
  const LandmarkSection board = TargetLandmark(Board());
  const std::array<double, 7> ready = {0.0, -0.2, 0.0, -2.3, 0.0, 2.1, 0.785};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::array<double, 7>> postures;
  for (int attempt = 0; attempt < 20000 && static_cast<int>(postures.size()) < kViews; ++attempt) {
    std::array<double, 7> q = ready;
    for (int i = 0; i < 7; ++i) q[i] += (i < 4 ? 0.25 : 0.45) * u(rng);
    const Rigid3d pose = camera_from_board(q);
    bool inside = (pose * Eigen::Vector3d::Zero()).z() > 0.25;
    for (const Eigen::Vector3d& p : board.points) {
      Eigen::Vector2d uv;
      inside = inside && camera.Project(pose * p, &uv) && camera.InImage(uv, 40.0);
    }
    if (inside) postures.push_back(q);
  }
  return postures;
}

// The rendered images (dir/images/00.png, ...), the joints file
// dir/joints.txt (in degrees when `degrees`) and the DH table
// dir/panda_dh.yaml.
void WriteArmSet(const std::string& dir, const std::vector<std::array<double, 7>>& postures,
                 const std::function<Rigid3d(const std::array<double, 7>&)>& camera_from_board, bool degrees) {
  const TargetDescription target = Board();
  fs::create_directories(dir + "/images");
  std::string joints = std::string("# panda_joint1 ... panda_joint7 (") + (degrees ? "deg" : "rad") +
                       "), one row per image\n";
  for (size_t k = 0; k < postures.size(); ++k) {
    const cv::Mat image =
        RenderObservation(TestCamera(), camera_from_board(postures[k]),
                          ChessboardPattern(target.rows, target.cols, target.square), RenderOptions(), 200 + k);
    char name[48];
    std::snprintf(name, sizeof(name), "/images/%02zu.png", k);
    ASSERT_TRUE(cv::imwrite(dir + name, image));
    for (int i = 0; i < 7; ++i) joints += (i ? " " : "") + G(postures[k][i] * (degrees ? 180.0 / M_PI : 1.0));
    joints += "\n";
  }
  WriteText(dir + "/joints.txt", joints);
  std::string table = "# Franka Emika Panda, Craig's (modified) DH: a_{i-1}, alpha_{i-1}, d_i\n"
                      "convention: modified\narm_dh:\n";
  for (const CraigRow& r : kPanda)
    table += "  - {a: " + G(r.a) + ", alpha: " + G(r.alpha) + ", d: " + G(r.d) + ", theta_offset: 0}\n";
  WriteText(dir + "/panda_dh.yaml", table);
}

Result ImportArmSet(const std::string& dir, const std::string& setup, const std::string& extra = "") {
  return RunProgram("activecal_import", "--source=folder --images=" + Quote(dir + "/images") + " --poses=" +
                                            Quote(dir + "/joints.txt") + " --dh=" + Quote(dir + "/panda_dh.yaml") +
                                            " --setup=" + setup +
                                            " --target=chessboard --target_rows=6 --target_cols=9"
                                            " --target_square_m=0.03 --out=" + Quote(dir + "/dataset") + " " + extra);
}

// Calibrates dir/dataset; expects the refined hand_from_camera slot and
// station 0 at the truth, printing how far they are.
void CalibratesToTheTruth(const std::string& dir, const Rigid3d& hand_from_camera, const Rigid3d& station,
                          const std::string& what) {
  const Result cal = RunProgram("activecal_calibrate", "--dataset=" + Quote(dir + "/dataset") + " --out=" +
                                                           Quote(dir + "/result.yaml"));
  ASSERT_EQ(cal.exit_code, 0) << cal.err;
  const Rigid3d he = ResultHandFromCamera(dir + "/result.yaml");
  const Rigid3d st = ResultStation(dir + "/result.yaml");
  const double dt = (he.translation - hand_from_camera.translation).norm();
  const double dr = RotationAngleBetween(he.rotation, hand_from_camera.rotation) * 180.0 / M_PI;
  const double s_t = (st.translation - station.translation).norm();
  const double s_r = RotationAngleBetween(st.rotation, station.rotation) * 180.0 / M_PI;
  std::printf("%s: %.3f mm, %.4f deg and the station %.3f mm, %.4f deg from the truth\n", what.c_str(), 1e3 * dt,
              dr, 1e3 * s_t, s_r);
  EXPECT_LT(dt, kHandEyeTolM) << what;
  EXPECT_LT(dr, kHandEyeTolDeg) << what;
  EXPECT_LT(s_t, kStationTolM) << what;
  EXPECT_LT(s_r, kStationTolDeg) << what;
}

TEST(ModifiedDh, EyeInHandJointsCalibrateToTheTruth) {
  TempDir tmp("activecal_modified_dh");
  // On the flange (link 7; the Panda's 0.107 m flange offset is part of the
  // hand-eye), looking along the flange's z, turned 45 degrees about it.
  const Rigid3d hand_from_camera(
      Eigen::Matrix3d(Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(0.05, Eigen::Vector3d(1.0, 0.4, 0.0).normalized())),
      Eigen::Vector3d(0.045, -0.03, 0.107 + 0.05));
  // The board on the table under the ready pose, its front (-z) up: the
  // world is the board's frame, the station board_from_base.
  const Rigid3d base_from_board(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                                Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                                Eigen::Vector3d(0.36, 0.1, 0.0));
  const auto camera_from_board = [&](const std::array<double, 7>& q) {
    return (CraigBaseFromHand(q) * hand_from_camera).Inverse() * base_from_board;
  };
  const auto postures = Postures(camera_from_board);
  ASSERT_EQ(static_cast<int>(postures.size()), kViews);
  WriteArmSet(tmp.path(), postures, camera_from_board, false);
  const Result imported = ImportArmSet(tmp.path(), "eye_in_hand");
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_NE(imported.out.find("joint angles, one row per image (7 joints)"), std::string::npos) << imported.out;
  EXPECT_NE(imported.out.find("images:       12 used, 0 left out (of 12)"), std::string::npos) << imported.out;
  // The dataset holds the joints and the URDF made from the table.
  EXPECT_TRUE(fs::exists(tmp.Sub("dataset/robot.urdf")));
  const YAML::Node first = YAML::LoadFile(tmp.Sub("dataset/dataset.yaml"))["observations"][0];
  ASSERT_TRUE(first["joints"]) << "the observations keep their joint angles";
  EXPECT_EQ(first["joints"].size(), 7u);
  CalibratesToTheTruth(tmp.path(), hand_from_camera, base_from_board.Inverse(), "modified DH, eye-in-hand: hand-eye");
}

// Eye-to-hand: the camera fixed 0.45 m out along the flange's axis at the
// ready pose, looking back at it; the board on the flange, facing out. The
// result's hand_from_camera slot is base_from_camera, its station
// board_from_hand.
TEST(ModifiedDh, EyeToHandJointsCalibrateToTheTruth) {
  TempDir tmp("activecal_modified_dh_e2h");
  const Rigid3d ready = CraigBaseFromHand({0.0, -0.2, 0.0, -2.3, 0.0, 2.1, 0.785});
  const Eigen::Vector3d out = ready.RotationMatrix().col(2);
  Eigen::Matrix3d r;
  r.col(2) = -out;
  r.col(0) = out.unitOrthogonal();
  r.col(1) = r.col(2).cross(r.col(0));
  const Rigid3d base_from_camera(Eigen::Matrix3d(r * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
                                 ready.translation + 0.45 * out + Eigen::Vector3d(0.02, -0.03, 0.0));
  const Eigen::Matrix3d board_rotation(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                       Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const Rigid3d hand_from_board(board_rotation,
                                Eigen::Vector3d(0.0, 0.0, 0.03) - board_rotation * Eigen::Vector3d(0.12, 0.075, 0.0));
  const auto camera_from_board = [&](const std::array<double, 7>& q) {
    return base_from_camera.Inverse() * CraigBaseFromHand(q) * hand_from_board;
  };
  const auto postures = Postures(camera_from_board);
  ASSERT_EQ(static_cast<int>(postures.size()), kViews);
  WriteArmSet(tmp.path(), postures, camera_from_board, false);
  const Result imported = ImportArmSet(tmp.path(), "eye_to_hand");
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_NE(imported.out.find("turned into the hand's poses by the arm's forward kinematics"), std::string::npos)
      << imported.out;
  EXPECT_NE(imported.err.find("joint offsets are not refined"), std::string::npos) << imported.err;
  EXPECT_NE(imported.out.find("images:       12 used, 0 left out (of 12)"), std::string::npos) << imported.out;
  // The dataset holds the hand's poses, not the joints nor the arm.
  EXPECT_FALSE(fs::exists(tmp.Sub("dataset/robot.urdf")));
  const YAML::Node first = YAML::LoadFile(tmp.Sub("dataset/dataset.yaml"))["observations"][0];
  EXPECT_FALSE(first["joints"]);
  EXPECT_TRUE(first["base_from_hand"]);
  CalibratesToTheTruth(tmp.path(), base_from_camera, hand_from_board.Inverse(),
                       "modified DH, eye-to-hand: base_from_camera");

  // The same angles written in degrees: refused, naming the flag that reads
  // them; with it, the same answer.
  TempDir deg("activecal_modified_dh_deg");
  WriteArmSet(deg.path(), postures, camera_from_board, true);
  const Result refused = ImportArmSet(deg.path(), "eye_to_hand");
  EXPECT_EQ(refused.exit_code, 4) << refused.err;
  EXPECT_NE(refused.err.find("--pose_angle_units=deg"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(deg.Sub("dataset")));
  const Result fixed = ImportArmSet(deg.path(), "eye_to_hand", "--pose_angle_units=deg");
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  CalibratesToTheTruth(deg.path(), base_from_camera, hand_from_board.Inverse(),
                       "modified DH, eye-to-hand, degrees with --pose_angle_units=deg");
  // Radians said to be degrees: refused the other way.
  TempDir rad("activecal_modified_dh_rad");
  WriteArmSet(rad.path(), postures, camera_from_board, false);
  const Result said_deg = ImportArmSet(rad.path(), "eye_to_hand", "--pose_angle_units=deg");
  EXPECT_EQ(said_deg.exit_code, 4) << said_deg.err;
  EXPECT_NE(said_deg.err.find("--pose_angle_units=rad"), std::string::npos) << said_deg.err;
  // The flags for written poses do not apply to joint angles.
  const Result direction = ImportArmSet(rad.path(), "eye_to_hand", "--poses_are=hand_from_base");
  EXPECT_EQ(direction.exit_code, 1) << direction.err;
  EXPECT_NE(direction.err.find("leave --poses_are out"), std::string::npos) << direction.err;
  const Result units = ImportArmSet(rad.path(), "eye_to_hand", "--pose_units=mm");
  EXPECT_EQ(units.exit_code, 1) << units.err;
  EXPECT_NE(units.err.find("leave --pose_units out"), std::string::npos) << units.err;
}

}  // namespace
}  // namespace activecal::apptest

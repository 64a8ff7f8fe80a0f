// The dataset contract's extensions for a user's own robot (datasets/FORMAT.md):
// quaternion poses, rotations rounded by a controller (re-orthonormalised with
// one warning), robot.setup and robot.frames, and the arm from a URDF file
// (robot.urdf, base_link, tip_link, joint_names per observation), each read,
// written and read back, and each misuse refused naming its key.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "estimation/dataset/dataset_io.h"
#include "kinematics/urdf_chain.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

constexpr double kTight = 1e-12;

class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "activecal_robot_XXXXXX").string();
    EXPECT_NE(::mkdtemp(templ.data()), nullptr);
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string p = (fs::path(path_) / name).string();
    fs::create_directories(fs::path(p).parent_path());
    std::ofstream(p) << text;
    return p;
  }

 private:
  std::string path_;
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string G(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// A minimal fixed-arm dataset; `robot` and `observation` are spliced in.
std::string DatasetText(const std::string& robot, const std::string& observation) {
  return "format: activecal-dataset/1\nname: robot\n"
         "camera: {image_size: [640, 480], focal_length: 600, scale_x: 1, principal_point: [320, 240], "
         "distortion: [0, 0]}\n"
         "landmark:\n  world_from_landmark: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 0]}\n"
         "  points: [[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0]]\n"
         "robot:\n  base: spatial\n  base_from_arm: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 0]}\n" +
         robot +
         "  hand_from_camera: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 0.05]}\n"
         "stations:\n  - {}\nobservations:\n  - station: 0\n" + observation +
         "    points: [{id: 0, uv: [320, 240]}]\n";
}

const std::string kNoArm = "  arm_dh: []\n";

TEST(RobotContract, QuaternionPosesInBothOrders) {
  const Rigid3d pose = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.3, -1.2, 0.5), Eigen::Vector3d(0.4, -0.1, 0.9));
  const Eigen::Quaterniond q = pose.rotation;
  const std::string t = "translation: [" + G(pose.translation.x()) + ", " + G(pose.translation.y()) + ", " +
                        G(pose.translation.z()) + "]";
  for (const std::string& rotation :
       {"quaternion_wxyz: [" + G(q.w()) + ", " + G(q.x()) + ", " + G(q.y()) + ", " + G(q.z()) + "]",
        "quaternion_xyzw: [" + G(q.x()) + ", " + G(q.y()) + ", " + G(q.z()) + ", " + G(q.w()) + "]"}) {
    TempDir tmp;
    tmp.Write("dataset.yaml", DatasetText(kNoArm, "    base_from_hand: {" + rotation + ", " + t + "}\n"));
    std::vector<std::string> warnings;
    auto d = ReadDataset(tmp.path(), {}, &warnings);
    ASSERT_TRUE(d.ok()) << d.message();
    EXPECT_TRUE(warnings.empty());
    const Rigid3d& got = *d->observations[0].base_from_hand;
    EXPECT_LT(RotationAngleBetween(got.rotation, pose.rotation), kTight);
    EXPECT_LT((got.translation - pose.translation).norm(), kTight);
  }
}

// A pose rounded to 4 decimals (|R^T R - I| about 1e-4): read, projected
// onto the nearest rotation, one warning naming the count and the first key.
TEST(RobotContract, RoundedRotationsAreRepairedWithOneWarning) {
  const Rigid3d pose = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.3, -1.2, 0.5), Eigen::Vector3d(0.4, -0.1, 0.9));
  const Eigen::Matrix3d r = pose.RotationMatrix();
  std::string rows;
  for (int i = 0; i < 3; ++i) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%s[%.4f, %.4f, %.4f]", i ? ", " : "", r(i, 0), r(i, 1), r(i, 2));
    rows += buf;
  }
  TempDir tmp;
  tmp.Write("dataset.yaml",
            DatasetText(kNoArm, "    base_from_hand: {rotation: [" + rows + "], translation: [0.4, -0.1, 0.9]}\n"));
  std::vector<std::string> warnings;
  auto d = ReadDataset(tmp.path(), {}, &warnings);
  ASSERT_TRUE(d.ok()) << d.message();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("1 pose re-orthonormalised"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("observations[0].base_from_hand"), std::string::npos) << warnings[0];
  const Rigid3d& got = *d->observations[0].base_from_hand;
  EXPECT_LT(OrthonormalityError(got.RotationMatrix()), kTight);
  EXPECT_LT(RotationAngleBetween(got.rotation, pose.rotation), 1e-4);
}

// Frame names reach exported shell lines and URDF: only ROS names pass, and
// four different ones.
TEST(RobotContract, FrameNamesAreRosNamesAndDifferent) {
  for (const char* bad : {"\"a; touch /tmp/x\"", "\"$(id)\"", "\"two words\"", "\"line\\nbreak\"", "\"9lives\"",
                          "\"camera-link\"", "\"caf\\u00e9\""}) {
    TempDir tmp;
    tmp.Write("dataset.yaml", DatasetText(std::string("  frames: {base: ") + bad + "}\n" + kNoArm,
                                          "    base_from_hand: {quaternion_wxyz: [1, 0, 0, 0], translation: [0, 0, 1]}\n"));
    auto d = ReadDataset(tmp.path());
    ASSERT_FALSE(d.ok()) << bad;
    EXPECT_NE(d.message().find("robot.frames.base"), std::string::npos) << d.message();
    EXPECT_NE(d.message().find("not a ROS frame name"), std::string::npos) << d.message();
  }
  TempDir tmp;
  tmp.Write("dataset.yaml", DatasetText("  frames: {base: /world, hand: tool0, camera: tool0}\n" + kNoArm,
                                        "    base_from_hand: {quaternion_wxyz: [1, 0, 0, 0], translation: [0, 0, 1]}\n"));
  auto d = ReadDataset(tmp.path());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.message().find("'tool0' names two frames (hand and camera)"), std::string::npos) << d.message();
  EXPECT_TRUE(ValidFrameName("/robot_1/base_link"));
  EXPECT_TRUE(ValidFrameName("_private"));
  EXPECT_FALSE(ValidFrameName(""));
  EXPECT_FALSE(ValidFrameName(std::string(256, 'a')));
}

TEST(RobotContract, SetupAndFramesRoundTrip) {
  TempDir tmp;
  tmp.Write("dataset.yaml",
            DatasetText("  setup: eye_to_hand\n  frames: {base: base, hand: flange, camera: cam_optical, landmark: board}\n" + kNoArm,
                        "    base_from_hand: {quaternion_wxyz: [1, 0, 0, 0], translation: [0, 0, 1]}\n"));
  auto d = ReadDataset(tmp.path());
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->robot.setup, HandEyeSetup::kEyeToHand);
  EXPECT_EQ(d->robot.frames.hand, "flange");
  EXPECT_EQ(d->robot.frames.camera, "cam_optical");
  EXPECT_TRUE(UnknownDatasetKeys(tmp.path()).empty());
  TempDir out;
  ASSERT_TRUE(WriteDataset(*d, out.path()).ok());
  auto back = ReadDataset(out.path(), DatasetReadOptions{false});
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->robot.setup, HandEyeSetup::kEyeToHand);
  EXPECT_EQ(back->robot.frames.landmark, "board");
  // The default setup is not written: datasets without the extension keep
  // their bytes.
  Dataset plain = *d;
  plain.robot.setup = HandEyeSetup::kEyeInHand;
  plain.robot.has_frames = false;
  TempDir out2;
  ASSERT_TRUE(WriteDataset(plain, out2.path()).ok());
  const std::string text = ReadFile(out2.path() + "/dataset.yaml");
  EXPECT_EQ(text.find("setup:"), std::string::npos);
  EXPECT_EQ(text.find("frames:"), std::string::npos);
}

std::string CorridorUrdf() { return ReadFile(ACTIVECAL_SOURCE_DIR "/datasets/robots/corridor_arm.urdf"); }
const std::string kUrdfRobot = "  urdf: robot.urdf\n  base_link: arm_base\n  tip_link: hand\n";

TEST(RobotContract, UrdfArmWithJointNames) {
  TempDir tmp;
  tmp.Write("robot.urdf", CorridorUrdf());
  // The controller's full joint state, in its own order, a gripper joint too.
  tmp.Write("dataset.yaml",
            DatasetText(kUrdfRobot, "    joint_names: [wrist_roll, gripper, elbow, shoulder_yaw, wrist_pitch, "
                                    "shoulder_pitch]\n    joints: [0.5, 0.04, 0.3, 0.1, 0.4, 0.2]\n"));
  auto d = ReadDataset(tmp.path());
  ASSERT_TRUE(d.ok()) << d.message();
  ASSERT_TRUE(d->robot.model.arm.is_urdf());
  ASSERT_EQ(d->robot.model.arm.num_joints(), 5);
  const Eigen::VectorXd& q = *d->observations[0].joints;
  EXPECT_EQ(q, (Eigen::VectorXd(5) << 0.1, 0.2, 0.3, 0.4, 0.5).finished());
  EXPECT_TRUE(UnknownDatasetKeys(tmp.path()).empty());
  // Written elsewhere: the URDF goes along, and reads back the same chain.
  TempDir out;
  ASSERT_TRUE(WriteDataset(*d, out.path()).ok());
  EXPECT_EQ(ReadFile(out.path() + "/robot.urdf"), CorridorUrdf());
  auto back = ReadDataset(out.path(), DatasetReadOptions{false});
  ASSERT_TRUE(back.ok()) << back.message();
  const Eigen::Matrix4d a = d->robot.model.arm.ArmFromHandMatrix<double>(q.data());
  const Eigen::Matrix4d b = back->robot.model.arm.ArmFromHandMatrix<double>(back->observations[0].joints->data());
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), kTight);
}

TEST(RobotContract, UrdfMisuseIsRefusedNamingTheKey) {
  struct Case {
    std::string robot, observation, expected;
  };
  const std::string ok_joints = "    joints: [0.1, 0.2, 0.3, 0.4, 0.5]\n";
  const std::vector<Case> cases = {
      {"  urdf: missing.urdf\n  base_link: arm_base\n  tip_link: hand\n", ok_joints,
       "robot.urdf: " },
      {"  urdf: robot.urdf\n  base_link: arm_base\n  tip_link: gripper\n", ok_joints,
       "robot.urdf: no link 'gripper' in the URDF"},
      {"  urdf: robot.urdf\n  tip_link: hand\n", ok_joints, "robot.base_link: missing required key"},
      {kUrdfRobot + "  arm_dh: [{a: 0, alpha: 0, d: 0, theta_offset: 0}]\n", ok_joints,
       "robot.arm_dh: give either arm_dh or urdf, not both"},
      {kUrdfRobot, "    joints: [0.1, 0.2, 0.3]\n",
       "observations[0].joints: expected 5 numbers (the URDF chain from arm_base to hand has 5 movable joints"},
      {kUrdfRobot, "    joint_names: [shoulder_yaw, shoulder_pitch, elbow, wrist_pitch]\n    joints: [0.1, 0.2, 0.3, 0.4]\n",
       "observations[0].joint_names: joint 'wrist_roll' of the URDF chain is missing"},
      {kUrdfRobot, "    joint_names: [a, a]\n    joints: [0.1, 0.2]\n", "observations[0].joint_names[1]: joint 'a' is named twice"},
      {kUrdfRobot, "    joint_names: [a, b, c, d, e]\n    joints: [0.1, 0.2]\n",
       "observations[0].joints: expected 5 numbers (as joint_names has), got 2"},
      {"  arm_dh: [{a: 0, alpha: 0, d: 0, theta_offset: 0}]\n", "    joint_names: [a]\n    joints: [0.1]\n",
       "observations[0].joint_names: joint_names need robot.urdf"},
  };
  for (const Case& c : cases) {
    TempDir tmp;
    tmp.Write("robot.urdf", CorridorUrdf());
    tmp.Write("dataset.yaml", DatasetText(c.robot, c.observation));
    auto d = ReadDataset(tmp.path());
    ASSERT_FALSE(d.ok()) << c.expected;
    EXPECT_NE(d.message().find(c.expected), std::string::npos) << d.message();
    EXPECT_NE(d.message().find("dataset.yaml: "), std::string::npos) << d.message();
  }
}

}  // namespace
}  // namespace activecal

// Robot pose files (estimation/dataset/pose_formats.h): every format, unit,
// angle order and file layout read back to the exact poses they were written
// from; rounded rotations repaired with one warning; each malformed file
// refused with its file, line and reason.
#include "estimation/dataset/pose_formats.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace activecal {
namespace {

namespace fs = std::filesystem;

// Numbers written with 17 significant digits read back exactly; a pose
// through its quaternion or matrix to rounding.
constexpr double kRoundTrip = 1e-14;
// A controller's pose rounded to 4 decimals is off by up to 5e-5 per entry.
constexpr double kRounded = 2e-4;

class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "activecal_poses_XXXXXX").string();
    EXPECT_NE(::mkdtemp(templ.data()), nullptr);
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string p = (fs::path(path_) / name).string();
    std::ofstream(p) << text;
    return p;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::vector<Rigid3d> RandomPoses(int n, uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Rigid3d> out;
  for (int i = 0; i < n; ++i) {
    out.push_back(Rigid3d::FromAngleAxis(Eigen::Vector3d(g(rng), g(rng), g(rng)),
                                         Eigen::Vector3d(0.5 * g(rng), 0.5 * g(rng), 0.5 * g(rng))));
  }
  return out;
}

std::string G(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// One pose in `format` (translation scaled by `scale`, angles in degrees
// when asked), separated by `sep`.
std::string Numbers(const Rigid3d& p, PoseFormat format, double scale = 1.0, bool degrees = false,
                    RpyOrder order = RpyOrder::kRollPitchYaw, const std::string& sep = " ") {
  std::vector<double> v;
  const Eigen::Vector3d t = p.translation * scale;
  const double a = degrees ? 180.0 / M_PI : 1.0;
  const Eigen::Quaterniond q = p.rotation;
  switch (format) {
    case PoseFormat::kMatrix4x4: {
      const Eigen::Matrix4d m = p.Matrix();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) v.push_back(c == 3 && r < 3 ? m(r, c) * scale : m(r, c));
      break;
    }
    case PoseFormat::kXyzQuatXyzw:
      v = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
      break;
    case PoseFormat::kXyzQuatWxyz:
      v = {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()};
      break;
    case PoseFormat::kXyzRotvec: {
      const Eigen::Vector3d w = p.AngleAxis() * a;
      v = {t.x(), t.y(), t.z(), w.x(), w.y(), w.z()};
      break;
    }
    case PoseFormat::kXyzRpy: {
      const Eigen::Vector3d e = RotationToAngles(p.RotationMatrix(), order) * a;
      v = {t.x(), t.y(), t.z(), e.x(), e.y(), e.z()};
      break;
    }
  }
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + G(v[i]);
  return s;
}

void ExpectSamePoses(const std::vector<Rigid3d>& expected, const std::vector<WrittenPose>& got, double tol) {
  ASSERT_EQ(expected.size(), got.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_LT((expected[i].translation - got[i].pose.translation).norm(), tol) << got[i].where;
    EXPECT_LT(RotationAngleBetween(expected[i].rotation, got[i].pose.rotation), tol) << got[i].where;
  }
}

PoseConvention Convention(PoseFormat f, double metres_per_unit = 1.0, bool degrees = false,
                          RpyOrder order = RpyOrder::kRollPitchYaw) {
  PoseConvention c;
  c.format = f;
  c.metres_per_unit = metres_per_unit;
  c.degrees = degrees;
  c.rpy_order = order;
  return c;
}

TEST(PoseFormats, EveryFormatOnePosePerLine) {
  const std::vector<Rigid3d> poses = RandomPoses(12);
  TempDir tmp;
  for (PoseFormat f : {PoseFormat::kMatrix4x4, PoseFormat::kXyzQuatXyzw, PoseFormat::kXyzQuatWxyz,
                       PoseFormat::kXyzRotvec, PoseFormat::kXyzRpy}) {
    std::string text = "# written by a test\n";
    for (const Rigid3d& p : poses) text += Numbers(p, f) + "\n";
    auto list = ReadPoseList(tmp.Write(std::string(PoseFormatName(f)) + ".txt", text), Convention(f));
    ASSERT_TRUE(list.ok()) << PoseFormatName(f) << ": " << list.message();
    EXPECT_NE(list->layout.find("one pose per line"), std::string::npos);
    ExpectSamePoses(poses, list->poses, kRoundTrip);
    EXPECT_TRUE(list->warnings.empty());
  }
}

TEST(PoseFormats, MillimetresDegreesAndAngleOrders) {
  const std::vector<Rigid3d> poses = RandomPoses(8, 2);
  TempDir tmp;
  for (RpyOrder order : {RpyOrder::kRollPitchYaw, RpyOrder::kYawPitchRoll, RpyOrder::kXyzIntrinsic}) {
    std::string text;
    for (const Rigid3d& p : poses) text += Numbers(p, PoseFormat::kXyzRpy, 1e3, true, order, ", ") + "\n";
    auto list = ReadPoseList(tmp.Write("rpy.csv", text), Convention(PoseFormat::kXyzRpy, 1e-3, true, order));
    ASSERT_TRUE(list.ok()) << list.message();
    ExpectSamePoses(poses, list->poses, 1e-12);
  }
  std::string text;
  for (const Rigid3d& p : poses) text += Numbers(p, PoseFormat::kXyzRotvec, 1e3, true) + "\n";
  auto list = ReadPoseList(tmp.Write("rotvec.txt", text), Convention(PoseFormat::kXyzRotvec, 1e-3, true));
  ASSERT_TRUE(list.ok()) << list.message();
  ExpectSamePoses(poses, list->poses, 1e-12);
}

// KUKA's A B C is yaw, pitch, roll of the same rotation as ROS's r p y.
TEST(PoseFormats, AngleOrdersAgreeOnKnownRotations) {
  const Eigen::Vector3d rpy(0.1, -0.2, 0.3);
  const Eigen::Matrix3d r = RotationFromAngles(rpy, RpyOrder::kRollPitchYaw);
  EXPECT_LT((RotationFromAngles(Eigen::Vector3d(0.3, -0.2, 0.1), RpyOrder::kYawPitchRoll) - r).norm(), 1e-15);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_LT((r - expected).norm(), 1e-15);
  const Eigen::Matrix3d staubli = (Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  EXPECT_LT((RotationFromAngles(rpy, RpyOrder::kXyzIntrinsic) - staubli).norm(), 1e-15);
}

// Tabb's robot_cali.txt: the count, then 4x4 matrices over four lines each.
TEST(PoseFormats, NumbersInARowAfterTheirCount) {
  const std::vector<Rigid3d> poses = RandomPoses(5, 3);
  std::string text = "5\n";
  for (const Rigid3d& p : poses) {
    const Eigen::Matrix4d m = p.Matrix();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) text += G(c == 3 && r < 3 ? 1e3 * m(r, c) : m(r, c)) + " ";
      text += "\n";
    }
    text += "\n";
  }
  TempDir tmp;
  auto list = ReadPoseList(tmp.Write("robot_cali.txt", text), Convention(PoseFormat::kMatrix4x4, 1e-3));
  ASSERT_TRUE(list.ok()) << list.message();
  EXPECT_NE(list->layout.find("after their count"), std::string::npos);
  ExpectSamePoses(poses, list->poses, 1e-12);
}

TEST(PoseFormats, HeaderAndIndexColumn) {
  const std::vector<Rigid3d> poses = RandomPoses(6, 4);
  std::string text = "t,x,y,z,qx,qy,qz,qw\n";
  for (size_t i = 0; i < poses.size(); ++i) text += G(0.5 * i) + "," + Numbers(poses[i], PoseFormat::kXyzQuatXyzw, 1, false, {}, ",") + "\n";
  TempDir tmp;
  const std::string path = tmp.Write("log.csv", text);
  auto list = ReadPoseList(path, Convention(PoseFormat::kXyzQuatXyzw));
  ASSERT_TRUE(list.ok()) << list.message();
  ExpectSamePoses(poses, list->poses, kRoundTrip);
  ASSERT_EQ(list->warnings.size(), 1u);
  EXPECT_NE(list->warnings[0].find("index or time stamp"), std::string::npos);
  // The header names w last: reading it as wxyz is refused, naming the fix.
  auto wrong = ReadPoseList(path, Convention(PoseFormat::kXyzQuatWxyz));
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("give --pose_format=xyz_quat_xyzw"), std::string::npos) << wrong.message();
}

// A controller's poses rounded to 4 decimals: re-orthonormalised, one warning
// for the file.
TEST(PoseFormats, RoundedRotationsAreRepairedWithOneWarning) {
  const std::vector<Rigid3d> poses = RandomPoses(10, 5);
  std::string text;
  for (const Rigid3d& p : poses) {
    const Eigen::Matrix4d m = p.Matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%.4f ", m(r, c));
        text += buf;
      }
    text += "\n";
  }
  TempDir tmp;
  auto list = ReadPoseList(tmp.Write("rounded.txt", text), Convention(PoseFormat::kMatrix4x4));
  ASSERT_TRUE(list.ok()) << list.message();
  ExpectSamePoses(poses, list->poses, kRounded);
  ASSERT_EQ(list->warnings.size(), 1u);
  EXPECT_NE(list->warnings[0].find("re-orthonormalised"), std::string::npos) << list->warnings[0];
  for (const WrittenPose& p : list->poses) EXPECT_LT(OrthonormalityError(p.pose.RotationMatrix()), 1e-12);
}

TEST(PoseFormats, OpenCvFileStorageList) {
  const std::vector<Rigid3d> poses = RandomPoses(4, 6);
  TempDir tmp;
  const std::string path = (fs::path(tmp.path()) / "poses.yml").string();
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "poses" << "[";
    for (const Rigid3d& p : poses) {
      cv::Mat m(4, 4, CV_64F);
      const Eigen::Matrix4d e = p.Matrix();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m.at<double>(r, c) = e(r, c);
      fs << m;
    }
    fs << "]";
  }
  PoseConvention c;  // matrices need no format
  auto list = ReadPoseList(path, c);
  ASSERT_TRUE(list.ok()) << list.message();
  EXPECT_EQ(list->layout, "OpenCV FileStorage matrices");
  ExpectSamePoses(poses, list->poses, kRoundTrip);
}

// A FileStorage file nested 100,000 deep (1.3 MB of "[") is refused before
// OpenCV's recursive parser sees it (it ran out of stack), naming the file;
// so is the XML form.
TEST(PoseFormats, FileStorageNestedTooDeepIsRefused) {
  TempDir tmp;
  for (const bool xml : {false, true}) {
    const std::string path = (fs::path(tmp.path()) / (xml ? "deep.xml" : "deep.yml")).string();
    std::string text = xml ? "<?xml version=\"1.0\"?>\n<opencv_storage>\n" : "%YAML:1.0\npose: ";
    for (int i = 0; i < 100000; ++i) text += xml ? "<a>" : "[";
    {
      std::ofstream out(path);
      out << text << "\n";
    }
    auto list = ReadPoseList(path, PoseConvention());
    ASSERT_FALSE(list.ok());
    EXPECT_NE(list.message().find(path + ": nested deeper than 256 levels"), std::string::npos) << list.message();
  }
}

// What pose_file_fuzzer found in OpenCV's FileStorage, refused as a Status:
// a matrix declaring 4 x 10^8 (>> allocated it), a malformed one its parser
// answered with std::length_error (uncaught: abort), and a NUL byte in XML
// (a null dereference in OpenCV's XML parser).
TEST(PoseFormats, FileStorageTrapsAreStatuses) {
  TempDir tmp;
  const auto read = [&](const std::string& name, const std::string& text) {
    const std::string path = (fs::path(tmp.path()) / name).string();
    {
      std::ofstream out(path, std::ios::binary);
      out << text;
    }
    return ReadPoseList(path, PoseConvention());
  };
  auto huge = read("huge.yml", "%YAML:1.0\nposes:\n  - !!opencv-matrix\n    rows: 4\n    cols: 100000000\n"
                               "    dt: d\n    data: [1., 0., 0., 0.3]\n");
  EXPECT_FALSE(huge.ok());
  auto malformed = read("bad.yml", "%YAML:1.0\nposes:\n  - !!opencv-matrix\n    rows: 4\n    cols: 4\n    dt: d\n"
                                   "    :tada [1., 0., 0., 0.3, 0., 1,. 0., 0., 0., 0., 1., 0.5, 0.,0. ,.,0  1.]\n");
  EXPECT_FALSE(malformed.ok());
  auto nul = read("nul.xml", std::string("<?xml version=\"1.0\"?>\n<opencv_storage>\0</opencv_storage>\n", 57));
  ASSERT_FALSE(nul.ok());
  EXPECT_NE(nul.message().find("NUL byte"), std::string::npos) << nul.message();
}

// easy_handeye2's samples: the robot transforms, their direction and the
// setup from the calibration type, the frames' names.
TEST(PoseFormats, EasyHandeyeSamples) {
  const std::vector<Rigid3d> poses = RandomPoses(3, 7);
  std::string text =
      "parameters:\n  name: demo\n  calibration_type: eye_on_base\n  robot_base_frame: base_link\n"
      "  robot_effector_frame: tool0\n  tracking_base_frame: camera_color_optical_frame\n"
      "  tracking_marker_frame: board\nsamples:\n";
  for (const Rigid3d& p : poses) {
    const Eigen::Quaterniond q = p.rotation;
    text += "- robot:\n    translation: {x: " + G(p.translation.x()) + ", y: " + G(p.translation.y()) +
            ", z: " + G(p.translation.z()) + "}\n    rotation: {x: " + G(q.x()) + ", y: " + G(q.y()) +
            ", z: " + G(q.z()) + ", w: " + G(q.w()) +
            "}\n  tracking:\n    translation: {x: 0, y: 0, z: 1}\n    rotation: {x: 0, y: 0, z: 0, w: 1}\n";
  }
  TempDir tmp;
  auto list = ReadPoseList(tmp.Write("demo.samples", text), PoseConvention());
  ASSERT_TRUE(list.ok()) << list.message();
  ExpectSamePoses(poses, list->poses, kRoundTrip);
  ASSERT_TRUE(list->facts.setup && list->facts.direction && list->facts.frames);
  EXPECT_EQ(*list->facts.setup, HandEyeSetup::kEyeToHand);
  EXPECT_EQ(*list->facts.direction, PoseDirection::kHandFromBase);
  EXPECT_EQ(list->facts.frames->camera, "camera_color_optical_frame");
  EXPECT_EQ(list->facts.frames->landmark, "board");
}

// One pose per file, in the forms tools write.
TEST(PoseFormats, OnePosePerFileForms) {
  const Rigid3d p = RandomPoses(1, 8).front();
  const Eigen::Quaterniond q = p.rotation;
  const Eigen::Vector3d& t = p.translation;
  const Eigen::Vector3d w = p.AngleAxis();
  TempDir tmp;
  const std::vector<std::pair<std::string, std::string>> files = {
      // ros-industrial's poses/N.yaml, keys in any order.
      {"ri.yaml", "qz: " + G(q.z()) + "\nx: " + G(t.x()) + "\nqw: " + G(q.w()) + "\ny: " + G(t.y()) + "\nqx: " +
                      G(q.x()) + "\nz: " + G(t.z()) + "\nqy: " + G(q.y()) + "\n"},
      // geometry_msgs/Pose.
      {"pose.yaml", "position: {x: " + G(t.x()) + ", y: " + G(t.y()) + ", z: " + G(t.z()) + "}\norientation: {x: " +
                        G(q.x()) + ", y: " + G(q.y()) + ", z: " + G(q.z()) + ", w: " + G(q.w()) + "}\n"},
      // ViSP's vpPoseVector.
      {"visp.yaml", "rows: 6\ncols: 1\ndata:\n  - [" + G(t.x()) + "]\n  - [" + G(t.y()) + "]\n  - [" + G(t.z()) +
                        "]\n  - [" + G(w.x()) + "]\n  - [" + G(w.y()) + "]\n  - [" + G(w.z()) + "]\n"},
      // Plain numbers.
      {"plain.txt", Numbers(p, PoseFormat::kXyzRotvec) + "\n"},
  };
  for (const auto& [name, text] : files) {
    std::string warning;
    auto pose = ReadPoseFile(tmp.Write(name, text), Convention(PoseFormat::kXyzRotvec), &warning);
    ASSERT_TRUE(pose.ok()) << name << ": " << pose.message();
    EXPECT_LT((pose->pose.translation - t).norm(), kRoundTrip) << name;
    EXPECT_LT(RotationAngleBetween(pose->pose.rotation, p.rotation), kRoundTrip) << name;
  }
}

TEST(PoseFormats, TransposedRotationsWhenAskedFor) {
  const std::vector<Rigid3d> poses = RandomPoses(3, 9);
  std::string text;
  for (const Rigid3d& p : poses) {
    const Rigid3d written(Eigen::Matrix3d(p.RotationMatrix().transpose()), p.translation);
    text += Numbers(written, PoseFormat::kMatrix4x4) + "\n";
  }
  TempDir tmp;
  PoseConvention c = Convention(PoseFormat::kMatrix4x4);
  c.transpose_rotations = true;
  auto list = ReadPoseList(tmp.Write("t.txt", text), c);
  ASSERT_TRUE(list.ok()) << list.message();
  ExpectSamePoses(poses, list->poses, kRoundTrip);
}

// Each malformed file: one message with the file, the line and the reason.
TEST(PoseFormats, MalformedFilesAreRefusedWithTheirLine) {
  TempDir tmp;
  const Rigid3d p = RandomPoses(1, 10).front();
  struct Case {
    std::string name, text;
    PoseConvention convention;
    std::string expected;
  };
  const std::string good = Numbers(p, PoseFormat::kXyzQuatXyzw);
  Eigen::Matrix4d transposed = p.Matrix().transpose();
  std::string column_major;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) column_major += G(transposed(r, c)) + " ";
  const std::vector<Case> cases = {
      {"short.txt", good + "\n0 1 2 3 4 5\n" + good + "\n", Convention(PoseFormat::kXyzQuatXyzw),
       "short.txt:2: expected 7 numbers per pose (x y z qx qy qz qw, --pose_format=xyz_quat_xyzw), got 6"},
      {"word.txt", good + "\n" + good + " oops\n", Convention(PoseFormat::kXyzQuatXyzw),
       "word.txt:2: 'oops' is not a finite number"},
      {"nan.txt", "0 0 0 0 0 0 nan\n", Convention(PoseFormat::kXyzQuatXyzw), "nan.txt:1: 'nan' is not a finite number"},
      {"norm.txt", "0 0 0 0.5 0.5 0.5 0.9\n", Convention(PoseFormat::kXyzQuatXyzw),
       "norm.txt:1: quaternion norm 1.25 is not 1"},
      {"colmajor.txt", column_major + "\n", Convention(PoseFormat::kMatrix4x4),
       "the matrix is written column by column"},
      {"notrot.txt", "1 0 0 0 0 2 0 0 0 0 1 0 0 0 0 1\n", Convention(PoseFormat::kMatrix4x4),
       "rotation not orthonormal to 1e-3"},
      {"noformat.txt", good + "\n", PoseConvention(), "give --pose_format"},
      {"empty.txt", "\n\n", Convention(PoseFormat::kXyzQuatXyzw), "file is empty"},
  };
  for (const Case& c : cases) {
    auto list = ReadPoseList(tmp.Write(c.name, c.text), c.convention);
    ASSERT_FALSE(list.ok()) << c.name;
    EXPECT_NE(list.message().find(c.expected), std::string::npos) << c.name << ": " << list.message();
    EXPECT_NE(list.message().find(c.name), std::string::npos) << c.name << ": " << list.message();
  }
  auto folder = ReadPoseList(tmp.path(), Convention(PoseFormat::kXyzQuatXyzw));
  ASSERT_FALSE(folder.ok());
  EXPECT_NE(folder.message().find("is a folder"), std::string::npos) << folder.message();
}

TEST(PoseFormats, NamesParseAndRefuse) {
  EXPECT_EQ(*ParsePoseFormat("xyz_quat_wxyz"), PoseFormat::kXyzQuatWxyz);
  EXPECT_FALSE(ParsePoseFormat("xyz_quat").ok());
  EXPECT_NE(ParsePoseFormat("quat").message().find("known: matrix4x4"), std::string::npos);
  EXPECT_EQ(*ParsePoseDirection("hand_from_base"), PoseDirection::kHandFromBase);
  EXPECT_FALSE(ParsePoseDirection("base_to_hand").ok());
  EXPECT_EQ(*ParseHandEyeSetup("eye_to_hand"), HandEyeSetup::kEyeToHand);
  EXPECT_FALSE(ParseHandEyeSetup("eye_on_base").ok());
  EXPECT_EQ(*ParseRpyOrder("ypr"), RpyOrder::kYawPitchRoll);
}

// Files as robots' own tools write them, read with no conversion script.
// One JSON per image with the pose as a row-major 4 x 4 under its own key
// beside a position and a quaternion: the one matrix key found, or named.
TEST(PoseFormats, PerImageJsonWithThePoseUnderAKey) {
  TempDir tmp;
  std::string w;
  const Rigid3d p = RandomPoses(1, 21).front();
  const Eigen::Matrix4d m = p.Matrix();
  std::string rows = "[";
  for (int r = 0; r < 4; ++r) {
    rows += std::string(r ? ", " : "") + "[";
    for (int c = 0; c < 4; ++c) rows += (c ? ", " : "") + G(m(r, c));
    rows += "]";
  }
  rows += "]";
  const Eigen::Quaterniond q = p.rotation;
  const std::string json = "{\"image\": \"img_003.png\", \"T_ee2base\": " + rows + ", \"ee_position\": [" +
                           G(p.translation.x()) + ", " + G(p.translation.y()) + ", " + G(p.translation.z()) +
                           "], \"ee_orientation\": [" + G(q.x()) + ", " + G(q.y()) + ", " + G(q.z()) + ", " +
                           G(q.w()) + "]}";
  const std::string path = tmp.Write("img_003.json", json);
  auto found = ReadPoseFile(path, PoseConvention(), &w);
  ASSERT_TRUE(found.ok()) << found.message();
  ExpectSamePoses({p}, {*found}, kRoundTrip);
  PoseConvention keyed;
  keyed.key = "T_ee2base";
  auto named = ReadPoseFile(path, keyed, &w);
  ASSERT_TRUE(named.ok()) << named.message();
  ExpectSamePoses({p}, {*named}, kRoundTrip);
  // The position and quaternion lists, when the format names the order.
  auto lists = ReadPoseFile(tmp.Write("lists.json", "{\"ee_position\": [" + G(p.translation.x()) + ", " +
                                                        G(p.translation.y()) + ", " + G(p.translation.z()) +
                                                        "], \"ee_orientation\": [" + G(q.x()) + ", " + G(q.y()) +
                                                        ", " + G(q.z()) + ", " + G(q.w()) + "]}"),
                            Convention(PoseFormat::kXyzQuatXyzw), &w);
  ASSERT_TRUE(lists.ok()) << lists.message();
  ExpectSamePoses({p}, {*lists}, kRoundTrip);
  auto unordered = ReadPoseFile(tmp.path() + "/lists.json", PoseConvention(), &w);
  ASSERT_FALSE(unordered.ok());
  EXPECT_NE(unordered.message().find("xyz_quat_xyzw or xyz_quat_wxyz"), std::string::npos) << unordered.message();
  keyed.key = "T_base2ee";
  auto missing = ReadPoseFile(path, keyed, &w);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("no key 'T_base2ee' (--pose_key; keys here: image, T_ee2base, ee_position"),
            std::string::npos)
      << missing.message();
  auto two = ReadPoseFile(tmp.Write("two.json", "{\"A\": " + rows + ", \"B\": " + rows + "}"), PoseConvention(),
                          &w);
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.message().find("2 keys hold a 4 x 4 matrix (A, B): name the robot's pose with --pose_key"),
            std::string::npos)
      << two.message();
}

// libfranka's data.json: O_T_EE as 16 numbers column by column beside the
// joints; refused with the flag that reads it, then read with it.
TEST(PoseFormats, ColumnMajorMatrixWithItsFlag) {
  TempDir tmp;
  std::string w;
  const Rigid3d p = RandomPoses(1, 22).front();
  const Eigen::Matrix4d m = p.Matrix();
  std::string by_column;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) by_column += std::string(by_column.empty() ? "" : ", ") + G(m(r, c));
  const std::string path = tmp.Write("data.json", "{\"O_T_EE\": [" + by_column +
                                                      "], \"joint_pose\": [0.1, -0.7, 0.0, -2.3, 0.0, 1.6, 0.8]}");
  auto refused = ReadPoseFile(path, PoseConvention(), &w);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("--matrix_order=column_major"), std::string::npos) << refused.message();
  PoseConvention column;
  column.column_major = true;
  auto read = ReadPoseFile(path, column, &w);
  ASSERT_TRUE(read.ok()) << read.message();
  ExpectSamePoses({p}, {*read}, kRoundTrip);
}

// A FileStorage list that states its own rotation kind and units: read as
// it says; a contradicting flag, a count that disagrees and an unknown unit
// refused by key.
TEST(PoseFormats, FileStorageListStatingItsConventions) {
  TempDir tmp;
  const std::vector<Rigid3d> poses = RandomPoses(3, 23);
  std::string text = "%YAML:1.0\n---\nnum_of_poses: 3\nrot_type: \"rotation vector\"\ndistance_unit: mm\n"
                     "angle_unit: radian\n";
  for (int i = 0; i < 3; ++i) {
    text += "pose" + std::to_string(i + 1) + ": [ " + Numbers(poses[i], PoseFormat::kXyzRotvec, 1000.0, false,
                                                             RpyOrder::kRollPitchYaw, ", ") + " ]\n";
  }
  const std::string path = tmp.Write("robot_poses.yml", text);
  auto list = ReadPoseList(path, PoseConvention());
  ASSERT_TRUE(list.ok()) << list.message();
  ExpectSamePoses(poses, list->poses, 1e-12);
  EXPECT_NE(list->layout.find("as the file states (rot_type: rotation vector, distance_unit: mm"), std::string::npos)
      << list->layout;
  PoseConvention metres;
  metres.units_stated = true;
  auto contradicted = ReadPoseList(path, metres);
  ASSERT_FALSE(contradicted.ok());
  EXPECT_NE(contradicted.message().find("distance_unit: the file says 'mm', --pose_units says otherwise"),
            std::string::npos)
      << contradicted.message();
  std::string miscounted = text;
  miscounted.replace(miscounted.find("num_of_poses: 3"), 15, "num_of_poses: 4");
  auto count = ReadPoseList(tmp.Write("count.yml", miscounted), PoseConvention());
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.message().find("num_of_poses says 4, the file has 3"), std::string::npos) << count.message();
  std::string furlongs = text;
  furlongs.replace(furlongs.find("distance_unit: mm"), 17, "distance_unit: in");
  auto unit = ReadPoseList(tmp.Write("unit.yml", furlongs), PoseConvention());
  ASSERT_FALSE(unit.ok());
  EXPECT_NE(unit.message().find("distance_unit: 'in' is not a unit read here"), std::string::npos) << unit.message();
  // The numbers in natural order of their key (pose10 after pose9).
  std::string ten = "rot_type: quaternion wxyz\n";
  const std::vector<Rigid3d> many = RandomPoses(11, 24);
  for (int i = 10; i >= 0; --i)
    ten += "pose" + std::to_string(i + 1) + ": [" + Numbers(many[i], PoseFormat::kXyzQuatWxyz, 1.0, false,
                                                            RpyOrder::kRollPitchYaw, ", ") + "]\n";
  auto ordered = ReadPoseList(tmp.Write("ten.yaml", ten), PoseConvention());
  ASSERT_TRUE(ordered.ok()) << ordered.message();
  ExpectSamePoses(many, ordered->poses, kRoundTrip);
}

}  // namespace
}  // namespace activecal

// The dataset contract reader and writer (estimation/dataset/dataset_io.h,
// datasets/FORMAT.md): exact round trips, then one test per bad input, each
// asserting that the message names the file, the key path and the reason.
#include "estimation/dataset/dataset_io.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace activecal {
namespace {

namespace fs = std::filesystem;

// Rotations are stored as quaternions but written as matrices, so a round
// trip changes them by rounding only.
constexpr double kRotationRoundTripTol = 1e-15;

// A fresh temporary folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "activecal_io_XXXXXX").string();
    char* made = ::mkdtemp(templ.data());
    EXPECT_NE(made, nullptr);
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string Sub(const std::string& name) const { return (fs::path(path_) / name).string(); }

 private:
  std::string path_;
};

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Rigid3d RandomPose(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(n(*rng), n(*rng), n(*rng));
  const Eigen::Vector3d t(n(*rng), n(*rng), n(*rng));
  return Rigid3d::FromAngleAxis(w, t);
}

// A dataset that sets every field the contract has, with awkward numbers
// (many digits, tiny and huge magnitudes, negative zero).
Dataset MakeDataset(BaseType base = BaseType::kPlanar) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Dataset d;
  d.name = "round trip: \"quoted\" name";
  d.camera.width = 640;
  d.camera.height = 480;
  d.camera.has_pixel_pitch = true;
  d.camera.num_distortion = 5;
  Camera& c = d.camera.camera;
  c.width = 640;
  c.height = 480;
  c.pixel_pitch_x = 9.9e-6;
  c.pixel_pitch_y = 1.0 / 101000.0;
  c.focal_length = 0.008 + 1e-13;
  c.scale_x = 1.0 / 3.0;
  c.cx = 320.123456789012345;
  c.cy = 239.9;
  c.distortion = {-0.1234567890123, 0.01, 1e-300, -0.0, 2.5e-7};
  d.landmark.world_from_landmark = RandomPose(&rng);
  for (int i = 0; i < 8; ++i) d.landmark.points.emplace_back(u(rng), u(rng), 0.1 * u(rng));
  d.landmark.segments = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 7}};
  Circle3d circle;
  circle.center = Eigen::Vector3d(0.2, -0.1, 0.0);
  circle.normal = Eigen::Vector3d(0.0, 0.6, 0.8);
  circle.radius = 0.025;
  d.landmark.circles = {circle};
  Sphere3d sphere;
  sphere.center = Eigen::Vector3d(u(rng), u(rng), u(rng));
  sphere.radius = 0.04;
  d.landmark.spheres = {sphere};
  RobotModel& robot = d.robot.model;
  robot.base = base;
  robot.base_from_arm = RandomPose(&rng);
  std::vector<DhJoint> joints(5);
  for (size_t i = 0; i < joints.size(); ++i) {
    joints[i].a = u(rng);
    joints[i].alpha = M_PI / 2 * u(rng);
    joints[i].d = u(rng);
    joints[i].theta_offset = u(rng);
  }
  joints[1].min_angle = -2.0;
  joints[1].max_angle = 2.5;
  robot.arm = DhArm(joints);
  robot.hand_from_camera = RandomPose(&rng);
  for (int k = 0; k < 3; ++k) {
    Station s;
    if (base == BaseType::kPlanar && k != 1) s.odometry = Pose2d{u(rng), u(rng), u(rng)};
    if (base == BaseType::kSpatial && k != 1) s.world_from_base = RandomPose(&rng);
    d.stations.push_back(s);
  }
  for (int i = 0; i < 4; ++i) {
    Observation o;
    o.station = i % 3;
    if (i == 2) {
      o.base_from_hand = RandomPose(&rng);
    } else {
      Eigen::VectorXd q(5);
      for (int j = 0; j < 5; ++j) q[j] = u(rng);
      o.joints = q;
    }
    if (i == 0) o.image = "images/000.png";
    for (int p = 0; p < 4; ++p) o.points.push_back({p + i % 2, Eigen::Vector2d(320 + 300 * u(rng), 240 + 200 * u(rng))});
    o.segments.push_back({4, Eigen::Vector2d(1.5, 2.25), Eigen::Vector2d(600.125, 400.0625)});
    if (i != 3) {
      ConicObservation conic;
      conic.kind = (i == 1) ? ConicObservation::Kind::kSphere : ConicObservation::Kind::kCircle;
      conic.id = 0;
      for (int e = 0; e < 6; ++e) {
        conic.edge.emplace_back(100 + 10 * std::cos(e), 100 + 7 * std::sin(e));
      }
      o.conics.push_back(conic);
    }
    d.observations.push_back(o);
  }
  return d;
}

void ExpectPoseEq(const Rigid3d& a, const Rigid3d& b, const std::string& what) {
  EXPECT_LE((a.RotationMatrix() - b.RotationMatrix()).cwiseAbs().maxCoeff(), kRotationRoundTripTol)
      << what;
  EXPECT_EQ(a.translation, b.translation) << what;
}

void ExpectDatasetsEqual(const Dataset& a, const Dataset& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.camera.width, b.camera.width);
  EXPECT_EQ(a.camera.height, b.camera.height);
  EXPECT_EQ(a.camera.has_pixel_pitch, b.camera.has_pixel_pitch);
  EXPECT_EQ(a.camera.num_distortion, b.camera.num_distortion);
  const Camera& ca = a.camera.camera;
  const Camera& cb = b.camera.camera;
  EXPECT_EQ(ca.width, cb.width);
  EXPECT_EQ(ca.height, cb.height);
  EXPECT_EQ(ca.pixel_pitch_x, cb.pixel_pitch_x);
  EXPECT_EQ(ca.pixel_pitch_y, cb.pixel_pitch_y);
  EXPECT_EQ(ca.focal_length, cb.focal_length);
  EXPECT_EQ(ca.scale_x, cb.scale_x);
  EXPECT_EQ(ca.cx, cb.cx);
  EXPECT_EQ(ca.cy, cb.cy);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(ca.distortion[i], cb.distortion[i]) << i;
    EXPECT_EQ(std::signbit(ca.distortion[i]), std::signbit(cb.distortion[i])) << i;
  }
  ExpectPoseEq(a.landmark.world_from_landmark, b.landmark.world_from_landmark, "world_from_landmark");
  ASSERT_EQ(a.landmark.points.size(), b.landmark.points.size());
  for (size_t i = 0; i < a.landmark.points.size(); ++i) EXPECT_EQ(a.landmark.points[i], b.landmark.points[i]);
  EXPECT_EQ(a.landmark.segments, b.landmark.segments);
  ASSERT_EQ(a.landmark.circles.size(), b.landmark.circles.size());
  for (size_t i = 0; i < a.landmark.circles.size(); ++i) {
    EXPECT_EQ(a.landmark.circles[i].center, b.landmark.circles[i].center);
    EXPECT_EQ(a.landmark.circles[i].normal, b.landmark.circles[i].normal);
    EXPECT_EQ(a.landmark.circles[i].radius, b.landmark.circles[i].radius);
  }
  ASSERT_EQ(a.landmark.spheres.size(), b.landmark.spheres.size());
  for (size_t i = 0; i < a.landmark.spheres.size(); ++i) {
    EXPECT_EQ(a.landmark.spheres[i].center, b.landmark.spheres[i].center);
    EXPECT_EQ(a.landmark.spheres[i].radius, b.landmark.spheres[i].radius);
  }
  const RobotModel& ra = a.robot.model;
  const RobotModel& rb = b.robot.model;
  EXPECT_EQ(ra.base, rb.base);
  ExpectPoseEq(ra.base_from_arm, rb.base_from_arm, "base_from_arm");
  ExpectPoseEq(ra.hand_from_camera, rb.hand_from_camera, "hand_from_camera");
  ASSERT_EQ(ra.arm.num_joints(), rb.arm.num_joints());
  for (int i = 0; i < ra.arm.num_joints(); ++i) {
    const DhJoint& ja = ra.arm.joints()[i];
    const DhJoint& jb = rb.arm.joints()[i];
    EXPECT_EQ(ja.a, jb.a);
    EXPECT_EQ(ja.alpha, jb.alpha);
    EXPECT_EQ(ja.d, jb.d);
    EXPECT_EQ(ja.theta_offset, jb.theta_offset);
    EXPECT_EQ(ja.HasLimits(), jb.HasLimits());
    if (ja.HasLimits()) {
      EXPECT_EQ(ja.min_angle, jb.min_angle);
      EXPECT_EQ(ja.max_angle, jb.max_angle);
    }
  }
  ASSERT_EQ(a.stations.size(), b.stations.size());
  for (size_t k = 0; k < a.stations.size(); ++k) {
    ASSERT_EQ(a.stations[k].odometry.has_value(), b.stations[k].odometry.has_value());
    if (a.stations[k].odometry) {
      EXPECT_EQ(a.stations[k].odometry->x, b.stations[k].odometry->x);
      EXPECT_EQ(a.stations[k].odometry->y, b.stations[k].odometry->y);
      EXPECT_EQ(a.stations[k].odometry->theta, b.stations[k].odometry->theta);
    }
    ASSERT_EQ(a.stations[k].world_from_base.has_value(), b.stations[k].world_from_base.has_value());
    if (a.stations[k].world_from_base) {
      ExpectPoseEq(*a.stations[k].world_from_base, *b.stations[k].world_from_base, "world_from_base");
    }
  }
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (size_t i = 0; i < a.observations.size(); ++i) {
    const Observation& oa = a.observations[i];
    const Observation& ob = b.observations[i];
    EXPECT_EQ(oa.station, ob.station);
    ASSERT_EQ(oa.joints.has_value(), ob.joints.has_value());
    if (oa.joints) {
      EXPECT_EQ(*oa.joints, *ob.joints);
    }
    ASSERT_EQ(oa.base_from_hand.has_value(), ob.base_from_hand.has_value());
    if (oa.base_from_hand) ExpectPoseEq(*oa.base_from_hand, *ob.base_from_hand, "base_from_hand");
    EXPECT_EQ(oa.image, ob.image);
    ASSERT_EQ(oa.points.size(), ob.points.size());
    for (size_t j = 0; j < oa.points.size(); ++j) {
      EXPECT_EQ(oa.points[j].id, ob.points[j].id);
      EXPECT_EQ(oa.points[j].uv, ob.points[j].uv);
    }
    ASSERT_EQ(oa.segments.size(), ob.segments.size());
    for (size_t j = 0; j < oa.segments.size(); ++j) {
      EXPECT_EQ(oa.segments[j].id, ob.segments[j].id);
      EXPECT_EQ(oa.segments[j].uv1, ob.segments[j].uv1);
      EXPECT_EQ(oa.segments[j].uv2, ob.segments[j].uv2);
    }
    ASSERT_EQ(oa.conics.size(), ob.conics.size());
    for (size_t j = 0; j < oa.conics.size(); ++j) {
      EXPECT_EQ(oa.conics[j].kind, ob.conics[j].kind);
      EXPECT_EQ(oa.conics[j].id, ob.conics[j].id);
      ASSERT_EQ(oa.conics[j].edge.size(), ob.conics[j].edge.size());
      for (size_t e = 0; e < oa.conics[j].edge.size(); ++e) {
        EXPECT_EQ(oa.conics[j].edge[e], ob.conics[j].edge[e]);
      }
    }
  }
}

GroundTruth MakeGroundTruth(const Dataset& d) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GroundTruth t;
  t.base = d.robot.model.base;
  t.camera = d.camera.camera;
  t.camera.focal_length = 0.0081234567890123;
  t.camera.distortion = {-0.2, 0.05, 0.0, 0.0, 0.0};
  t.num_distortion = 2;
  t.hand_from_camera = RandomPose(&rng);
  for (size_t k = 0; k < d.stations.size(); ++k) {
    if (t.base == BaseType::kPlanar) {
      t.planar_stations.push_back(Pose2d{u(rng), u(rng), u(rng)});
    } else {
      t.spatial_stations.push_back(RandomPose(&rng));
    }
  }
  return t;
}

// Writes the dataset with its image so that check_images passes.
void WriteWithImage(const Dataset& d, const std::string& dir) {
  ASSERT_TRUE(WriteDataset(d, dir).ok());
  fs::create_directories(fs::path(dir) / "images");
  WriteText((fs::path(dir) / "images" / "000.png").string(), "not decoded by the reader");
}

void WriteImage(const std::string& dir) {
  fs::create_directories(fs::path(dir) / "images");
  WriteText((fs::path(dir) / "images" / "000.png").string(), "not decoded by the reader");
}

// The text WriteDataset writes for d (the bad-input cases edit it; writing
// it once keeps the suite free of a hundred fsyncs).
std::string ValidText(const Dataset& d) {
  static std::map<BaseType, std::string> cache;
  auto it = cache.find(d.robot.model.base);
  if (it == cache.end()) {
    TempDir tmp;
    EXPECT_TRUE(WriteDataset(d, tmp.path()).ok());
    it = cache.emplace(d.robot.model.base, ReadAll(tmp.Sub("dataset.yaml"))).first;
  }
  return it->second;
}

TEST(DatasetIo, RoundTripIsExact) {
  for (BaseType base : {BaseType::kPlanar, BaseType::kSpatial}) {
    TempDir tmp;
    const Dataset d = MakeDataset(base);
    WriteWithImage(d, tmp.path());
    const StatusOr<Dataset> back = ReadDataset(tmp.path());
    ASSERT_TRUE(back.ok()) << back.message();
    ExpectDatasetsEqual(d, *back);
  }
}

TEST(DatasetIo, WriteIsDeterministic) {
  TempDir a, b;
  const Dataset d = MakeDataset();
  ASSERT_TRUE(WriteDataset(d, a.path()).ok());
  ASSERT_TRUE(WriteDataset(d, b.path()).ok());
  EXPECT_EQ(ReadAll(a.Sub("dataset.yaml")), ReadAll(b.Sub("dataset.yaml")));
  const GroundTruth t = MakeGroundTruth(d);
  ASSERT_TRUE(WriteGroundTruth(t, a.path()).ok());
  ASSERT_TRUE(WriteGroundTruth(t, b.path()).ok());
  EXPECT_EQ(ReadAll(a.Sub("ground_truth.yaml")), ReadAll(b.Sub("ground_truth.yaml")));
  // No temporary files left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(a.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 2);
}

TEST(DatasetIo, WritesReadableFlowStyle) {
  TempDir tmp;
  ASSERT_TRUE(WriteDataset(MakeDataset(), tmp.path()).ok());
  const std::string text = ReadAll(tmp.Sub("dataset.yaml"));
  EXPECT_NE(text.find("format: activecal-dataset/1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("image_size: [640, 480]"), std::string::npos) << text;
  EXPECT_NE(text.find("pixel_pitch: [9.9e-06, "), std::string::npos) << text;
  EXPECT_NE(text.find("scale_x: 0.3333333333333333\n"), std::string::npos) << text;
  EXPECT_NE(text.find("- [0, 1]"), std::string::npos) << text;
}

TEST(DatasetIo, OptionalKeysAbsent) {
  TempDir tmp;
  Dataset d = MakeDataset();
  d.camera.has_pixel_pitch = false;
  d.camera.camera.pixel_pitch_x = d.camera.camera.pixel_pitch_y = 1.0;
  d.camera.num_distortion = 2;
  d.camera.camera.distortion = {0.1, -0.01, 0.0, 0.0, 0.0};
  d.landmark.circles.clear();
  d.landmark.spheres.clear();
  for (Observation& o : d.observations) {
    o.conics.clear();
    o.image.clear();
  }
  for (Station& s : d.stations) s.odometry.reset();
  ASSERT_TRUE(WriteDataset(d, tmp.path()).ok());
  const std::string text = ReadAll(tmp.Sub("dataset.yaml"));
  EXPECT_EQ(text.find("pixel_pitch"), std::string::npos);
  EXPECT_NE(text.find("distortion: [0.1, -0.01]"), std::string::npos) << text;
  const StatusOr<Dataset> back = ReadDataset(tmp.path());
  ASSERT_TRUE(back.ok()) << back.message();
  ExpectDatasetsEqual(d, *back);
}

TEST(DatasetIo, SpatialBaseWithoutArm) {
  TempDir tmp;
  Dataset d = MakeDataset(BaseType::kSpatial);
  d.robot.model.arm = DhArm();
  std::mt19937 rng(3);
  for (Observation& o : d.observations) {
    o.joints.reset();
    o.base_from_hand = RandomPose(&rng);
  }
  WriteWithImage(d, tmp.path());
  const StatusOr<Dataset> back = ReadDataset(tmp.path());
  ASSERT_TRUE(back.ok()) << back.message();
  ExpectDatasetsEqual(d, *back);
}

TEST(DatasetIo, GroundTruthRoundTrip) {
  for (BaseType base : {BaseType::kPlanar, BaseType::kSpatial}) {
    TempDir tmp;
    const Dataset d = MakeDataset(base);
    const GroundTruth t = MakeGroundTruth(d);
    ASSERT_TRUE(WriteGroundTruth(t, tmp.path()).ok());
    ASSERT_EQ(FindGroundTruth(tmp.path()), tmp.Sub("ground_truth.yaml"));
    const StatusOr<GroundTruth> back = ReadGroundTruth(tmp.path(), d);
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_EQ(back->base, t.base);
    EXPECT_EQ(back->num_distortion, t.num_distortion);
    EXPECT_EQ(back->camera.focal_length, t.camera.focal_length);
    EXPECT_EQ(back->camera.scale_x, t.camera.scale_x);
    EXPECT_EQ(back->camera.cx, t.camera.cx);
    EXPECT_EQ(back->camera.cy, t.camera.cy);
    EXPECT_EQ(back->camera.distortion, t.camera.distortion);
    EXPECT_EQ(back->camera.pixel_pitch_x, d.camera.camera.pixel_pitch_x);
    ExpectPoseEq(back->hand_from_camera, t.hand_from_camera, "hand_from_camera");
    ASSERT_EQ(back->num_stations(), t.num_stations());
    for (size_t k = 0; k < t.num_stations(); ++k) {
      if (base == BaseType::kPlanar) {
        EXPECT_EQ(back->planar_stations[k].x, t.planar_stations[k].x);
        EXPECT_EQ(back->planar_stations[k].y, t.planar_stations[k].y);
        EXPECT_EQ(back->planar_stations[k].theta, t.planar_stations[k].theta);
      } else {
        ExpectPoseEq(back->spatial_stations[k], t.spatial_stations[k], "station");
      }
    }
  }
}

TEST(DatasetIo, NoGroundTruth) {
  TempDir tmp;
  EXPECT_FALSE(FindGroundTruth(tmp.path()).has_value());
  const StatusOr<GroundTruth> t = ReadGroundTruth(tmp.path(), MakeDataset());
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.message().find(tmp.path()), std::string::npos);
}

TEST(DatasetIo, WriterRefusesInvalidDataset) {
  TempDir tmp;
  Dataset d = MakeDataset();
  d.camera.camera.focal_length = std::numeric_limits<double>::quiet_NaN();
  const Status s = WriteDataset(d, tmp.path());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("camera.focal_length"), std::string::npos) << s.message();
  EXPECT_FALSE(fs::exists(tmp.Sub("dataset.yaml")));
}

TEST(DatasetIo, WriterRefusesInvalidGroundTruth) {
  TempDir tmp;
  GroundTruth t = MakeGroundTruth(MakeDataset());
  t.camera.cx = std::numeric_limits<double>::infinity();
  const Status s = WriteGroundTruth(t, tmp.path());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("camera.principal_point[0]: Inf is not allowed"), std::string::npos)
      << s.message();
  EXPECT_FALSE(fs::exists(tmp.Sub("ground_truth.yaml")));
}

TEST(DatasetIo, UnknownKeysAreIgnoredAndListed) {
  TempDir tmp;
  WriteImage(tmp.path());
  YAML::Node root = YAML::Load(ValidText(MakeDataset()));
  root["camera"]["pixel_pich"] = std::vector<double>{1e-5, 1e-5};
  root["observations"][1]["points"][0]["sigma"] = 0.5;
  root["robot"]["hand_from_camera"]["quaternion"] = std::vector<double>{1, 0, 0, 0};
  root["vendor"] = "x";
  YAML::Emitter out;
  out << root;
  WriteText(tmp.Sub("dataset.yaml"), out.c_str());
  EXPECT_TRUE(ReadDataset(tmp.path()).ok());
  std::vector<std::string> unknown = UnknownDatasetKeys(tmp.path());
  std::sort(unknown.begin(), unknown.end());
  EXPECT_EQ(unknown, (std::vector<std::string>{"camera.pixel_pich", "observations[1].points[0].sigma",
                                               "robot.hand_from_camera.quaternion", "vendor"}));
  // A dataset the writer made has none.
  WriteWithImage(MakeDataset(BaseType::kSpatial), tmp.path());
  EXPECT_TRUE(UnknownDatasetKeys(tmp.path()).empty());
}

TEST(DatasetIo, FileInsteadOfFolder) {
  TempDir tmp;
  ASSERT_TRUE(WriteDataset(MakeDataset(), tmp.path()).ok());
  const StatusOr<Dataset> d = ReadDataset(tmp.Sub("dataset.yaml"));
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.message().find("not a folder"), std::string::npos) << d.message();
}

TEST(DatasetIo, WriterCreatesFolder) {
  TempDir tmp;
  const std::string dir = tmp.Sub("a/b/c");
  ASSERT_TRUE(WriteDataset(MakeDataset(), dir).ok());
  EXPECT_TRUE(fs::exists(fs::path(dir) / "dataset.yaml"));
}

TEST(DatasetIo, UnwritableFolderIsAnError) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  TempDir tmp;
  const std::string dir = tmp.Sub("locked");
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  const Status s = WriteDataset(MakeDataset(), dir);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(dir), std::string::npos) << s.message();
  const Status s2 = WriteDataset(MakeDataset(), dir + "/sub");
  ASSERT_FALSE(s2.ok());
  EXPECT_NE(s2.message().find("cannot create folder"), std::string::npos) << s2.message();
  fs::permissions(dir, fs::perms::owner_all);
}

// Works for root too: a regular file where a folder should be.
TEST(DatasetIo, FolderBlockedByFileIsAnError) {
  TempDir tmp;
  WriteText(tmp.Sub("file"), "x");
  const Status s = WriteDataset(MakeDataset(), tmp.Sub("file/sub"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(tmp.Sub("file/sub")), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("cannot create folder"), std::string::npos) << s.message();
  const Status g = WriteGroundTruth(MakeGroundTruth(MakeDataset()), tmp.Sub("file"));
  ASSERT_FALSE(g.ok());
}

TEST(DatasetIo, WriteFileAtomicallyReplaces) {
  TempDir tmp;
  const std::string path = tmp.Sub("x.txt");
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "new contents").ok());
  EXPECT_EQ(ReadAll(path), "new contents");
}

// ---------------------------------------------------------------------------
// Bad inputs. Each case edits the YAML tree of a valid dataset, writes it as
// YAML or JSON, and expects one message naming the file, key and reason.

// Emits a YAML tree as JSON (scalars that read as numbers stay numbers).
void EmitJson(const YAML::Node& node, std::ostream& out) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      out << "{";
      bool first = true;
      for (const auto& kv : node) {
        out << (first ? "" : ", ") << "\"" << kv.first.Scalar() << "\": ";
        EmitJson(kv.second, out);
        first = false;
      }
      out << "}";
      break;
    }
    case YAML::NodeType::Sequence: {
      out << "[";
      for (size_t i = 0; i < node.size(); ++i) {
        out << (i ? ", " : "");
        EmitJson(node[i], out);
      }
      out << "]";
      break;
    }
    case YAML::NodeType::Scalar: {
      const std::string s = node.Scalar();
      char* end = nullptr;
      std::strtod(s.c_str(), &end);
      const bool number = !s.empty() && end != s.c_str() && *end == '\0' &&
                          s.find_first_of("nN") == std::string::npos;  // not nan/inf
      if (node.Tag() != "!" && number) {
        out << s;
      } else {
        std::string escaped;
        for (char ch : s) {
          if (ch == '\n') {
            escaped += "\\n";
          } else {
            escaped += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
          }
        }
        out << "\"" << escaped << "\"";
      }
      break;
    }
    default:
      out << "null";
  }
}

enum class Syntax { kYaml, kJson };

struct BadCase {
  std::string key;     // expected key path in the message
  std::string reason;  // expected words of the reason
};

class DatasetBadInput : public ::testing::TestWithParam<Syntax> {
 protected:
  // Writes MakeDataset() edited by `edit` and expects ReadDataset to fail with
  // a message "FILE: KEY: ...REASON...".
  void ExpectBad(const std::function<void(YAML::Node&)>& edit, const BadCase& expected,
                 const Dataset& base_dataset = MakeDataset(BaseType::kPlanar)) {
    TempDir tmp;
    WriteImage(tmp.path());
    YAML::Node root = YAML::Load(ValidText(base_dataset));
    edit(root);
    std::string file;
    if (GetParam() == Syntax::kYaml) {
      file = tmp.Sub("dataset.yaml");
      YAML::Emitter out;
      out << root;
      WriteText(file, out.c_str());
    } else {
      file = tmp.Sub("dataset.json");
      std::ostringstream out;
      EmitJson(root, out);
      WriteText(file, out.str());
    }
    ExpectMessage(ReadDataset(tmp.path()), file, expected);
  }

  static void ExpectMessage(const StatusOr<Dataset>& result, const std::string& file,
                            const BadCase& expected) {
    ASSERT_FALSE(result.ok()) << "accepted a bad dataset; expected " << expected.key;
    const std::string& m = result.message();
    const std::string prefix = file + ": " + (expected.key.empty() ? "" : expected.key + ": ");
    EXPECT_EQ(m.rfind(prefix, 0), 0u) << "message: " << m << "\nexpected prefix: " << prefix;
    EXPECT_NE(m.find(expected.reason), std::string::npos)
        << "message: " << m << "\nexpected reason: " << expected.reason;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line: " << m;
  }
};

const char* const kNan = ".nan";

// Sets a scalar so that YAML reads NaN and JSON (which has no NaN) gets the
// same spelling as a string.
void SetScalar(YAML::Node node, const std::string& value) { node = value; }

TEST_P(DatasetBadInput, MissingFolderAndFile) {
  TempDir tmp;
  const StatusOr<Dataset> none = ReadDataset(tmp.Sub("nowhere"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find(tmp.Sub("nowhere")), std::string::npos);
  EXPECT_NE(none.message().find("not found"), std::string::npos) << none.message();
  const StatusOr<Dataset> empty_dir = ReadDataset(tmp.path());
  ASSERT_FALSE(empty_dir.ok());
  EXPECT_NE(empty_dir.message().find("no dataset.yaml or dataset.json"), std::string::npos)
      << empty_dir.message();
}

TEST_P(DatasetBadInput, EmptyFile) {
  TempDir tmp;
  const std::string file = tmp.Sub(GetParam() == Syntax::kYaml ? "dataset.yaml" : "dataset.json");
  WriteText(file, "  \n");
  ExpectMessage(ReadDataset(tmp.path()), file, {"", "file is empty"});
}

TEST_P(DatasetBadInput, Malformed) {
  TempDir tmp;
  const bool yaml = GetParam() == Syntax::kYaml;
  const std::string file = tmp.Sub(yaml ? "dataset.yaml" : "dataset.json");
  WriteText(file, yaml ? "format: activecal-dataset/1\ncamera: [1, 2\nname: x\n"
                       : "{\"format\": \"activecal-dataset/1\", \"camera\": {\"image_size\": [1, 2}");
  ExpectMessage(ReadDataset(tmp.path()), file,
                {"", std::string("malformed ") + (yaml ? "YAML" : "JSON") + " at line "});
}

TEST_P(DatasetBadInput, TopLevelNotAMapping) {
  TempDir tmp;
  const std::string file = tmp.Sub(GetParam() == Syntax::kYaml ? "dataset.yaml" : "dataset.json");
  WriteText(file, "[1, 2, 3]\n");
  ExpectMessage(ReadDataset(tmp.path()), file, {"", "expected a mapping at the top level"});
}

TEST_P(DatasetBadInput, WrongFormat) {
  ExpectBad([](YAML::Node& r) { r["format"] = "activecal-dataset/2"; },
            {"format", "expected 'activecal-dataset/1', got 'activecal-dataset/2'"});
}

TEST_P(DatasetBadInput, MissingFormat) {
  ExpectBad([](YAML::Node& r) { r.remove("format"); }, {"format", "missing required key"});
}

// Every required key, removed in turn.
TEST_P(DatasetBadInput, EachRequiredKeyMissing) {
  struct Required {
    std::vector<std::string> path;  // map keys, or "#N" for sequence index N
  };
  const std::vector<std::vector<std::string>> keys = {
      {"name"},
      {"camera"},
      {"camera", "image_size"},
      {"camera", "focal_length"},
      {"camera", "scale_x"},
      {"camera", "principal_point"},
      {"camera", "distortion"},
      {"landmark"},
      {"landmark", "world_from_landmark"},
      {"landmark", "world_from_landmark", "rotation"},
      {"landmark", "world_from_landmark", "translation"},
      {"landmark", "circles", "#0", "center"},
      {"landmark", "circles", "#0", "normal"},
      {"landmark", "circles", "#0", "radius"},
      {"landmark", "spheres", "#0", "center"},
      {"landmark", "spheres", "#0", "radius"},
      {"robot"},
      {"robot", "base"},
      {"robot", "base_from_arm"},
      {"robot", "arm_dh"},
      {"robot", "arm_dh", "#2", "a"},
      {"robot", "arm_dh", "#2", "alpha"},
      {"robot", "arm_dh", "#2", "d"},
      {"robot", "arm_dh", "#2", "theta_offset"},
      {"robot", "hand_from_camera"},
      {"robot", "hand_from_camera", "translation"},
      {"stations"},
      {"observations"},
      {"observations", "#1", "station"},
      {"observations", "#1", "points", "#0", "id"},
      {"observations", "#1", "points", "#0", "uv"},
      {"observations", "#1", "segments", "#0", "id"},
      {"observations", "#1", "segments", "#0", "uv"},
      {"observations", "#1", "conics", "#0", "edge"},
  };
  for (const auto& path : keys) {
    std::string expected_key;
    for (const std::string& k : path) {
      if (k[0] == '#') {
        expected_key += "[" + k.substr(1) + "]";
      } else {
        expected_key += (expected_key.empty() ? "" : ".") + k;
      }
    }
    SCOPED_TRACE(expected_key);
    ExpectBad(
        [&path](YAML::Node& r) {
          std::vector<YAML::Node> chain = {r};
          for (size_t i = 0; i + 1 < path.size(); ++i) {
            const std::string& k = path[i];
            chain.push_back(k[0] == '#' ? chain.back()[std::stoi(k.substr(1))] : chain.back()[k]);
          }
          chain.back().remove(path.back());
        },
        {expected_key, "missing required key"});
  }
}

TEST_P(DatasetBadInput, WrongLengthVector) {
  ExpectBad([](YAML::Node& r) { r["landmark"]["points"][3].push_back(1.0); },
            {"landmark.points[3]", "expected 3 numbers, got 4"});
}

TEST_P(DatasetBadInput, WrongLengthPrincipalPoint) {
  ExpectBad([](YAML::Node& r) { r["camera"]["principal_point"] = std::vector<double>{320}; },
            {"camera.principal_point", "expected 2 numbers (cx, cy), got 1"});
}

TEST_P(DatasetBadInput, WrongLengthImageSize) {
  ExpectBad([](YAML::Node& r) { r["camera"]["image_size"] = std::vector<int>{640, 480, 3}; },
            {"camera.image_size", "expected 2 integers (width, height), got 3"});
}

TEST_P(DatasetBadInput, WrongLengthDistortion) {
  ExpectBad([](YAML::Node& r) { r["camera"]["distortion"] = std::vector<double>{0, 0, 0}; },
            {"camera.distortion", "expected 2 numbers (k1, k2) or 5 (k1, k2, p1, p2, k3), got 3"});
}

TEST_P(DatasetBadInput, WrongLengthRotation) {
  ExpectBad([](YAML::Node& r) { r["robot"]["base_from_arm"]["rotation"].remove(2); },
            {"robot.base_from_arm.rotation", "got 2 rows"});
}

TEST_P(DatasetBadInput, WrongLengthRotationRow) {
  ExpectBad([](YAML::Node& r) { r["robot"]["base_from_arm"]["rotation"][1].remove(0); },
            {"robot.base_from_arm.rotation[1]", "expected 3 numbers, got 2"});
}

TEST_P(DatasetBadInput, WrongLengthSegmentUv) {
  ExpectBad([](YAML::Node& r) { r["observations"][0]["segments"][0]["uv"].remove(1); },
            {"observations[0].segments[0].uv", "expected 2 image points"});
}

TEST_P(DatasetBadInput, WrongLengthOdometry) {
  ExpectBad([](YAML::Node& r) { r["stations"][0]["odometry"].remove(2); },
            {"stations[0].odometry", "expected 3 numbers (x, y, theta), got 2"});
}

TEST_P(DatasetBadInput, TooFewConicEdgePoints) {
  ExpectBad(
      [](YAML::Node& r) {
        YAML::Node edge = r["observations"][0]["conics"][0]["edge"];
        while (edge.size() > 4) edge.remove(edge.size() - 1);
      },
      {"observations[0].conics[0].edge", "expected at least 5 edge points"});
}

TEST_P(DatasetBadInput, NotANumber) {
  // In JSON the word arrives quoted: a string, not a number.
  const bool yaml = GetParam() == Syntax::kYaml;
  ExpectBad([](YAML::Node& r) { r["camera"]["focal_length"] = "eight"; },
            {"camera.focal_length", yaml ? "not a number: 'eight'"
                                         : "expected a number, got the string 'eight'"});
}

TEST_P(DatasetBadInput, MultiLineStringStaysOneLine) {
  ExpectBad([](YAML::Node& r) { r["camera"]["focal_length"] = "eight\nnine"; },
            {"camera.focal_length", "'eight\\nnine'"});
}

TEST_P(DatasetBadInput, NotANumberInList) {
  const bool yaml = GetParam() == Syntax::kYaml;
  ExpectBad([](YAML::Node& r) { r["observations"][2]["points"][1]["uv"][0] = "12px"; },
            {"observations[2].points[1].uv[0]", yaml ? "not a number: '12px'"
                                                     : "expected a number, got the string '12px'"});
}

TEST_P(DatasetBadInput, ListWhereNumberExpected) {
  ExpectBad([](YAML::Node& r) { r["robot"]["arm_dh"][0]["a"] = std::vector<double>{1, 2}; },
            {"robot.arm_dh[0].a", "expected a number, got a list"});
}

TEST_P(DatasetBadInput, NotAnInteger) {
  ExpectBad([](YAML::Node& r) { r["observations"][1]["station"] = 0.5; },
            {"observations[1].station", "not an integer: '0.5'"});
}

// YAML spells NaN and Inf .nan and .inf; JSON has neither, so in JSON they
// arrive as strings and are not numbers at all. Both are refused.
TEST_P(DatasetBadInput, NaN) {
  const bool yaml = GetParam() == Syntax::kYaml;
  ExpectBad([](YAML::Node& r) { SetScalar(r["landmark"]["points"][2][1], kNan); },
            {"landmark.points[2][1]", yaml ? "NaN is not allowed" : "expected a number, got the string"});
}

TEST_P(DatasetBadInput, NaNInPose) {
  const bool yaml = GetParam() == Syntax::kYaml;
  ExpectBad([](YAML::Node& r) { SetScalar(r["robot"]["hand_from_camera"]["translation"][0], kNan); },
            {"robot.hand_from_camera.translation[0]", yaml ? "NaN is not allowed" : "expected a number, got the string"});
}

TEST_P(DatasetBadInput, Inf) {
  const bool yaml = GetParam() == Syntax::kYaml;
  ExpectBad([](YAML::Node& r) { SetScalar(r["observations"][3]["joints"][4], "-.inf"); },
            {"observations[3].joints[4]", yaml ? "Inf is not allowed" : "expected a number, got the string"});
}

TEST_P(DatasetBadInput, HugeNumberOverflowsToInf) {
  // 1e999 is valid JSON and YAML and overflows a double.
  ExpectBad([](YAML::Node& r) { SetScalar(r["camera"]["principal_point"][0], "1e999"); },
            {"camera.principal_point[0]", "number out of range of a double: '1e999'"});
}

TEST_P(DatasetBadInput, NegativePixelPitch) {
  ExpectBad([](YAML::Node& r) { r["camera"]["pixel_pitch"][1] = -9.9e-6; },
            {"camera.pixel_pitch[1]", "must be positive, got -9.9e-06"});
}

TEST_P(DatasetBadInput, ZeroPixelPitch) {
  ExpectBad([](YAML::Node& r) { r["camera"]["pixel_pitch"][0] = 0; },
            {"camera.pixel_pitch[0]", "must be positive, got 0"});
}

TEST_P(DatasetBadInput, NegativeFocalLength) {
  ExpectBad([](YAML::Node& r) { r["camera"]["focal_length"] = -0.008; },
            {"camera.focal_length", "must be positive, got -0.008"});
}

TEST_P(DatasetBadInput, ZeroFocalLength) {
  ExpectBad([](YAML::Node& r) { r["camera"]["focal_length"] = 0; },
            {"camera.focal_length", "must be positive, got 0"});
}

TEST_P(DatasetBadInput, ZeroScaleX) {
  ExpectBad([](YAML::Node& r) { r["camera"]["scale_x"] = 0; },
            {"camera.scale_x", "must be positive, got 0"});
}

TEST_P(DatasetBadInput, NegativeImageSize) {
  ExpectBad([](YAML::Node& r) { r["camera"]["image_size"][1] = -480; },
            {"camera.image_size[1]", "height must be positive"});
}

TEST_P(DatasetBadInput, NegativeRadius) {
  ExpectBad([](YAML::Node& r) { r["landmark"]["circles"][0]["radius"] = -0.02; },
            {"landmark.circles[0].radius", "must be positive, got -0.02"});
}

TEST_P(DatasetBadInput, ZeroSphereRadius) {
  ExpectBad([](YAML::Node& r) { r["landmark"]["spheres"][0]["radius"] = 0; },
            {"landmark.spheres[0].radius", "must be positive, got 0"});
}

TEST_P(DatasetBadInput, ZeroCircleNormal) {
  ExpectBad([](YAML::Node& r) { r["landmark"]["circles"][0]["normal"] = std::vector<double>{0, 0, 0}; },
            {"landmark.circles[0].normal", "must not be the zero vector"});
}

TEST_P(DatasetBadInput, UnknownPointId) {
  ExpectBad([](YAML::Node& r) { r["observations"][1]["points"][2]["id"] = 8; },
            {"observations[1].points[2].id", "unknown point id 8 (landmark.points has 8 points)"});
}

TEST_P(DatasetBadInput, NegativePointId) {
  ExpectBad([](YAML::Node& r) { r["observations"][1]["points"][0]["id"] = -1; },
            {"observations[1].points[0].id", "unknown point id -1"});
}

TEST_P(DatasetBadInput, UnknownSegmentId) {
  ExpectBad([](YAML::Node& r) { r["observations"][0]["segments"][0]["id"] = 5; },
            {"observations[0].segments[0].id", "unknown segment id 5 (landmark.segments has 5 segments)"});
}

TEST_P(DatasetBadInput, SegmentEndpointOutOfRange) {
  ExpectBad([](YAML::Node& r) { r["landmark"]["segments"][4][1] = 8; },
            {"landmark.segments[4][1]", "unknown point id 8 (landmark.points has 8 points)"});
}

TEST_P(DatasetBadInput, SegmentWithOnePoint) {
  ExpectBad([](YAML::Node& r) { r["landmark"]["segments"][2][1] = 2; },
            {"landmark.segments[2]", "two different point ids"});
}

TEST_P(DatasetBadInput, UnknownCircleId) {
  ExpectBad([](YAML::Node& r) { r["observations"][0]["conics"][0]["circle"] = 1; },
            {"observations[0].conics[0].circle", "unknown circle id 1 (landmark.circles has 1 circle)"});
}

TEST_P(DatasetBadInput, UnknownSphereId) {
  ExpectBad([](YAML::Node& r) { r["observations"][1]["conics"][0]["sphere"] = 3; },
            {"observations[1].conics[0].sphere", "unknown sphere id 3 (landmark.spheres has 1 sphere)"});
}

TEST_P(DatasetBadInput, ConicBothCircleAndSphere) {
  ExpectBad([](YAML::Node& r) { r["observations"][0]["conics"][0]["sphere"] = 0; },
            {"observations[0].conics[0]", "give exactly one of circle and sphere, got both"});
}

TEST_P(DatasetBadInput, DuplicatePointIdInObservation) {
  ExpectBad([](YAML::Node& r) { r["observations"][0]["points"][3]["id"] = 1; },
            {"observations[0].points[3].id", "point id 1 appears more than once in this observation"});
}

TEST_P(DatasetBadInput, DuplicateSegmentIdInObservation) {
  ExpectBad([](YAML::Node& r) {
    YAML::Node segments = r["observations"][0]["segments"];
    segments.push_back(YAML::Clone(segments[0]));
  }, {"observations[0].segments[1].id", "segment id 4 appears more than once"});
}

TEST_P(DatasetBadInput, StationOutOfRange) {
  ExpectBad([](YAML::Node& r) { r["observations"][2]["station"] = 3; },
            {"observations[2].station", "station index 3 out of range (the dataset has 3 stations)"});
}

TEST_P(DatasetBadInput, NegativeStation) {
  ExpectBad([](YAML::Node& r) { r["observations"][2]["station"] = -1; },
            {"observations[2].station", "station index -1 out of range"});
}

// Beyond 1e-3 a rotation is refused (datasets/FORMAT.md, Conventions: Poses);
// within it, re-orthonormalised with a warning (DatasetIo tests below).
TEST_P(DatasetBadInput, RotationNotOrthonormal) {
  ExpectBad([](YAML::Node& r) {
    YAML::Node row = r["landmark"]["world_from_landmark"]["rotation"][0];
    row[0] = row[0].as<double>() + 1e-2;
  }, {"landmark.world_from_landmark.rotation", "rotation not orthonormal to 1e-3"});
}

TEST_P(DatasetBadInput, RotationIsAReflection) {
  ExpectBad([](YAML::Node& r) {
    YAML::Node rot = r["robot"]["hand_from_camera"]["rotation"];
    for (int j = 0; j < 3; ++j) rot[2][j] = -rot[2][j].as<double>();
  }, {"robot.hand_from_camera.rotation", "rotation is a reflection (det -1)"});
}

TEST_P(DatasetBadInput, QuaternionNotUnit) {
  ExpectBad([](YAML::Node& r) {
    YAML::Node pose = r["robot"]["hand_from_camera"];
    pose.remove("rotation");
    pose["quaternion_wxyz"] = std::vector<double>{0.5, 0.5, 0.5, 0.6};
  }, {"robot.hand_from_camera.quaternion_wxyz", "quaternion norm 1.05 is not 1 (to 1e-3)"});
}

TEST_P(DatasetBadInput, RotationAndQuaternionBoth) {
  ExpectBad([](YAML::Node& r) {
    r["robot"]["hand_from_camera"]["quaternion_xyzw"] = std::vector<double>{0.0, 0.0, 0.0, 1.0};
  }, {"robot.hand_from_camera", "give exactly one of rotation, quaternion_wxyz and quaternion_xyzw"});
}

TEST_P(DatasetBadInput, RotationWithinToleranceIsAccepted) {
  TempDir tmp;
  WriteImage(tmp.path());
  YAML::Node root = YAML::Load(ValidText(MakeDataset()));
  root["landmark"]["world_from_landmark"]["rotation"][0][0] =
      root["landmark"]["world_from_landmark"]["rotation"][0][0].as<double>() + 1e-7;
  YAML::Emitter out;
  out << root;
  WriteText(tmp.Sub("dataset.yaml"), out.c_str());
  const StatusOr<Dataset> d = ReadDataset(tmp.path());
  EXPECT_TRUE(d.ok()) << d.message();
}

TEST_P(DatasetBadInput, JointCountDiffersFromDhTable) {
  ExpectBad([](YAML::Node& r) { r["observations"][1]["joints"].remove(4); },
            {"observations[1].joints", "expected 5 numbers (the DH table has 5 joints), got 4"});
}

TEST_P(DatasetBadInput, JointsWithoutArm) {
  ExpectBad([](YAML::Node& r) { r["robot"]["arm_dh"] = YAML::Node(YAML::NodeType::Sequence); },
            {"observations[0].joints", "joints given but robot.arm_dh is empty"});
}

TEST_P(DatasetBadInput, BothJointsAndBaseFromHand) {
  ExpectBad([](YAML::Node& r) { r["observations"][2]["joints"] = r["observations"][0]["joints"]; },
            {"observations[2]", "give exactly one of joints and base_from_hand, got both"});
}

TEST_P(DatasetBadInput, NeitherJointsNorBaseFromHand) {
  ExpectBad([](YAML::Node& r) { r["observations"][3].remove("joints"); },
            {"observations[3]", "give exactly one of joints and base_from_hand, got neither"});
}

TEST_P(DatasetBadInput, ImageMissing) {
  ExpectBad([](YAML::Node& r) { r["observations"][0]["image"] = "images/999.png"; },
            {"observations[0].image", "image file not found: "});
}

TEST_P(DatasetBadInput, ImageMissingIgnoredWithoutCheck) {
  TempDir tmp;
  Dataset d = MakeDataset();
  d.observations[0].image = "images/none.png";
  ASSERT_TRUE(WriteDataset(d, tmp.path()).ok());
  DatasetReadOptions options;
  options.check_images = false;
  EXPECT_TRUE(ReadDataset(tmp.path(), options).ok());
  EXPECT_FALSE(ReadDataset(tmp.path()).ok());
}

TEST_P(DatasetBadInput, UnknownBaseType) {
  ExpectBad([](YAML::Node& r) { r["robot"]["base"] = "wheeled"; },
            {"robot.base", "expected 'planar' or 'spatial', got 'wheeled'"});
}

TEST_P(DatasetBadInput, OdometryOnSpatialBase) {
  ExpectBad([](YAML::Node& r) { r["robot"]["base"] = "spatial"; },
            {"stations[0].odometry", "odometry is for base: planar"});
}

TEST_P(DatasetBadInput, BadJointLimits) {
  ExpectBad([](YAML::Node& r) { r["robot"]["arm_dh"][1]["limits"] = std::vector<double>{1, -1}; },
            {"robot.arm_dh[1].limits", "min 1 is greater than max -1"});
}

TEST_P(DatasetBadInput, SectionOfWrongType) {
  ExpectBad([](YAML::Node& r) { r["camera"] = std::vector<int>{1, 2}; },
            {"camera", "expected a mapping, got a list"});
}

TEST_P(DatasetBadInput, ObservationsNotAList) {
  ExpectBad([](YAML::Node& r) { r["observations"] = 3; },
            {"observations", "expected a list, got '3'"});
}

INSTANTIATE_TEST_SUITE_P(Syntaxes, DatasetBadInput, ::testing::Values(Syntax::kYaml, Syntax::kJson),
                         [](const ::testing::TestParamInfo<Syntax>& info) {
                           return info.param == Syntax::kYaml ? "Yaml" : "Json";
                         });

// Ground truth: bad cases.
class GroundTruthBadInput : public ::testing::Test {
 protected:
  void ExpectBad(const std::function<void(YAML::Node&)>& edit, const BadCase& expected,
                 BaseType base = BaseType::kPlanar) {
    TempDir tmp;
    const Dataset d = MakeDataset(base);
    ASSERT_TRUE(WriteGroundTruth(MakeGroundTruth(d), tmp.path()).ok());
    const std::string file = tmp.Sub("ground_truth.yaml");
    YAML::Node root = YAML::Load(ReadAll(file));
    edit(root);
    YAML::Emitter out;
    out << root;
    WriteText(file, out.c_str());
    const StatusOr<GroundTruth> t = ReadGroundTruth(tmp.path(), d);
    ASSERT_FALSE(t.ok());
    const std::string prefix = file + ": " + expected.key + ": ";
    EXPECT_EQ(t.message().rfind(prefix, 0), 0u) << t.message();
    EXPECT_NE(t.message().find(expected.reason), std::string::npos) << t.message();
  }
};

TEST_F(GroundTruthBadInput, WrongFormat) {
  ExpectBad([](YAML::Node& r) { r["format"] = "activecal-dataset/1"; },
            {"format", "expected 'activecal-ground-truth/1'"});
}

TEST_F(GroundTruthBadInput, StationCount) {
  ExpectBad([](YAML::Node& r) { r["stations"].remove(0); },
            {"stations", "expected 3 stations (as in the dataset), got 2"});
}

TEST_F(GroundTruthBadInput, PlanarStationAsPose) {
  ExpectBad([](YAML::Node& r) { r["stations"][1] = r["hand_from_camera"]; },
            {"stations[1]", "expected [x, y, theta] (the dataset's base is planar)"});
}

TEST_F(GroundTruthBadInput, SpatialStationAsTriple) {
  ExpectBad([](YAML::Node& r) { r["stations"][1] = std::vector<double>{1, 2, 3}; },
            {"stations[1]", "the dataset's base is spatial"}, BaseType::kSpatial);
}

TEST_F(GroundTruthBadInput, MissingCameraKey) {
  ExpectBad([](YAML::Node& r) { r["camera"].remove("scale_x"); },
            {"camera.scale_x", "missing required key"});
}

TEST_F(GroundTruthBadInput, NegativeFocalLength) {
  ExpectBad([](YAML::Node& r) { r["camera"]["focal_length"] = -1; },
            {"camera.focal_length", "must be positive"});
}

TEST_F(GroundTruthBadInput, RotationNotOrthonormal) {
  ExpectBad([](YAML::Node& r) { r["hand_from_camera"]["rotation"][1][1] = 3.0; },
            {"hand_from_camera.rotation", "rotation not orthonormal to 1e-3"});
}

// The hand-written JSON dataset "from a tool outside the project".
TEST(DatasetIo, ExternalJsonDataset) {
  const std::string dir = ACTIVECAL_SOURCE_DIR "/tests/data/external_json";
  const StatusOr<Dataset> d = ReadDataset(dir);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->name, "external-tool-example");
  EXPECT_EQ(d->robot.model.base, BaseType::kPlanar);
  EXPECT_EQ(d->robot.model.arm.num_joints(), 5);
  EXPECT_FALSE(d->camera.has_pixel_pitch);
  EXPECT_EQ(d->camera.num_distortion, 2);
  EXPECT_EQ(d->landmark.points.size(), 8u);
  EXPECT_EQ(d->landmark.segments.size(), 8u);
  EXPECT_EQ(d->landmark.circles.size(), 1u);
  EXPECT_EQ(d->stations.size(), 2u);
  EXPECT_EQ(d->observations.size(), 2u);
  const std::optional<std::string> gt = FindGroundTruth(dir);
  ASSERT_TRUE(gt.has_value());
  EXPECT_EQ(*gt, dir + "/ground_truth.json");
  const StatusOr<GroundTruth> t = ReadGroundTruth(dir, *d);
  ASSERT_TRUE(t.ok()) << t.message();
  EXPECT_EQ(t->num_stations(), 2u);
}

}  // namespace
}  // namespace activecal

namespace activecal {
namespace {

// The short JSON example of datasets/FORMAT.md is a valid dataset.
TEST(DatasetIo, FormatDocExampleIsValid) {
  const std::string doc = ReadAll(ACTIVECAL_SOURCE_DIR "/datasets/FORMAT.md");
  // The first JSON block after its heading (other JSON blocks show other files).
  const size_t heading = doc.find("## A short JSON example");
  ASSERT_NE(heading, std::string::npos);
  const size_t begin = doc.find("```json\n", heading);
  ASSERT_NE(begin, std::string::npos);
  const size_t end = doc.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  TempDir tmp;
  WriteText(tmp.Sub("dataset.json"), doc.substr(begin + 8, end - begin - 8));
  const StatusOr<Dataset> d = ReadDataset(tmp.path());
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->name, "tiny");
  EXPECT_EQ(d->observations.size(), 1u);
}

}  // namespace
}  // namespace activecal

namespace activecal {
namespace {

// Not a fuzzer (tests/fuzz has that), a smoke test: mangled copies of a valid
// file never crash the reader, and every refusal names the file.
TEST(DatasetIo, MangledFilesNeverCrash) {
  constexpr int kTrials = 300;
  TempDir tmp;
  WriteWithImage(MakeDataset(), tmp.path());
  const std::string file = tmp.Sub("dataset.yaml");
  const std::string valid = ReadAll(file);
  std::mt19937 rng(2024);
  const std::string alphabet = "[]{}:,-#&*!|>'\"%@` \n\t0123456789.eE+-nainfNaN";
  int refused = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::string text = valid;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % text.size();
      switch (rng() % 4) {
        case 0: text[at] = alphabet[rng() % alphabet.size()]; break;
        case 1: text.erase(at, 1 + rng() % 20); break;
        case 2: text.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
        default: text.resize(at); break;
      }
      if (text.empty()) text = "x";
    }
    WriteText(file, text);
    const StatusOr<Dataset> d = ReadDataset(tmp.path());
    if (!d.ok()) {
      ++refused;
      EXPECT_EQ(d.message().rfind(file + ": ", 0), 0u) << d.message();
      EXPECT_EQ(d.message().find('\n'), std::string::npos) << d.message();
    }
  }
  EXPECT_GT(refused, kTrials / 2);
}

TEST(DatasetIo, DeepNestingIsRefused) {
  TempDir tmp;
  WriteText(tmp.Sub("dataset.json"), std::string(20000, '[') + std::string(20000, ']'));
  const StatusOr<Dataset> d = ReadDataset(tmp.path());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.message().find("nested too deeply"), std::string::npos) << d.message();
}

}  // namespace
}  // namespace activecal

namespace activecal {
namespace {

// JSON as other tools write it: tab-indented, minified, with a UTF-8 byte
// order mark, with CRLF line ends.
TEST(DatasetIo, ExternalJsonSpellings) {
  const std::string original = ReadAll(ACTIVECAL_SOURCE_DIR "/tests/data/external_json/dataset.json");
  std::string tabs, minified, crlf;
  bool in_string = false, line_start = true;
  for (char c : original) {
    if (c == '"') in_string = !in_string;
    if (line_start && c == ' ') continue;
    if (line_start) tabs += '\t';
    line_start = (c == '\n');
    tabs += c;
    if (in_string || (c != ' ' && c != '\n')) minified += c;
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  for (const std::string& text : {tabs, minified, "\xEF\xBB\xBF" + original, crlf}) {
    TempDir tmp;
    WriteText(tmp.Sub("dataset.json"), text);
    const StatusOr<Dataset> d = ReadDataset(tmp.path());
    ASSERT_TRUE(d.ok()) << d.message() << "\n" << text.substr(0, 200);
    EXPECT_EQ(d->observations.size(), 2u);
    EXPECT_EQ(d->observations[1].points[7].uv.x(), 128.639);
  }
}

// The same dataset as other tools write it reads the same: with a UTF-8
// byte-order mark, with CR LF or lone CR line breaks, and with a name
// Python's json.dumps writes as a UTF-16 surrogate pair (an emoji); an
// unpaired surrogate is refused naming the file.
TEST(DatasetIo, ExternalJsonAsOtherToolsWriteIt) {
  const std::string dir = ACTIVECAL_SOURCE_DIR "/tests/data/external_json";
  std::ifstream in(dir + "/dataset.json", std::ios::binary);
  const std::string original((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto replace_all = [](std::string s, const std::string& from, const std::string& to) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
    return s;
  };
  const std::string emoji = replace_all(original, "external-tool-example", "external \\ud83d\\ude00 tool");
  const std::vector<std::pair<std::string, std::string>> variants = {
      {"bom", "\xEF\xBB\xBF" + original},
      {"crlf", replace_all(original, "\n", "\r\n")},
      {"cr", replace_all(original, "\n", "\r")},
      {"surrogate pair", emoji},
  };
  for (const auto& [what, text] : variants) {
    SCOPED_TRACE(what);
    TempDir tmp;
    WriteText(tmp.Sub("dataset.json"), text);
    const StatusOr<Dataset> d = ReadDataset(tmp.path());
    ASSERT_TRUE(d.ok()) << d.message();
    EXPECT_EQ(d->observations.size(), 2u);
    EXPECT_EQ(d->landmark.points.size(), 8u);
    EXPECT_EQ(d->name, what == "surrogate pair" ? "external \xF0\x9F\x98\x80 tool" : "external-tool-example");
  }
  TempDir tmp;
  WriteText(tmp.Sub("dataset.json"), replace_all(original, "external-tool-example", "half \\ud83d only"));
  const StatusOr<Dataset> d = ReadDataset(tmp.path());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.message().find("dataset.json"), std::string::npos) << d.message();
}

}  // namespace
}  // namespace activecal

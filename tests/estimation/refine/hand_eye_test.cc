// A fixed arm's hand-eye calibration end to end on a synthetic scene with
// exact ground truth (tests/estimation/refine/hand_eye_scene.h): the
// convention check naming each usual pose mistake, the a-posteriori sigmas
// against the truth with a distorted lens, and every export read back.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/camera_formats.h"
#include "estimation/refine/calibration.h"
#include "estimation/refine/convention_check.h"
#include "estimation/refine/exports.h"
#include "estimation/refine/options.h"
#include "estimation/refine/result.h"
#include "estimation/refine/uncertainty.h"
#include "tests/estimation/refine/hand_eye_scene.h"

namespace activecal {
namespace {

using testing::HandEyeScene;
using testing::HandEyeSpec;
using testing::MakeHandEyeScene;

// The usual mistakes, applied to the poses a dataset holds.
enum class Mistake { kNone, kMillimetres, kTransposed, kInverted, kOtherSetup };

Dataset WithMistake(const HandEyeScene& scene, const HandEyeSpec& spec, Mistake m) {
  Dataset d = scene.dataset;
  for (size_t i = 0; i < d.observations.size(); ++i) {
    Rigid3d& b = *d.observations[i].base_from_hand;
    switch (m) {
      case Mistake::kNone:
        break;
      case Mistake::kMillimetres:  // written in mm, read as m
        b.translation *= 1000.0;
        break;
      case Mistake::kTransposed:
        b = Rigid3d(Eigen::Matrix3d(b.RotationMatrix().transpose()), b.translation);
        break;
      case Mistake::kInverted:  // hand_from_base given as base_from_hand
        b = b.Inverse();
        break;
      case Mistake::kOtherSetup:  // eye-to-hand data declared eye-in-hand
        EXPECT_TRUE(spec.eye_to_hand);
        b = scene.base_from_hand[i];
        d.robot.setup = HandEyeSetup::kEyeInHand;
        break;
    }
  }
  return d;
}

struct MistakeCase {
  const char* name;
  bool eye_to_hand;
  Mistake mistake;
  ConventionFix fix;
};

class ConventionCheckNames : public ::testing::TestWithParam<MistakeCase> {};

TEST_P(ConventionCheckNames, TheMistakeMade) {
  const MistakeCase& c = GetParam();
  HandEyeSpec spec;
  spec.eye_to_hand = c.eye_to_hand;
  const HandEyeScene scene = MakeHandEyeScene(spec);
  const Dataset d = WithMistake(scene, spec, c.mistake);
  auto check = CheckConventions(d);
  ASSERT_TRUE(check.ok()) << check.message();
  ASSERT_TRUE(check->applicable) << check->not_applicable;
  EXPECT_EQ(static_cast<int>(check->fix), static_cast<int>(c.fix)) << check->finding;
  if (c.fix == ConventionFix::kNone) {
    EXPECT_LT(check->as_given_rms_px(), ConventionCheckOptions().bad_fit_px);
  } else {
    EXPECT_FALSE(check->finding.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ConventionCheckNames,
    ::testing::Values(MistakeCase{"EyeInHandAsGiven", false, Mistake::kNone, ConventionFix::kNone},
                      MistakeCase{"EyeToHandAsGiven", true, Mistake::kNone, ConventionFix::kNone},
                      MistakeCase{"Millimetres", false, Mistake::kMillimetres, ConventionFix::kMillimetres},
                      MistakeCase{"Transposed", false, Mistake::kTransposed, ConventionFix::kTransposed},
                      MistakeCase{"Inverted", false, Mistake::kInverted, ConventionFix::kPoseDirection},
                      MistakeCase{"EyeToHandGivenAsEyeInHand", true, Mistake::kOtherSetup, ConventionFix::kSetup}),
    [](const ::testing::TestParamInfo<MistakeCase>& info) { return std::string(info.param.name); });

// The program's defaults (k1, k2 free, sigmas from the residual) on a lens
// with k1 = -0.08: the hand-eye within 3 reported sigmas of the truth, and
// the measured noise the simulated one. ACTIVECAL_HAND_EYE_TRIALS=200 runs
// the Monte Carlo comparison of the reported sigma with the spread.
constexpr double kWithinSigmas = 3.0;
constexpr double kNoiseTolerance = 0.15;  // relative, measured vs simulated noise
constexpr double kSpreadTolerance = 0.20;  // relative, reported sigma vs spread (many trials)

struct TrialOutcome {
  Eigen::Vector3d error_m;       // hand-eye translation error
  Eigen::Vector3d sigma_m;       // reported
  double noise_px = 0.0;         // measured
};

TrialOutcome RunTrial(uint32_t seed) {
  HandEyeSpec spec;
  spec.k1 = -0.08;
  spec.noise_px = 0.5;
  spec.seed = seed;
  const HandEyeScene scene = MakeHandEyeScene(spec);
  CalibrationOptions options;
  options.refine = ProgramDefaultOptions();
  auto run = CalibrateDataset(scene.dataset, options);
  EXPECT_TRUE(run.ok()) << run.message();
  if (!run.ok()) return {};
  auto u = AnalyzeUncertainty(scene.dataset, run->refine, options.refine, UncertaintyOptions());
  EXPECT_TRUE(u.ok()) << u.message();
  if (!u.ok()) return {};
  EXPECT_TRUE(u->hand_eye.has_sigma);
  TrialOutcome t;
  t.error_m = run->refine.summary.estimate.hand_from_camera.translation - scene.truth.hand_from_camera.translation;
  t.sigma_m = u->hand_eye.translation_sigma_m;
  t.noise_px = u->noise.sigma_px;
  return t;
}

TEST(HandEyeDistortedLens, DefaultsGiveTheHandEyeWithinItsSigmas) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const TrialOutcome t = RunTrial(seed);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(t.sigma_m[k], 0.0);
      EXPECT_LT(std::abs(t.error_m[k]), kWithinSigmas * t.sigma_m[k])
          << "seed " << seed << " axis " << k << ": error " << t.error_m[k] * 1e3 << " mm, sigma "
          << t.sigma_m[k] * 1e3 << " mm";
    }
    EXPECT_NEAR(t.noise_px, 0.5, kNoiseTolerance * 0.5) << "seed " << seed;
  }
}

TEST(HandEyeDistortedLens, ReportedSigmaMatchesTheSpread) {
  const char* env = std::getenv("ACTIVECAL_HAND_EYE_TRIALS");
  const int trials = env ? std::atoi(env) : 0;
  if (trials < 2) GTEST_SKIP() << "ACTIVECAL_HAND_EYE_TRIALS=200 runs it (about a minute per 100 trials)";
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero(), sigma_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < trials; ++i) {
    const TrialOutcome t = RunTrial(1000 + i);
    sum_sq += t.error_m.cwiseProduct(t.error_m);
    sigma_sum += t.sigma_m;
  }
  const Eigen::Vector3d spread = (sum_sq / trials).cwiseSqrt();
  const Eigen::Vector3d reported = sigma_sum / trials;
  for (int k = 0; k < 3; ++k) {
    std::printf("hand-eye t[%d]: RMS error over %d trials %.4f mm, mean reported sigma %.4f mm (ratio %.3f)\n", k,
                trials, spread[k] * 1e3, reported[k] * 1e3, reported[k] / spread[k]);
    EXPECT_NEAR(reported[k] / spread[k], 1.0, kSpreadTolerance);
  }
}

// Every export of a transform reads back to it: the 4x4, both quaternion
// orders into our pose type, RPY, the static transform lines, and the URDF
// through urdfdom.
constexpr double kReadBack = 1e-12;

Rigid3d FromQuaternionWxyz(const YAML::Node& n, const YAML::Node& t) {
  return Rigid3d(Eigen::Quaterniond(n[0].as<double>(), n[1].as<double>(), n[2].as<double>(), n[3].as<double>()),
                 Eigen::Vector3d(t[0].as<double>(), t[1].as<double>(), t[2].as<double>()));
}

void ExpectSame(const Rigid3d& a, const Rigid3d& b, const std::string& what) {
  EXPECT_LT((a.Matrix() - b.Matrix()).cwiseAbs().maxCoeff(), kReadBack) << what;
}

TEST(Exports, EveryFormReadsBack) {
  for (bool eye_to_hand : {false, true}) {
    HandEyeSpec spec;
    spec.eye_to_hand = eye_to_hand;
    const HandEyeScene scene = MakeHandEyeScene(spec);
    const CalibrationEstimate truth = EstimateFromTruth(scene.dataset, scene.truth);
    const std::vector<ExportedTransform> exports = ExportedTransforms(scene.dataset, truth, nullptr);
    ASSERT_EQ(exports.size(), 2u);
    // The hand-eye is hand_from_camera (eye-in-hand) or base_from_camera
    // (eye-to-hand: ours is then base_from_camera, estimation/dataset/dataset.h).
    ExpectSame(exports[0].parent_from_child, scene.truth.hand_from_camera, "hand-eye");

    const YAML::Node doc = YAML::Load(ResultText(ExportsDocument(exports), ResultFormat::kYaml));
    ASSERT_EQ(doc["format"].as<std::string>(), "activecal-exports/1");
    for (size_t i = 0; i < exports.size(); ++i) {
      const YAML::Node n = doc["transforms"][i];
      const Rigid3d& want = exports[i].parent_from_child;
      Eigen::Matrix4d m;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m(r, c) = n["matrix_4x4"][r][c].as<double>();
      ExpectSame(Rigid3d::FromMatrix(m), want, "matrix_4x4");
      ExpectSame(FromQuaternionWxyz(n["quaternion_wxyz"], n["translation_m"]), want, "quaternion_wxyz");
      const YAML::Node xyzw = n["quaternion_xyzw"];
      YAML::Node as_wxyz;
      for (int k : {3, 0, 1, 2}) as_wxyz.push_back(xyzw[k]);
      ExpectSame(FromQuaternionWxyz(as_wxyz, n["translation_m"]), want, "quaternion_xyzw");
      const YAML::Node rpy = n["rpy_rad"];
      const Eigen::Matrix3d r = (Eigen::AngleAxisd(rpy[2].as<double>(), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(rpy[1].as<double>(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rpy[0].as<double>(), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      ExpectSame(Rigid3d(r, want.translation), want, "rpy");
      // ros2 ... --x X --y Y --z Z --qx QX --qy QY --qz QZ --qw QW --frame-id P --child-frame-id C
      std::istringstream ros2(n["ros2_static_transform_publisher"].as<std::string>());
      std::string word, parent, child;
      double v[7] = {0};
      int k = 0;
      while (ros2 >> word) {
        if (word.rfind("--", 0) != 0) continue;
        if (word == "--frame-id") {
          ros2 >> parent;
        } else if (word == "--child-frame-id") {
          ros2 >> child;
        } else if (k < 7) {
          ros2 >> v[k++];
        }
      }
      // The names are quoted for the shell.
      EXPECT_EQ(parent, "'" + exports[i].parent + "'");
      EXPECT_EQ(child, "'" + exports[i].child + "'");
      ExpectSame(Rigid3d(Eigen::Quaterniond(v[6], v[3], v[4], v[5]), Eigen::Vector3d(v[0], v[1], v[2])), want,
                 "ros2 static_transform_publisher");
      std::istringstream ros1(n["ros1_static_transform_publisher"].as<std::string>());
      std::string rosrun, pkg, node;
      double w[7];
      ros1 >> rosrun >> pkg >> node;
      for (double& x : w) ros1 >> x;
      ExpectSame(Rigid3d(Eigen::Quaterniond(w[6], w[3], w[4], w[5]), Eigen::Vector3d(w[0], w[1], w[2])), want,
                 "ros1 static_transform_publisher");
    }

    // The URDF file and each <joint> snippet, through urdfdom.
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(ExportsUrdf(exports));
    ASSERT_TRUE(model != nullptr);
    for (const ExportedTransform& t : exports) {
      urdf::JointConstSharedPtr joint;
      for (const auto& [name, j] : model->joints_) {
        if (j->parent_link_name == t.parent && j->child_link_name == t.child) joint = j;
      }
      ASSERT_TRUE(joint != nullptr) << t.parent << " -> " << t.child;
      const urdf::Pose& p = joint->parent_to_joint_origin_transform;
      double qx, qy, qz, qw;
      p.rotation.getQuaternion(qx, qy, qz, qw);
      ExpectSame(Rigid3d(Eigen::Quaterniond(qw, qx, qy, qz), Eigen::Vector3d(p.position.x, p.position.y, p.position.z)),
                 t.parent_from_child, "URDF " + t.name);
      const std::string snippet = "<robot name=\"r\"><link name=\"" + t.parent + "\"/><link name=\"" + t.child +
                                  "\"/>" + UrdfJointElement(t) + "</robot>";
      const urdf::ModelInterfaceSharedPtr one = urdf::parseURDF(snippet);
      ASSERT_TRUE(one != nullptr) << snippet;
      ASSERT_EQ(one->joints_.size(), 1u);
      const urdf::Pose& q = one->joints_.begin()->second->parent_to_joint_origin_transform;
      q.rotation.getQuaternion(qx, qy, qz, qw);
      ExpectSame(Rigid3d(Eigen::Quaterniond(qw, qx, qy, qz), Eigen::Vector3d(q.position.x, q.position.y, q.position.z)),
                 t.parent_from_child, "URDF <joint> " + t.name);
    }
  }
}

// What ROS users load: the intrinsics as camera_info YAML read back (by
// the project's camera file reader, as any YAML reader) to 1e-12; the
// hand-eye to a camera driver's link frame (REP 103 and a given offset),
// exported beside the optical one and parsed by urdfdom; easy_handeye's
// keys.
TEST(Exports, RosCameraInfoCameraLinkAndEasyHandeye) {
  const HandEyeScene scene = MakeHandEyeScene(HandEyeSpec());
  CalibrationEstimate truth = EstimateFromTruth(scene.dataset, scene.truth);
  truth.camera.distortion = {-0.11, 0.085, 0.0004, -0.0003, -0.02};
  const std::string info = CameraInfoYaml(truth.camera, "camera_optical_frame");
  const std::string path = ::testing::TempDir() + "/activecal_camera_info.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(info.c_str(), f);
    std::fclose(f);
  }
  const auto read = ReadCameraFile(path);
  ASSERT_TRUE(read.ok()) << read.message();
  EXPECT_EQ(read->format, "ROS camera_info");
  EXPECT_NEAR(read->camera.fx(), truth.camera.fx(), 1e-12 * truth.camera.fx());
  EXPECT_NEAR(read->camera.fy(), truth.camera.fy(), 1e-12 * truth.camera.fy());
  EXPECT_NEAR(read->camera.cx, truth.camera.cx, 1e-12 * truth.camera.cx);
  EXPECT_NEAR(read->camera.cy, truth.camera.cy, 1e-12 * truth.camera.cy);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(read->camera.distortion[i], truth.camera.distortion[i], 1e-15) << i;
  EXPECT_EQ(read->camera.width, truth.camera.width);
  const YAML::Node y = YAML::Load(info);
  EXPECT_EQ(y["projection_matrix"]["data"].size(), 12u);
  EXPECT_EQ(y["distortion_model"].as<std::string>(), "plumb_bob");

  for (const bool rep103 : {true, false}) {
    CameraLinkExport link;
    link.name = "camera_link";
    if (!rep103) {
      // A RealSense-like colour optical frame: 15 mm along the link's y and
      // REP 103's rotation.
      link.link_from_optical =
          Rigid3d(CameraLinkExport::Rep103LinkFromOptical().rotation, Eigen::Vector3d(0.0, 0.015, 0.0003));
    }
    const std::vector<ExportedTransform> exports = ExportedTransforms(scene.dataset, truth, nullptr, link);
    ASSERT_EQ(exports.size(), 3u);
    EXPECT_EQ(exports[1].name, "hand_eye_link");
    EXPECT_EQ(exports[1].child, "camera_link");
    ExpectSame(exports[1].parent_from_child * link.link_from_optical, truth.hand_from_camera, "hand_eye_link");
    if (rep103) {
      // The link's x axis is the optical z (forward), its z the optical -y (up).
      const Eigen::Matrix3d link_in_optical = truth.hand_from_camera.RotationMatrix().transpose() *
                                              exports[1].parent_from_child.RotationMatrix();
      EXPECT_LT((link_in_optical.col(0) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
      EXPECT_LT((link_in_optical.col(2) + Eigen::Vector3d::UnitY()).norm(), 1e-12);
    }
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(ExportsUrdf(exports));
    ASSERT_TRUE(model != nullptr);
    EXPECT_EQ(model->joints_.count("hand_eye_link_joint"), 1u);
    const YAML::Node e = YAML::Load(ResultText(EasyHandeyeDocument(scene.dataset, exports), ResultFormat::kYaml));
    EXPECT_TRUE(e["parameters"]["eye_on_hand"].as<bool>());
    EXPECT_EQ(e["parameters"]["tracking_base_frame"].as<std::string>(), "camera_link");
    EXPECT_EQ(e["parameters"]["robot_effector_frame"].as<std::string>(), scene.dataset.robot.frames.hand);
    const YAML::Node t = e["transformation"];
    ExpectSame(Rigid3d(Eigen::Quaterniond(t["qw"].as<double>(), t["qx"].as<double>(), t["qy"].as<double>(),
                                          t["qz"].as<double>()),
                       Eigen::Vector3d(t["x"].as<double>(), t["y"].as<double>(), t["z"].as<double>())),
               exports[1].parent_from_child, "easy_handeye transformation");
  }
}

}  // namespace
}  // namespace activecal

namespace activecal {
namespace {

// The per-image flags on nearly exact corners (0.02 px of noise, as the
// classic chessboard detector leaves on clean renders): a corner 0.15 px
// off is within any sub-pixel detector's precision and flags nothing; one
// 2 px off still flags its image, the floor named as the limit.
constexpr double kTinyNoisePx = 0.02;
constexpr double kWithinPrecisionPx = 0.14;  // per axis: a feature RMS of 0.14 px
constexpr double kOutlierPx = 2.0;

// The flagged observations after one corner of observation 1 is moved by
// (offset, offset) px, with the given floor.
std::vector<int> FlaggedWith(double offset, double floor, std::string* why, double* noise) {
  HandEyeSpec spec;
  spec.k1 = 0.0;
  spec.noise_px = kTinyNoisePx;
  spec.seed = 7;
  HandEyeScene scene = MakeHandEyeScene(spec);
  scene.dataset.observations[1].points[5].uv += Eigen::Vector2d(offset, offset);
  CalibrationOptions options;
  options.refine = ProgramDefaultOptions();
  auto run = CalibrateDataset(scene.dataset, options);
  EXPECT_TRUE(run.ok()) << run.message();
  if (!run.ok()) return {};
  UncertaintyOptions u;
  u.flag_floor_px = floor;
  auto summary = AnalyzeUncertainty(scene.dataset, run->refine, options.refine, u);
  EXPECT_TRUE(summary.ok()) << summary.message();
  if (!summary.ok()) return {};
  *noise = summary->noise.sigma_px;
  std::vector<int> flagged;
  for (const ImageResidual& r : summary->images) {
    if (!r.flagged) continue;
    flagged.push_back(r.observation);
    if (r.observation == 1) *why = r.why;
  }
  return flagged;
}

TEST(ImageFlags, NothingBelowTheFloorIsFlagged) {
  const double floor = UncertaintyOptions().flag_floor_px;
  std::string why;
  double noise = 0.0;
  // 0.14 px: above 4 times the measured noise, below the floor.
  EXPECT_TRUE(FlaggedWith(kWithinPrecisionPx, floor, &why, &noise).empty()) << why;
  EXPECT_LT(4.0 * noise, kWithinPrecisionPx);
  // Without the floor the relative test alone flags it.
  EXPECT_EQ(FlaggedWith(kWithinPrecisionPx, 0.0, &why, &noise), std::vector<int>{1});
  EXPECT_NE(why.find("times the noise"), std::string::npos) << why;
  // 2 px: flagged either way.
  EXPECT_EQ(FlaggedWith(kOutlierPx, floor, &why, &noise), std::vector<int>{1});
  UncertaintyOptions bad;
  bad.flag_floor_px = -1.0;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace activecal

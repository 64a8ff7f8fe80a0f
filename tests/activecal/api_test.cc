// The public API (activecal/activecal.h) on a scene made here from arrays:
// a chessboard seen from views around it by a camera on a fixed arm's hand.
// Exact data first (the answer to the truth), then noise (the truth within
// a few sigmas), then what a caller gets wrong (one Status naming the field).
#include "activecal/activecal.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace activecal::api {
namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d FromMatrix(const Matrix4& m) {
  Eigen::Matrix4d e;
  for (int i = 0; i < 16; ++i) e(i / 4, i % 4) = m[i];
  return Eigen::Isometry3d(e);
}

Matrix4 ToMatrix(const Eigen::Isometry3d& t) {
  Matrix4 m;
  for (int i = 0; i < 16; ++i) m[i] = t.matrix()(i / 4, i % 4);
  return m;
}

struct Scene {
  DatasetInput input;
  Eigen::Isometry3d hand_from_camera;
  Eigen::Isometry3d target_from_base;
  Intrinsics camera;
};

// A 6 x 9 chessboard (25 mm) in the target frame; the camera 0.45-0.65 m from
// it, tilted up to 30 deg, rolled about its axis; the base 0.6 m away.
Scene MakeScene(int views, double noise_px, unsigned seed, Setup setup = Setup::kEyeInHand) {
  Scene s;
  s.camera = {1280, 1024, 1400.0, 1395.0, 641.5, 509.0, {-0.05, 0.02, 0.0, 0.0, 0.0}};
  s.hand_from_camera = Eigen::Translation3d(0.03, -0.05, 0.11) *
                       Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1.0, 0.1).normalized());
  s.target_from_base = Eigen::Translation3d(0.1, -0.6, -0.3) * Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, noise_px);
  s.input.setup = setup;
  s.input.image_width = s.camera.width;
  s.input.image_height = s.camera.height;
  const Eigen::Vector3d centre(0.1, 0.0625, 0.0);
  for (int v = 0; v < views; ++v) {
    // The camera on a sphere cap above the board, looking at its centre.
    const double tilt = 0.52 * std::sqrt(std::abs(u(rng))), azimuth = M_PI * u(rng);
    const double distance = 0.55 + 0.1 * u(rng);
    const Eigen::Vector3d eye =
        centre + distance * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                                            -std::cos(tilt));
    const Eigen::Vector3d z = (centre - eye).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
    Eigen::Matrix3d r;
    r << x, z.cross(x), z;
    Eigen::Isometry3d target_from_camera = Eigen::Translation3d(eye) * Eigen::Quaterniond(r) *
                                           Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d::UnitZ());
    const Eigen::Isometry3d base_from_hand =
        s.target_from_base.inverse() * target_from_camera * s.hand_from_camera.inverse();
    View view;
    // eye_to_hand: the same numbers read as the camera fixed in the base
    // and the target on the hand (hand_from_target = target_from_base here).
    view.base_from_hand = ToMatrix(setup == Setup::kEyeInHand ? base_from_hand : base_from_hand.inverse());
    const Eigen::Isometry3d camera_from_target = target_from_camera.inverse();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 9; ++j) {
        const Eigen::Vector3d p(0.025 * j, 0.025 * i, 0.0);
        const Eigen::Vector3d c = camera_from_target * p;
        const double x1 = c.x() / c.z(), y1 = c.y() / c.z(), r2 = x1 * x1 + y1 * y1;
        const double radial = 1.0 + s.camera.distortion[0] * r2 + s.camera.distortion[1] * r2 * r2;
        view.object_points.push_back({p.x(), p.y(), p.z()});
        view.image_points.push_back({s.camera.cx + s.camera.fx * x1 * radial + n(rng),
                                     s.camera.cy + s.camera.fy * y1 * radial + n(rng)});
      }
    s.input.views.push_back(view);
  }
  return s;
}

double TranslationError(const Matrix4& a, const Eigen::Isometry3d& b) {
  return (FromMatrix(a).translation() - b.translation()).norm();
}
double RotationErrorDeg(const Matrix4& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(FromMatrix(a).rotation().transpose() * b.rotation()).angle() * 180.0 / M_PI;
}

TEST(Api, ExactArraysGiveTheTruth) {
  const Scene s = MakeScene(12, 0.0, 1);
  Dataset dataset;
  ASSERT_TRUE(MakeDataset(s.input, &dataset).ok());
  EXPECT_EQ(dataset.num_views(), 12);
  EXPECT_EQ(dataset.num_points(), 54);
  CalibrateOptions options;
  options.sigma_px = 0.1;  // noise-free data: the sigmas at a stated noise
  Result result;
  const Status status = Calibrate(dataset, options, &result);
  ASSERT_TRUE(status.ok()) << status.message;
  constexpr double kExactM = 1e-6, kExactDeg = 1e-5, kExactPx = 1e-4;
  EXPECT_LT(TranslationError(result.hand_eye.a_from_b, s.hand_from_camera), kExactM);
  EXPECT_LT(RotationErrorDeg(result.hand_eye.a_from_b, s.hand_from_camera), kExactDeg);
  ASSERT_EQ(result.stations.size(), 1u);
  EXPECT_LT(TranslationError(result.stations[0].a_from_b, s.target_from_base), kExactM);
  EXPECT_NEAR(result.intrinsics.fx, s.camera.fx, kExactPx);
  EXPECT_NEAR(result.intrinsics.fy, s.camera.fy, kExactPx);
  EXPECT_NEAR(result.intrinsics.cx, s.camera.cx, kExactPx);
  EXPECT_NEAR(result.intrinsics.distortion[0], s.camera.distortion[0], 1e-7);
  EXPECT_EQ(result.hand_eye.name, "hand_from_camera");
  // Exact data at a stated 0.1 px: the jackknife finds the model pessimistic
  // and the verdict says "check"; never unusable.
  EXPECT_NE(result.verdict, "unusable") << result.verdict_headline;
  for (double sigma : result.hand_eye.translation_sigma_mm) EXPECT_TRUE(std::isfinite(sigma) && sigma > 0.0);
  EXPECT_NE(result.result_yaml.find("activecal-result/1"), std::string::npos);
  EXPECT_NE(result.exports_urdf.find("<robot"), std::string::npos);
}

TEST(Api, NoisyArraysWithinTheirSigmas) {
  const Scene s = MakeScene(16, 0.3, 2);
  Dataset dataset;
  ASSERT_TRUE(MakeDataset(s.input, &dataset).ok());
  Result result;
  const Status status = Calibrate(dataset, {}, &result);
  ASSERT_TRUE(status.ok()) << status.message;
  // The pixel noise measured from the residuals, the hand-eye within 4
  // of its own sigmas per axis (a 1e-4 chance for each under the model).
  EXPECT_NEAR(result.noise_sigma_px, 0.3, 0.05);
  EXPECT_TRUE(result.noise_measured);
  const Eigen::Vector3d error =
      FromMatrix(result.hand_eye.a_from_b).translation() - s.hand_from_camera.translation();
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(1e3 * error[a]), 4.0 * result.hand_eye.translation_sigma_mm[a]);
  EXPECT_LT(RotationErrorDeg(result.hand_eye.a_from_b, s.hand_from_camera), 0.2);
  EXPECT_FALSE(result.intrinsics_sigmas.empty());
  EXPECT_EQ(result.verdict, "good") << result.verdict_headline;
}

TEST(Api, EyeToHandReadsTheSameNumbersBackwards) {
  const Scene s = MakeScene(12, 0.0, 3, Setup::kEyeToHand);
  Dataset dataset;
  ASSERT_TRUE(MakeDataset(s.input, &dataset).ok());
  CalibrateOptions options;
  options.sigma_px = 0.1;
  Result result;
  const Status status = Calibrate(dataset, options, &result);
  ASSERT_TRUE(status.ok()) << status.message;
  EXPECT_EQ(result.hand_eye.name, "base_from_camera");
  EXPECT_LT(TranslationError(result.hand_eye.a_from_b, s.hand_from_camera), 1e-6);
}

TEST(Api, WritesWhatTheProgramWrites) {
  const Scene s = MakeScene(10, 0.2, 4);
  Dataset dataset;
  ASSERT_TRUE(MakeDataset(s.input, &dataset).ok());
  Result result;
  ASSERT_TRUE(Calibrate(dataset, {}, &result).ok());
  const fs::path dir = fs::temp_directory_path() / ("activecal_api_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ASSERT_TRUE(WriteResult(result, (dir / "result.yaml").string()).ok());
  for (const char* f : {"result.yaml", "result_camera.yml", "result_exports.yaml", "result_exports.urdf",
                        "result_caminfo.yaml", "result_handeye.yaml"})
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  ASSERT_TRUE(WriteDataset(dataset, (dir / "data").string()).ok());
  Dataset again;
  ASSERT_TRUE(ReadDataset((dir / "data").string(), &again).ok());
  EXPECT_EQ(again.num_views(), 10);
  // Never over an input of the calibration.
  Result from_folder;
  ASSERT_TRUE(Calibrate(again, {}, &from_folder).ok());
  const Status over = WriteResult(from_folder, (dir / "data" / "dataset.yaml").string());
  EXPECT_EQ(over.code, StatusCode::kInvalidInput);
  EXPECT_NE(over.message.find("input"), std::string::npos) << over.message;
  EXPECT_EQ(WriteResult(result, (dir / "result.txt").string()).code, StatusCode::kInvalidInput);
  fs::remove_all(dir);
}

TEST(Api, MistakesAreOneStatusNamingTheField) {
  const Scene good = MakeScene(8, 0.0, 5);
  Dataset dataset;
  const auto refused = [&dataset](DatasetInput input, const std::string& names) {
    const Status s = MakeDataset(input, &dataset);
    EXPECT_EQ(s.code, StatusCode::kInvalidInput) << names;
    EXPECT_NE(s.message.find(names), std::string::npos) << s.message;
  };
  DatasetInput in = good.input;
  in.views[3].image_points.pop_back();
  refused(in, "views[3].image_points");
  in = good.input;
  in.views[2].image_points[5][0] = std::nan("");
  refused(in, "views[2]: point 5");
  in = good.input;
  (*in.views[1].base_from_hand)[0] = 2.0;  // not a rotation
  refused(in, "views[1].base_from_hand");
  in = good.input;
  in.views[0].joints = {0.1, 0.2};
  refused(in, "views[0]: give exactly one");
  in = good.input;
  in.image_width = 0;
  refused(in, "image_width");
  in = good.input;
  in.views.clear();
  refused(in, "views");

  ASSERT_TRUE(MakeDataset(good.input, &dataset).ok());
  Result result;
  CalibrateOptions options;
  options.loss = "l1";
  Status s = Calibrate(dataset, options, &result);
  EXPECT_EQ(s.code, StatusCode::kInvalidInput);
  EXPECT_NE(s.message.find("loss"), std::string::npos) << s.message;
  EXPECT_EQ(s.message.rfind("--", 0), std::string::npos) << "the API's fields have no dashes: " << s.message;
  options = {};
  options.free = "focal_lenght";
  EXPECT_FALSE(options.Validate().ok());
  EXPECT_EQ(Calibrate(Dataset(), {}, &result).code, StatusCode::kInvalidInput);
}

TEST(Api, NearRotationsRepairedAsTheReaderDoes) {
  // A controller's poses printed to 4-5 decimals: within 1e-3 of a rotation,
  // replaced by the nearest one with a warning; beyond, refused.
  Scene s = MakeScene(10, 0.2, 8);
  (*s.input.views[2].base_from_hand)[0] += 2e-4;
  Dataset dataset;
  ASSERT_TRUE(MakeDataset(s.input, &dataset).ok());
  ASSERT_EQ(dataset.warnings().size(), 1u);
  EXPECT_NE(dataset.warnings()[0].find("views[2].base_from_hand"), std::string::npos) << dataset.warnings()[0];
  (*s.input.views[2].base_from_hand)[0] += 0.05;
  const Status far = MakeDataset(s.input, &dataset);
  EXPECT_EQ(far.code, StatusCode::kInvalidInput);
  EXPECT_NE(far.message.find("views[2].base_from_hand"), std::string::npos) << far.message;
}

TEST(Api, InvertedPosesAreRefusedNamingTheReading) {
  Scene s = MakeScene(12, 0.1, 6);
  for (View& v : s.input.views) v.base_from_hand = ToMatrix(FromMatrix(*v.base_from_hand).inverse());
  Dataset dataset;
  ASSERT_TRUE(MakeDataset(s.input, &dataset).ok());
  Result result;
  const Status status = Calibrate(dataset, {}, &result);
  EXPECT_EQ(status.code, StatusCode::kPoseConvention) << status.message;
  EXPECT_NE(status.message.find("invert"), std::string::npos) << status.message;
}

TEST(Api, StopIsCancelled) {
  const Scene s = MakeScene(8, 0.2, 7);
  Dataset dataset;
  ASSERT_TRUE(MakeDataset(s.input, &dataset).ok());
  CalibrateOptions options;
  options.should_stop = [] { return true; };
  Result result;
  EXPECT_EQ(Calibrate(dataset, options, &result).code, StatusCode::kCancelled);
}

}  // namespace
}  // namespace activecal::api

// The activecal-result/1 document (estimation/refine/result.h) built from a
// small exact scene: its keys and values as datasets/FORMAT.md ("Result and
// plan files") lists them, the errors against the truth, the warnings, the
// YAML and JSON texts and the OpenCV camera file.
#include "estimation/refine/result.h"

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/refine/calibration.h"
#include "tests/estimation/refine/bundle_scene.h"

namespace activecal {
namespace {

// Exact data: the refinement reaches the truth to this (as in exact_test.cc).
constexpr double kExactPositionTolM = 1e-8;

// 3 stations x 6 postures, points and segments, no noise.
const testing::Scene& ExactScene() {
  static const testing::Scene scene = [] {
    testing::SceneSpec spec;
    spec.segments = true;
    return testing::MakeScene(spec);
  }();
  return scene;
}

const CalibrationRun& ExactRun() {
  static const CalibrationRun run = [] {
    auto r = CalibrateDataset(ExactScene().dataset, CalibrationOptions());
    CHECK(r.ok()) << r.message();
    return *r;
  }();
  return run;
}

ResultInput Input(const CalibrationRun& run, const RefineOptions& options, const GroundTruth* truth) {
  ResultInput in;
  in.dataset = &ExactScene().dataset;
  in.dataset_path = "datasets/exact_scene";
  in.run = &run;
  in.options = &options;
  in.truth = truth;
  return in;
}

void ExpectPose(const YAML::Node& n, const Rigid3d& pose) {
  ASSERT_TRUE(n["rotation"]);
  ASSERT_EQ(n["rotation"].size(), 3u);
  const Eigen::Matrix3d r = pose.RotationMatrix();
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(n["rotation"][i].size(), 3u);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(n["rotation"][i][j].as<double>(), r(i, j));
  }
  ASSERT_EQ(n["translation"].size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(n["translation"][i].as<double>(), pose.translation[i]);
}

void ExpectEstimate(const YAML::Node& section, const CalibrationEstimate& e) {
  ASSERT_EQ(section["stations"].size(), e.world_from_base.size());
  for (size_t k = 0; k < e.world_from_base.size(); ++k) {
    const Pose2d p = Rigid3ToPlanar(e.world_from_base[k]);
    const YAML::Node s = section["stations"][k];
    EXPECT_EQ(s["x"].as<double>(), p.x);
    EXPECT_EQ(s["y"].as<double>(), p.y);
    EXPECT_EQ(s["theta"].as<double>(), p.theta);
    EXPECT_FALSE(s["world_from_base"]) << "planar bases have no full pose";
  }
  const YAML::Node c = section["camera"];
  EXPECT_EQ(c["focal_length"].as<double>(), e.camera.focal_length);
  EXPECT_EQ(c["scale_x"].as<double>(), e.camera.scale_x);
  ASSERT_EQ(c["principal_point"].size(), 2u);
  EXPECT_EQ(c["principal_point"][0].as<double>(), e.camera.cx);
  EXPECT_EQ(c["principal_point"][1].as<double>(), e.camera.cy);
  ASSERT_EQ(c["distortion"].size(), 2u);  // the paper's k1, k2
  EXPECT_EQ(c["distortion"][0].as<double>(), e.camera.distortion[0]);
  ExpectPose(section["hand_from_camera"], e.hand_from_camera);
}

TEST(CalibrationResult, DocumentHoldsBothMethodsAndTheErrors) {
  const testing::Scene& scene = ExactScene();
  const CalibrationRun& run = ExactRun();
  const RefineOptions options;
  auto result = BuildCalibrationResult(Input(run, options, &scene.truth));
  ASSERT_TRUE(result.ok()) << result.message();
  const YAML::Node& doc = result->document;

  EXPECT_EQ(doc["format"].as<std::string>(), "activecal-result/1");
  EXPECT_EQ(doc["dataset"].as<std::string>(), "datasets/exact_scene");
  EXPECT_FALSE(doc["images"]) << "a dataset with features has no images block";

  // closed_form: the paper's closed form when it succeeded, else the
  // refinement's seed, named under `method`.
  const YAML::Node cf = doc["closed_form"];
  ASSERT_TRUE(cf);
  if (run.closed_form_ok) {
    EXPECT_EQ(result->closed, &run.closed_form_estimate);
    EXPECT_EQ(cf["method"].as<std::string>(), "closed form (" + run.closed_form_variant + ")");
    EXPECT_EQ(result->closed_rms_px, run.closed_form.reprojection_rms_px);
  } else {
    EXPECT_EQ(cf["method"].as<std::string>(),
              run.refine.seed + " (closed form failed: " + run.closed_form_message + ")");
  }
  EXPECT_EQ(cf["method"].as<std::string>(), result->closed_method);
  std::printf("closed_form.method: %s\n", result->closed_method.c_str());
  EXPECT_EQ(cf["reprojection_rms_px"].as<double>(), result->closed_rms_px);
  ExpectEstimate(cf, *result->closed);
  EXPECT_FALSE(cf["stations"][0]["covariance"]) << "the closed form has no covariance";

  // refined: the estimate, its covariance and the solve.
  const YAML::Node rf = doc["refined"];
  const RefineSummary& summary = run.refine.summary;
  ASSERT_TRUE(rf);
  ExpectEstimate(rf, summary.estimate);
  for (size_t k = 0; k < scene.truth.planar_stations.size(); ++k) {
    EXPECT_NEAR(rf["stations"][k]["x"].as<double>(), scene.truth.planar_stations[k].x, kExactPositionTolM);
    EXPECT_NEAR(rf["stations"][k]["y"].as<double>(), scene.truth.planar_stations[k].y, kExactPositionTolM);
    const YAML::Node cov = rf["stations"][k]["covariance"];
    ASSERT_EQ(cov.size(), 3u) << "x, y, theta";
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(cov[i].size(), 3u);
      for (int j = 0; j < 3; ++j) EXPECT_EQ(cov[i][j].as<double>(), summary.station_covariance[k](i, j));
    }
  }
  EXPECT_EQ(rf["reprojection_rms_px"].as<double>(), summary.reprojection_rms_px);
  EXPECT_EQ(rf["iterations"].as<int>(), summary.iterations);
  EXPECT_EQ(rf["solve_seconds"].as<double>(), summary.solve_seconds);
  EXPECT_EQ(rf["termination"].as<std::string>(), summary.termination);
  EXPECT_TRUE(rf["outliers"].IsSequence());
  EXPECT_EQ(rf["outliers"].size(), 0u) << "exact data";
  EXPECT_EQ(rf["final_cost"].as<double>(), summary.final_cost);
  EXPECT_EQ(rf["jacobian_rank"].as<int>(), run.refine.observability.information.rank);
  EXPECT_EQ(rf["jacobian_columns"].as<int>(), run.refine.observability.information.num_columns);
  EXPECT_EQ(rf["jacobian_condition"].as<double>(), run.refine.observability.information.condition);
  EXPECT_TRUE(rf["fixed_unobservable"].IsSequence());
  EXPECT_EQ(rf["fixed_unobservable"].size(), 0u);

  // Exact data that fits: nothing to warn about, and no `warnings` key.
  EXPECT_TRUE(result->warnings.empty());
  EXPECT_FALSE(doc["warnings"]);

  // errors: both methods against the truth.
  ASSERT_TRUE(result->closed_errors && result->refined_errors);
  const YAML::Node errors = doc["errors"];
  ASSERT_TRUE(errors);
  for (const auto& [key, e] : {std::pair<const char*, const EstimateErrors*>{"closed_form", &*result->closed_errors},
                               {"refined", &*result->refined_errors}}) {
    const YAML::Node n = errors[key];
    ASSERT_TRUE(n) << key;
    ASSERT_EQ(n["station_position_m"].size(), 3u) << key;
    ASSERT_EQ(n["station_heading_rad"].size(), 3u) << key;
    EXPECT_EQ(n["station_position_rms_m"].as<double>(), e->position_rms_m) << key;
    EXPECT_EQ(n["station_heading_rms_rad"].as<double>(), e->heading_rms_rad) << key;
    EXPECT_EQ(n["focal_length"].as<double>(), e->focal_length) << key;
    EXPECT_EQ(n["scale_x"].as<double>(), e->scale_x) << key;
  }
  EXPECT_LT(errors["refined"]["station_position_rms_m"].as<double>(), kExactPositionTolM);
}

TEST(CalibrationResult, NoTruthNoErrorsAndImageCounts) {
  const CalibrationRun& run = ExactRun();
  const RefineOptions options;
  ResultInput in = Input(run, options, nullptr);
  in.images = ResultImages{12, 10, 2, 4, "out/detections.json"};
  auto result = BuildCalibrationResult(in);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_FALSE(result->closed_errors);
  EXPECT_FALSE(result->document["errors"]);
  const YAML::Node images = result->document["images"];
  ASSERT_TRUE(images);
  EXPECT_EQ(images["total"].as<int>(), 12);
  EXPECT_EQ(images["detected"].as<int>(), 10);
  EXPECT_EQ(images["left_out"].as<int>(), 2);
  EXPECT_EQ(images["reused_detections"].as<int>(), 4);
  EXPECT_EQ(images["detections"].as<std::string>(), "out/detections.json");
}

// A failed closed form: the section holds the refinement's winning seed,
// its RMS evaluated on the refinement's problem.
TEST(CalibrationResult, FailedClosedFormWritesTheWinningSeed) {
  const testing::Scene& scene = ExactScene();
  CalibrationRun run = ExactRun();
  run.closed_form_ok = false;
  run.closed_form_message = "too few views";
  run.seeds = {NamedSeed{"nominal", NominalCalibration(scene.dataset)},
               NamedSeed{"truth", EstimateFromTruth(scene.dataset, scene.truth)}};
  run.refine.seed = "truth";
  const RefineOptions options;
  auto result = BuildCalibrationResult(Input(run, options, &scene.truth));
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_EQ(result->closed, &run.seeds[1].estimate);
  EXPECT_EQ(result->document["closed_form"]["method"].as<std::string>(), "truth (closed form failed: too few views)");
  EXPECT_LT(result->closed_rms_px, 1e-6) << "the truth reprojects exactly";
  EXPECT_LT(result->closed_errors->position_rms_m, kExactPositionTolM);

  run.refine.seed = "missing";
  EXPECT_FALSE(BuildCalibrationResult(Input(run, options, nullptr)).ok());
}

TEST(CalibrationResult, WarningsGoIntoTheDocument) {
  const testing::Scene& scene = ExactScene();
  CalibrationRun run = ExactRun();
  run.refine.summary.converged = false;
  run.refine.summary.termination = "NO_CONVERGENCE";
  run.refine.fixed_by_observability = {RefineParameter::kScaleX};
  const RefineOptions options;
  auto result = BuildCalibrationResult(Input(run, options, nullptr));
  ASSERT_TRUE(result.ok()) << result.message();
  ASSERT_EQ(result->warnings.size(), 2u);
  EXPECT_EQ(result->warnings[0],
            "the data cannot determine scale_x: fixed at the seed's values (--fix_unobservable), so they are "
            "not estimated");
  EXPECT_EQ(result->warnings[1], "the refinement did not converge: NO_CONVERGENCE");
  const YAML::Node w = result->document["warnings"];
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].as<std::string>(), result->warnings[1]);
  EXPECT_EQ(result->document["refined"]["fixed_unobservable"][0].as<std::string>(), "scale_x");

  // A misfit: the RMS more than three sigmas.
  RefineResult misfit = ExactRun().refine;
  misfit.summary.reprojection_rms_px = 5.0;
  const std::vector<std::string> lines = CalibrationWarnings(scene.dataset, misfit, 1.0);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "reprojection RMS 5 px is 5 times --sigma_px=1: the data do not fit the model (outliers, "
                      "a wrong --sigma_px or bad features)");
}

TEST(CalibrationResult, YamlAndJsonTextsReadBackToTheSameNumbers) {
  const RefineOptions options;
  auto result = BuildCalibrationResult(Input(ExactRun(), options, &ExactScene().truth));
  ASSERT_TRUE(result.ok()) << result.message();
  const std::string yaml = ResultText(result->document, ResultFormat::kYaml);
  const std::string json = ResultText(result->document, ResultFormat::kJson);
  ASSERT_FALSE(yaml.empty());
  EXPECT_EQ(yaml.back(), '\n');
  EXPECT_EQ(json.front(), '{');
  EXPECT_EQ(json.back(), '\n');
  const CalibrationEstimate& e = ExactRun().refine.summary.estimate;
  for (const std::string& text : {yaml, json}) {
    const YAML::Node doc = YAML::Load(text);  // yaml-cpp reads JSON too
    EXPECT_EQ(doc["format"].as<std::string>(), "activecal-result/1");
    EXPECT_EQ(doc["refined"]["camera"]["focal_length"].as<double>(), e.camera.focal_length);
    EXPECT_EQ(doc["refined"]["stations"][2]["theta"].as<double>(), Rigid3ToPlanar(e.world_from_base[2]).theta);
    EXPECT_EQ(doc["errors"]["refined"]["station_position_m"].size(), 3u);
  }
}

TEST(CalibrationResult, CameraFileReadsBackInOpenCv) {
  const CalibrationEstimate& e = ExactRun().refine.summary.estimate;
  cv::FileStorage fs(CameraFileText(e), cv::FileStorage::READ | cv::FileStorage::MEMORY);
  ASSERT_TRUE(fs.isOpened());
  int width = 0, height = 0;
  fs["image_width"] >> width;
  fs["image_height"] >> height;
  EXPECT_EQ(width, e.camera.width);
  EXPECT_EQ(height, e.camera.height);
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  ASSERT_EQ(k.rows, 3);
  ASSERT_EQ(k.cols, 3);
  const cv::Matx33d expected = ToOpenCvCameraMatrix(e.camera);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(k.at<double>(i, j), expected(i, j));
  EXPECT_EQ(d.total(), 5u);
}

}  // namespace
}  // namespace activecal

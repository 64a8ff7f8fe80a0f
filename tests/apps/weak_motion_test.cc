// Weak motion named end to end: a fixed-arm eye-in-hand chessboard set
// whose relative rotations are all under 10 deg (tests/estimation/refine/
// hand_eye_scene.h), calibrated with the camera's intrinsics held as a
// user with a calibrated camera would: the console warns, the result's
// refined.uncertainty.motion says weak, and the report's verdict is
// "Check" naming the hand-eye translation and the motion that would fix it.
// The same scene with ordinary motion stays silent.
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "tests/apps/app_runner.h"
#include "tests/estimation/refine/hand_eye_scene.h"

namespace activecal::apptest {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Calibrated {
  Result program;
  std::string html;
  YAML::Node motion;
};

Calibrated Calibrate(const testing::HandEyeSpec& spec, const TempDir& tmp) {
  testing::HandEyeScene scene = testing::MakeHandEyeScene(spec);
  scene.dataset.camera.camera = scene.truth.camera;
  Calibrated r;
  const std::string dir = tmp.Sub("dataset");
  EXPECT_TRUE(WriteDataset(scene.dataset, dir).ok());
  r.program = RunProgram("activecal_calibrate", "--dataset=" + Quote(dir) + " --out=" + Quote(tmp.Sub("result.yaml")) +
                                                    " --report=" + Quote(tmp.Sub("report")) +
                                                    " --fix=focal_length,scale_x,principal_point");
  r.html = ReadAll(tmp.Sub("report") + "/report.html");
  if (r.program.exit_code == 0) r.motion = YAML::LoadFile(tmp.Sub("result.yaml"))["refined"]["uncertainty"]["motion"];
  return r;
}

TEST(WeakMotion, RotationsUnderTenDegreesGetCheckNamingTheHandEyeTranslation) {
  testing::HandEyeSpec spec;
  spec.views = 16;
  spec.tilt_rad = 6.0 * kDeg;
  spec.roll_rad = 3.0 * kDeg;
  spec.azimuth_span_rad = 0.1;
  spec.x_across_base_y = true;
  TempDir tmp("activecal_weak_motion");
  const Calibrated r = Calibrate(spec, tmp);
  ASSERT_EQ(r.program.exit_code, 0) << r.program.err;
  ASSERT_TRUE(r.motion.IsMap());
  EXPECT_LT(r.motion["max_relative_rotation_deg"].as<double>(), 10.0);
  EXPECT_TRUE(r.motion["weak"].as<bool>());
  EXPECT_NE(r.program.err.find("weak motion"), std::string::npos) << r.program.err;
  EXPECT_NE(r.html.find("Verdict: Check"), std::string::npos);
  EXPECT_NE(r.html.find("weak motion"), std::string::npos);
  EXPECT_NE(r.html.find("hand_from_camera.translation"), std::string::npos);
  EXPECT_NE(r.html.find("about at least two different axes"), std::string::npos);
}

TEST(WeakMotion, OrdinaryMotionIsSilent) {
  TempDir tmp("activecal_weak_motion");
  const Calibrated r = Calibrate(testing::HandEyeSpec(), tmp);
  ASSERT_EQ(r.program.exit_code, 0) << r.program.err;
  ASSERT_TRUE(r.motion.IsMap());
  EXPECT_FALSE(r.motion["weak"].as<bool>());
  EXPECT_EQ(r.program.err.find("weak motion"), std::string::npos) << r.program.err;
  EXPECT_EQ(r.html.find("weak motion"), std::string::npos);
}

}  // namespace
}  // namespace activecal::apptest

// The lens model's own uncertainty (CalibrationOptions::distortion_trial,
// UncertaintyOptions::model_alternative): on the fixed-arm chessboard scene
// a lens with real tangential terms calibrated with k1, k2 is caught by the
// likelihood-ratio test and every sigma widens by the richer fit's
// difference; a lens without them is not; the library tries nothing unless
// asked.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "estimation/refine/calibration.h"
#include "estimation/refine/uncertainty.h"
#include "tests/estimation/refine/hand_eye_scene.h"

namespace activecal {
namespace {

// Tangential terms a real lens has (OpenCV fits of webcams: 1e-3 to 1e-2):
// about 1.5 px at the image corners here, seen through 0.3 px noise.
constexpr double kP1 = 0.006, kP2 = -0.005;

struct Calibrated {
  testing::HandEyeScene scene;
  CalibrationOptions options;
  CalibrationRun run;
};

Calibrated Calibrate(const testing::HandEyeSpec& spec, bool trial) {
  Calibrated c;
  c.scene = testing::MakeHandEyeScene(spec);
  c.options.refine = ProgramDefaultOptions();
  if (trial) c.options.distortion_trial = {false, false, true, true, true};
  auto run = CalibrateDataset(c.scene.dataset, c.options);
  EXPECT_TRUE(run.ok()) << run.message();
  if (run.ok()) c.run = *run;
  return c;
}

UncertaintySummary Analyze(const Calibrated& c, bool with_alternative) {
  UncertaintyOptions u;
  if (with_alternative) {
    u.model_alternative = c.run.lens_alternative;
    u.model_alternative_name = c.run.lens_alternative_name;
  }
  auto s = AnalyzeUncertainty(c.scene.dataset, c.run.refine, c.options.refine, u);
  EXPECT_TRUE(s.ok()) << s.message();
  return s.ok() ? *s : UncertaintySummary();
}

TEST(LensModel, RealTangentialTermsWidenEverySigmaByTheDifference) {
  testing::HandEyeSpec spec;
  spec.k1 = -0.1;
  spec.p1 = kP1;
  spec.p2 = kP2;
  const Calibrated c = Calibrate(spec, true);
  ASSERT_TRUE(c.run.lens_alternative.has_value()) << c.run.distortion_trial;
  EXPECT_NE(c.run.distortion_trial.find("the data call for them"), std::string::npos) << c.run.distortion_trial;
  // The alternative found the lens's tangential terms.
  EXPECT_NEAR(c.run.lens_alternative->camera.distortion[2], kP1, 0.5 * std::abs(kP1));
  EXPECT_NEAR(c.run.lens_alternative->camera.distortion[3], kP2, 0.5 * std::abs(kP2));
  // The answer is the model asked for.
  EXPECT_EQ(c.run.refine.summary.estimate.camera.distortion[2], 0.0);
  const UncertaintySummary plain = Analyze(c, false), widened = Analyze(c, true);
  ASSERT_TRUE(widened.model_shift_included);
  EXPECT_FALSE(plain.model_shift_included);
  for (int i = 0; i < 3; ++i) {
    const double shift = widened.hand_eye_shift_translation_m[i];
    const double sigma = plain.hand_eye.translation_sigma_m[i];
    EXPECT_NEAR(widened.hand_eye.translation_sigma_m[i], std::sqrt(sigma * sigma + shift * shift), 1e-12) << i;
  }
  ASSERT_EQ(plain.column_sigmas.size(), widened.column_sigmas.size());
  for (size_t k = 0; k < plain.column_sigmas.size(); ++k)
    EXPECT_GE(widened.column_sigmas[k].second, plain.column_sigmas[k].second) << plain.column_sigmas[k].first;
  EXPECT_NE(widened.model_shift_message.find("p1, p2"), std::string::npos) << widened.model_shift_message;
}

TEST(LensModel, ALensWithoutTangentialTermsIsNotCaught) {
  testing::HandEyeSpec spec;
  spec.k1 = -0.1;
  const Calibrated c = Calibrate(spec, true);
  EXPECT_FALSE(c.run.lens_alternative.has_value()) << c.run.distortion_trial;
  EXPECT_NE(c.run.distortion_trial.find("not called for"), std::string::npos) << c.run.distortion_trial;
}

TEST(LensModel, TheLibraryTriesNothingUnlessAsked) {
  testing::HandEyeSpec spec;
  spec.p1 = kP1;
  const Calibrated c = Calibrate(spec, false);
  EXPECT_TRUE(c.run.distortion_trial.empty());
  EXPECT_FALSE(c.run.lens_alternative.has_value());
}

}  // namespace
}  // namespace activecal

// Outlier stress: the corridor scene with half its features
// outliers (activecal_simulate --outlier_rate=0.5: each displaced by 15-30
// px) through activecal_calibrate with a robust loss must converge (station
// positions within a named tolerance of the truth) or refuse with one clear
// line, never NaN. 6 stations x 3 postures keep a run near 3 s (most of it
// RANSAC in the closed form, whose hopeless samples run long at 50%).
//
// Measured (Release, seeds 1-5 of this setup, station position RMS m):
//   cauchy alone:                       0.43 0.17 0.19 0.47 0.11
//   cauchy + odometry prior 0.1 m/0.03: 0.10 0.09 0.10 0.06 0.07
//   the odometry seed itself:           0.14 0.15 0.15 0.18 0.13
// so without a prior the robust fit can end worse than the odometry it
// starts from (a station drifts along its weakly determined direction,
// taking more features as outliers); with the odometry prior the scenario
// states (nominal.odometry_sigma_*), it improves on it in every seed.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

const std::string kCorridor = ACTIVECAL_SOURCE_DIR "/datasets/scenarios/corridor.yaml";
// With the odometry prior: within this of the truth (RMS over stations) and
// better than the odometry seed.
constexpr double kOutlierStationRmsM = 0.2;
// Without a prior: loose, a result must at least be in the right place.
constexpr double kOutlierStationRmsLooseM = 0.6;

class OutlierStress : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("activecal_outliers");
    const Result r = RunProgram("activecal_simulate", "--scenario=" + Quote(kCorridor) +
                                                          " --outlier_rate=0.5 --postures=3 --seed=1 --out=" +
                                                          Quote(tmp_->Sub("corridor")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }

  // RMS over stations of the odometry seed's horizontal position error.
  static double OdometryRmsM() {
    auto dataset = ReadDataset(tmp_->Sub("corridor"));
    EXPECT_TRUE(dataset.ok()) << dataset.message();
    auto truth = ReadGroundTruth(tmp_->Sub("corridor"), *dataset);
    EXPECT_TRUE(truth.ok()) << truth.message();
    double sum = 0.0;
    for (size_t k = 0; k < dataset->stations.size(); ++k) {
      const Pose2d& o = *dataset->stations[k].odometry;
      const Pose2d& t = truth->planar_stations[k];
      sum += (o.x - t.x) * (o.x - t.x) + (o.y - t.y) * (o.y - t.y);
    }
    return std::sqrt(sum / dataset->stations.size());
  }

  // Runs activecal_calibrate with `flags`; on success returns the refined
  // station position RMS error against the truth, on a refusal -1.
  // `ambiguous`, when given: whether the result reports another minimum the
  // data cannot tell from the answer (refined.search.ambiguities).
  static double Calibrate(const std::string& flags, bool* ambiguous = nullptr) {
    TempDir out("activecal_outliers_out");
    const std::string file = out.Sub("result.yaml");
    const Result r = RunProgram("activecal_calibrate",
                                "--dataset=" + Quote(tmp_->Sub("corridor")) + " --out=" + Quote(file) + " " + flags);
    EXPECT_FALSE(r.signaled) << r.err;
    if (r.exit_code != 0) {
      ExpectCleanFailure(r, "activecal_calibrate", {}, r.exit_code == 3 ? 3 : 1);  // 3: unusable result
      return -1.0;
    }
    const std::string text = ReadAll(file);
    EXPECT_FALSE(HasNonFinite(text)) << text;
    const YAML::Node doc = YAML::Load(text);
    const double rms = doc["errors"]["refined"]["station_position_rms_m"].as<double>();
    if (ambiguous) *ambiguous = doc["refined"]["search"]["ambiguities"].size() > 0;
    std::printf("%s: station position RMS %.3f m (odometry seed %.3f m)\n", flags.c_str(), rms, OdometryRmsM());
    // Half the features are outliers: the program must say so.
    EXPECT_NE(r.err.find("are outliers"), std::string::npos) << r.err;
    return rms;
  }

  static TempDir* tmp_;
};
TempDir* OutlierStress::tmp_ = nullptr;

TEST_F(OutlierStress, CauchyWithOdometryPriorConverges) {
  const double rms = Calibrate("--loss=cauchy --odometry_sigma_xy_m=0.1 --odometry_sigma_theta_rad=0.03");
  if (rms < 0.0) return;  // a clean refusal is acceptable
  EXPECT_LT(rms, kOutlierStationRmsM);
  EXPECT_LT(rms, OdometryRmsM());
}

// Without the prior, 3 postures a station at 5-8 m with half the features
// outliers leave a station's mirror image (about the landmark's normal
// plane) as likely as the station: the answer may be either, and then the
// result must say so.
TEST_F(OutlierStress, CauchyAloneConvergesLoosely) {
  bool ambiguous = false;
  const double rms = Calibrate("--loss=cauchy", &ambiguous);
  if (rms < 0.0) return;
  if (!ambiguous) {
    EXPECT_LT(rms, kOutlierStationRmsLooseM);
  }
  EXPECT_LT(rms, kOutlierStationRmsLooseM * 2.0);
}

}  // namespace
}  // namespace activecal::apptest

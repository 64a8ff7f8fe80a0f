// A residual of one's own in the joint refinement: the hand-eye's offset
// along the flange's z axis measured with a tape (110 mm, sigma 0.5 mm) is
// added to the Ceres problem of activecal's refinement
// (estimation/refine/problem.h) before it is solved, as ceres-solver's
// examples add theirs. The scene is the installed fixed_arm scenario
// (datasets/scenarios/), simulated with its truth.
//
//   custom_residual [scenario.yaml]
#include <cstdio>
#include <memory>
#include <string>

#include <ceres/ceres.h>

#include "estimation/refine/calibration.h"
#include "estimation/refine/options.h"
#include "estimation/refine/problem.h"
#include "estimation/simulation/simulate.h"

// The measured z of hand_from_camera's translation; the block is [qw, qx,
// qy, qz, tx, ty, tz] (estimation/refine/chain.h). Whitened to its sigma, as
// every residual of the problem.
struct TapeMeasureCost {
  TapeMeasureCost(double z_m, double sigma_m) : z_m(z_m), sigma_m(sigma_m) {}
  template <typename T>
  bool operator()(const T* hand_from_camera, T* residual) const {
    residual[0] = (hand_from_camera[6] - T(z_m)) / T(sigma_m);
    return true;
  }
  static ceres::CostFunction* Create(double z_m, double sigma_m) {
    return new ceres::AutoDiffCostFunction<TapeMeasureCost, 1, 7>(new TapeMeasureCost(z_m, sigma_m));
  }
  double z_m, sigma_m;
};

int main(int argc, char** argv) {
  using namespace activecal;
  const std::string path = argc > 1 ? argv[1] : std::string(ACTIVECAL_DATA_DIR) + "/scenarios/fixed_arm.yaml";
  auto scenario = ReadScenario(path);
  if (!scenario.ok()) return std::fprintf(stderr, "%s\n", scenario.message().c_str()), 1;
  scenario->postures_per_station = 8;  // few views: the tape measure matters
  auto sim = Simulate(*scenario, /*seed=*/7);
  if (!sim.ok()) return std::fprintf(stderr, "%s\n", sim.message().c_str()), 1;
  const double truth_z = sim->truth.hand_from_camera.translation.z();
  // The closed form of the whole chain seeds the refinement, as in activecal_calibrate.
  const RefineOptions options = ProgramDefaultOptions();
  CalibrationOptions calibration;
  calibration.refine = options;
  auto seed = BestClosedForm(sim->dataset, calibration);
  if (!seed.ok()) return std::fprintf(stderr, "closed form: %s\n", seed.message().c_str()), 1;
  for (const bool tape : {false, true}) {
    auto problem = BuildProblem(sim->dataset, seed->estimate, options);
    if (!problem.ok()) return std::fprintf(stderr, "%s\n", problem.message().c_str()), 1;
    if (tape) {
      (*problem)->problem().AddResidualBlock(TapeMeasureCost::Create(truth_z + 0.0002, 0.0005), nullptr,
                                             (*problem)->hand_from_camera_block());
    }
    const RefineSummary summary = Solve(problem->get());
    std::printf("%-22s hand-eye z %.2f mm (truth %.2f), RMS %.3f px, %s\n",
                tape ? "with the tape measure:" : "images alone:",
                1e3 * summary.estimate.hand_from_camera.translation.z(), 1e3 * truth_z,
                summary.reprojection_rms_px, summary.converged ? "converged" : "NOT converged");
    if (!summary.converged) return 1;
  }
  return 0;
}

// The main job on one dataset: the closed form of the whole chain
// (estimation/closed_form/chain_closed_form.h: intrinsics, hand-eye and every
// station from all views), then ONE joint refinement (estimation/refine/
// refine.h) started from it. Only when that refinement's result is not
// credible (CredibleResult below) are the other seeds (nominal values,
// per-view PnP, the OpenCV pipeline) refined too, the lowest final cost
// winning. activecal_calibrate and the experiments run this.
#ifndef ACTIVECAL_ESTIMATION_REFINE_CALIBRATION_H_
#define ACTIVECAL_ESTIMATION_REFINE_CALIBRATION_H_

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "estimation/refine/global_search.h"
#include "estimation/refine/refine.h"
#include "estimation/refine/seeds.h"
#include "estimation/closed_form/chain_closed_form.h"
#include "estimation/dataset/dataset.h"
#include "geometry/status.h"

namespace activecal {

struct CalibrationOptions {
  RefineOptions refine;
  // The closed form of the whole chain.
  ChainClosedFormOptions closed_form;
  // The refinement's seeds (estimation/refine/seeds.h): which kinds, and the
  // size up to which the OpenCV pipeline runs. Where the nominal hand-eye
  // is far from the truth and the closed form fails (a real arm with its
  // camera mounted at 90 degrees), the OpenCV seed is the one near the
  // global minimum; elsewhere its higher cost leaves it unused. Which seeds
  // are all refined (multi-start) is refine.driver.refine_every_seed.
  SeedOptions seeds;
  // Refine the other seeds only when the closed form's refinement is not
  // credible (true), or always, as a multi-start over every seed (false).
  bool other_seeds_only_when_needed = true;
  // The lens model's own uncertainty: after the refinement, the
  // distortion coefficients named here (k1, k2, p1, p2, k3) that it held
  // are freed in one more refinement started from its solution (those the
  // observability check cannot determine stay held). When the cost falls
  // by more than chance allows (a likelihood-ratio test: the fall in the
  // sum of squared whitened residuals over the richer fit's variance
  // factor, against chi-square with one degree of freedom per coefficient
  // at distortion_trial_confidence) the data call for the richer model,
  // and the simpler answer may be biased by the difference: the run keeps
  // the richer fit as lens_alternative and the sigmas include the
  // difference (uncertainty.h). The answer itself is not replaced: on real
  // sets the test passes on the robot's pose error too (residuals shared
  // by a view are not independent), and a free p1, p2 then trades with the
  // principal point (Tabb's set: p1, p2 = 0.017, 0.014 and the centre 100
  // px off, the hand-eye 5.5 deg from the authors'); where the tangential
  // terms are real (the ros-industrial ChArUco set) the k1, k2 answer is
  // 0.5 deg off the joint BA's camera rotation with sigma 0.09 deg, the
  // five-term one 0.17 deg. Either way the widened sigma holds. (Which
  // model is right the data do not say: held-out views, refitted in 8
  // folds, favour the five terms on Tabb's set, by 4 standard errors, and
  // the two on the ChArUco set, the opposite of the published answers.)
  // Default none (the library keeps the caller's model);
  // activecal_calibrate tries p1, p2, k3 unless the user names distortion.
  std::array<bool, 5> distortion_trial = {false, false, false, false, false};
  double distortion_trial_confidence = 0.999;
  // After the refinement, the search for other minima along the stations'
  // weakest axes (global_search.h): a lower one replaces the answer, one
  // the data cannot tell from it is reported and widens the sigmas.
  GlobalSearchOptions search;

  Status Validate() const;
};

// Whether a refinement's result can stand without trying other seeds: it
// converged, its reprojection RMS is at most kMisfitFactor sigma_px and at
// most kOutlierFractionWarn of the features are outliers -- the same tests
// after which the result file warns that the data do not fit (refine/
// result.h) -- and no station's position is uncertain to more than
// kFlatStationFraction of its distance to the landmark. That last is the
// threshold effect: where the landmark spans few pixels for the noise (the
// corridor at 1 px: 5-8 % of 5-8 m) the cost has several minima, and one
// solve from the closed form ended above the lowest in 16-18 of 200 trials;
// the bundled corridor's stations are within 2.2 %, a near view's far less.
inline constexpr double kMisfitFactor = 3.0;
inline constexpr double kOutlierFractionWarn = 0.2;
inline constexpr double kFlatStationFraction = 0.03;
bool CredibleResult(const Dataset& dataset, const RefineResult& result, double sigma_px, std::string* why = nullptr);
// The largest, over the stations, standard deviation of a station's
// position (its covariance's largest axis, scaled to the measured noise:
// (RMS / sigma_px)^2) over its distance to the landmark; `station` the one.
// 0 without a covariance.
double StationSpread(const RefineSummary& summary, double sigma_px, int* station = nullptr);

struct CalibrationRun {
  // The closed form, when it succeeded (closed_form_message says why not).
  bool closed_form_ok = false;
  std::string closed_form_message;
  ChainClosedForm closed_form;
  // Where its parts came from, e.g. "intrinsics: planar homographies ...;
  // hand-eye: AX = XB; stations: all postures at once".
  std::string closed_form_variant;
  CalibrationEstimate closed_form_estimate;
  // Every seed refined, and those that could not be made ("name: why").
  std::vector<NamedSeed> seeds;
  std::vector<std::string> unavailable_seeds;
  RefineResult refine;
  // How many solves ran, and why the other seeds were (not) tried.
  int solves = 0;
  std::string seed_policy;
  // The trial's outcome in words (CalibrationOptions::distortion_trial),
  // empty when none ran, and when the data call for the richer lens model
  // its fit: the answer stays `refine`, the uncertainty takes the
  // difference into its sigmas (UncertaintyOptions::model_alternative).
  std::optional<CalibrationEstimate> lens_alternative;
  std::string lens_alternative_name;  // "p1, p2, k3"
  std::string distortion_trial;
  // The search for other minima (CalibrationOptions::search): whether the
  // answer moved to a lower one, and the ambiguities it found.
  GlobalSearchSummary search;
};

// The closed form alone (its variants compared by the whole chain's
// reprojection RMS, never by ground truth).
StatusOr<ChainClosedForm> BestClosedForm(const Dataset& dataset, const CalibrationOptions& options);
// "intrinsics: ...; hand-eye: ...; stations: ..." of a closed form.
std::string ClosedFormDescription(const ChainClosedForm& closed_form);

// Closed form then refinement. Fails only when the refinement cannot run
// (every seed bad, options invalid, the observability check refusing); a
// failed closed form is reported in the run, not fatal.
StatusOr<CalibrationRun> CalibrateDataset(const Dataset& dataset, const CalibrationOptions& options);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_CALIBRATION_H_

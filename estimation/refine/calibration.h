// The main job on one dataset: the paper's closed form (estimation/
// closed_form_seed.h), then the joint refinement (estimation/refine/refine.h
// Refine) seeded from it and from the dataset's own seeds (nominal values,
// per-view PnP), the lowest-cost seed winning. activecal_calibrate, the
// experiments and the planner all run this.
#ifndef ACTIVECAL_ESTIMATION_CALIBRATION_H_
#define ACTIVECAL_ESTIMATION_CALIBRATION_H_

#include <string>
#include <vector>

#include "estimation/refine/refine.h"
#include "estimation/closed_form/closed_form_seed.h"
#include "estimation/dataset/dataset.h"
#include "geometry/status.h"

namespace activecal {

struct CalibrationOptions {
  RefineOptions refine;
  // The paper's closed form estimates f and S in every view. Far from a
  // small landmark (weak perspective) a single view cannot separate f from
  // distance, so the closed form is also run with the nominal f and S as
  // known intrinsics, and the variant whose prediction through the whole
  // chain (base, arm, hand-eye) reprojects best wins; both seed the refinement.
  ClosedFormOptions closed_form;
  bool also_try_nominal_intrinsics = true;
  // Offer the dataset's nominal values and the per-view PnP chain
  // (DatasetSeeds, estimation/refine/seeds.h) as refinement seeds.
  bool seed_from_nominal = true;
  bool seed_from_pnp = true;
  // Offer the closed form as a refinement seed (besides nominal and PnP).
  // Which seeds are all refined (multi-start) is refine.refine_every_seed.
  bool seed_from_closed_form = true;
  // Also offer the OpenCV pipeline's estimate (estimation/refine/opencv_baseline.h:
  // calibrateCamera, then calibrateRobotWorldHandEye) as a seed. Where the
  // nominal hand-eye is far from the truth and the closed form fails (a real
  // arm with its camera mounted at 90 degrees), it is the seed near the
  // global minimum; elsewhere its higher cost leaves it unused.
  bool seed_from_opencv = true;
  // ... on datasets of at most this many observations: calibrateCamera's
  // normal equations are dense in every view's pose, so its time grows with
  // the cube of the views (240 corridor views: minutes).
  int opencv_seed_max_observations = 100;

  Status Validate() const;
};

struct CalibrationRun {
  // The closed form, when it succeeded (closed_form_message says why not).
  bool closed_form_ok = false;
  std::string closed_form_message;
  ClosedFormSeed closed_form;
  // "estimated intrinsics" or "nominal intrinsics": which variant won.
  std::string closed_form_variant;
  CalibrationEstimate closed_form_estimate;
  // Every seed offered to the refinement, and those that could not be made
  // ("name: why").
  std::vector<NamedSeed> seeds;
  std::vector<std::string> unavailable_seeds;
  RefineResult refine;
};

// The closed form as a full estimate: its camera and stations, the dataset's
// nominal hand_from_camera, landmark and zero joint offsets.
CalibrationEstimate EstimateFromClosedForm(const Dataset& dataset, const ClosedFormSeed& seed);

// The closed form alone: both variants above, the better by chain
// reprojection RMS (never by ground truth).
StatusOr<ClosedFormSeed> BestClosedForm(const Dataset& dataset, const CalibrationOptions& options,
                                        std::string* variant = nullptr,
                                        std::vector<NamedSeed>* all_as_seeds = nullptr);

// Closed form then refinement. Fails only when the refinement cannot run
// (every seed bad, options invalid, the observability check refusing); a
// failed closed form is reported in the run, not fatal.
StatusOr<CalibrationRun> CalibrateDataset(const Dataset& dataset, const CalibrationOptions& options);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CALIBRATION_H_

// The main job on one dataset: the paper's closed form (estimation/
// closed_form_seed.h), then the joint refinement (estimation/refine/refine.h
// Refine) seeded from it and from the dataset's own seeds (nominal values,
// per-view PnP), the lowest-cost seed winning. activecal_calibrate, the
// experiments and the planner all run this.
#ifndef ACTIVECAL_ESTIMATION_REFINE_CALIBRATION_H_
#define ACTIVECAL_ESTIMATION_REFINE_CALIBRATION_H_

#include <string>
#include <vector>

#include "estimation/refine/refine.h"
#include "estimation/refine/seeds.h"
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
  // The refinement's seeds (estimation/refine/seeds.h): which kinds, and the
  // size up to which the OpenCV pipeline runs. Where the nominal hand-eye
  // is far from the truth and the closed form fails (a real arm with its
  // camera mounted at 90 degrees), the OpenCV seed is the one near the
  // global minimum; elsewhere its higher cost leaves it unused. Which seeds
  // are all refined (multi-start) is refine.driver.refine_every_seed.
  SeedOptions seeds;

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

// The closed form alone: both variants above, the better by chain
// reprojection RMS (never by ground truth).
// `variants` (may be null) receives every variant that succeeded, named as
// its seed ("closed_form", "closed_form_nominal_intrinsics").
StatusOr<ClosedFormSeed> BestClosedForm(const Dataset& dataset, const CalibrationOptions& options,
                                        std::string* variant = nullptr,
                                        std::vector<ClosedFormVariant>* variants = nullptr);

// Closed form then refinement. Fails only when the refinement cannot run
// (every seed bad, options invalid, the observability check refusing); a
// failed closed form is reported in the run, not fatal.
StatusOr<CalibrationRun> CalibrateDataset(const Dataset& dataset, const CalibrationOptions& options);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_CALIBRATION_H_

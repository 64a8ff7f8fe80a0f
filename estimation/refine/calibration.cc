#include "estimation/refine/calibration.h"

#include <optional>

namespace activecal {

Status CalibrationOptions::Validate() const {
  for (const Status& s : {refine.Validate(), closed_form.Validate(), seeds.Validate()}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

StatusOr<ClosedFormSeed> BestClosedForm(const Dataset& dataset, const CalibrationOptions& options,
                                        std::string* variant, std::vector<ClosedFormVariant>* variants) {
  auto estimated = SeedFromClosedForm(dataset, options.closed_form);
  std::optional<ClosedFormSeed> nominal;
  if (options.also_try_nominal_intrinsics && options.closed_form.solver.estimate_intrinsics) {
    ClosedFormOptions known = options.closed_form;
    known.solver.estimate_intrinsics = false;
    auto k = SeedFromClosedForm(dataset, known);
    if (k.ok()) nominal = *k;
  }
  if (variants != nullptr) {
    if (estimated.ok()) variants->push_back(ClosedFormVariant{"closed_form", *estimated});
    if (nominal) variants->push_back(ClosedFormVariant{"closed_form_nominal_intrinsics", *nominal});
  }
  const bool use_nominal =
      nominal && (!estimated.ok() || nominal->reprojection_rms_px < estimated->reprojection_rms_px);
  if (variant != nullptr) *variant = use_nominal ? "nominal intrinsics" : "estimated intrinsics";
  if (use_nominal) return *nominal;
  return estimated;
}

StatusOr<CalibrationRun> CalibrateDataset(const Dataset& dataset, const CalibrationOptions& options) {
  const Status valid = options.Validate();
  if (!valid.ok()) return valid;
  CalibrationRun run;
  std::vector<ClosedFormVariant> variants;
  auto closed_form = BestClosedForm(dataset, options, &run.closed_form_variant, &variants);
  if (closed_form.ok()) {
    run.closed_form_ok = true;
    run.closed_form = *closed_form;
    run.closed_form_estimate = EstimateFromClosedForm(dataset, run.closed_form);
  } else {
    run.closed_form_message = closed_form.message();
  }
  // Between stages, the caller's stop predicate (the stages themselves poll
  // it where they can: RANSAC and the solver; OpenCV's calibration cannot).
  if (options.refine.driver.StopRequested()) return Status::Error("interrupted");
  run.seeds = MakeSeeds(dataset, options.seeds, variants, run.closed_form_message, &run.unavailable_seeds);
  if (options.refine.driver.StopRequested()) return Status::Error("interrupted");
  if (run.seeds.empty()) {
    std::string why;
    for (const std::string& u : run.unavailable_seeds) why += (why.empty() ? "" : "; ") + u;
    return Status::Error("no seed can be made (" + why + ")");
  }
  auto refined = Refine(dataset, run.seeds, options.refine);
  if (!refined.ok()) return refined.status();
  run.refine = std::move(refined).value();
  return run;
}

}  // namespace activecal

#include "estimation/refine/calibration.h"

#include "estimation/refine/opencv_baseline.h"

#include <optional>

#include "estimation/refine/seeds.h"

namespace activecal {

Status CalibrationOptions::Validate() const {
  const Status refine_status = refine.Validate();
  if (!refine_status.ok()) return refine_status;
  std::string why;
  if (!closed_form.Valid(&why)) return Status::Error("closed-form options: " + why);
  return Status::Ok();
}

CalibrationEstimate EstimateFromClosedForm(const Dataset& dataset, const ClosedFormSeed& seed) {
  CalibrationEstimate e = NominalCalibration(dataset);
  e.camera = seed.camera;
  e.camera.width = dataset.camera.width;
  e.camera.height = dataset.camera.height;
  e.hand_from_camera = seed.hand_from_camera;
  e.world_from_base = seed.world_from_base;
  return e;
}

StatusOr<ClosedFormSeed> BestClosedForm(const Dataset& dataset, const CalibrationOptions& options,
                                        std::string* variant, std::vector<NamedSeed>* all_as_seeds) {
  auto estimated = SeedFromClosedForm(dataset, options.closed_form);
  std::optional<ClosedFormSeed> nominal;
  if (options.also_try_nominal_intrinsics && options.closed_form.solver.estimate_intrinsics) {
    ClosedFormOptions known = options.closed_form;
    known.solver.estimate_intrinsics = false;
    auto k = SeedFromClosedForm(dataset, known);
    if (k.ok()) nominal = *k;
  }
  if (all_as_seeds != nullptr) {
    // Each variant, and its robust station pick where that differs from the
    // paper's mean (ClosedFormOptions::robust_station_choice).
    auto offer = [&](const std::string& name, const ClosedFormSeed& seed) {
      NamedSeed plain{name, EstimateFromClosedForm(dataset, seed)};
      if (seed.robust_differs) {
        NamedSeed robust{name + "_robust", plain.estimate};
        robust.estimate.world_from_base = seed.robust_world_from_base;
        all_as_seeds->push_back(std::move(plain));
        all_as_seeds->push_back(std::move(robust));
      } else {
        all_as_seeds->push_back(std::move(plain));
      }
    };
    if (estimated.ok()) offer("closed_form", *estimated);
    if (nominal) offer("closed_form_nominal_intrinsics", *nominal);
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
  std::vector<NamedSeed> seeds;
  for (NamedSeed& seed : DatasetSeeds(dataset, &run.unavailable_seeds)) {
    const bool wanted = seed.name == "nominal" ? options.seed_from_nominal
                        : seed.name == "pnp"   ? options.seed_from_pnp
                                               : true;
    if (wanted) seeds.push_back(std::move(seed));
  }
  std::vector<NamedSeed> variants;
  auto closed_form = BestClosedForm(dataset, options, &run.closed_form_variant, &variants);
  if (closed_form.ok()) {
    run.closed_form_ok = true;
    run.closed_form = *closed_form;
    run.closed_form_estimate = EstimateFromClosedForm(dataset, run.closed_form);
    if (options.seed_from_closed_form) seeds.insert(seeds.end(), variants.begin(), variants.end());
  } else {
    run.closed_form_message = closed_form.message();
    run.unavailable_seeds.push_back("closed_form: " + closed_form.message());
  }
  // Between stages, the caller's stop predicate (the stages themselves poll
  // it where they can: RANSAC and the solver; OpenCV's calibration cannot).
  const auto stop = [&options]() { return options.refine.driver.should_stop && options.refine.driver.should_stop(); };
  if (stop()) return Status::Error("interrupted");
  if (options.seed_from_opencv &&
      static_cast<int>(dataset.observations.size()) <= options.opencv_seed_max_observations) {
    auto opencv = RunOpenCvBaseline(dataset);
    bool all_stations = opencv.ok();
    if (opencv.ok()) {
      for (bool ok : opencv->station_ok) all_stations = all_stations && ok;
    }
    if (all_stations) {
      CalibrationEstimate e = NominalCalibration(dataset);
      e.camera = opencv->camera;
      e.hand_from_camera = opencv->hand_from_camera;
      e.world_from_base = opencv->world_from_base;
      seeds.push_back(NamedSeed{"opencv", e});
    } else {
      run.unavailable_seeds.push_back("opencv: " + (opencv.ok() ? std::string("a station has too few usable views")
                                                                : opencv.message()));
    }
  }
  if (stop()) return Status::Error("interrupted");
  if (seeds.empty()) {
    std::string why;
    for (const std::string& u : run.unavailable_seeds) why += (why.empty() ? "" : "; ") + u;
    return Status::Error("no seed can be made (" + why + ")");
  }
  auto refined = Refine(dataset, seeds, options.refine);
  if (!refined.ok()) return refined.status();
  run.refine = std::move(refined).value();
  run.seeds = std::move(seeds);
  return run;
}

}  // namespace activecal

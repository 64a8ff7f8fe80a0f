// Seeds for the joint refinement (estimation/refine/problem.h), each a full
// CalibrationEstimate, to be costed and the best one used (Refine in
// estimation/refine/refine.h). The kinds, and the names the seeds carry:
//  - nominal ("nominal"): the dataset's nominal camera and hand_from_camera
//    and the stations' odometry (fails when a station has none);
//  - pnp ("pnp"): the nominal camera and hand-eye, every view's camera pose
//    from OpenCV's solvePnP (SQPNP) on its points, each station's base pose
//    from eq. (6) inverted and averaged over its postures (MeanPose),
//    projected onto the floor for planar bases;
//  - closed_form ("closed_form"): the closed form of the whole chain
//    (estimation/closed_form/chain_closed_form.h), made by the caller;
//  - opencv ("opencv"): the OpenCV pipeline's estimate (opencv_baseline.h),
//    on datasets small enough for calibrateCamera.
// MakeSeeds is the one place they are assembled.
#ifndef ACTIVECAL_ESTIMATION_REFINE_SEEDS_H_
#define ACTIVECAL_ESTIMATION_REFINE_SEEDS_H_

#include <array>
#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "estimation/refine/refine.h"
#include "geometry/status.h"

namespace activecal {

enum class SeedKind { kNominal, kPnp, kClosedForm, kOpenCv };
inline constexpr int kNumSeedKinds = 4;
// "nominal", "pnp", "closed_form", "opencv".
const char* SeedKindName(SeedKind kind);

// Which kinds of seed the refinement starts from: all by default.
struct SeedSelection {
  std::array<bool, kNumSeedKinds> use = {true, true, true, true};

  bool Uses(SeedKind kind) const { return use[static_cast<int>(kind)]; }
  void Set(SeedKind kind, bool on) { use[static_cast<int>(kind)] = on; }
  bool Any() const;
  // Exactly the named kinds ("nominal", "pnp", "closed_form", "opencv");
  // an unknown name is an error naming it and the known ones.
  static StatusOr<SeedSelection> FromNames(const std::vector<std::string>& names);
};

struct SeedOptions {
  SeedSelection kinds;
  // The opencv seed only on datasets of at most this many observations:
  // calibrateCamera's normal equations are dense in every view's pose, so its
  // time grows with the cube of the views (240 corridor views: minutes).
  int opencv_max_observations = 100;

  Status Validate() const;
};

// The seeds of options.kinds in a fixed order: nominal, pnp, the closed
// form (when given: `closed_form` may be null, with closed_form_failure
// saying why), opencv. Each that cannot be made is listed in `unavailable`
// as "name: why".
std::vector<NamedSeed> MakeSeeds(const Dataset& dataset, const SeedOptions& options,
                                 const CalibrationEstimate* closed_form, const std::string& closed_form_failure,
                                 std::vector<std::string>* unavailable);

StatusOr<CalibrationEstimate> NominalSeed(const Dataset& dataset);

// Station poses from per-view PnP with the camera and hand-eye of `base`.
// Fails when a station has no view with at least 4 points.
StatusOr<CalibrationEstimate> PnpSeed(const Dataset& dataset, const CalibrationEstimate& base);

// Station poses from given per-observation world_from_camera (e.g. a closed
// form), with the camera and hand-eye of `base`: eq. (6) inverted, averaged.
StatusOr<CalibrationEstimate> SeedFromCameraPoses(const Dataset& dataset,
                                                  const CalibrationEstimate& base,
                                                  const std::vector<Rigid3d>& world_from_camera);

// The seeds that can be made from the dataset alone (nominal, pnp): MakeSeeds
// with those two kinds.
std::vector<NamedSeed> DatasetSeeds(const Dataset& dataset, std::vector<std::string>* unavailable);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_SEEDS_H_

// Seeds for the joint refinement (estimation/refine/problem.h), each a full
// CalibrationEstimate, to be costed and the best one used (Refine in
// estimation/refine/refine.h):
//  - "nominal": the dataset's nominal camera and hand_from_camera and the
//    stations' odometry (fails when a station has none);
//  - "pnp": the nominal camera and hand-eye, every view's camera pose from
//    OpenCV's solvePnP (SQPNP) on its points, each station's base pose from
//    eq. (6) inverted and averaged over its postures (MeanPose), projected
//    onto the floor for planar bases;
//  - "closed_form": the paper's closed form (estimation/closed_form/closed_form_seed.h),
//    added by the caller when available.
#ifndef ACTIVECAL_ESTIMATION_BUNDLE_SEED_H_
#define ACTIVECAL_ESTIMATION_BUNDLE_SEED_H_

#include <vector>

#include "estimation/refine/refine.h"
#include "estimation/dataset/dataset.h"
#include "geometry/status.h"

namespace activecal {

StatusOr<CalibrationEstimate> NominalSeed(const Dataset& dataset);

// Station poses from per-view PnP with the camera and hand-eye of `base`.
// Fails when a station has no view with at least 4 points.
StatusOr<CalibrationEstimate> PnpSeed(const Dataset& dataset, const CalibrationEstimate& base);

// Station poses from given per-observation world_from_camera (e.g. a closed
// form), with the camera and hand-eye of `base`: eq. (6) inverted, averaged.
StatusOr<CalibrationEstimate> SeedFromCameraPoses(const Dataset& dataset,
                                                  const CalibrationEstimate& base,
                                                  const std::vector<Rigid3d>& world_from_camera);

// Every seed that can be made from the dataset alone ("nominal", "pnp"),
// with the reasons for those that cannot.
std::vector<NamedSeed> DatasetSeeds(const Dataset& dataset, std::vector<std::string>* unavailable);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_BUNDLE_SEED_H_

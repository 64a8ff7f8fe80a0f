// The reprojection error of a whole-chain estimate (intrinsics, hand-eye,
// every station) over every feature of a dataset, through eqs. 6-8 and the
// camera model of eqs. 1-5: how closed-form variants are compared, and how
// a closed form's result is reported. Points: the pixel error (2
// coordinates). Segments: the distance of each observed end point to the
// image of the 3-D line (2 coordinates, undistorted). Conics: each edge
// point's Sampson distance to the image conic of the circle or sphere (1
// coordinate, undistorted). A feature the chain puts behind the camera
// counts as kUnpredictablePx per coordinate.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_CHAIN_RESIDUALS_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_CHAIN_RESIDUALS_H_

#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"

namespace activecal {

inline constexpr double kUnpredictablePx = 1e6;

struct ChainResiduals {
  double rms_px = 0.0;              // over every coordinate
  long coordinates = 0;
  int unpredictable = 0;            // features behind a camera or not finite
  std::vector<double> view_rms_px;  // per observation (0 without features)
};

ChainResiduals EvaluateChain(const Dataset& dataset, const CalibrationEstimate& estimate);

// One observation's world_from_camera through the chain of `estimate`.
Rigid3d ChainWorldFromCamera(const Dataset& dataset, const CalibrationEstimate& estimate, int observation);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_CHAIN_RESIDUALS_H_

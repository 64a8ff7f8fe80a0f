// An estimate of every quantity the calibration estimates: the closed form's
// result (estimation/closed_form/), a refinement's seed or its result
// (estimation/refine/). Plain data over the dataset contract, so that every
// layer can produce, compare and write one; SI units, poses a_from_b.
#ifndef ACTIVECAL_ESTIMATION_DATASET_ESTIMATE_H_
#define ACTIVECAL_ESTIMATION_DATASET_ESTIMATE_H_

#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct CalibrationEstimate {
  Camera camera;
  int num_distortion = 2;  // 2: k1, k2 (the paper's model); 5: OpenCV's
  Rigid3d hand_from_camera;
  std::vector<Rigid3d> world_from_base;  // per station (planar: on the floor)
  Eigen::VectorXd joint_offsets;         // empty: zeros
  Rigid3d world_from_landmark;

  std::vector<Pose2d> PlanarStations() const;
};

// A finite, positive-focal estimate with one pose per station; says what is wrong.
Status CheckEstimate(const Dataset& dataset, const CalibrationEstimate& estimate);

// The nominal camera, hand-eye and landmark of the dataset, zero joint
// offsets, no stations.
CalibrationEstimate NominalCalibration(const Dataset& dataset);

// The ground truth as an estimate (camera, hand-eye, stations, landmark from
// the dataset, zero joint offsets).
CalibrationEstimate EstimateFromTruth(const Dataset& dataset, const GroundTruth& truth);

// An estimate against the ground truth. Planar bases: the horizontal
// position error and the heading error on the floor; spatial bases: the
// translation error and the rotation angle between the poses.
struct EstimateErrors {
  std::vector<double> position_m;   // per station
  std::vector<double> heading_rad;  // per station, >= 0
  double position_rms_m = 0.0;      // over the stations; 0 for none
  double heading_rms_rad = 0.0;
  double focal_length = 0.0;        // estimate - truth, f's unit
  double focal_rel = 0.0;           // (estimate - truth) / truth
  double scale_x = 0.0;             // estimate - truth
  bool AllFinite() const;
};
EstimateErrors CompareWithTruth(const CalibrationEstimate& estimate, const GroundTruth& truth);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DATASET_ESTIMATE_H_

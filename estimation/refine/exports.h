// The calibrated transforms in the forms a robot stack takes them
// (datasets/FORMAT.md, "Exports"), written beside the result:
//
//   the hand-eye   eye_in_hand: hand -> camera (hand_from_camera);
//                  eye_to_hand: base -> camera (our hand_from_camera is
//                  base_from_camera there, estimation/dataset/dataset.h)
//   the target     a fixed arm (one spatial station): eye_in_hand base ->
//                  target, eye_to_hand hand -> target (the station inverted,
//                  times world_from_landmark)
//
// each as a 4x4 matrix (row by row), the translation in m, the quaternion in
// both orders (labelled: xyzw as ROS and Eigen's coefficients, wxyz as this
// project and Ceres), roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll), as
// URDF), a URDF <joint> element and the ROS 1 and ROS 2
// static_transform_publisher lines, all with 17 significant digits, so that
// every form reads back to the estimate to about 1e-16. Frame names come from
// the dataset's robot.frames (defaults: base_link, tool0,
// camera_optical_frame, calibration_target): the camera frame is the optical
// one (x right, y down, z forward), as the project's camera model.
#ifndef ACTIVECAL_ESTIMATION_REFINE_EXPORTS_H_
#define ACTIVECAL_ESTIMATION_REFINE_EXPORTS_H_

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"
#include "estimation/refine/uncertainty.h"
#include "geometry/rigid3.h"

namespace activecal {

struct ExportedTransform {
  std::string name;    // "hand_eye", "target"
  std::string parent;  // frame names
  std::string child;
  Rigid3d parent_from_child;
  bool has_sigma = false;
  Eigen::Vector3d translation_sigma_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Zero();
};

// A camera driver whose optical frame already has a parent (camera_link,
// published by the driver's own URDF): the hand-eye is then wanted to that
// parent, hand_from_link = hand_from_optical * optical_from_link.
struct CameraLinkExport {
  std::string name;  // the link frame ("camera_link"); empty: no such export
  // The driver's link_from_optical (what `tf2_echo LINK OPTICAL` prints);
  // by default REP 103's: optical x right, y down, z forward in a link
  // frame x forward, y left, z up, no offset.
  Rigid3d link_from_optical = Rep103LinkFromOptical();

  static Rigid3d Rep103LinkFromOptical();
};

// The transforms to export for this dataset and estimate (sigmas from
// `uncertainty` when given, may be null). With a camera link, a third one,
// "hand_eye_link", from the hand (eye-to-hand: the base) to the link; it
// carries no sigma (the hand-eye's are about the optical frame's axes).
std::vector<ExportedTransform> ExportedTransforms(const Dataset& dataset, const CalibrationEstimate& estimate,
                                                  const UncertaintySummary* uncertainty,
                                                  const CameraLinkExport& link = {});

// The refined intrinsics as ROS camera_info YAML (camera_calibration_parsers'
// format, what a driver's camera_info_url loads): camera_matrix, plumb_bob
// distortion_coefficients (k1, k2, p1, p2, k3), rectification identity,
// projection [K | 0], 17 significant digits (read back to 1e-12 and better).
std::string CameraInfoYaml(const Camera& camera, const std::string& camera_name);

// The hand-eye as easy_handeye's saved calibration (its ROS 1 file:
// parameters {eye_on_hand, robot_base_frame, robot_effector_frame,
// tracking_base_frame, tracking_marker_frame} and transformation {x, y, z,
// qx, qy, qz, qw}: effector_from_camera eye-in-hand, base_from_camera
// eye-to-hand), with the link frame as tracking_base_frame when exported.
YAML::Node EasyHandeyeDocument(const Dataset& dataset, const std::vector<ExportedTransform>& transforms);

// The forms of one transform.
std::string UrdfJointElement(const ExportedTransform& t);
std::string Ros2StaticTransformLine(const ExportedTransform& t);
std::string Ros1StaticTransformLine(const ExportedTransform& t);

// The exports file (FILE-stem_exports.yaml): format activecal-exports/1 and
// one entry per transform with every form.
YAML::Node ExportsDocument(const std::vector<ExportedTransform>& transforms);
// A URDF robot holding the transforms as fixed joints between their links
// (FILE-stem_exports.urdf), readable by any URDF parser.
std::string ExportsUrdf(const std::vector<ExportedTransform>& transforms);
// What the program prints: per transform the translation in mm, the
// rotation as roll, pitch, yaw in degrees and the quaternion, with sigmas.
std::string ExportsSummaryText(const std::vector<ExportedTransform>& transforms);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_EXPORTS_H_

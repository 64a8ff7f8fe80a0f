// The dataset contract shared by every estimator and tool (datasets/FORMAT.md).
//
// A dataset is a folder holding dataset.yaml or dataset.json, optional
// images/, and optionally ground_truth.yaml|json that estimators never read.
// These structs mirror the file one to one; ReadDataset/WriteDataset in
// estimation/dataset/dataset_io.h convert. SI units throughout; every pose named
// a_from_b maps frame-b coordinates into frame a.
#ifndef ACTIVECAL_ESTIMATION_DATASET_H_
#define ACTIVECAL_ESTIMATION_DATASET_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/target_description.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"
#include "kinematics/frame_chain.h"

namespace activecal {

inline constexpr const char* kDatasetFormat = "activecal-dataset/1";
inline constexpr const char* kGroundTruthFormat = "activecal-ground-truth/1";

// camera: nominal values, starting guesses, not truth.
struct CameraSection {
  int width = 0, height = 0;  // image_size
  // pixel_pitch is optional in the file: without it f is in pixels (dx = dy = 1).
  bool has_pixel_pitch = false;
  // The paper's radial model writes 2 distortion numbers, OpenCV's 5.
  int num_distortion = 2;
  Camera camera;  // f, S, cx, cy, dx, dy, distortion, width, height
};

// The camera a calibration starts from when no intrinsics are given: f = the
// image width in pixels (about a 53 deg horizontal field of view, the middle
// of what lenses on arms have), S = 1, the centre in the middle of the image
// ((w - 1) / 2, (h - 1) / 2 in OpenCV's pixel-centre convention), unit pixel
// pitch, no distortion. Every importer and the API start from this one guess.
Camera NominalCamera(int width, int height);

struct Circle3d {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double radius = 0.0;
};

struct Sphere3d {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// landmark: known a priori, in the landmark's own frame.
struct LandmarkSection {
  Rigid3d world_from_landmark;
  // The calibration target the features below were expanded from (the
  // `landmark.target` extension): it tells an image dataset's detector what to
  // look for. The points, segments and circles are always filled in.
  std::optional<TargetDescription> target;
  std::vector<Eigen::Vector3d> points;           // index = point id
  std::vector<std::pair<int, int>> segments;     // point ids; index = segment id
  std::vector<Circle3d> circles;
  std::vector<Sphere3d> spheres;
};

// Where the camera is (the `robot.setup` extension, datasets/FORMAT.md). The
// chain is the same in both; the setup says what its parts are physically.
//   eye_in_hand  the camera on the hand: observations give base_from_hand,
//                hand_from_camera is the hand-eye transform, a fixed arm's
//                station (world = landmark frame) is landmark_from_base.
//   eye_to_hand  the camera fixed, the landmark on the hand: the chain is
//                the eye-in-hand one read backwards, so observations give
//                hand_from_base, `hand_from_camera` is base_from_camera and
//                the station is landmark_from_hand.
enum class HandEyeSetup { kEyeInHand, kEyeToHand };
const char* HandEyeSetupName(HandEyeSetup setup);  // "eye_in_hand", "eye_to_hand"

// The names of the physical frames (the `robot.frames` extension), used to
// label exported transforms (URDF joints, ROS static transforms).
struct FrameNames {
  std::string base = "base_link";
  std::string hand = "tool0";
  std::string camera = "camera_optical_frame";  // x right, y down, z forward (ROS optical frame)
  std::string landmark = "calibration_target";
};

// Whether `name` is a ROS name usable as a tf frame id: 1 to 255
// characters, a letter, '_' or '/' first, then letters, digits, '_' and
// '/' (ROS wiki, Names). Frame names go into exported shell command lines,
// URDF and YAML: nothing else may reach them (the reader refuses it).
bool ValidFrameName(const std::string& name);

struct RobotSection {
  RobotModel model;  // base type, base_from_arm, arm_dh, hand_from_camera (nominal)
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;  // robot.setup
  bool has_frames = false;                        // robot.frames given
  FrameNames frames;
  // robot.urdf, robot.base_link, robot.tip_link: the arm from a URDF file
  // (path as written, relative to the dataset folder) instead of arm_dh;
  // model.arm then holds the chain (kinematics/urdf_chain.h). `urdf_xml` is
  // the file's text, so that a dataset can be written elsewhere with it.
  std::string urdf;
  std::string urdf_xml;
  std::string base_link, tip_link;
};

struct Station {
  std::optional<Pose2d> odometry;  // optional starting guess (planar base)
  // Optional starting guess for base: spatial (a FORMAT.md extension).
  std::optional<Rigid3d> world_from_base;
};

struct PointObservation {
  int id = 0;  // landmark point id
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
};

struct SegmentObservation {
  int id = 0;  // landmark segment id
  // Any two image points on the imaged line.
  Eigen::Vector2d uv1 = Eigen::Vector2d::Zero();
  Eigen::Vector2d uv2 = Eigen::Vector2d::Zero();
};

struct ConicObservation {
  enum class Kind { kCircle, kSphere };
  Kind kind = Kind::kCircle;
  int id = 0;  // circle or sphere id
  std::vector<Eigen::Vector2d> edge;  // edge points, pixels
};

struct Observation {
  int station = 0;
  // Exactly one of joints and base_from_hand is given.
  std::optional<Eigen::VectorXd> joints;
  std::optional<Rigid3d> base_from_hand;
  std::string image;  // relative to the dataset folder; empty when absent
  std::vector<PointObservation> points;
  std::vector<SegmentObservation> segments;
  std::vector<ConicObservation> conics;
};

// An image an importer could not use, with why (dataset.yaml `left_out`,
// datasets/FORMAT.md): it travels with the dataset so that a calibration's
// report lists it beside the images used. Never read by estimators.
struct LeftOutImage {
  std::string image;   // as an observation's image: relative to the dataset folder
  std::string reason;  // "target not found", "size 640x480 differs from 1280x720"
};

struct Dataset {
  std::string name;
  CameraSection camera;
  LandmarkSection landmark;
  RobotSection robot;
  std::vector<Station> stations;
  std::vector<Observation> observations;
  std::vector<LeftOutImage> left_out;  // optional; empty for most datasets
};

// ground_truth.yaml|json: never read by estimators.
struct GroundTruth {
  Camera camera;  // focal_length, scale_x, principal_point, distortion
  int num_distortion = 2;
  Rigid3d hand_from_camera;
  // world_from_base per station; planar bases also keep (x, y, theta).
  std::vector<Pose2d> planar_stations;
  std::vector<Rigid3d> spatial_stations;
  BaseType base = BaseType::kPlanar;

  // world_from_base of station k, whatever the base type.
  Rigid3d WorldFromBase(size_t k) const {
    return base == BaseType::kPlanar ? PlanarToRigid3(planar_stations[k]) : spatial_stations[k];
  }
  size_t num_stations() const {
    return base == BaseType::kPlanar ? planar_stations.size() : spatial_stations.size();
  }
};

// base_from_hand of an observation: the controller's pose when given,
// otherwise forward kinematics of the joints (plus optional offsets).
Rigid3d ObservationBaseFromHand(const RobotModel& robot, const Observation& observation,
                                const Eigen::VectorXd* joint_offsets = nullptr);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DATASET_H_

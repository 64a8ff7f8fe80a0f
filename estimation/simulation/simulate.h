// The simulator: a scenario (camera truth, robot, landmark, stations, how many
// postures, noise, outliers, which features) becomes a dataset in the
// contract of estimation/dataset/dataset.h plus its ground truth. Deterministic:
// same scenario and seed, same dataset, same bytes when written.
//
// Scenario files (datasets/scenarios/*.yaml) are documented in
// datasets/FORMAT.md ("Scenario files").
#ifndef ACTIVECAL_ESTIMATION_SIMULATION_SIMULATE_H_
#define ACTIVECAL_ESTIMATION_SIMULATION_SIMULATE_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "estimation/simulation/posture_sampling.h"
#include "geometry/status.h"

namespace activecal {

struct Scenario {
  std::string name = "scenario";
  // The true camera; the dataset's nominal camera is this one perturbed by
  // the nominal_* errors below.
  CameraSection camera;
  LandmarkSection landmark;
  // The true robot; hand_from_camera here is the truth.
  RobotModel robot;
  std::vector<Pose2d> stations;            // true world_from_base, planar bases
  std::vector<Rigid3d> spatial_stations;   // true world_from_base, base: spatial
  int postures_per_station = 6;

  // Posture sampling: joint angles are drawn uniformly in each joint's
  // limits (or +-pi), then the arm is steered so the camera looks at the
  // landmark's centre up to aim_jitter_rad, and kept only when every landmark
  // point projects inside the image with `border_px` to spare and the
  // landmark spans at least min_extent_px.
  double aim_jitter_rad = 0.05;
  double border_px = 10.0;
  double min_extent_px = 8.0;
  // Give observations base_from_hand (as a controller reports it) instead of joints.
  bool give_base_from_hand = false;

  // Measurement model.
  double noise_px = 0.5;       // Gaussian sigma on every image coordinate
  double outlier_rate = 0.0;   // fraction of features displaced grossly
  double outlier_px = 30.0;    // outliers are displaced uniformly up to this
  bool points = true;
  bool segments = true;
  bool conics = false;
  int conic_edge_points = 40;  // edge points per imaged circle or sphere
  double joint_noise_rad = 0.0;  // noise on reported joint angles
  // The robot's pose error: each observation's features are made from the
  // flange at base_from_hand * Exp(omega, tau) (omega, tau in the flange
  // frame, each axis N(0, sigma^2)) while the dataset reports the nominal
  // joints or base_from_hand (estimation/refine/robot_noise.h's model).
  double robot_pose_sigma_m = 0.0;
  double robot_pose_sigma_rad = 0.0;

  // Nominal values written to the dataset (starting guesses).
  double nominal_focal_error = 0.02;     // relative error of the nominal f
  double nominal_center_error_px = 3.0;  // nominal principal point offset
  double nominal_hand_eye_rot_rad = 0.02;
  double nominal_hand_eye_trans_m = 0.005;
  double odometry_sigma_xy_m = 0.10;     // odometry guess noise (planar)
  double odometry_sigma_theta_rad = 0.03;
};

// Reads a scenario file; errors name the file, key path and reason.
StatusOr<Scenario> ReadScenario(const std::string& path);

struct Simulation {
  Dataset dataset;
  GroundTruth truth;
  // True world_from_camera of every observation, in dataset order.
  std::vector<Rigid3d> world_from_camera;
  // Which features were made outliers: (observation, "point"|"segment"|"conic", index).
  struct Outlier {
    int observation;
    std::string kind;
    int index;
  };
  std::vector<Outlier> outliers;
};

// Simulates the scenario with the given seed. Fails (with a message) when no
// posture with the landmark in view can be found for a station.
StatusOr<Simulation> Simulate(const Scenario& scenario, uint64_t seed);

// One more observation of the scenario from station `station` with the arm
// at joints `q` (the true robot, camera and station; no posture check): the
// features Simulate would record there, with the scenario's noise (pixel and
// joint) and outliers, drawn from `rng`. Used to take the image a planner
// asks for (estimation/planning/posture_loop.h).
Observation SimulateObservation(const Scenario& scenario, int station, const Eigen::VectorXd& q,
                                PortableRng& rng);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_SIMULATION_SIMULATE_H_

// Drawing arm postures that keep the whole landmark in view, shared by the
// simulator (estimation/simulation/simulate.h) and the posture planner
// (estimation/planning/posture_planner.h), so that both propose postures from the
// same distribution:
//
//  1. joint angles uniformly within each joint's limits (or +-pi);
//  2. the arm steered (damped Gauss-Newton on the joints, clamped to the
//     limits) so that the camera's optical axis points at the landmark's
//     centre up to an aim jitter;
//  3. kept only when the joints are within their limits and every landmark
//     point (circle samples, sphere contours) projects inside the image with
//     a border to spare, the landmark at least some pixels across.
//
// The camera pose of a posture is the frame chain of the paper's eq. (6).
#ifndef ACTIVECAL_ESTIMATION_SIMULATION_POSTURE_SAMPLING_H_
#define ACTIVECAL_ESTIMATION_SIMULATION_POSTURE_SAMPLING_H_

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"
#include "kinematics/frame_chain.h"

namespace activecal {

// A portable generator: mt19937_64 is specified bit for bit by the standard,
// while std::normal_distribution is not, so same seed gives same numbers on
// every standard library.
class PortableRng {
 public:
  explicit PortableRng(uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  double Normal() {  // Box-Muller
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  Eigen::Vector3d UnitVector() {
    Eigen::Vector3d v(Normal(), Normal(), Normal());
    const double n = v.norm();
    return n > 0.0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::UnitX();
  }

 private:
  std::mt19937_64 engine_;
};

// Centre of everything the landmark shows, in the world.
Eigen::Vector3d LandmarkCentreWorld(const LandmarkSection& landmark);

// Every 3-D point (camera frame) whose image must lie in view: landmark
// points, samples of each circle, and each sphere's occluding contour as
// seen from this camera.
std::vector<Eigen::Vector3d> VisibilityPointsCamera(const LandmarkSection& landmark,
                                                    const Rigid3d& camera_from_landmark);

// Whether the whole landmark is in view at a usable scale: every visibility
// point in front of the camera and inside the image with `border_px` to
// spare, the landmark's image at least `min_extent_px` across (largest side
// of its bounding box), and the camera outside every sphere.
bool LandmarkInView(const Camera& camera, const LandmarkSection& landmark,
                    const Rigid3d& camera_from_landmark, double border_px, double min_extent_px);

// Steers the joints so that the camera's optical axis points along
// `direction_camera` (a unit vector in the camera frame) at the target: the
// residual is the unit direction to the target in the camera frame minus the
// wanted one, minimised by damped Gauss-Newton with numeric derivatives and
// the joints clamped to their limits.
Eigen::VectorXd SteerToward(const RobotModel& robot, const Rigid3d& world_from_base,
                            const Eigen::Vector3d& target_world,
                            const Eigen::Vector3d& direction_camera, Eigen::VectorXd q);

// Steps 1 and 2 above: draws joints within the limits (num_joints uniforms),
// an aim direction within aim_jitter_rad of the optical axis (2 uniforms),
// and steers the arm toward `target_world`.
Eigen::VectorXd DrawSteeredPosture(PortableRng& rng, const RobotModel& robot,
                                   const Rigid3d& world_from_base,
                                   const Eigen::Vector3d& target_world, double aim_jitter_rad);

// Step 3: why a posture is kept or not.
enum class PostureCheck { kAccepted, kOutsideLimits, kNotInView };
struct PostureView {
  PostureCheck check = PostureCheck::kAccepted;
  Rigid3d base_from_hand;
  Rigid3d world_from_camera;
  Rigid3d camera_from_landmark;
};
PostureView CheckPosture(const RobotModel& robot, const Rigid3d& world_from_base,
                         const Camera& camera, const LandmarkSection& landmark, double border_px,
                         double min_extent_px, const Eigen::VectorXd& q);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_SIMULATION_POSTURE_SAMPLING_H_

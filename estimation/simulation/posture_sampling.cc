#include "estimation/simulation/posture_sampling.h"

#include "geometry/conic.h"

#include <algorithm>

#include <Eigen/Dense>

namespace activecal {
namespace {

double ClampToLimits(const DhJoint& j, double q) {
  return j.HasLimits() ? std::clamp(q, j.min_angle, j.max_angle) : q;
}

}  // namespace

Eigen::Vector3d LandmarkCentreWorld(const LandmarkSection& l) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& p : l.points) sum += p, ++n;
  for (const auto& c : l.circles) sum += c.center, ++n;
  for (const auto& s : l.spheres) sum += s.center, ++n;
  return l.world_from_landmark * (sum / std::max(n, 1));
}

std::vector<Eigen::Vector3d> VisibilityPointsCamera(const LandmarkSection& l,
                                                    const Rigid3d& camera_from_landmark) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : l.points) pts.push_back(camera_from_landmark * p);
  for (const auto& c : l.circles) {
    for (int k = 0; k < 16; ++k) {
      pts.push_back(camera_from_landmark * PointOnCircle3d(c.center, c.normal, c.radius, 2.0 * M_PI * k / 16));
    }
  }
  for (const auto& s : l.spheres) {
    // The sphere's great circle across the line of sight: a margin around
    // its outline (which lies inside it).
    const Eigen::Vector3d c = camera_from_landmark * s.center;
    for (int k = 0; k < 16; ++k) pts.push_back(PointOnCircle3d(c, c.normalized(), s.radius, 2.0 * M_PI * k / 16));
  }
  return pts;
}

bool LandmarkInView(const Camera& cam, const LandmarkSection& landmark,
                    const Rigid3d& camera_from_landmark, double border_px, double min_extent_px) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& p : VisibilityPointsCamera(landmark, camera_from_landmark)) {
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    if (!cam.Project(p, &uv, 1e-3) || !cam.InImage(uv, border_px)) return false;
    lo = lo.cwiseMin(uv);
    hi = hi.cwiseMax(uv);
  }
  for (const auto& sphere : landmark.spheres) {  // the camera must be outside each sphere
    if ((camera_from_landmark * sphere.center).norm() <= sphere.radius * 1.5) return false;
  }
  return (hi - lo).maxCoeff() >= min_extent_px;
}

Eigen::VectorXd SteerToward(const RobotModel& robot, const Rigid3d& world_from_base,
                            const Eigen::Vector3d& target_world,
                            const Eigen::Vector3d& direction_camera, Eigen::VectorXd q) {
  const int n = robot.arm.num_joints();
  auto residual = [&](const Eigen::VectorXd& qq) {
    const Rigid3d world_from_camera =
        WorldFromCamera(world_from_base, BaseFromHand(robot, qq), robot.hand_from_camera);
    const Eigen::Vector3d d = (world_from_camera.Inverse() * target_world).normalized();
    return Eigen::Vector3d(d - direction_camera);
  };
  double lambda = 1e-3;
  Eigen::Vector3d r = residual(q);
  for (int it = 0; it < 100 && r.norm() > 1e-12; ++it) {
    Eigen::Matrix<double, 3, Eigen::Dynamic> j(3, n);
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd qp = q;
      qp[k] += 1e-7;
      j.col(k) = (residual(qp) - r) / 1e-7;
    }
    const Eigen::MatrixXd h = j.transpose() * j + lambda * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd step = -h.ldlt().solve(j.transpose() * r);
    Eigen::VectorXd candidate = q + step;
    for (int k = 0; k < n; ++k) candidate[k] = ClampToLimits(robot.arm.joints()[k], candidate[k]);
    const Eigen::Vector3d rc = residual(candidate);
    if (rc.norm() < r.norm()) {
      q = candidate;
      r = rc;
      lambda = std::max(lambda * 0.3, 1e-9);
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) break;
    }
  }
  return q;
}

Eigen::VectorXd DrawSteeredPosture(PortableRng& rng, const RobotModel& robot,
                                   const Rigid3d& world_from_base,
                                   const Eigen::Vector3d& target_world, double aim_jitter_rad) {
  const int n = robot.arm.num_joints();
  Eigen::VectorXd q(n);
  for (int j = 0; j < n; ++j) {
    const DhJoint& joint = robot.arm.joints()[j];
    q[j] = joint.HasLimits() ? rng.Uniform(joint.min_angle, joint.max_angle)
                             : rng.Uniform(-M_PI, M_PI);
  }
  const double jitter = aim_jitter_rad;
  // Kept as one expression, as the simulator always had it: the order in
  // which the compiler evaluates the two draws is then unchanged, and so
  // are the simulated datasets.
  const Eigen::Vector3d wanted =
      Eigen::Vector3d(std::tan(jitter * rng.Uniform(-1.0, 1.0)),
                      std::tan(jitter * rng.Uniform(-1.0, 1.0)), 1.0)
          .normalized();
  return SteerToward(robot, world_from_base, target_world, wanted, q);
}

PostureView CheckPosture(const RobotModel& robot, const Rigid3d& world_from_base,
                         const Camera& camera, const LandmarkSection& landmark, double border_px,
                         double min_extent_px, const Eigen::VectorXd& q) {
  PostureView v;
  if (!robot.arm.WithinLimits(q)) {
    v.check = PostureCheck::kOutsideLimits;
    return v;
  }
  v.base_from_hand = BaseFromHand(robot, q);
  v.world_from_camera = WorldFromCamera(world_from_base, v.base_from_hand, robot.hand_from_camera);
  v.camera_from_landmark = v.world_from_camera.Inverse() * landmark.world_from_landmark;
  v.check = LandmarkInView(camera, landmark, v.camera_from_landmark, border_px, min_extent_px)
                ? PostureCheck::kAccepted
                : PostureCheck::kNotInView;
  return v;
}

}  // namespace activecal

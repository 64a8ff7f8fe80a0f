#include "geometry/rigid3.h"

#include <algorithm>

#include <Eigen/SVD>
#include <glog/logging.h>

namespace activecal {

Rigid3d Rigid3d::FromAngleAxis(const Eigen::Vector3d& w, const Eigen::Vector3d& t) {
  const double angle = w.norm();
  if (angle < 1e-300) return Rigid3d(Eigen::Quaterniond::Identity(), t);
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)), t);
}

Eigen::Vector3d Rigid3d::AngleAxis() const {
  Eigen::AngleAxisd aa(rotation.normalized());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {  // Eigen may return angles in (pi, 2 pi)
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle;
}

Eigen::Matrix4d Rigid3d::Matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = RotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix<double, 3, 4> Rigid3d::Matrix3x4() const {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = RotationMatrix();
  m.col(3) = translation;
  return m;
}

double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // |w| of the relative quaternion; atan2 form is accurate at small angles.
  const Eigen::Quaterniond d = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RotationAngleBetween(Eigen::Quaterniond(ProjectToRotation(a)),
                              Eigen::Quaterniond(ProjectToRotation(b)));
}

Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double OrthonormalityError(const Eigen::Matrix3d& m) {
  const double e = (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return std::max(e, std::abs(m.determinant() - 1.0));
}

Eigen::Quaterniond MeanRotation(const std::vector<Eigen::Quaterniond>& rotations,
                                const std::vector<double>& weights) {
  CHECK(weights.empty() || weights.size() == rotations.size());
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  double total = 0.0;
  for (size_t i = 0; i < rotations.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    sum += w * rotations[i].normalized().toRotationMatrix();
    total += w;
  }
  if (rotations.empty() || total <= 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(ProjectToRotation(sum / total)).normalized();
}

Rigid3d MeanPose(const std::vector<Rigid3d>& poses, const std::vector<double>& weights) {
  CHECK(weights.empty() || weights.size() == poses.size());
  std::vector<Eigen::Quaterniond> rotations;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    rotations.push_back(poses[i].rotation);
    t += w * poses[i].translation;
    total += w;
  }
  if (poses.empty() || total <= 0.0) return Rigid3d();
  return Rigid3d(MeanRotation(rotations, weights), t / total);
}

double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);  // in [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

Rigid3d PlanarToRigid3(const Pose2d& p) {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ())),
                 Eigen::Vector3d(p.x, p.y, 0.0));
}

Pose2d Rigid3ToPlanar(const Rigid3d& world_from_base) {
  const Eigen::Vector3d x_axis = world_from_base.rotation * Eigen::Vector3d::UnitX();
  Pose2d p;
  p.x = world_from_base.translation.x();
  p.y = world_from_base.translation.y();
  p.theta = std::atan2(x_axis.y(), x_axis.x());
  return p;
}

}  // namespace activecal

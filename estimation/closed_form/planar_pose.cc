#include "estimation/closed_form/planar_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "estimation/closed_form/planar_intrinsics.h"

namespace activecal {
namespace {

// The rotation taking the z axis to the unit vector along a.
Eigen::Matrix3d RotationFromZTo(const Eigen::Vector3d& a) {
  const Eigen::Vector3d u = a.normalized();
  if (1.0 + u.z() < 1e-12) return Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  const double d = 1.0 / (1.0 + u.z());
  Eigen::Matrix3d r;  // maps u to z; its transpose is returned
  r << 1.0 - u.x() * u.x() * d, -u.x() * u.y() * d, -u.x(),  //
      -u.x() * u.y() * d, 1.0 - u.y() * u.y() * d, -u.y(),   //
      u.x(), u.y(), 1.0 - (u.x() * u.x() + u.y() * u.y()) * d;
  return r.transpose();
}

// The translation minimising the algebraic projection error for rotation r
// (plane points at z = 0): per point [1 0 -qx; 0 1 -qy] t = q rz - r_xy.
bool Translation(const std::vector<Eigen::Vector2d>& plane, const std::vector<Eigen::Vector2d>& q,
                 const Eigen::Matrix3d& r, Eigen::Vector3d* t) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < plane.size(); ++i) {
    const Eigen::Vector3d p = r.col(0) * plane[i].x() + r.col(1) * plane[i].y();
    const Eigen::RowVector3d ax(1.0, 0.0, -q[i].x()), ay(0.0, 1.0, -q[i].y());
    const double bx = q[i].x() * p.z() - p.x(), by = q[i].y() * p.z() - p.y();
    ata += ax.transpose() * ax + ay.transpose() * ay;
    atb += ax.transpose() * bx + ay.transpose() * by;
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return false;
  *t = ldlt.solve(atb);
  return t->allFinite();
}

// RMS of the normalised residuals; infinite when a point is not in front.
double Rms(const std::vector<Eigen::Vector2d>& plane, const std::vector<Eigen::Vector2d>& q, const Eigen::Matrix3d& r,
           const Eigen::Vector3d& t) {
  double sum = 0.0;
  for (size_t i = 0; i < plane.size(); ++i) {
    const Eigen::Vector3d p = r.col(0) * plane[i].x() + r.col(1) * plane[i].y() + t;
    if (!(p.z() > 0.0)) return std::numeric_limits<double>::infinity();
    sum += (p.head<2>() / p.z() - q[i]).squaredNorm();
  }
  return std::sqrt(sum / (2.0 * static_cast<double>(plane.size())));
}

}  // namespace

StatusOr<std::vector<PlanarPoseSolution>> SolvePlanarPose(const std::vector<Eigen::Vector3d>& landmark,
                                                          const std::vector<Eigen::Vector2d>& normalized) {
  const size_t n = landmark.size();
  if (n < 4 || normalized.size() != n) return Status::Error("a planar pose needs >= 4 point pairs");
  // The plane's frame: centred on the points, z along their normal.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : landmark) centroid += x;
  centroid /= static_cast<double>(n);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& x : landmark) scatter += (x - centroid) * (x - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (!(ev[2] > 0.0)) return Status::Error("the points coincide");
  if (!(ev[0] <= 1e-10 * ev[2])) return Status::Error("the points are not coplanar");
  Eigen::Matrix3d plane_from_landmark;
  plane_from_landmark.row(0) = eig.eigenvectors().col(2).transpose();
  plane_from_landmark.row(1) = eig.eigenvectors().col(1).transpose();
  plane_from_landmark.row(2) = plane_from_landmark.row(0).cross(plane_from_landmark.row(1));
  PlanarView view;
  view.plane.reserve(n);
  for (const Eigen::Vector3d& x : landmark) view.plane.push_back((plane_from_landmark * (x - centroid)).head<2>());
  view.uv = normalized;
  const auto homography = PlaneHomography(view);
  if (!homography.ok()) return homography.status();
  const Eigen::Matrix3d& h = *homography;
  if (!(std::abs(h(2, 2) - 1.0) < 1e-9)) return Status::Error("the plane's centre does not image (homography)");

  // IPPE's rotations from the homography's Jacobian at the plane's origin.
  const Eigen::Vector2d v(h(0, 2), h(1, 2));
  Eigen::Matrix2d j;
  j << h(0, 0) - h(2, 0) * h(0, 2), h(0, 1) - h(2, 1) * h(0, 2),  //
      h(1, 0) - h(2, 0) * h(1, 2), h(1, 1) - h(2, 1) * h(1, 2);
  const Eigen::Matrix3d rv = RotationFromZTo(Eigen::Vector3d(v.x(), v.y(), 1.0));
  Eigen::Matrix<double, 2, 3> project;
  project << 1.0, 0.0, -v.x(), 0.0, 1.0, -v.y();
  const Eigen::Matrix2d b = project * rv.leftCols<2>();
  if (!(std::abs(b.determinant()) > 1e-15)) return Status::Error("degenerate view of the plane");
  const Eigen::Matrix2d a = b.inverse() * j;
  const Eigen::Matrix2d aat = a * a.transpose();
  const double gamma = std::sqrt(0.5 * (aat(0, 0) + aat(1, 1) +
                                        std::sqrt((aat(0, 0) - aat(1, 1)) * (aat(0, 0) - aat(1, 1)) +
                                                  4.0 * aat(0, 1) * aat(0, 1))));
  if (!(gamma > 0.0) || !std::isfinite(gamma)) return Status::Error("degenerate view of the plane");
  const Eigen::Matrix2d rt = a / gamma;
  const double b0 = std::sqrt(std::max(0.0, 1.0 - rt(0, 0) * rt(0, 0) - rt(1, 0) * rt(1, 0)));
  double b1 = std::sqrt(std::max(0.0, 1.0 - rt(0, 1) * rt(0, 1) - rt(1, 1) * rt(1, 1)));
  // The columns (rt, b) are orthogonal: b0 b1 = -(rt00 rt01 + rt10 rt11), b0 >= 0.
  if (-rt(0, 0) * rt(0, 1) - rt(1, 0) * rt(1, 1) < 0.0) b1 = -b1;

  std::vector<PlanarPoseSolution> out;
  for (const double sign : {1.0, -1.0}) {
    const Eigen::Vector3d c1(rt(0, 0), rt(1, 0), sign * b0), c2(rt(0, 1), rt(1, 1), sign * b1);
    Eigen::Matrix3d m;
    m << c1, c2, c1.cross(c2);
    const Eigen::Matrix3d r = rv * m;
    Eigen::Vector3d t;
    if (!r.allFinite() || !Translation(view.plane, normalized, r, &t)) continue;
    PlanarPoseSolution s;
    s.rms = Rms(view.plane, normalized, r, t);
    const Eigen::Matrix3d rotation = r * plane_from_landmark;
    s.camera_from_landmark = Rigid3d(rotation, t - rotation * centroid);
    out.push_back(s);
  }
  if (out.empty()) return Status::Error("no finite pose");
  std::stable_sort(out.begin(), out.end(),
                   [](const PlanarPoseSolution& x, const PlanarPoseSolution& y) { return x.rms < y.rms; });
  return out;
}

}  // namespace activecal
